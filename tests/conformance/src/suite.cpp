#include <imrl/conformance/suite.hpp>

#include "checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace imrl::conformance {

namespace {

struct catalogue_entry {
  check_info info;
  detail::check_function run;
};

constexpr std::optional<plugin_kind> every_kind = std::nullopt;
constexpr std::optional<plugin_kind> environments = plugin_kind::environment;
constexpr std::optional<plugin_kind> motivations = plugin_kind::motivation;
constexpr std::optional<plugin_kind> learners = plugin_kind::learner;
constexpr std::optional<plugin_kind> representations = plugin_kind::representation;

const std::vector<catalogue_entry>& entries() {
  using namespace detail;
  static const std::vector<catalogue_entry> table{
      {{"plugin.load",
        "loads with every symbol bound; exports imrl_plugin_entry; this host's ABI and build fingerprint", every_kind},
       plugin_load},
      {{"plugin.exports", "exports no symbol but imrl_plugin_entry", every_kind}, plugin_exports},
      {{"plugin.descriptor", "descriptor fields present and well-formed", every_kind}, plugin_descriptor_fields},
      {{"plugin.id", "id of the form namespace/name-vN", every_kind}, plugin_id},
      {{"params.defaults", "every default valid against its own type, range and choices", every_kind}, params_defaults},
      {{"params.rejected", "bad parameter values refused with an error naming the parameter", every_kind},
       params_rejected},
      {{"params.bounds", "each bound and choice of the schema works, or is refused with a reason", every_kind},
       params_bounds},
      {{"lifecycle.leak", "created, used and destroyed many times without leaking memory", every_kind}, lifecycle_leak},
      {{"lifecycle.independent", "two objects used in turns do not affect each other", every_kind},
       lifecycle_independent},
      {{"lifecycle.threads", "objects used at once from different threads do not affect each other", every_kind},
       lifecycle_threads},
      {{"environment.spec", "spaces consistent: states, actions and names, feature bounds, event catalogue",
        environments},
       environment_spec_fields},
      {{"environment.observations", "observations inside the declared space", environments}, environment_observations},
      {{"environment.events", "events inside the declared catalogue", environments}, environment_events},
      {{"environment.rewards", "rewards finite", environments}, environment_rewards},
      {{"environment.determinism", "same seed, same reset and same 1,000-step rollout (digests compared)",
        environments},
       environment_determinism},
      {{"environment.seeding", "different seeds give different starts where the start is random", environments},
       environment_seeding},
      {{"environment.invalid_action", "an invalid action throws std::invalid_argument", environments},
       environment_invalid_action},
      {{"environment.step_before_reset", "step() before reset() throws std::logic_error", environments},
       environment_step_before_reset},
      {{"environment.episode_end", "terminated and truncated honoured; reset() after them works", environments},
       environment_episode_end},
      {{"motivation.finite", "finite rewards for random transitions", motivations}, motivation_finite},
      {{"motivation.determinism", "same seed, same rewards", motivations}, motivation_determinism},
      {{"motivation.reset", "reset() restores the initial state", motivations}, motivation_reset},
      {{"motivation.no_event",
        "finite rewards when no event occurs; a world without events works or is refused with a reason", motivations},
       motivation_no_event},
      {{"motivation.predictor", "declares and honours its need for a predictor", motivations}, motivation_predictor},
      {{"learner.actions", "actions always valid, in training and from every evaluation policy", learners},
       learner_actions},
      {{"learner.determinism", "same seed, same actions", learners}, learner_determinism},
      {{"learner.evaluation", "evaluation changes nothing learned", learners}, learner_evaluation},
      {{"learner.predictor", "the predictor it provides answers probabilities and is pure", learners},
       learner_predictor},
      {{"learner.environments", "works with every environment on the search path that provides what it needs",
        learners},
       learner_environments},
      {{"representation.determinism", "same seed and observations, same encodings", representations},
       representation_determinism},
      {{"representation.bounds", "encodings inside the spec, which agrees with the descriptor's yields",
        representations},
       representation_bounds},
      {{"representation.frozen",
        "encode_frozen() repeatable, and calls of it between training steps change nothing encode() returns",
        representations},
       representation_frozen},
      {{"representation.reset", "reset() restores the initial state", representations}, representation_reset},
  };
  return table;
}

const catalogue_entry& entry_named(std::string_view name) {
  const auto& table = entries();
  const auto it =
      std::find_if(table.begin(), table.end(), [&](const catalogue_entry& e) { return e.info.name == name; });
  if (it == table.end()) throw std::invalid_argument(fmt::format("there is no conformance check named '{}'", name));
  return *it;
}

detail::child_outcome run_entry(const std::filesystem::path& path, const catalogue_entry& entry, const options& opts) {
  return detail::run_in_child(entry.info.name, entry.info.description, opts.time_limit, [&] {
    detail::check_context ctx(path, opts);
    try {
      return entry.run(ctx);
    } catch (const detail::skipped& reason) {
      return detail::skip(reason.what());
    } catch (const detail::invalid_params& e) {
      return detail::fail("the parameters the suite was given are valid for the plugin", e.what(),
                          "the parameters given to the suite (imrl check --params, or options::params) are wrong");
    }
  });
}

bool wanted(const options& opts, std::string_view name) {
  return opts.only.empty() || std::find(opts.only.begin(), opts.only.end(), name) != opts.only.end();
}

check_result skipped_result(std::string_view name, std::string reason) {
  check_result r;
  r.name = std::string(name);
  r.result = verdict::skip;
  r.cause = std::move(reason);
  return r;
}

std::string_view description_of(std::string_view name) {
  const auto& table = entries();
  const auto it =
      std::find_if(table.begin(), table.end(), [&](const catalogue_entry& e) { return e.info.name == name; });
  return it != table.end() ? it->info.description : std::string_view();
}

} // namespace

std::string_view to_string(verdict v) noexcept {
  switch (v) {
  case verdict::pass:
    return "pass";
  case verdict::fail:
    return "fail";
  case verdict::skip:
    return "skip";
  }
  return "fail";
}

const std::vector<check_info>& catalogue() {
  static const std::vector<check_info> infos = [] {
    std::vector<check_info> out;
    for (const catalogue_entry& e : entries())
      out.push_back(e.info);
    return out;
  }();
  return infos;
}

std::vector<check_info> checks_for(plugin_kind kind) {
  std::vector<check_info> out;
  for (const check_info& c : catalogue())
    if (!c.kind || *c.kind == kind) out.push_back(c);
  return out;
}

bool plugin_report::passed() const noexcept {
  return std::none_of(checks.begin(), checks.end(), [](const check_result& c) { return c.result == verdict::fail; });
}

probe_result probe(const std::filesystem::path& path, const options& opts) {
  const detail::child_outcome out = run_entry(path, entry_named("plugin.load"), opts);
  probe_result p;
  p.load = out.result;
  if (out.result.result != verdict::pass) return p;
  p.id = out.extra.value("id", "");
  if (out.extra.contains("kind")) p.kind = static_cast<plugin_kind>(out.extra["kind"].get<std::uint32_t>());
  return p;
}

check_result run_check(const std::filesystem::path& path, std::string_view name, const options& opts) {
  return run_entry(path, entry_named(name), opts).result;
}

plugin_report check_plugin(const std::filesystem::path& path, const options& opts) {
  plugin_report report;
  report.path = path;
  probe_result found = probe(path, opts);
  report.id = found.id;
  report.kind = found.kind;
  if (opts.expected_kind && found.kind && *found.kind != *opts.expected_kind) {
    found.load.result = verdict::fail;
    found.load.expected = fmt::format("a plugin of kind {}", to_string(*opts.expected_kind));
    found.load.actual = fmt::format("{} declares kind {}", found.id, to_string(*found.kind));
    found.load.cause = "the KIND given to imrl_add_plugin (or imrl check --kind) and the descriptor's kind disagree: "
                       "fix whichever is wrong";
  }
  report.checks.push_back(std::move(found.load));
  const bool loaded = report.checks.front().result == verdict::pass;
  for (const catalogue_entry& e : entries()) {
    if (e.info.name == "plugin.load" || !wanted(opts, e.info.name)) continue;
    if (e.info.kind && (!report.kind || *e.info.kind != *report.kind)) continue;
    if (!loaded) {
      report.checks.push_back(skipped_result(e.info.name, "the library does not load (see plugin.load)"));
      continue;
    }
    report.checks.push_back(run_entry(path, e, opts).result);
  }
  return report;
}

nlohmann::json to_json(const plugin_report& report) {
  nlohmann::json checks = nlohmann::json::array();
  for (const check_result& c : report.checks) {
    nlohmann::json j{{"name", c.name},
                     {"description", description_of(c.name)},
                     {"result", to_string(c.result)},
                     {"seconds", c.seconds}};
    for (const auto& [key, value] : {std::pair{"expected", &c.expected}, std::pair{"actual", &c.actual},
                                     std::pair{"cause", &c.cause}, std::pair{"output", &c.output}})
      if (!value->empty()) j[key] = *value;
    checks.push_back(std::move(j));
  }
  return {{"plugin", report.path.string()},
          {"id", report.id.empty() ? nlohmann::json() : nlohmann::json(report.id)},
          {"kind", report.kind ? nlohmann::json(to_string(*report.kind)) : nlohmann::json()},
          {"passed", report.passed()},
          {"checks", std::move(checks)}};
}

std::string format_report(const plugin_report& report) {
  std::string text = fmt::format("{} ({}, {})\n", report.id.empty() ? "?" : report.id,
                                 report.kind ? to_string(*report.kind) : "kind unknown", report.path.string());
  std::size_t width = 0;
  for (const check_result& c : report.checks)
    width = std::max(width, c.name.size());
  std::array<int, 3> counts{};
  double seconds = 0.0;
  for (const check_result& c : report.checks) {
    ++counts[static_cast<std::size_t>(c.result)];
    seconds += c.seconds;
    const std::string_view mark = c.result == verdict::pass ? "pass" : c.result == verdict::fail ? "FAIL" : "skip";
    const std::string_view note = c.result == verdict::skip ? std::string_view(c.cause) : description_of(c.name);
    text += fmt::format("  {}  {:<{}}  {}\n", mark, c.name, width, note);
    if (c.result != verdict::fail) continue;
    const std::string indent(width + 10, ' ');
    text += fmt::format("{}expected: {}\n{}actual:   {}\n{}cause:    {}\n", indent, c.expected, indent, c.actual,
                        indent, c.cause);
    if (c.output.empty()) continue;
    text += fmt::format("{}output:\n", indent);
    for (std::size_t start = 0; start < c.output.size();) {
      const std::size_t end = std::min(c.output.find('\n', start), c.output.size());
      text += fmt::format("{}  | {}\n", indent, std::string_view(c.output).substr(start, end - start));
      start = end + 1;
    }
  }
  text += fmt::format("  {} passed, {} failed, {} skipped ({:.1f} s)\n", counts[0], counts[1], counts[2], seconds);
  return text;
}

} // namespace imrl::conformance
