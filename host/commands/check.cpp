// imrl check PLUGIN_OR_ID...: the conformance suite on plugin libraries.
#include "host.hpp"

#include <imrl/conformance/suite.hpp>
#include <imrl/runtime/manifest.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace imrl::host {

namespace {

namespace fs = std::filesystem;

struct check_settings {
  std::vector<std::string> plugins;
  bool json = false;
  bool quiet = false;
  double timeout = 10.0;
  std::string params;
  std::vector<std::string> only;
  std::string kind;
};

/// The library file `plugin` names: a file as it is, else an id resolved through the registry.
fs::path library_of(const std::string& plugin, std::optional<registry::registry>& reg) {
  if (fs::is_regular_file(plugin)) return fs::absolute(plugin);
  if (!runtime::valid_plugin_id(plugin))
    throw runtime::user_error("check.no_plugin",
                              fmt::format("'{}' is neither a plugin library file nor a plugin id such as "
                                          "imrl/gridworld-v1",
                                          plugin));
  if (!reg) reg.emplace(make_registry());
  return reg->resolve(plugin)->path();
}

conformance::options options_of(const check_settings& s) {
  conformance::options opts;
  opts.time_limit = std::chrono::milliseconds(static_cast<std::int64_t>(std::ceil(s.timeout * 1000.0)));
  opts.environment_path = registry::registry::default_search_path(builtin_plugin_dir());
  if (!s.params.empty()) {
    opts.params = nlohmann::json::parse(s.params, nullptr, false);
    if (!opts.params.is_object())
      throw runtime::user_error(
          "check.params", fmt::format("--params must be a JSON object such as '{{\"size\": 7}}', not {}", s.params));
  }
  std::vector<std::string> names;
  for (const conformance::check_info& c : conformance::catalogue())
    names.emplace_back(c.name);
  for (const std::string& name : s.only) {
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    const auto near = runtime::did_you_mean(name, names);
    throw runtime::user_error("check.unknown_check",
                              fmt::format("--only {}: there is no such check{}", name,
                                          near ? fmt::format("; did you mean {}?", *near) : std::string()));
  }
  opts.only = s.only;
  for (const plugin_kind kind :
       {plugin_kind::environment, plugin_kind::learner, plugin_kind::motivation, plugin_kind::representation})
    if (s.kind == to_string(kind)) opts.expected_kind = kind;
  return opts;
}

} // namespace

command_action add_check_command(CLI::App& app) {
  auto s = std::make_shared<check_settings>();
  CLI::App* cmd = app.add_subcommand("check", "Run the conformance suite on plugins (library files or ids)");
  cmd->add_option("plugins", s->plugins, "Plugin library files, or plugin ids resolved in the search path")->required();
  cmd->add_flag("--json", s->json, "Machine-readable output: one object per plugin");
  cmd->add_flag("--quiet", s->quiet, "Print only the reports of plugins that fail a check");
  cmd->add_option("--timeout", s->timeout, "Time limit of each check, in seconds (default 10)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--params", s->params, "Parameters to create the plugins with, over their defaults (JSON object)");
  cmd->add_option("--only", s->only, "Run only this check (repeatable), e.g. environment.determinism");
  cmd->add_option("--kind", s->kind, "Fail plugin.load unless each plugin is of this kind")
      ->check(CLI::IsMember({"environment", "learner", "motivation", "representation"}));
  return [cmd, s]() -> int {
    if (!*cmd) return -1;
    const conformance::options opts = options_of(*s);
    std::optional<registry::registry> reg;
    std::vector<fs::path> libraries;
    for (const std::string& plugin : s->plugins)
      libraries.push_back(library_of(plugin, reg));

    nlohmann::json reports = nlohmann::json::array();
    std::size_t passed = 0;
    for (std::size_t i = 0; i < libraries.size(); ++i) {
      const conformance::plugin_report report = conformance::check_plugin(libraries[i], opts);
      passed += report.passed() ? 1 : 0;
      if (s->json) {
        reports.push_back(conformance::to_json(report));
      } else if (!s->quiet || !report.passed()) {
        fmt::print("{}{}", i > 0 ? "\n" : "", conformance::format_report(report));
        std::fflush(stdout);
      }
    }
    if (s->json)
      fmt::print("{}\n", reports.dump(2));
    else if (libraries.size() > 1 && !(s->quiet && passed == libraries.size()))
      fmt::print("\n{} of {} plugins passed\n", passed, libraries.size());
    return passed == libraries.size() ? exit_ok : exit_failed;
  };
}

} // namespace imrl::host
