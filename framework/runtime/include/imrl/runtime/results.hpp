#pragma once
/// The run directory: tidy long-format CSV, summary.json, manifest.resolved.json and
/// provenance.json, each written atomically (temporary file, then rename).

#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/runner.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::runtime {

/// Writes `contents` to `file` so that `file` is either absent, its old self, or complete, and
/// no partly written file is left under any name if the process is killed meanwhile: the data goes
/// to an unnamed file (O_TMPFILE) that is given its name once complete and on disk (fsync). Where
/// the file system has no unnamed files, a hidden ".<name>.tmp-<pid>-<n>" beside it is renamed
/// instead. Throws user_error "io.write".
void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// Gives `file` the contents `contents` unless it exists: true when it was created, false when a
/// file of that name was there already (it is left as it was). Many processes, on one machine or
/// on several sharing a file system, may race to create one file: exactly one wins, and the file
/// appears complete or not at all. Throws user_error "io.write".
[[nodiscard]] bool create_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// Receives a file's contents piece by piece, in order.
using content_sink = std::function<void(std::string_view piece)>;
/// As above, for contents that `produce` hands to its sink in pieces, so that a large file is never
/// held in memory whole. `produce` may be called again (when the unnamed file cannot be used) and
/// must then produce the same contents.
void write_file_atomically(const std::filesystem::path& file, const std::function<void(const content_sink&)>& produce);

/// The name of the file that the hidden temporary named `name` (".<name>.tmp-<pid>-<n>", see
/// write_file_atomically) was written for, or "" when `name` is not such a temporary: a writer
/// killed mid-write can leave one, and only those are removed, not a user's ".index.tmp-9".
[[nodiscard]] std::string temporary_written_for(std::string_view name);

/// The files write_run_directory writes, by name (the figures are the plotting script's);
/// occupancy.csv only when the manifest records occupancy. The learner's reports add learner.csv
/// and learner_<table>.csv, named by the tables of the reports. "intrinsic.csv" is what run
/// directories held before intrinsic.csv.gz: a run started over in one removes it too.
inline constexpr std::array<const char*, 10> run_directory_files{
    "manifest.resolved.json", "provenance.json", "episodes.csv",  "intrinsic.csv.gz", "intrinsic_bins.json",
    "evaluation.csv",         "runs.csv",        "summary.json",  "occupancy.csv",    "intrinsic.csv"};

/// The width, in training steps, of intrinsic_bins.json's bins: Figure 2's default bin.
inline constexpr std::int64_t intrinsic_bin_steps = 250;

/// The phase (phases_of) that a row of the result files belongs to, found by its training step:
/// the `phase` column of every result file.
struct phase_index {
  std::vector<std::string> names;
  std::vector<std::int64_t> ends; ///< training steps taken when each phase ends, increasing
  /// The phase of a row at `step` steps taken, a phase's last step included (an intrinsic row, an
  /// evaluation, a learner report): the first phase ending at or after it.
  [[nodiscard]] const std::string& ending_at(std::int64_t step) const;
  /// The phase in which what began after `start` steps taken began (an episode): the first phase
  /// ending after it.
  [[nodiscard]] const std::string& starting_at(std::int64_t start) const;
};
[[nodiscard]] phase_index phase_index_of(const experiment& e);
/// phase_index_of each of m.variants, in order.
[[nodiscard]] std::vector<phase_index> phase_indices(const manifest& m);

/// Acquisition step of one event in one run: the first evaluation step at which the event is
/// achieved and from which it is achieved in at least 8 of the 10 evaluations starting there
/// (the window is all evaluations when there are fewer than 10). -1 when never acquired.
/// `achieved` and `steps` are per evaluation, in order.
[[nodiscard]] std::int64_t acquisition_step(const std::vector<bool>& achieved,
                                            const std::vector<std::int64_t>& steps);

/// Linear-interpolation quantile (numpy's default) of `values`; +inf values count as larger
/// than any other, and a quantile that lands on one is +inf.
[[nodiscard]] double quantile(std::vector<double> values, double q);

/// What provenance.json records besides the manifest.
struct provenance_info {
  std::string host_version;
  std::string git_commit;
  std::string compiler;
  std::string command_line;
  std::string started_at; ///< UTC, ISO 8601
  std::vector<std::string> resumed_at; ///< when the sweep was resumed (--resume), oldest first
  /// When the sweep ran in shards: each shard's record (run_store::shards()); else empty, and
  /// provenance.json has no "shards".
  nlohmann::json shards = nlohmann::json::array();
};

/// Everything the run directory holds: manifest.resolved.json, provenance.json, episodes.csv,
/// intrinsic.csv.gz (gzip: one row per salient-event occurrence is most of a run's output, and
/// packs about 17 times), intrinsic_bins.json (what Figure 2 draws), evaluation.csv, runs.csv, summary.json, when the manifest records occupancy,
/// occupancy.csv and, when the learner reports what it learned, learner.csv and
/// learner_<table>.csv.
/// `figure_inputs_written`, when given, is called as soon as the files the figure script reads are
/// written (manifest.resolved.json, evaluation.csv, intrinsic_bins.json and the learner's
/// reports), so that the figures can be drawn while the others are.
void write_run_directory(const std::filesystem::path& dir, const manifest& m,
                         const std::vector<run_result>& results, const provenance_info& info,
                         const std::function<void()>& figure_inputs_written = {});

/// summary.json's content: per variant and event, acquisition steps over seeds with median and
/// interquartile range, and the final achievement rate over the last 20 evaluations.
[[nodiscard]] nlohmann::json summarize(const manifest& m, const std::vector<run_result>& results);

/// UTC now as "2026-01-31T12:00:00Z".
[[nodiscard]] std::string utc_timestamp();

} // namespace imrl::runtime
