#pragma once
/// A run's record: every field of a run_result in a compact binary form that reads back bit for
/// bit (doubles as their 64 bits), closed by a checksum. The run store keeps one file per run in
/// this form, and an isolated run sends its result to the parent process in it.

#include <imrl/runtime/runner.hpp>

#include <cstdint>
#include <string>
#include <string_view>

namespace imrl::runtime {

/// The record of `r`, a run of variant `variant`.
[[nodiscard]] std::string encode_run(const run_result& r, std::string_view variant);

/// `record` packed as the run store saves it: a magic, its size and its bytes compressed with zlib.
[[nodiscard]] std::string pack_record(std::string_view record);

/// The run_result that `bytes` records, packed or not (variant_index left 0, for the caller to set). Throws
/// std::runtime_error saying what is wrong when `bytes` is not one whole record of run
/// (`variant`, `seed`): truncated, damaged, another format version, or another run's.
[[nodiscard]] run_result decode_run(std::string_view bytes, std::string_view variant, std::uint64_t seed);

} // namespace imrl::runtime
