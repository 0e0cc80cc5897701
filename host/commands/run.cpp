// imrl run: every variant x seed of a manifest, then the run directory and its figures.
#include "host.hpp"

#include <imrl/runtime/cluster.hpp>
#include <imrl/runtime/results.hpp>
#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/runner.hpp>
#include <imrl/runtime/sweep_marks.hpp>
#include <imrl/version.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>
#include <unistd.h>

namespace imrl::host {
namespace {

namespace fs = std::filesystem;

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) return fmt::format("{:.0f}s", seconds);
  if (seconds < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(seconds / 60), std::fmod(seconds, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(seconds / 3600), std::fmod(seconds / 60, 60));
}

/// On a terminal: one line rewritten in place (runs done, steps per second, time left).
/// Elsewhere: one line per finished run, for logs.
class progress_reporter {
public:
  progress_reporter(std::int64_t total_steps, std::size_t total_runs)
      : tty_(::isatty(STDERR_FILENO) != 0), total_steps_(total_steps), total_runs_(total_runs),
        start_(std::chrono::steady_clock::now()) {
    if (tty_) ticker_ = std::jthread([this](std::stop_token stop) { tick(stop); });
  }
  ~progress_reporter() {
    if (ticker_.joinable()) {
      ticker_.request_stop();
      wake_.notify_all();
      ticker_.join();
      std::fputs("\n", stderr);
    }
  }
  progress_reporter(const progress_reporter&) = delete;
  progress_reporter& operator=(const progress_reporter&) = delete;

  std::atomic<std::int64_t>& steps() { return steps_; }

  void run_done(const runtime::run_result& r, const std::string& variant, std::size_t done) {
    runs_done_ = done;
    if (tty_) return;
    const double rate = r.seconds > 0 ? static_cast<double>(r.steps_done) / r.seconds : 0.0;
    fmt::print(stderr, "[{}/{}] {} seed {}: {}, {} steps in {:.3f} s ({:.3g} steps/s){}{}\n", done, total_runs_,
               variant, r.seed, r.ok ? "ok" : "FAILED", r.steps_done, r.seconds, rate, r.ok ? "" : ": ", r.error);
  }

private:
  void tick(const std::stop_token& stop) {
    std::mutex m;
    std::unique_lock lock(m);
    while (!stop.stop_requested()) {
      wake_.wait_for(lock, std::chrono::milliseconds(250));
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      const auto done = static_cast<double>(steps_.load(std::memory_order_relaxed));
      const double rate = elapsed > 0 ? done / elapsed : 0.0;
      const double left = rate > 0 ? (static_cast<double>(total_steps_) - done) / rate : -1.0;
      fmt::print(stderr, "\r  runs {}/{}  {:.3g} steps/s  {} left    ", runs_done_.load(), total_runs_, rate,
                 format_duration(left));
      std::fflush(stderr);
    }
  }

  bool tty_;
  std::int64_t total_steps_;
  std::size_t total_runs_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::int64_t> steps_{0};
  std::atomic<std::size_t> runs_done_{0};
  std::condition_variable_any wake_;
  std::jthread ticker_;
};

/// Whether `p` holds anything but what taking its lock made there (a store folder that holds only
/// the lock file), which is no earlier sweep's.
bool holds_more_than_its_lock(const fs::path& p) {
  if (!fs::is_directory(p)) return false;
  for (const fs::directory_entry& entry : fs::directory_iterator(p)) {
    if (entry.path().filename() != runtime::run_store_folder || !fs::is_directory(entry.symlink_status())) return true;
    for (const fs::directory_entry& inside : fs::directory_iterator(entry.path()))
      if (inside.path().filename() != runtime::lock_file_name) return true;
  }
  return false;
}

struct run_options {
  manifest_options manifest;
  unsigned jobs = 0;
  bool force = false;
  bool resume = false;
  bool isolate = false;
  double run_timeout = 0.0;
  bool no_plot = false;
  std::string shard; ///< "K/N" or "auto"; empty: the whole sweep
};

// Set by the first SIGINT or SIGTERM; the sweep starts no run after it and abandons those in
// progress. Lock-free, hence safe to set from the handler.
std::atomic<bool> stop_requested{false};
volatile std::sig_atomic_t stop_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void request_stop(int signal) {
  stop_signal = signal;
  stop_requested.store(true);
}

/// While it lives, the first SIGINT or SIGTERM stops the sweep cleanly, and a second one ends the
/// host at once (SA_RESETHAND puts the default action back after the first).
class stop_on_signals {
public:
  stop_on_signals() {
    struct sigaction action {};
    action.sa_handler = request_stop;
    action.sa_flags = SA_RESETHAND;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~stop_on_signals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  stop_on_signals(const stop_on_signals&) = delete;
  stop_on_signals& operator=(const stop_on_signals&) = delete;

private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

/// The command that finishes this sweep: the same manifest, options and run directory, with --resume.
std::string resume_command(const run_options& o, const fs::path& dir) {
  std::string command = "imrl run " + runtime::shell_word(o.manifest.file);
  for (const std::string& assignment : o.manifest.overrides)
    command += " --set " + runtime::shell_word(assignment);
  if (o.manifest.seeds > 0) command += fmt::format(" --seeds {}", o.manifest.seeds);
  if (o.jobs > 0) command += fmt::format(" --jobs {}", o.jobs);
  if (o.isolate) command += " --isolate";
  if (o.run_timeout > 0) command += fmt::format(" --run-timeout {}", o.run_timeout);
  if (o.no_plot) command += " --no-plot";
  if (!o.shard.empty()) command += " --shard " + o.shard;
  return command + " --out " + runtime::shell_word(dir.string()) + " --resume";
}

/// Refuses to write into a run directory that holds anything, unless asked to (--force), saying
/// how to finish the sweep when it is one that was interrupted.
void refuse_a_used_directory(const runtime::manifest& m, const run_options& o) {
  if (!holds_more_than_its_lock(m.output)) return;
  const std::optional<std::size_t> saved = runtime::run_store::saved_runs(m.output);
  if (saved && !fs::exists(m.output / "runs.csv"))
    throw runtime::user_error(
        "run.output_exists",
        fmt::format("the run directory {} holds an unfinished sweep ({} of {} runs saved); finish it with `{}`, "
                    "or pass --force to start it over",
                    m.output.string(), *saved, m.variants.size() * m.seeds.size(), resume_command(o, m.output)));
  throw runtime::user_error("run.output_exists",
                            fmt::format("the run directory {} exists and is not empty; choose another with --out, "
                                        "or pass --force to overwrite it",
                                        m.output.string()));
}

/// The end of a shard: its runs are saved, and the result files are the gathering's. A failed run
/// is a result like any other (it fails again when run again), so it does not fail the shard: the
/// task succeeds, and the gathering that waits for every task reports it.
int shard_done(const runtime::manifest& m, const std::vector<runtime::run_result>& results, runtime::shard part) {
  const auto failed = static_cast<std::size_t>(
      std::count_if(results.begin(), results.end(), [](const runtime::run_result& r) { return !r.ok; }));
  for (const auto& r : results) {
    if (!r.ok) fmt::print(stderr, "  {} seed {}: {}\n", m.variants[r.variant_index].variant, r.seed, r.error);
  }
  fmt::print(stderr,
             "imrl: shard {}/{} done: {} runs saved in {} ({} failed); once every shard is done, `imrl "
             "gather {}` writes the results\n",
             part.index, part.count, results.size(), m.output.string(), failed, runtime::shell_word(m.output.string()));
  return exit_ok;
}

/// The run directory's lock for this sweep, or for this shard (shared with the sweep's other
/// shards), taken before anything is written there and held until the sweep ends: a second sweep
/// writing into the same directory would mix its runs with this one's. A used directory without a
/// store is refused before the lock would put one into it; a directory that --resume finds without
/// a store is not locked (nullopt): run_store::resume refuses it, writing nothing.
std::optional<runtime::run_directory_lock> lock_run_directory(const runtime::manifest& m, const run_options& o,
                                                              runtime::shard part) {
  const bool starts_anew = part.whole() && !o.resume && !o.force;
  std::error_code ec;
  const bool has_store = fs::exists(fs::symlink_status(m.output / runtime::run_store_folder, ec));
  if (starts_anew && !has_store) refuse_a_used_directory(m, o);
  if (part.whole() && o.resume && !has_store) return std::nullopt;
  using sharing = runtime::run_directory_lock::sharing;
  std::optional<runtime::run_directory_lock> lock = runtime::run_directory_lock::take(
      m.output, part.whole() ? sharing::alone : sharing::with_shards,
      part.whole() ? std::string("imrl run") : fmt::format("imrl run --shard {}/{}", part.index, part.count));
  if (!lock->unsupported().empty())
    fmt::print(stderr,
               "imrl: note: the run directory {} is not locked, its file system cannot lock files ({}): nothing "
               "stops a second sweep from writing into it at the same time (the runs' fingerprints still keep "
               "another sweep's records out of this one's results)\n",
               m.output.string(), lock->unsupported());
  // Again under the lock: another sweep may have written there since the check above.
  if (starts_anew) refuse_a_used_directory(m, o);
  return lock;
}

/// The store of a sweep, or of a shard of it, as the options ask, under the run directory's lock.
runtime::run_store open_store(const runtime::manifest& m, const run_options& o, runtime::shard part,
                              const std::string& command_line, const std::string& now) {
  if (!part.whole()) return runtime::run_store::join(m.output, m, part, command_line, now);
  return o.resume ? runtime::run_store::resume(m.output, m, now)
                  : runtime::run_store::create(m.output, m, command_line, now);
}

/// Signals written in Python share one interpreter per process, and its GIL runs one thread's
/// Python at a time: in a threaded sweep their calls take turns, in an isolated one they do not.
void suggest_isolate_for_python_signals(const runtime::manifest& m, const run_options& o) {
  constexpr std::string_view python_signal = "imrl/python-v1";
  const unsigned jobs = o.jobs != 0 ? o.jobs : std::thread::hardware_concurrency();
  if (o.isolate || jobs <= 1 || m.variants.size() * m.seeds.size() <= 1) return;
  const bool uses_python = std::any_of(m.variants.begin(), m.variants.end(), [&](const runtime::experiment& e) {
    return std::any_of(e.motivation.begin(), e.motivation.end(),
                       [&](const runtime::component& c) { return c.plugin == python_signal; });
  });
  if (uses_python)
    fmt::print(stderr,
               "imrl: note: {} signals share this process's one Python interpreter, whose GIL runs one thread's "
               "Python at a time: their calls take turns whatever --jobs is; --isolate runs each run in a process "
               "(and interpreter) of its own, {} at a time\n",
               python_signal, jobs);
}

int run(const run_options& o, const std::string& command_line) {
  // A malformed --shard is found before anything is loaded, one with more shards than runs once the manifest is.
  const runtime::shard part = o.shard.empty()
                                  ? runtime::shard{}
                                  : runtime::parse_shard(o.shard, [](const char* name) { return std::getenv(name); });
  registry::registry reg = make_registry();
  const runtime::manifest m = load_manifest(o.manifest, reg);
  const std::size_t sweep_runs = m.variants.size() * m.seeds.size();
  if (!part.whole()) runtime::check_shard_count(part, o.shard, sweep_runs);
  // A sweep.json that a resume or another shard would read is checked before anything is written.
  if (std::error_code ec; (o.resume || !part.whole()) &&
                          fs::is_regular_file(m.output / runtime::run_store_folder / "sweep.json", ec))
    runtime::check_recorded_shard_count(runtime::run_store::recorded_sweep(m.output), m.output, sweep_runs);
  suggest_isolate_for_python_signals(m, o);
  const std::optional<runtime::run_directory_lock> lock = lock_run_directory(m, o, part);
  const std::string now = runtime::utc_timestamp();
  const runtime::run_store store = open_store(m, o, part, command_line, now);
  if (o.resume) {
    for (const std::string& earlier : runtime::interrupted_sweeps(m.output)) fmt::print(stderr, "imrl: {}\n", earlier);
    runtime::forget_interrupted_sweeps(m.output);
  }
  const runtime::sweep_running_mark running(m.output);

  std::size_t total_runs = 0;
  std::int64_t steps_to_do = 0;
  std::size_t saved = 0;
  for (std::size_t v = 0; v < m.variants.size(); ++v) {
    for (std::size_t s = 0; s < m.seeds.size(); ++s) {
      if (!part.holds(v * m.seeds.size() + s)) continue;
      ++total_runs;
      if (store.holds(m, v, m.seeds[s])) {
        ++saved;
      } else {
        steps_to_do += m.variants[v].steps;
      }
    }
  }
  if (!part.whole()) {
    if (saved > 0 && !o.resume)
      throw runtime::user_error(
          "shard.runs_saved",
          fmt::format("shard {}/{}: {} of its {} runs are saved in {} already; pass --resume to run only the others",
                      part.index, part.count, saved, total_runs, m.output.string()));
    fmt::print(stderr, "imrl: {}: shard {}/{}: {} of {} runs -> {}\n", m.name, part.index, part.count, total_runs,
               m.variants.size() * m.seeds.size(), m.output.string());
  } else {
    fmt::print(stderr, "imrl: {}: {} variant(s) x {} seed(s) = {} runs -> {}\n", m.name, m.variants.size(),
               m.seeds.size(), total_runs, m.output.string());
  }
  if (o.resume) fmt::print(stderr, "imrl: resuming: {} of {} runs are saved already\n", saved, total_runs);

  // The figure scripts load their libraries while the runs run.
  result_scripts scripts = result_scripts::start(m, !o.no_plot && part.whole());
  std::vector<runtime::run_result> results;
  {
    progress_reporter progress(steps_to_do, total_runs);
    runtime::sweep_options options;
    options.jobs = o.jobs;
    options.steps_counter = &progress.steps();
    options.isolate = o.isolate;
    options.run_timeout = o.run_timeout;
    options.stop = &stop_requested;
    options.store = &store;
    options.part = part;
    options.on_run_done = [&](const runtime::run_result& r, std::size_t done, std::size_t) {
      progress.run_done(r, m.variants[r.variant_index].variant, done);
    };
    const stop_on_signals stopping;
    results = runtime::run_sweep(m, options);
  }
  const auto unfinished = static_cast<std::size_t>(
      std::count_if(results.begin(), results.end(), [](const runtime::run_result& r) { return r.interrupted; }));
  if (unfinished > 0) {
    fmt::print(stderr, "imrl: stopped by {}: {} of {} runs are saved in {}; finish the other {} with `{}`\n",
               stop_signal == SIGTERM ? "SIGTERM" : "SIGINT", total_runs - unfinished, total_runs, m.output.string(),
               unfinished, resume_command(o, m.output));
    return 128 + (stop_signal != 0 ? static_cast<int>(stop_signal) : SIGINT);
  }
  running.finished();
  if (!part.whole()) return shard_done(m, results, part);
  return write_results(
      m, results,
      {IMRL_VERSION_STRING, git_commit(), host_compiler(), store.command(), store.started_at(), store.resumed_at()},
      scripts);
}

} // namespace

command_action add_run_command(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<run_options>();
  CLI::App* cmd = app.add_subcommand("run", "Run every variant x seed of a manifest and write its run directory");
  add_manifest_options(*cmd, o->manifest);
  cmd->add_option("--jobs,-j", o->jobs,
                  "Runs at a time, as threads or, with --isolate, processes (default: one per core); results do "
                  "not depend on it");
  CLI::Option* force = cmd->add_flag("--force", o->force, "Start over in a non-empty run directory, replacing its results");
  cmd->add_flag("--resume", o->resume,
                "Finish an interrupted sweep in its run directory: only the runs not saved there run")
      ->excludes(force);
  cmd->add_flag("--isolate", o->isolate,
                "Run each run in a process of its own, so that a plugin that crashes or hangs fails its run alone");
  cmd->add_option("--run-timeout", o->run_timeout,
                  "Fail a run that takes longer than SECONDS (checked every few thousand steps unless --isolate)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shard", o->shard,
                  "Run only shard K of N of the sweep (K/N, 0 <= K < N; auto: from Slurm's array or srun task) "
                  "into a run directory that other shards share; `imrl gather` writes the results")
      ->excludes(force);
  cmd->add_flag("--no-plot", o->no_plot,
                "Do not draw the figures nor compare the variants (imrl plot and imrl compare can, later)");
  return [cmd, o, command_line]() -> int { return *cmd ? run(*o, command_line) : -1; };
}

} // namespace imrl::host
