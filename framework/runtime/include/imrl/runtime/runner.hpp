#pragma once
/// The experiment runner: trains one (variant, seed) run, and runs every run of a manifest over a
/// pool of threads. Each run is single-threaded and derives all its random streams from
/// (root seed, seed index), so results are bit-identical whatever the number of threads.

#include <imrl/runtime/manifest.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace imrl::runtime {

/// One salient-event occurrence during training (intrinsic.csv.gz).
struct intrinsic_row {
  std::int64_t step;  ///< training steps taken, this one included (1 for the first)
  event_id event;
  double reward;      ///< the combined intrinsic reward the learner received at that step
};

/// One event at one evaluation (evaluation.csv).
struct evaluation_row {
  std::int64_t step;  ///< training steps taken before the evaluation
  event_id event;
  std::int32_t steps; ///< evaluation steps until the event first occurred, or the horizon
  bool achieved;
};

/// One finished training episode (episodes.csv).
struct episode_row {
  std::int64_t episode;    ///< from 0 within the run
  std::int64_t start_step; ///< training steps taken before it began
  std::int64_t steps;
  double return_ext;
  double return_int;
};

/// The late steps that ended at one value of one recorded feature (occupancy.csv).
struct occupancy_row {
  std::uint32_t feature; ///< index into the experiment's occupancy.features
  std::int64_t value;
  std::int64_t steps;
  std::uint32_t phase = 0; ///< index into the experiment's phases_of(): the late steps of that phase
};

/// One table of a learner's report as its CSV file takes it: the columns in the order they first
/// appear in its rows (each row's in the order of its JSON object, by name), and each row's cells
/// under them as CSV text joined by ','. A cell the row does not give is empty, as is a null or a
/// number that is not finite; a boolean is 1 or 0.
struct report_table {
  std::string name; ///< the report's member that holds the table; "" for the report's scalars
  std::vector<std::string> columns;
  std::vector<std::string> rows;
  bool operator==(const report_table&) const = default;
};

/// What the learner said it had learned (learner::report()) at one point of training, digested
/// where it is made into rows of learner.csv (the scalars, one row) and of learner_<table>.csv
/// (each table): writing the files then only places rows, and a run's record stores no JSON.
struct learner_report {
  std::int64_t step = 0;            ///< training steps taken before the report
  std::vector<report_table> tables; ///< the scalars first when there are any, then the tables by name
  bool operator==(const learner_report&) const = default;
};

/// What the extrinsic reward (the world's, or its task's) of one phase of a run came to.
struct phase_reward {
  /// Steps into the phase up to the first step whose extrinsic reward is positive (1: its first
  /// step), or -1 when none was.
  std::int64_t first_reward_step = -1;
  double late_reward = 0.0;     ///< extrinsic reward summed over the phase's last tenth
  std::int64_t late_steps = 0;  ///< the steps of that last tenth
};

/// What one run produced. Every field is saved, one by one, in the run's record (run_store.cpp's
/// encode_run): a field added here must be added there too, or a resumed sweep loses it.
struct run_result {
  std::size_t variant_index = 0;
  std::uint64_t seed = 0;        ///< the seed index
  bool ok = false;
  std::string error;             ///< why it failed, when !ok
  /// Stopped on request (sweep_options::stop) before it finished: neither ok nor failed, never
  /// saved, and run again by a resumed sweep.
  bool interrupted = false;
  /// Not in the store when the results were gathered (imrl gather --partial): neither ok nor
  /// failed, never saved; runs.csv marks it "missing".
  bool missing = false;
  double seconds = 0.0;
  std::int64_t steps_done = 0;
  std::vector<std::string> event_names; ///< the environment's catalogue, for the event ids below
  std::vector<intrinsic_row> intrinsic;
  /// Each signal's raw reward at each intrinsic row: row i's values are
  /// intrinsic_raw[i * signal_count .. (i + 1) * signal_count), NaN at a position where the row's
  /// phase has no signal.
  std::vector<double> intrinsic_raw;
  std::size_t signal_count = 0; ///< signal positions: the most signals of any phase
  std::vector<evaluation_row> evaluation;
  std::vector<episode_row> episodes;
  /// For each phase, and in it each recorded feature, in order, one row per value between its
  /// bounds.
  std::vector<occupancy_row> occupancy;
  std::vector<phase_reward> phase_rewards; ///< one per phase, in order (phases_of)
  /// The learner's report after every evaluation and at the end of training, in order; none when
  /// its report is empty.
  std::vector<learner_report> reports;
};

/// The seed from which every stream of run (root, seed index) derives: the environment's
/// ("environment"), the learner's ("learner"), signal i's ("motivation" then i), evaluation's
/// ("evaluation"). The variant is deliberately not part of it: variants of one seed index share
/// their random streams (common random numbers), so their comparison is paired.
[[nodiscard]] std::uint64_t run_seed(std::uint64_t root_seed, std::uint64_t seed_index) noexcept;

/// Limits on one run, checked between training steps every few thousand steps (with the progress
/// report): a plugin call that never returns is not interrupted; only an isolated run
/// (sweep_options::isolate) can be stopped then.
struct run_limits {
  /// When it becomes true the run stops and comes back interrupted. Lock-free, so a signal handler
  /// may set it.
  const std::atomic<bool>* stop = nullptr;
  /// Wall-time limit in seconds, 0 for none; a run past it fails with "run.timeout".
  double seconds = 0.0;
};

/// Trains one run. `steps_counter`, when given, is advanced every few thousand steps for progress
/// reports. Never throws for plugin failures: they come back as !ok with the reason.
[[nodiscard]] run_result run_one(const experiment& exp, std::uint64_t root_seed, std::uint64_t seed_index,
                                 std::atomic<std::int64_t>* steps_counter = nullptr, const run_limits& limits = {});

class run_store;

/// A share of a sweep's runs, for processes that split one sweep between them: run i of the
/// sweep's canonical order (variant, then seed) belongs to shard i mod count, so every shard gets
/// runs of every variant. {0, 1} is the whole sweep.
struct shard {
  std::size_t index = 0;
  std::size_t count = 1;
  [[nodiscard]] bool holds(std::size_t run) const noexcept { return run % count == index; }
  [[nodiscard]] bool whole() const noexcept { return count == 1; }
};

struct sweep_options {
  unsigned jobs = 0; ///< runs at a time (threads, or child processes when isolated); 0: one per core
  /// Called (under a lock, from a worker or, when isolated, from the calling thread) each time a
  /// run finishes, after the store has saved it.
  std::function<void(const run_result&, std::size_t done, std::size_t total)> on_run_done;
  /// Advanced as training steps are taken in any run, for progress reports.
  std::atomic<std::int64_t>* steps_counter = nullptr;
  /// Runs each run in a child process of its own (fork), so that a run that crashes (segfault,
  /// abort) or hangs costs that run alone: it fails with "run.crashed" or "run.timeout".
  bool isolate = false;
  /// Wall-time limit per run in seconds, 0 for none. An isolated run past it is killed; otherwise
  /// the run checks it every few thousand steps (see run_limits).
  double run_timeout = 0.0;
  /// When it becomes true no further run starts and the runs in progress stop; they come back
  /// interrupted. Lock-free, so a signal handler may set it.
  const std::atomic<bool>* stop = nullptr;
  /// When given, a run it already holds is not run again (its saved result is returned), and every
  /// run that finishes, ok or failed, is saved to it before on_run_done is called.
  const run_store* store = nullptr;
  /// Only the runs of this shard run (and are returned).
  shard part;
};

/// Runs every variant x seed of `m` that belongs to options.part. Results are ordered by variant,
/// then by seed, whatever the order in which they finished. Throws user_error "io.write" when the store cannot save a
/// run (after the runs in progress have stopped).
[[nodiscard]] std::vector<run_result> run_sweep(const manifest& m, const sweep_options& options);

} // namespace imrl::runtime
