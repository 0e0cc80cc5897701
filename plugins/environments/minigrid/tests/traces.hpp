#pragma once
// Reads the reference traces recorded from Farama's MiniGrid (tests/traces/*.jsonl.gz, one
// episode a line; the format is in docs/minigrid.md).

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace imrl::minigrid::testing {

/// The folder of the trace files, set by the build.
inline std::filesystem::path trace_folder() { return IMRL_MINIGRID_TRACE_DIR; }

/// Every episode of one gzip JSONL file.
std::vector<nlohmann::json> read_trace_file(const std::filesystem::path& file);

/// "MiniGrid-DoorKey-8x8-v0" -> "DoorKey-8x8".
std::string family_name_of(const std::string& env_id);

} // namespace imrl::minigrid::testing
