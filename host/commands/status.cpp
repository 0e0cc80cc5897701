// imrl status: how far a sweep is, from the runs saved in its run directory.
#include "host.hpp"

#include <imrl/runtime/cluster.hpp>
#include <imrl/runtime/sweep_marks.hpp>

#include <fmt/format.h>

namespace imrl::host {
namespace {

namespace fs = std::filesystem;

struct status_options {
  std::string dir;
  bool json = false;
};

// A damaged record is listed among the runs, and the command still ends with status 2, as when
// it stopped at the record: the sweep cannot be gathered until the record is deleted.
int status(const status_options& o) {
  registry::registry reg = make_registry();
  const fs::path dir = fs::absolute(o.dir).lexically_normal();
  const runtime::manifest m = runtime::recorded_manifest(dir, reg);
  const runtime::run_store store = runtime::run_store::open(dir, m);
  const runtime::sweep_status s = runtime::survey(store, m);
  const int status = s.damaged.empty() ? exit_ok : exit_user_error;
  const std::vector<std::string> interrupted = runtime::interrupted_sweeps(dir);
  if (o.json) {
    nlohmann::json j = runtime::to_json(s, m);
    j["interrupted"] = interrupted;
    fmt::print("{}\n", j.dump(2));
    return status;
  }
  fmt::print("{}: {} variant(s) x {} seed(s), {} shard(s)\n", dir.string(), m.variants.size(), m.seeds.size(),
             s.shard_count);
  std::size_t width = 7;
  for (const auto& t : s.variants)
    width = std::max(width, t.variant.size());
  fmt::print("  {:<{}}  {:>6}  {:>6}  {:>7}  {:>7}\n", "variant", width, "done", "failed", "damaged", "missing");
  for (const auto& t : s.variants)
    fmt::print("  {:<{}}  {:>6}  {:>6}  {:>7}  {:>7}\n", t.variant, width, t.ok, t.failed, t.damaged, t.missing);
  for (const runtime::damaged_run& r : s.damaged)
    fmt::print("  damaged: {} seed {} (shard {})\n", m.variants[r.variant_index].variant, r.seed, r.shard);
  for (const runtime::missing_run& r : s.missing)
    fmt::print("  missing: {} seed {} (shard {})\n", m.variants[r.variant_index].variant, r.seed, r.shard);
  for (const std::string& sweep : interrupted) fmt::print("  interrupted: {}\n", sweep);
  if (s.complete()) {
    fmt::print("every run is saved; `imrl gather {}` writes the results\n", runtime::shell_word(dir.string()));
  } else {
    fmt::print("incomplete shards: {}\n", fmt::join(s.incomplete_shards, " "));
  }
  // After the table, on stderr, as every error is reported: what is wrong with each record.
  std::fflush(stdout);
  for (const runtime::damaged_run& r : s.damaged)
    fmt::print(stderr, "imrl: {}\n", r.error.what());
  return status;
}

} // namespace

command_action add_status_command(CLI::App& app) {
  auto o = std::make_shared<status_options>();
  CLI::App* cmd =
      app.add_subcommand("status", "Runs done, failed and missing in a run directory, per variant and shard");
  cmd->add_option("dir", o->dir, "The run directory")->required();
  cmd->add_flag("--json", o->json, "Print the status as JSON");
  return [cmd, o]() -> int { return *cmd ? status(*o) : -1; };
}

} // namespace imrl::host
