#pragma once
/// Isolated runs: each run of a sweep in a child process of its own, so that a plugin that crashes
/// the process (segfault, abort) or hangs costs its run and nothing else.

#include <imrl/runtime/runner.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace imrl::runtime {

/// A run a sweep still has to do: its place among the sweep's results, its variant and seed index.
struct pending_run {
  std::size_t index;
  std::size_t variant_index;
  std::uint64_t seed;
};

/// Runs `runs` in order, each in a forked child process, at most `jobs` at a time, and calls
/// `finished(index, result)` in the calling thread as each ends: with the child's result, or
/// failed with "run.crashed" (the child died or exited without a result) or "run.timeout"
/// (options.run_timeout passed: the child is killed), or interrupted (options.stop: the child is
/// killed). A run starts only while `may_start()` is true. Throws user_error "run.isolate" when
/// no child process can be started, after the children already started have ended.
void run_isolated(const manifest& m, const std::vector<pending_run>& runs, unsigned jobs, const sweep_options& options,
                  const std::function<bool()>& may_start,
                  const std::function<void(std::size_t, run_result&&)>& finished);

} // namespace imrl::runtime
