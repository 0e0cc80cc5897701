// imrl validate: check a manifest against every plugin's schema, run nothing.
#include "host.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <string>
#include <vector>

namespace imrl::host {

command_action add_validate_command(CLI::App& app) {
  auto o = std::make_shared<manifest_options>();
  CLI::App* cmd = app.add_subcommand("validate", "Check a manifest against the plugins' schemas, run nothing");
  add_manifest_options(*cmd, *o);
  return [cmd, o]() -> int {
    if (!*cmd) return -1;
    registry::registry reg = make_registry();
    const runtime::manifest m = load_manifest(*o, reg);
    const std::size_t runs = m.variants.size() * m.seeds.size();
    if (m.sweep_points > 0) {
      fmt::print("{}: valid: {} point(s) x {} variant(s) swept = {} variant(s) x {} seed(s) = {} run(s), output {}\n",
                 o->file, m.sweep_points, m.variants.size() / m.sweep_points, m.variants.size(), m.seeds.size(), runs,
                 m.output.string());
    } else {
      fmt::print("{}: valid: {} variant(s) x {} seed(s) = {} run(s), output {}\n", o->file, m.variants.size(),
                 m.seeds.size(), runs, m.output.string());
    }
    for (const auto& v : m.variants) {
      // With phases the world and the signals are each phase's, listed below.
      std::vector<std::string> parts;
      if (v.phases.empty()) parts.push_back(v.environment.plugin);
      if (v.representation) parts.push_back(v.representation->plugin);
      parts.push_back(v.learner.plugin);
      if (v.phases.empty())
        for (const auto& s : v.motivation) parts.push_back(fmt::format("{} x {}", s.plugin, s.weight));
      fmt::print("  {}: {}, {} steps\n", v.variant, fmt::join(parts, " + "), v.steps);
      // A development: what each phase gives the learner it carries over.
      for (const auto& phase : v.phases) {
        fmt::print("    phase {}: {}", phase.name, phase.environment.plugin);
        for (const auto& s : phase.motivation) fmt::print(" + {} x {}", s.plugin, s.weight);
        if (phase.keep_motivation) fmt::print(" (signals kept)");
        if (phase.task) {
          std::vector<std::string> rewarded;
          for (const auto& reward : phase.task->reward_events) rewarded.push_back(reward.first);
          fmt::print(", task {}", fmt::join(rewarded, "+"));
        }
        fmt::print(", {} steps\n", phase.steps);
      }
    }
    return exit_ok;
  };
}

} // namespace imrl::host
