// imrl compare RUN_DIR: a run directory's variants side by side over seeds.
#include "host.hpp"

#include <fmt/format.h>

#include <sys/wait.h>

#include <cstdlib>
#include <memory>

namespace imrl::host {
namespace {

namespace fs = std::filesystem;

struct compare_options {
  std::string run_dir;
  std::string baseline;
};

} // namespace

int compare_variants(const fs::path& run_dir, const std::string& baseline, started_script* ahead) {
  const fs::path script = data_file("imrl_compare.py");
  if (!fs::exists(script)) {
    fmt::print(stderr, "imrl compare: the comparison script is missing ({}): reinstall imrl\n", script.string());
    return exit_user_error;
  }
  const std::string command = comparison_command(run_dir, baseline);
  const int status = ahead != nullptr ? ahead->begin_and_wait() : std::system(command.c_str());
  if (status == 0) return exit_ok;
  // The script exits with the host's status for bad input after saying in one line what is wrong
  // with the run directory, or which file it cannot write and why; anything else is the
  // interpreter's or its libraries' failure.
  if (WIFEXITED(status) && WEXITSTATUS(status) == exit_user_error) return exit_user_error;
  fmt::print(stderr,
             "imrl compare: comparing the variants failed ({}); are python3-numpy and python3-matplotlib "
             "installed?\n",
             command);
  return exit_failed;
}

command_action add_compare_command(CLI::App& app) {
  auto o = std::make_shared<compare_options>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Compare a run directory's variants over seeds: comparison.md, comparison.json and figures");
  cmd->add_option("run_dir", o->run_dir, "A run directory written by imrl run")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--baseline", o->baseline,
                  "The variant the others are compared with (default: the manifest's baseline, else base, else the "
                  "first variant)");
  return [cmd, o]() -> int { return *cmd ? compare_variants(o->run_dir, o->baseline) : -1; };
}

} // namespace imrl::host
