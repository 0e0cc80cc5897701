#pragma once
/// A run directory's result in a few lines: what `imrl run` ends with and `imrl summary` prints.
/// Built from summary.json and, with variants, comparison.json, so that any command holding those
/// (a sweep just written, a run directory read back, gathered results) prints the same table.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace imrl::runtime {

/// The digest of `summary` (summary.json's content) and `comparison` (comparison.json's, or null
/// when there is none): per variant and event, the acquisition step (median, quartiles, seeds that
/// never acquired it), the final achievement rate and median steps; the comparison's headline (its
/// first metric group: per metric and variant the IQM, its interval and P(beats the baseline));
/// and `figures`, the folder of the figures ("" when there are none).
[[nodiscard]] nlohmann::json results_digest(const nlohmann::json& summary, const nlohmann::json& comparison,
                                            const std::string& figures);

/// The digest of the run directory `dir`: summary.json, comparison.json when present, figures/
/// when present. Throws user_error "summary.unreadable" when summary.json is missing or damaged.
[[nodiscard]] nlohmann::json read_results_digest(const std::filesystem::path& dir);

/// The digest as plain-text tables, one line each, ending with a newline.
[[nodiscard]] std::string format_digest(const nlohmann::json& digest);

} // namespace imrl::runtime
