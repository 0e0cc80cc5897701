#pragma once
/// The learner's reports (learner::report()) in the run directory: each report is a JSON object
/// whose scalar members form one row of learner.csv and whose members that are arrays of flat
/// objects are tables, each written to learner_<name>.csv, every row prefixed with the run and the
/// training step of the report. A run digests each report into those rows as it is made
/// (digest_report); the files are written from the digests of every run (write_learner_reports).

#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/runner.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::runtime {

/// What is wrong with `report` as a report the host can write, or nullopt when it is one: an
/// object whose members are scalars (number, string, boolean, null) or arrays of objects whose
/// members are scalars; names of letters, digits and '_', none of them variant, seed, phase or step.
[[nodiscard]] std::optional<std::string> report_problem(const nlohmann::json& report);

/// `report`, of which report_problem finds nothing wrong, as the host keeps it (see
/// learner_report): digested in the run that made it, which then stores and sends on no JSON.
[[nodiscard]] learner_report digest_report(std::int64_t step, const nlohmann::json& report);

/// Whether a file of a run directory named `name` is one that write_learner_reports writes.
[[nodiscard]] bool is_learner_report_file(std::string_view name);

/// Writes learner.csv and every learner_<table>.csv of the runs' reports into `dir`: the columns
/// variant, seed, step, then every column any run's report gives the table, in the order they
/// first appear (a report's in the order of its JSON object, by name), then phase (the phase
/// the report was made in); cells as report_table has them. A file is written when some report has
/// the scalar or the table; a table present but empty in every report gives a file of its header.
/// Returns the names of the files written, which provenance.json records so that starting the
/// sweep over removes exactly these (a user's learner_notes.csv beside them is not imrl's).
std::vector<std::string> write_learner_reports(const std::filesystem::path& dir, const manifest& m,
                                               const std::vector<run_result>& results);

} // namespace imrl::runtime
