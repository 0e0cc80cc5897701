// imrl validate: check a manifest against every plugin's schema, run nothing.
#include "host.hpp"

#include <fmt/format.h>

namespace imrl::host {

command_action add_validate_command(CLI::App& app) {
  auto o = std::make_shared<manifest_options>();
  CLI::App* cmd = app.add_subcommand("validate", "Check a manifest against the plugins' schemas, run nothing");
  add_manifest_options(*cmd, *o);
  return [cmd, o]() -> int {
    if (!*cmd) return -1;
    registry::registry reg = make_registry();
    const runtime::manifest m = load_manifest(*o, reg);
    fmt::print("{}: valid: {} variant(s) x {} seed(s), output {}\n", o->file, m.variants.size(), m.seeds.size(),
               m.output.string());
    for (const auto& v : m.variants) {
      fmt::print("  {}: {}", v.variant, v.environment.plugin);
      if (v.representation) fmt::print(" + {}", v.representation->plugin);
      fmt::print(" + {}", v.learner.plugin);
      for (const auto& s : v.motivation) fmt::print(" + {} x {}", s.plugin, s.weight);
      fmt::print(", {} steps\n", v.steps);
    }
    return exit_ok;
  };
}

} // namespace imrl::host
