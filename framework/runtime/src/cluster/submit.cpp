#include <imrl/runtime/cluster.hpp>

#include <fmt/format.h>

#include <iterator>

namespace imrl::runtime {
namespace {

/// The #SBATCH lines both scripts share: job name, the user's own options.
std::string common_lines(const slurm_submission& s, const std::string& name) {
  std::string lines = fmt::format("#SBATCH --job-name={}\n", name);
  for (const std::string& arg : s.sbatch_args)
    lines += fmt::format("#SBATCH {}\n", arg);
  return lines;
}

/// The imrl command line a script runs, every path absolute.
std::string command(const slurm_submission& s, const std::string& subcommand) {
  std::string line = fmt::format("{} {}", shell_word(s.imrl.string()), subcommand);
  if (subcommand == "run") {
    fmt::format_to(std::back_inserter(line), " {}", shell_word(s.manifest_file.string()));
    for (const std::string& assignment : s.overrides)
      fmt::format_to(std::back_inserter(line), " --set {}", shell_word(assignment));
    if (s.seeds > 0) fmt::format_to(std::back_inserter(line), " --seeds {}", s.seeds);
    fmt::format_to(std::back_inserter(line), " --out {} --shard auto --resume", shell_word(s.dir.string()));
  } else {
    fmt::format_to(std::back_inserter(line), " {}{}", shell_word(s.dir.string()), s.plot ? "" : " --no-plot");
  }
  return line;
}

} // namespace

std::string array_range(std::size_t tasks, const std::vector<std::size_t>& shards) {
  if (shards.empty() || shards.size() == tasks) return tasks == 1 ? "0" : fmt::format("0-{}", tasks - 1);
  return fmt::format("{}", fmt::join(shards, ","));
}

std::string array_script(const slurm_submission& s) {
  const std::string logs = (s.dir / "slurm" / "logs" / "array-%A_%a.out").string();
  return fmt::format("#!/bin/sh\n"
                     "# The {tasks} shards of the sweep in {dir}: array task K runs the runs of shard K of {tasks}\n"
                     "# (run i of the sweep belongs to shard i mod {tasks}) and saves each into the run\n"
                     "# directory's store. --resume skips the runs saved already, so a task that is requeued or\n"
                     "# submitted again does only what is missing. Written by `imrl submit`; edit it and submit it\n"
                     "# again with `sbatch {script}` (a subset of tasks: sbatch --array=1,3 {script}).\n"
                     "#SBATCH --array={array}\n"
                     "#SBATCH --output={logs}\n"
                     "#SBATCH --requeue\n"
                     "{common}"
                     "# The number of shards, also when only some of the tasks are submitted.\n"
                     "export IMRL_SHARD_COUNT={tasks}\n"
                     "exec {command}\n",
                     fmt::arg("tasks", s.tasks), fmt::arg("dir", s.dir.string()),
                     fmt::arg("script", (s.dir / "slurm" / "array.sbatch").string()),
                     fmt::arg("array", array_range(s.tasks, {})), fmt::arg("logs", logs),
                     fmt::arg("common", common_lines(s, s.job_name)), fmt::arg("command", command(s, "run")));
}

std::string gather_script(const slurm_submission& s) {
  const std::string logs = (s.dir / "slurm" / "logs" / "gather-%j.out").string();
  return fmt::format("#!/bin/sh\n"
                     "# Writes the result files of the sweep in {dir} (CSV, summary.json, figures, comparison)\n"
                     "# once every array task has succeeded: `imrl submit` gives it\n"
                     "# --dependency=afterok:<array job id> --kill-on-invalid-dep=yes. Written by `imrl submit`;\n"
                     "# submit it again with `sbatch {script}`, or run `imrl gather {dir}` anywhere that sees the\n"
                     "# run directory.\n"
                     "#SBATCH --output={logs}\n"
                     "{common}"
                     "exec {command}\n",
                     fmt::arg("dir", s.dir.string()), fmt::arg("script", (s.dir / "slurm" / "gather.sbatch").string()),
                     fmt::arg("logs", logs), fmt::arg("common", common_lines(s, s.job_name + "-gather")),
                     fmt::arg("command", command(s, "gather")));
}

} // namespace imrl::runtime
