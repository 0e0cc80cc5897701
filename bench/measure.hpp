#pragma once
/// Timing for the benchmarks: repetitions after warm-ups, medians, paired comparisons, and child
/// processes measured with wait4 (wall time and peak resident memory).

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace imrl::bench {

/// How often a benchmark's body runs: first `warmups` times untimed, then `repetitions` times timed.
struct protocol {
  int warmups = 1;
  int repetitions = 7;
};

/// The median (mean of the two middle values for an even count) and the extremes of a sample.
struct summary {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};
[[nodiscard]] summary summarize(std::vector<double> values);

/// `work` done in each of `seconds`, as a rate in units of `per` (1e6: millions a second).
[[nodiscard]] summary rate(const std::vector<double>& seconds, double work, double per);

/// Wall seconds of each timed repetition of `body`.
[[nodiscard]] std::vector<double> time_repetitions(const protocol& p, const std::function<void()>& body);

/// Wall seconds of `a` and of `b`, run back to back in each repetition (a first, then b; the order
/// alternates every repetition so that neither always runs on a warmer machine). Pairing makes
/// their ratio robust to load that changes between repetitions.
[[nodiscard]] std::pair<std::vector<double>, std::vector<double>>
time_pairs(const protocol& p, const std::function<void()>& a, const std::function<void()>& b);

/// This thread's CPU seconds so far.
[[nodiscard]] double thread_cpu_seconds();

/// Wall seconds and this thread's CPU seconds of each timed repetition: on a machine shared with
/// other work the CPU time is the cost of the work itself, the wall time that plus the waits for a
/// core.
struct timings {
  std::vector<double> wall;
  std::vector<double> cpu;
};
[[nodiscard]] timings time_wall_and_cpu(const protocol& p, const std::function<void()>& body);

/// This thread's CPU seconds of each timed repetition of `body`.
[[nodiscard]] std::vector<double> cpu_repetitions(const protocol& p, const std::function<void()>& body);

/// What a finished child process used.
struct child_usage {
  double seconds = 0.0;           ///< wall time from fork to reaping
  std::int64_t peak_rss_kib = 0;  ///< ru_maxrss of the child, KiB
  int exit_status = -1;           ///< its exit status; 128 + signal when a signal killed it
};

/// Runs `argv` (argv[0] is the program's path) with stdin, stdout and stderr on /dev/null and
/// waits for it with wait4. Throws std::runtime_error when it cannot be started.
[[nodiscard]] child_usage run_child(const std::vector<std::string>& argv);

} // namespace imrl::bench
