// The cluster group: `imrl gather` of a 2,000-run directory against the time that `imrl run`
// spends writing the same files at its end.
#include "benchmarks.hpp"

#include <imrl/registry/registry.hpp>
#include <imrl/runtime/cluster.hpp>
#include <imrl/runtime/results.hpp>

#include <fmt/format.h>

#include <stdexcept>

namespace imrl::bench {

namespace fs = std::filesystem;

void gathering(const context& ctx, const reporter& report) {
  // compare-motivation's 8 variants at 250 seeds, with runs shortened to 1,000 steps (4
  // evaluations): the files are those of 2,000 runs, and the sweep that makes them takes seconds.
  const int seeds = ctx.smoke ? 2 : 250;
  const fs::path manifest = ctx.manifest.parent_path() / "compare-motivation.json";
  const fs::path out = ctx.scratch / "gather";
  const std::vector<std::string> sweep{
      ctx.host.string(), "run",       manifest.string(), "--seeds", std::to_string(seeds), "--set",
      "/steps=1000",     "--no-plot", "--force",         "--out",   out.string()};
  if (const child_usage u = run_child(sweep); u.exit_status != 0)
    throw std::runtime_error(fmt::format("{} exited with status {}", fmt::join(sweep, " "), u.exit_status));

  // What imrl run does at its end, in this process, from the runs loaded once beforehand.
  registry::registry reg({ctx.plugin_dir});
  const runtime::manifest m = runtime::recorded_manifest(out, reg);
  const runtime::run_store store = runtime::run_store::open(out, m);
  const std::vector<runtime::run_result> runs = runtime::gather_runs(store, m).results;
  const runtime::provenance_info info{"bench", "", "", store.command(), store.started_at(), {}};

  const std::vector<std::string> gather{ctx.host.string(), "gather", out.string(), "--no-plot"};
  std::vector<double> megabytes; // of every gather, warm-ups too: each holds the same records
  const auto [gathered, written] = time_pairs(
      ctx.timing,
      [&] {
        const child_usage u = run_child(gather);
        if (u.exit_status != 0)
          throw std::runtime_error(fmt::format("imrl gather exited with status {}", u.exit_status));
        megabytes.push_back(static_cast<double>(u.peak_rss_kib) * 1024.0 / 1e6);
      },
      [&] { runtime::write_run_directory(out, m, runs, info); });
  std::vector<double> ratios;
  for (std::size_t i = 0; i < gathered.size(); ++i)
    ratios.push_back(gathered[i] / written[i]);
  const std::string name = fmt::format("{} runs", runs.size());
  report({"cluster", name + ": imrl gather (start, load every record, write every file)", summarize(gathered), "s",
          "--no-plot"});
  report({"cluster", name + ": imrl run's writing of the same files, in process", summarize(written), "s", ""});
  report({"cluster", name + ": gather over writing, paired", summarize(ratios), "x", "target <= 1.5"});
  report({"cluster", name + ": imrl gather peak resident memory", summarize(megabytes), "MB", ""});
}

} // namespace imrl::bench
