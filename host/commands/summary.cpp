// imrl summary RUN_DIR: the table `imrl run` ends with, again, from the run directory's files.
#include "host.hpp"

#include <imrl/runtime/digest.hpp>

#include <fmt/format.h>

namespace imrl::host {

command_action add_summary_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "summary", "Print a run directory's result: acquisition steps, final achievement, the comparison's headline");
  cmd->add_option("run_dir", *dir, "A run directory written by imrl run")->required()->check(CLI::ExistingDirectory);
  cmd->add_flag("--json", *as_json, "Print the same as JSON");
  return [cmd, dir, as_json]() -> int {
    if (!*cmd) return -1;
    const nlohmann::json digest = runtime::read_results_digest(*dir);
    fmt::print("{}", *as_json ? digest.dump(2) + "\n" : runtime::format_digest(digest));
    return exit_ok;
  };
}

} // namespace imrl::host
