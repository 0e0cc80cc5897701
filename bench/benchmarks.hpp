#pragma once
/// The benchmarks of docs/performance.md, one function per group, each with a fixed protocol
/// (bench/README.md states them). Each reports its figures as soon as they are measured.

#include "measure.hpp"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace imrl {
struct plugin_descriptor;
}

namespace imrl::bench {

/// A plugin's parameters with every default, as the host would complete an empty params object.
[[nodiscard]] nlohmann::json defaults_of(const plugin_descriptor& d);

/// Where the benchmarks find what they run, and how long they run.
struct context {
  bool smoke = false;                 ///< tiny sizes and one repetition: checks that everything runs
  protocol timing;                    ///< warm-ups and timed repetitions of every measurement
  std::filesystem::path host;         ///< the imrl command, for the benchmarks that run it as a child
  std::filesystem::path plugin_dir;   ///< the in-tree plugins
  std::filesystem::path manifest;     ///< the paper's experiment, manifests/playworld.json
  std::filesystem::path scratch;      ///< a private folder for run directories, on disk
  std::filesystem::path memory_scratch; ///< the same in memory (tmpfs), or empty when there is none
};

/// One measured figure: the median over the timed repetitions, with their extremes.
struct figure {
  std::string group;  ///< the benchmark group, e.g. "agent"
  std::string name;   ///< what was measured, e.g. "plugins, 25,000-step runs"
  summary value;      ///< in `unit`
  std::string unit;   ///< e.g. "M steps/s", "ms", "MB", "x"
  std::string note;   ///< a target or a count that explains the figure; may be empty
};

using reporter = std::function<void(const figure&)>;

/// A group of benchmarks: its name (for --only) and what it measures.
struct group {
  const char* name;
  const char* summary;
  void (*run)(const context&, const reporter&);
};

/// The cluster group (cluster.cpp): imrl gather of a 2,000-run directory against imrl run's writing.
void gathering(const context& ctx, const reporter& report);

/// Every group, in the order they run.
[[nodiscard]] const std::vector<group>& groups();

} // namespace imrl::bench
