// The imrl command. Each subcommand lives in commands/<name>.cpp; this file only dispatches and
// reports the errors that escape them.
#include "host.hpp"

#include <imrl/runtime/errors.hpp>
#include <imrl/version.hpp>

#include <fmt/format.h>

#include <vector>

int main(int argc, char** argv) {
  using namespace imrl::host;
  CLI::App app{"imrl: experiments in intrinsically motivated reinforcement learning", "imrl"};
  app.set_version_flag("--version", fmt::format("imrl {} ({})", IMRL_VERSION_STRING, git_commit()));
  app.require_subcommand(1);

  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  const std::vector<command_action> commands{add_run_command(app, command_line), add_validate_command(app),
                                             add_plugins_command(app), add_describe_command(app),
                                             add_plot_command(app), add_compare_command(app), add_check_command(app),
                                             add_new_command(app), add_summary_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here too, with status 0; a bad command line is bad input.
    const int parser_status = app.exit(e);
    return parser_status == 0 ? exit_ok : exit_user_error;
  }
  try {
    for (const command_action& action : commands) {
      // An action returns -1 when its subcommand was not the one chosen.
      if (const int status = action(); status >= 0) return status;
    }
  } catch (const imrl::runtime::user_errors& e) {
    for (const imrl::runtime::user_error& each : e.errors()) fmt::print(stderr, "imrl: {}\n", each.what());
    fmt::print(stderr, "imrl: {}\n", e.summary());
    return exit_user_error;
  } catch (const imrl::runtime::user_error& e) {
    fmt::print(stderr, "imrl: {}\n", e.what());
    return exit_user_error;
  } catch (const std::exception& e) {
    fmt::print(stderr, "imrl: internal error: {}\n", e.what());
    return exit_user_error;
  }
  return exit_user_error;
}
