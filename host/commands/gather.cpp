// imrl gather: the result files of a sweep whose runs were saved by shards (imrl run --shard).
#include "host.hpp"

#include <imrl/runtime/cluster.hpp>
#include <imrl/version.hpp>

#include <fmt/format.h>

namespace imrl::host {
namespace {

namespace fs = std::filesystem;

struct gather_options {
  std::string dir;
  bool partial = false;
  bool no_plot = false;
};

int gather(const gather_options& o) {
  registry::registry reg = make_registry();
  const fs::path dir = fs::absolute(o.dir).lexically_normal();
  const runtime::manifest m = runtime::recorded_manifest(dir, reg);
  const runtime::run_store store = runtime::run_store::open(dir, m);
  // The result files are written alone: not while a sweep or its shards still save runs there.
  const runtime::run_directory_lock lock =
      runtime::run_directory_lock::take(dir, runtime::run_directory_lock::sharing::alone, "imrl gather");
  runtime::gathered_runs gathered = runtime::gather_runs(store, m);
  if (!gathered.missing.empty()) {
    const std::size_t total = gathered.results.size();
    for (const runtime::missing_run& r : gathered.missing)
      fmt::print(stderr, "  missing: {} seed {} (shard {}/{})\n", m.variants[r.variant_index].variant, r.seed, r.shard,
                 store.shard_count());
    if (!o.partial) {
      fmt::print(stderr,
                 "imrl: {} of {} runs of {} are missing, so nothing was written; finish their shards (imrl run "
                 "--shard K/N --resume, or imrl submit --resume), or pass --partial to write what is there\n",
                 gathered.missing.size(), total, dir.string());
      return exit_failed;
    }
    fmt::print(stderr, "imrl: writing {} of {} runs; runs.csv marks the {} missing\n", total - gathered.missing.size(),
               total, gathered.missing.size());
  }
  runtime::provenance_info info{IMRL_VERSION_STRING, git_commit(),       host_compiler(),
                                store.command(),     store.started_at(), store.resumed_at()};
  info.shards = store.shards();
  result_scripts scripts = result_scripts::start(m, !o.no_plot);
  return write_results(m, gathered.results, info, scripts);
}

} // namespace

command_action add_gather_command(CLI::App& app) {
  auto o = std::make_shared<gather_options>();
  CLI::App* cmd = app.add_subcommand(
      "gather", "Write a run directory's result files from the runs its shards saved (imrl run --shard)");
  cmd->add_option("dir", o->dir, "The run directory the shards wrote into")->required();
  cmd->add_flag("--partial", o->partial, "Write the results of the runs there are, marking the missing in runs.csv");
  cmd->add_flag("--no-plot", o->no_plot,
                "Do not draw the figures nor compare the variants (imrl plot and imrl compare can, later)");
  return [cmd, o]() -> int { return *cmd ? gather(*o) : -1; };
}

} // namespace imrl::host
