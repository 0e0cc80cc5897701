// imrl submit: a sweep as a Slurm job array of shards, and its gathering as a job that waits for it.
#include "host.hpp"

#include <imrl/runtime/cluster.hpp>
#include <imrl/runtime/results.hpp>
#include <imrl/runtime/run_store.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <sys/wait.h>

namespace imrl::host {
namespace {

namespace fs = std::filesystem;

struct submit_options {
  manifest_options manifest;
  std::size_t tasks = 0;
  std::vector<std::string> sbatch;
  bool dry_run = false;
  bool resume = false;
  bool no_plot = false;
};

/// Runs sbatch with `args` (each a shell word already); its job id. Throws user_error
/// "submit.sbatch" with what sbatch said when it fails.
std::string sbatch(const std::string& args) {
  const std::string command = "sbatch --parsable " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) throw runtime::user_error("submit.sbatch", fmt::format("cannot run `{}`", command));
  std::string out;
  std::array<char, 4096> buffer{};
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;)
    out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r'))
    out.pop_back();
  // --parsable prints "<job id>" or "<job id>;<cluster>".
  const std::string id = out.substr(0, out.find(';'));
  const bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !numeric)
    throw runtime::user_error("submit.sbatch",
                              fmt::format("`sbatch --parsable {}` failed: {}; is Slurm's sbatch on PATH, and "
                                          "SLURM_CONF set where the cluster needs it?",
                                          args, out.empty() ? "it printed nothing" : out));
  return id;
}

int submit(const submit_options& o) {
  registry::registry reg = make_registry();
  // Everything a task would refuse is refused here first: the manifest, its plugins, --set.
  const runtime::manifest m = load_manifest(o.manifest, reg);
  const std::size_t total_runs = m.variants.size() * m.seeds.size();
  if (o.tasks > total_runs)
    throw runtime::user_error("submit.tasks",
                              fmt::format("--tasks {}: the sweep has {} runs, so at most {} tasks have runs to do",
                                          o.tasks, total_runs, total_runs));
  const fs::path& dir = m.output;
  std::error_code ec;
  const bool started = fs::exists(dir / runtime::run_store_folder / "sweep.json", ec);
  std::vector<std::size_t> shards; // to submit; empty: all
  if (started && !o.resume)
    throw runtime::user_error("submit.started",
                              fmt::format("{} holds a sweep already; pass --resume to submit the tasks of its "
                                          "missing runs, or choose another --out",
                                          dir.string()));
  if (started) {
    runtime::check_recorded_shard_count(runtime::run_store::recorded_sweep(dir), dir, total_runs);
    const runtime::run_store store = runtime::run_store::open(dir, m);
    if (store.shard_count() != o.tasks)
      throw runtime::user_error("shard.count_mismatch",
                                fmt::format("--tasks {}: the sweep in {} is split into {} shards; resume it with "
                                            "--tasks {}",
                                            o.tasks, dir.string(), store.shard_count(), store.shard_count()));
    const runtime::sweep_status status = runtime::survey(store, m);
    // A shard would stop at a damaged record: it is deleted first, as `imrl status` says.
    if (!status.damaged.empty()) throw status.damaged.front().error;
    shards = status.incomplete_shards;
  }

  runtime::slurm_submission s;
  s.imrl = fs::absolute(boost::dll::program_location().string());
  s.manifest_file = fs::absolute(o.manifest.file).lexically_normal();
  s.dir = dir;
  s.overrides = o.manifest.overrides;
  s.seeds = o.manifest.seeds;
  s.tasks = o.tasks;
  s.job_name = "imrl-" + m.name;
  s.sbatch_args = o.sbatch;
  s.plot = !o.no_plot;
  const fs::path slurm = dir / "slurm";
  try {
    fs::create_directories(slurm / "logs");
  } catch (const fs::filesystem_error& e) {
    throw runtime::user_error("io.write", fmt::format("cannot create {}: {}", (slurm / "logs").string(), e.what()));
  }
  const fs::path array_file = slurm / "array.sbatch", gather_file = slurm / "gather.sbatch";
  runtime::write_file_atomically(array_file, runtime::array_script(s));
  runtime::write_file_atomically(gather_file, runtime::gather_script(s));

  const bool nothing_missing = started && shards.empty();
  const std::string array_args =
      (shards.empty() ? std::string() : "--array=" + runtime::array_range(o.tasks, shards) + " ") +
      runtime::shell_word(array_file.string());
  if (o.dry_run) {
    fmt::print("wrote {} and {}; submit them with\n", array_file.string(), gather_file.string());
    if (!nothing_missing) fmt::print("  sbatch --parsable {}\n", array_args);
    fmt::print("  sbatch {}{}\n",
               nothing_missing ? "" : "--dependency=afterok:<array job id> --kill-on-invalid-dep=yes ",
               runtime::shell_word(gather_file.string()));
    return exit_ok;
  }
  if (nothing_missing) {
    const std::string gather_id = sbatch(runtime::shell_word(gather_file.string()));
    fmt::print("every run of {} is saved: no task to resubmit\ngather job {}\nwatch it with: squeue -j {}\n",
               dir.string(), gather_id, gather_id);
    return exit_ok;
  }
  const std::string array_id = sbatch(array_args);
  const std::string gather_id = sbatch(fmt::format("--dependency=afterok:{} --kill-on-invalid-dep=yes {}", array_id,
                                                   runtime::shell_word(gather_file.string())));
  fmt::print("array job {}: {} of {} tasks (--array={}), logs in {}\n", array_id,
             shards.empty() ? o.tasks : shards.size(), o.tasks, runtime::array_range(o.tasks, shards),
             (slurm / "logs").string());
  fmt::print("gather job {}: runs once every task has succeeded, cancelled if one does not\n", gather_id);
  fmt::print("watch them with: squeue -j {},{}   and: imrl status {}\n", array_id, gather_id,
             runtime::shell_word(dir.string()));
  return exit_ok;
}

} // namespace

command_action add_submit_command(CLI::App& app) {
  auto o = std::make_shared<submit_options>();
  CLI::App* cmd = app.add_subcommand(
      "submit", "Run a sweep as a Slurm job array of --tasks shards, then gather its results in a job after it");
  add_manifest_options(*cmd, o->manifest);
  cmd->add_option("--tasks", o->tasks, "Array tasks, one shard of the sweep each")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sbatch", o->sbatch,
                  "An sbatch option for both jobs, as one word (--sbatch=--time=30 --sbatch=--partition=short; "
                  "repeatable): time, memory, CPUs per task, partition, account")
      ->allow_extra_args(false);
  cmd->add_flag("--dry-run", o->dry_run, "Write the scripts into DIR/slurm and submit nothing");
  cmd->add_flag("--resume", o->resume, "Submit again the tasks of the shards that have missing runs");
  cmd->add_flag("--no-plot", o->no_plot, "The gather job draws no figures and compares no variants");
  return [cmd, o]() -> int { return *cmd ? submit(*o) : -1; };
}

} // namespace imrl::host
