#include <imrl/runtime/manifest.hpp>

#include "json_text.hpp"
#include "manifest_check.hpp"
#include "sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>

namespace imrl::runtime {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using json_pointer = json::json_pointer;

const std::array<std::string, 19> top_level_keys{
    "name",     "description", "environment", "representation", "learner",   "motivation", "steps",
    "seeds",    "evaluation",  "task",        "output",         "plugin_path", "run_base", "variants",
    "baseline", "occupancy",   "sweep",       "sweep_mode",     "phases"};
/// What a variant may change; the other top-level keys describe the whole manifest.
const std::array<std::string, 8> experiment_keys{"environment", "representation", "learner", "motivation",
                                                 "steps",       "evaluation",     "task",    "phases"};
/// What a phase holds: its own name, steps and switch, and merge patches for what it changes.
const std::array<std::string, 7> phase_keys{"name",       "steps",      "keep_motivation", "environment",
                                            "motivation", "evaluation", "task"};
const std::array<std::string, 4> phase_patch_keys{"environment", "motivation", "evaluation", "task"};
const std::array<std::string, 2> component_keys{"plugin", "params"};
const std::array<std::string, 5> signal_keys{"plugin", "params", "weight", "normalize", "decay"};
const std::array<std::string, 3> seeds_keys{"count", "list", "root"};
const std::array<std::string, 2> occupancy_keys{"features", "from"};
const std::array<std::string, 3> task_keys{"reward_events", "end_episode_on_reward", "replace_world_reward"};

/// Deeper than this, a manifest (or an override's value) is refused before it is parsed.
constexpr std::size_t max_manifest_depth = 100;

const param_spec steps_spec{.name = "steps", .type = param_type::integer, .default_json = "", .min = 1};
const param_spec weight_spec{.name = "weight", .type = param_type::real, .default_json = "1.0"};
const param_spec normalize_spec{.name = "normalize",
                                .type = param_type::string,
                                .default_json = "\"none\"",
                                .choices = "none|running_std|min_max"};
const std::array<param_spec, 2> decay_specs{{
    {.name = "schedule",
     .type = param_type::string,
     .default_json = "\"constant\"",
     .choices = "constant|exponential|inverse_sqrt"},
    {.name = "time_scale", .type = param_type::real, .default_json = "10000.0", .min = 1e-9},
}};
// Bounded so that a slip of the finger ("seeds": 2000000000) is an error, not gigabytes of runs.
constexpr double max_seed_count = 100000;
const param_spec seed_count_spec{
    .name = "count", .type = param_type::integer, .default_json = "", .min = 1, .max = max_seed_count};
const param_spec seed_index_spec{.name = "seed", .type = param_type::integer, .default_json = "0", .min = 0};
const param_spec occupancy_from_spec{.name = "from", .type = param_type::real, .default_json = "0.75", .min = 0, .max = 1};
const param_spec reward_weight_spec{.name = "weight", .type = param_type::real, .default_json = "1.0"};
const param_spec end_episode_spec{
    .name = "end_episode_on_reward", .type = param_type::boolean, .default_json = "false"};
const param_spec keep_motivation_spec{.name = "keep_motivation", .type = param_type::boolean, .default_json = "false"};
const param_spec replace_reward_spec{
    .name = "replace_world_reward", .type = param_type::boolean, .default_json = "false"};
const std::array<param_spec, 5> evaluation_specs{{
    {.name = "enabled", .type = param_type::boolean, .default_json = "true"},
    {.name = "every", .type = param_type::integer, .default_json = "250", .min = 1},
    {.name = "horizon", .type = param_type::integer, .default_json = "150", .min = 1},
    {.name = "policy", .type = param_type::string, .default_json = "\"behavior\"", .choices = "behavior|skill"},
    {.name = "epsilon", .type = param_type::real, .default_json = "0.0", .min = 0, .max = 1},
}};

/// The message of `e` without the "[imrl.<id>] " that user_error puts in front.
std::string message_of(const user_error& e) {
  const std::string_view what = e.what();
  const std::string prefix = "[imrl." + e.id() + "] ";
  return std::string(what.starts_with(prefix) ? what.substr(prefix.size()) : what);
}

/// Resolves each plugin id once per manifest, and says where in the manifest an id that the
/// resolver refuses was written.
class plugin_cache {
public:
  explicit plugin_cache(plugin_resolver& resolver) : resolver_(resolver) {}

  std::shared_ptr<const loaded_plugin> resolve(const std::string& id, const json_pointer& where,
                                               const manifest_checker& check) {
    if (const auto found = plugins_.find(id); found != plugins_.end()) return found->second;
    std::shared_ptr<const loaded_plugin> plugin;
    try {
      plugin = resolver_.resolve(id);
    } catch (const user_error& e) {
      check.fail(e.id(), where, message_of(e));
    }
    plugins_.emplace(id, plugin);
    return plugin;
  }

  /// The spec of environment `world`, read from an instance made with its params (once per
  /// distinct plugin and params: a sweep over a signal does not make more).
  const environment_spec& spec_of(const component& world, const manifest_checker& check) {
    const std::string key = world.plugin + '\n' + world.params.dump();
    if (const auto found = specs_.find(key); found != specs_.end()) return found->second;
    environment_spec spec;
    try {
      const std::shared_ptr<environment> instance = world.library->make_environment(world.params);
      spec = guarded(world.plugin, "spec", -1, [&] { return instance->spec(); });
    } catch (const user_error& e) {
      check.fail(e.id(), json_pointer("/environment"), message_of(e));
    }
    return specs_.emplace(key, std::move(spec)).first->second;
  }

  /// The salient-event catalogue of environment `world`: see spec_of.
  const std::vector<std::string>& events_of(const component& world, const manifest_checker& check) {
    return spec_of(world, check).events;
  }

private:
  plugin_resolver& resolver_;
  std::map<std::string, std::shared_ptr<const loaded_plugin>, std::less<>> plugins_;
  std::map<std::string, environment_spec, std::less<>> specs_;
};

std::vector<std::string> names_of(std::span<const param_spec> specs) {
  std::vector<std::string> names;
  for (const auto& spec : specs)
    names.emplace_back(spec.name);
  return names;
}

/// `given` (an object) checked against `specs`, with every missing value taken from its default.
json complete_object(std::span<const param_spec> specs, const json& given, const json_pointer& where,
                     const manifest_checker& check, std::string_view unknown_what) {
  check.check_keys(given, where, names_of(specs), unknown_what);
  json complete = json::object();
  bool ok = true;
  for (const auto& spec : specs) {
    // Defaults pass through the same check to be normalised ("1" for a real becomes 1.0); the
    // loader has already refused any default that does not fit its own type and range.
    const json value = given.contains(spec.name) ? given[spec.name] : json::parse(spec.default_json);
    ok &= check.part([&] { complete[spec.name] = check.checked_value(spec, value, where / spec.name); });
  }
  if (!ok) check.abandon();
  return complete;
}

component resolve_component(const json& value, const json_pointer& where, plugin_kind kind,
                            const manifest_checker& check, plugin_cache& plugins) {
  const bool is_signal = kind == plugin_kind::motivation;
  const std::string shape = is_signal ? R"(an object {"plugin": <id>, "params": {...}, "weight": <number>, )"
                                        R"("normalize": <string>, "decay": {...}})"
                                      : R"(an object {"plugin": <id>, "params": {...}})";
  if (!value.is_object())
    check.fail("manifest.type", where, fmt::format("expected {}, found {}", shape, describe_value(value)));
  const std::string_view role = kind == plugin_kind::environment      ? "the environment"
                                : kind == plugin_kind::representation ? "the representation"
                                : kind == plugin_kind::learner        ? "the learner"
                                                                      : "a motivation signal";
  if (is_signal) {
    check.check_keys(value, where, signal_keys, fmt::format("unknown key of {}", role));
  } else {
    check.check_keys(value, where, component_keys, fmt::format("unknown key of {}", role));
  }

  if (!value.contains("plugin"))
    check.fail("manifest.missing_key", where / "plugin", "required key is missing; expected a plugin id");
  const auto& id = value["plugin"];
  if (!id.is_string())
    check.fail("manifest.type", where / "plugin",
               fmt::format("expected a plugin id (a string), found {}", describe_value(id)));

  component result;
  result.plugin = id.get<std::string>();
  result.library = plugins.resolve(result.plugin, where / "plugin", check);
  if (result.library->kind() != kind)
    check.fail("manifest.kind", where / "plugin", kind_mismatch(result.plugin, result.library->kind(), kind));

  const auto& descriptor = result.library->descriptor();
  bool ok = check.part([&] {
    const json& given = value.contains("params") ? value["params"] : json::object();
    if (!given.is_object())
      check.fail("manifest.type", where / "params",
                 fmt::format("expected an object of parameters, found {}", describe_value(given)));
    if (descriptor.params.empty() && !given.empty())
      check.fail("manifest.unknown_key", where / "params" / given.begin().key(),
                 fmt::format("{} has no parameters", result.plugin));
    result.params = complete_object(descriptor.params, given, where / "params", check,
                                    fmt::format("unknown parameter of {}", result.plugin));
  });

  if (is_signal) {
    ok &= check.part([&] {
      if (value.contains("weight"))
        result.weight = check.checked_value(weight_spec, value["weight"], where / "weight").get<double>();
    });
    ok &= check.part([&] {
      if (!value.contains("normalize")) return;
      const std::string norm =
          check.checked_value(normalize_spec, value["normalize"], where / "normalize").get<std::string>();
      result.normalize = norm == "running_std" ? normalization::running_std
                         : norm == "min_max"   ? normalization::min_max
                                               : normalization::none;
    });
    ok &= check.part([&] {
      const json& decay = value.contains("decay") ? value["decay"] : json::object();
      if (!decay.is_object())
        check.fail("manifest.type", where / "decay",
                   fmt::format(R"(expected an object {{"schedule": "constant"|"exponential"|"inverse_sqrt", )"
                               R"("time_scale": <steps>}}, found {})",
                               describe_value(decay)));
      const json schedule = complete_object(decay_specs, decay, where / "decay", check, "unknown key of decay");
      result.decay.schedule = schedule["schedule"] == "exponential"    ? decay_schedule::kind::exponential
                              : schedule["schedule"] == "inverse_sqrt" ? decay_schedule::kind::inverse_sqrt
                                                                       : decay_schedule::kind::constant;
      result.decay.time_scale = schedule["time_scale"].get<double>();
    });
  }
  if (!ok) check.abandon();
  return result;
}

bool provides(const component& c, std::string_view capability) {
  const auto& offered = c.library->descriptor().provides;
  return std::any_of(offered.begin(), offered.end(), [&](const char* p) { return capability == p; });
}

/// Refuses an experiment in which a component needs a capability no other component provides.
void check_capabilities(const experiment& e, const manifest_checker& check) {
  std::vector<std::pair<const component*, json_pointer>> parts{{&e.environment, json_pointer("/environment")},
                                                               {&e.learner, json_pointer("/learner")}};
  if (e.representation) parts.emplace_back(&*e.representation, json_pointer("/representation"));
  for (std::size_t i = 0; i < e.motivation.size(); ++i)
    parts.emplace_back(&e.motivation[i], json_pointer("/motivation") / i);

  for (const auto& part : parts) {
    // Named apart, not as a structured binding: lambdas capture those only from clang 16 on.
    const component* needer = part.first;
    const json_pointer& where = part.second;
    for (const char* capability : needer->library->descriptor().needs) {
      const bool met = std::any_of(parts.begin(), parts.end(), [&](const auto& other) {
        return other.first != needer && provides(*other.first, capability);
      });
      if (met) continue;
      check.fail("manifest.capability", where / "plugin",
                 needer == &e.learner
                     ? fmt::format("{} needs capability {}, which no other component of the experiment provides",
                                   needer->plugin, capability)
                     : fmt::format("{} needs capability {}, which learner {} does not provide", needer->plugin,
                                   capability, e.learner.plugin));
    }
  }
  if (e.evaluation.enabled && e.evaluation.policy == policy_request::kind::skill &&
      !provides(e.learner, skill_policy_capability))
    check.fail("manifest.capability", json_pointer("/evaluation/policy"),
               fmt::format(R"(evaluation policy "skill" needs capability {}, which learner {} does not provide)",
                           skill_policy_capability, e.learner.plugin));
}

/// The top-level `task`'s shape: which events it rewards and how much, and its two switches.
task_settings resolve_task(const json& given, const manifest_checker& check) {
  const json_pointer where("/task");
  if (!given.is_object())
    check.fail("manifest.type", where,
               fmt::format(R"(expected an object {{"reward_events": {{<event>: <weight>, ...}}, )"
                           R"("end_episode_on_reward": <bool>, "replace_world_reward": <bool>}}, found {})",
                           describe_value(given)));
  check.check_keys(given, where, task_keys, "unknown key of task");
  task_settings task;
  bool ok = check.part([&] {
    if (!given.contains("reward_events"))
      check.fail("manifest.missing_key", where / "reward_events",
                 "required key is missing; expected an object mapping salient events of the environment to "
                 "reward weights, e.g. {\"door_close\": 1.0}");
    const json& events = given["reward_events"];
    if (!events.is_object() || events.empty())
      check.fail("manifest.type", where / "reward_events",
                 fmt::format("expected a non-empty object mapping salient events of the environment to reward "
                             "weights, found {}",
                             events.is_object() ? "an empty object" : describe_value(events)));
    bool weights_ok = true;
    for (const auto& item : events.items())
      weights_ok &= check.part([&] {
        task.reward_events.emplace_back(
            item.key(),
            check.checked_value(reward_weight_spec, item.value(), where / "reward_events" / item.key()).get<double>());
      });
    if (!weights_ok) check.abandon();
  });
  const auto read_flag = [&](const param_spec& spec, bool& flag) {
    return check.part([&] {
      if (given.contains(spec.name)) flag = check.checked_value(spec, given[spec.name], where / spec.name).get<bool>();
    });
  };
  ok &= read_flag(end_episode_spec, task.end_episode_on_reward);
  ok &= read_flag(replace_reward_spec, task.replace_world_reward);
  if (!ok) check.abandon();
  return task;
}

/// Refuses a task that names an event the environment does not declare, each with did-you-mean.
void check_task_events(const experiment& e, const manifest_checker& check, plugin_cache& plugins) {
  if (!e.task) return;
  const std::vector<std::string>& catalogue = plugins.events_of(e.environment, check);
  bool ok = true;
  for (const auto& reward : e.task->reward_events) {
    const std::string& name = reward.first;
    if (std::find(catalogue.begin(), catalogue.end(), name) != catalogue.end()) continue;
    ok &= check.part([&] {
      const auto close = did_you_mean(name, catalogue);
      check.fail("manifest.unknown_key", json_pointer("/task/reward_events") / name,
                 close               ? fmt::format("environment {} has no salient event '{}'; did you mean '{}'?",
                                                   e.environment.plugin, name, *close)
                 : catalogue.empty() ? fmt::format("environment {} has no salient events, so a task cannot reward any",
                                                   e.environment.plugin)
                                     : fmt::format("environment {} has no salient event '{}'; its events are {}",
                                                   e.environment.plugin, name, fmt::join(catalogue, ", ")));
    });
  }
  if (!ok) check.abandon();
}

/// "state ids", "dense features or sparse features", ...: the observation parts of `parts`.
std::string parts_text(std::uint32_t parts) {
  std::vector<std::string_view> names;
  if ((parts & observation_parts::state_ids) != 0) names.emplace_back("state ids");
  if ((parts & observation_parts::dense_features) != 0) names.emplace_back("dense features");
  if ((parts & observation_parts::sparse_features) != 0) names.emplace_back("sparse features");
  return fmt::format("{}", fmt::join(names, " or "));
}

/// "reads state ids, which X does not yield" or, for several parts, "reads A or B, none of which X
/// yields".
std::string unmet_reads(std::uint32_t reads, std::string_view given_by) {
  return std::popcount(reads) == 1 ? fmt::format("reads {}, which {} does not yield", parts_text(reads), given_by)
                                   : fmt::format("reads {}, none of which {} yields", parts_text(reads), given_by);
}

/// An in-tree representation that yields `parts`, as an example in a refusal; empty when none does.
std::string_view layer_yielding(std::uint32_t parts) {
  if ((parts & observation_parts::state_ids) != 0) return "imrl/grid-v1";
  if ((parts & observation_parts::sparse_features) != 0) return "imrl/tile-coding-v1";
  return "";
}

std::string with_example(std::string_view example) {
  return example.empty() ? std::string() : fmt::format(" (for example {})", example);
}

/// Refuses an experiment in which a learner, a signal or the representation reads none of the
/// observation parts it is given: the layer is given the world's, the learner the layer's (the
/// world's without a layer), each signal both. The world's are what its object yields with these
/// parameters (instance_yields).
void check_observation_parts(const experiment& e, const manifest_checker& check, plugin_cache& plugins) {
  const auto& env = e.environment;
  const auto met = [](std::uint32_t reads, std::uint32_t given) {
    return reads == observation_parts::none || (reads & given) != 0;
  };
  std::uint32_t world_yields = env.library->descriptor().yields;
  // Whether this world object yields state ids is its spec's to say (instance_yields): the world is
  // made to read it only when some reader would go without them.
  if ((world_yields & observation_parts::state_ids) != 0) {
    const std::uint32_t without_states = world_yields & ~observation_parts::state_ids;
    const std::uint32_t layer = e.representation ? e.representation->library->descriptor().yields : 0U;
    bool states_matter = e.representation ? !met(e.representation->library->descriptor().reads, without_states)
                                          : !met(e.learner.library->descriptor().reads, without_states);
    for (const component& signal : e.motivation)
      states_matter |= !met(signal.library->descriptor().reads, without_states | layer);
    if (states_matter) world_yields = instance_yields(world_yields, plugins.spec_of(env, check));
  }
  const std::string world = fmt::format("environment {}", env.plugin);
  if (e.representation) {
    const component& layer = *e.representation;
    if (auto problem =
            representation_reads_problem(layer.plugin, layer.library->descriptor().reads, env.plugin, world_yields))
      check.fail("manifest.reads", json_pointer("/representation/plugin"), *problem);
  }
  const std::uint32_t layer_yields = e.representation ? e.representation->library->descriptor().yields : 0U;
  const std::uint32_t learner_reads = e.learner.library->descriptor().reads;
  if (!met(learner_reads, e.representation ? layer_yields : world_yields)) {
    const std::string message =
        e.representation
            ? fmt::format("learner {} {}: choose a representation that yields them{}, or a learner that reads {}",
                          e.learner.plugin,
                          unmet_reads(learner_reads, fmt::format("representation {}", e.representation->plugin)),
                          with_example(layer_yielding(learner_reads)), parts_text(layer_yields))
            : fmt::format("learner {} {}: add a representation that yields them{}", e.learner.plugin,
                          unmet_reads(learner_reads, world), with_example(layer_yielding(learner_reads)));
    check.fail("manifest.reads", json_pointer("/learner/plugin"), message);
  }
  for (std::size_t i = 0; i < e.motivation.size(); ++i) {
    const component& signal = e.motivation[i];
    const std::uint32_t reads = signal.library->descriptor().reads;
    if (met(reads, world_yields | layer_yields)) continue;
    const std::string given_by =
        e.representation ? fmt::format("{} nor representation {}", world, e.representation->plugin) : world;
    check.fail("manifest.reads", json_pointer("/motivation") / i / "plugin",
               e.representation
                   ? fmt::format("motivation signal {} reads {}, which neither {} yields: choose a representation that "
                                 "yields them{}, or a signal that reads {}",
                                 signal.plugin, parts_text(reads), given_by, with_example(layer_yielding(reads)),
                                 parts_text(world_yields | layer_yields))
                   : fmt::format("motivation signal {} {}: add a representation that yields them{}", signal.plugin,
                                 unmet_reads(reads, given_by), with_example(layer_yielding(reads))));
  }
}

/// One experiment from a document holding the experiment keys (the base, or a variant merged in).
void resolve_phases(const json& doc, experiment& e, const manifest_checker& check, plugin_cache& plugins);
bool valid_variant_name(std::string_view name);

experiment resolve_experiment(const json& doc, std::string variant, const manifest_checker& check,
                              plugin_cache& plugins) {
  experiment e;
  e.variant = std::move(variant);
  const auto required = [&](const char* key, std::string_view expected) -> const json& {
    if (!doc.contains(key))
      check.fail("manifest.missing_key", json_pointer() / key,
                 fmt::format("required key is missing; expected {}", expected));
    return doc[key];
  };

  // Each part is checked even when another failed; the capabilities, which need every component,
  // only when none did.
  const bool environment_ok = check.part([&] {
    e.environment = resolve_component(required("environment", R"(an object {"plugin": <id>, "params": {...}})"),
                                      json_pointer("/environment"), plugin_kind::environment, check, plugins);
  });
  bool ok = environment_ok;
  ok &= check.part([&] {
    if (doc.contains("representation"))
      e.representation = resolve_component(doc["representation"], json_pointer("/representation"),
                                           plugin_kind::representation, check, plugins);
  });
  ok &= check.part([&] {
    e.learner = resolve_component(required("learner", R"(an object {"plugin": <id>, "params": {...}})"),
                                  json_pointer("/learner"), plugin_kind::learner, check, plugins);
  });
  ok &= check.part([&] {
    if (!doc.contains("motivation")) return;
    const auto& signals = doc["motivation"];
    if (!signals.is_array())
      check.fail("manifest.type", json_pointer("/motivation"),
                 fmt::format("expected an array of motivation signals, found {}", describe_value(signals)));
    bool signals_ok = true;
    for (std::size_t i = 0; i < signals.size(); ++i)
      signals_ok &= check.part([&] {
        e.motivation.push_back(
            resolve_component(signals[i], json_pointer("/motivation") / i, plugin_kind::motivation, check, plugins));
      });
    if (!signals_ok) check.abandon();
  });
  ok &= check.part([&] {
    if (doc.contains("phases") && !doc.contains("steps")) return; // the phases' sum, set with them
    e.steps = check.checked_value(steps_spec, required("steps", "an integer >= 1"), json_pointer("/steps"))
                  .get<std::int64_t>();
  });

  ok &= check.part([&] {
    const json& given = doc.contains("evaluation") ? doc["evaluation"] : json::object();
    if (!given.is_object())
      check.fail("manifest.type", json_pointer("/evaluation"),
                 fmt::format("expected an object with enabled, every, horizon, policy and epsilon, found {}",
                             describe_value(given)));
    const json evaluation =
        complete_object(evaluation_specs, given, json_pointer("/evaluation"), check, "unknown key of evaluation");
    e.evaluation.enabled = evaluation["enabled"].get<bool>();
    e.evaluation.every = evaluation["every"].get<std::int64_t>();
    e.evaluation.horizon = evaluation["horizon"].get<std::int64_t>();
    e.evaluation.policy =
        evaluation["policy"] == "skill" ? policy_request::kind::skill : policy_request::kind::behavior;
    e.evaluation.epsilon = evaluation["epsilon"].get<double>();
  });
  const bool task_ok = check.part([&] {
    if (doc.contains("task")) e.task = resolve_task(doc["task"], check);
  });
  ok &= task_ok;
  // The task's events need only the environment and the task.
  if (environment_ok && task_ok) ok &= check.part([&] { check_task_events(e, check, plugins); });

  if (!ok) check.abandon();
  check_capabilities(e, check);
  check_observation_parts(e, check, plugins);
  if (doc.contains("phases")) resolve_phases(doc, e, check, plugins);
  return e;
}

/// Each pointer that the merge patch `patch` sets (its leaves) paired with where the manifest holds
/// that value, `at` and the same path below it.
void patch_sources(const json& patch, const json_pointer& in_patch, const json_pointer& at,
                   std::vector<std::pair<json_pointer, json_pointer>>& out) {
  if (!patch.is_object() || patch.empty()) {
    out.emplace_back(in_patch, at);
    return;
  }
  for (const auto& item : patch.items())
    patch_sources(item.value(), in_patch / item.key(), at / item.key(), out);
}

/// Resolves `phases` of `doc` into e.phases, each as `doc` merged with the phase's patch, and sets
/// e.steps to their sum (refusing a `steps` that says otherwise).
void resolve_phases(const json& doc, experiment& e, const manifest_checker& check, plugin_cache& plugins) {
  const json_pointer where("/phases");
  const json& given = doc["phases"];
  if (!given.is_array() || given.empty())
    check.fail("manifest.type", where,
               fmt::format(R"(expected a non-empty array of phases, each {{"name": <name>, "steps": <integer>, ...}}, )"
                           R"(found {})",
                           given.is_array() ? "an empty array" : describe_value(given)));
  json unphased = doc;
  unphased.erase("phases");
  std::vector<std::string> known(phase_keys.begin(), phase_keys.end());
  known.insert(known.end(), {"learner", "representation"}); // refused below with their reason
  std::vector<std::string> names;
  std::optional<environment_spec> first_spec;
  std::int64_t total = 0;
  bool ok = true;
  for (std::size_t i = 0; i < given.size(); ++i) {
    ok &= check.part([&] {
      const json& p = given[i];
      const json_pointer at = where / i;
      if (!p.is_object())
        check.fail("manifest.type", at,
                   fmt::format(R"(expected a phase {{"name": <name>, "steps": <integer>, ...}}, found {})",
                               describe_value(p)));
      const std::size_t errors_before = check.error_count();
      check.check_keys(p, at, known, "unknown key of a phase");
      for (const char* carried : {"learner", "representation"})
        if (p.contains(carried))
          check.part([&] {
            check.fail("manifest.phase", at / carried,
                       fmt::format("the {} carries over from phase to phase with everything it learned, so a phase "
                                   "cannot change it; a variant can",
                                   carried));
          });
      if (!p.contains("name") || !p["name"].is_string() || !valid_variant_name(p["name"].get<std::string>()))
        check.fail(p.contains("name") ? "manifest.type" : "manifest.missing_key", at / "name",
                   fmt::format("a phase needs a name of letters, digits, '_', '.' and '-' (not . or ..), found {}",
                               p.contains("name") ? describe_value(p["name"]) : "none"));
      const std::string name = p["name"].get<std::string>();
      if (std::find(names.begin(), names.end(), name) != names.end())
        check.fail("manifest.duplicate", at / "name", fmt::format("two phases are named '{}'", name));
      names.push_back(name);
      if (!p.contains("steps"))
        check.fail("manifest.missing_key", at / "steps", "required key is missing; expected an integer >= 1");
      const auto steps = check.checked_value(steps_spec, p["steps"], at / "steps").get<std::int64_t>();
      const bool keep = p.contains("keep_motivation") &&
                        check.checked_value(keep_motivation_spec, p["keep_motivation"], at / "keep_motivation")
                            .get<bool>();
      if (keep && i == 0)
        check.fail("manifest.conflict", at / "keep_motivation",
                   "the first phase has no phase before it whose signals it could keep");
      if (keep && p.contains("motivation"))
        check.fail("manifest.conflict", at / "motivation",
                   "a phase that keeps the previous phase's signals (keep_motivation) cannot set signals of its own");
      if (check.error_count() != errors_before) check.abandon();

      json patch = json::object();
      for (const std::string& key : phase_patch_keys)
        if (p.contains(key)) patch[key] = p[key];
      json phased = unphased;
      phased.merge_patch(patch);
      phased["steps"] = steps;
      std::vector<std::pair<json_pointer, json_pointer>> sources;
      for (const auto& item : patch.items())
        patch_sources(item.value(), json_pointer() / item.key(), at / item.key(), sources);
      const manifest_checker phase_check = check.for_phase(name, std::move(sources));
      const experiment resolved = resolve_experiment(phased, e.variant, phase_check, plugins);
      const environment_spec& spec = plugins.spec_of(resolved.environment, phase_check);
      if (!first_spec) {
        first_spec = spec;
      } else if (const std::string differs = spec_difference(*first_spec, spec); !differs.empty()) {
        check.fail("manifest.phase", p.contains("environment") ? at / "environment" : at,
                   fmt::format("the world of phase '{}' is not the world of phase '{}': {} has {}. The learner "
                               "carries over from phase to phase, so every phase's world must have one spec",
                               name, names.front(), resolved.environment.plugin, differs));
      }
      e.phases.push_back({name, steps, resolved.environment,
                          keep && !e.phases.empty() ? e.phases.back().motivation : resolved.motivation, keep,
                          resolved.evaluation, resolved.task});
      total += steps;
    });
  }
  if (!ok) check.abandon();
  if (doc.contains("steps") && e.steps != total)
    check.fail("manifest.conflict", json_pointer("/steps"),
               fmt::format("steps is {}, but the phases take {} steps in all; with phases, leave steps out (it is "
                           "their sum)",
                           e.steps, total));
  e.steps = total;
}

json component_json(const component& c) { return {{"plugin", c.plugin}, {"params", c.params}}; }

json signals_json(const std::vector<component>& motivation) {
  json signals = json::array();
  for (const auto& signal : motivation) {
    auto j = component_json(signal);
    j["weight"] = signal.weight;
    j["normalize"] = signal.normalize == normalization::running_std ? "running_std"
                     : signal.normalize == normalization::min_max   ? "min_max"
                                                                    : "none";
    j["decay"] = {{"schedule", signal.decay.schedule == decay_schedule::kind::exponential    ? "exponential"
                               : signal.decay.schedule == decay_schedule::kind::inverse_sqrt ? "inverse_sqrt"
                                                                                             : "constant"},
                  {"time_scale", signal.decay.time_scale}};
    signals.push_back(std::move(j));
  }
  return signals;
}

json evaluation_json(const evaluation_settings& evaluation) {
  return {{"enabled", evaluation.enabled},
          {"every", evaluation.every},
          {"horizon", evaluation.horizon},
          {"policy", evaluation.policy == policy_request::kind::skill ? "skill" : "behavior"},
          {"epsilon", evaluation.epsilon}};
}

json task_json(const task_settings& task) {
  json events = json::object();
  for (const auto& reward : task.reward_events)
    events[reward.first] = reward.second;
  return {{"reward_events", std::move(events)},
          {"end_episode_on_reward", task.end_episode_on_reward},
          {"replace_world_reward", task.replace_world_reward}};
}

/// The experiment keys of a resolved experiment, every default in place.
json experiment_json(const experiment& e) {
  json keys = {{"environment", component_json(e.environment)},
               {"learner", component_json(e.learner)},
               {"motivation", signals_json(e.motivation)},
               {"steps", e.steps},
               {"evaluation", evaluation_json(e.evaluation)}};
  // Absent rather than null without one, so that the resolved manifests of experiments without a
  // layer read as they did before layers existed.
  if (e.representation) keys["representation"] = component_json(*e.representation);
  // Absent without one too: the resolved manifests of experiments without a task are unchanged.
  if (e.task) keys["task"] = task_json(*e.task);
  if (!e.phases.empty()) {
    // Each phase whole, so that the resolved manifest repeats it whatever the base says. A phase
    // without a task says so with null, which as a merge patch removes the base's.
    json phases = json::array();
    for (const phase_settings& p : e.phases) {
      json phase = {{"name", p.name}, {"steps", p.steps}, {"keep_motivation", p.keep_motivation},
                    {"environment", component_json(p.environment)}, {"evaluation", evaluation_json(p.evaluation)},
                    {"task", p.task ? task_json(*p.task) : json(nullptr)}};
      if (!p.keep_motivation) phase["motivation"] = signals_json(p.motivation);
      phases.push_back(std::move(phase));
    }
    keys["phases"] = std::move(phases);
  }
  return keys;
}

std::uint64_t seed_index(const json& value, const json_pointer& where, const manifest_checker& check) {
  return static_cast<std::uint64_t>(check.checked_value(seed_index_spec, value, where).get<std::int64_t>());
}

/// Reads `seeds` in any of its forms into m.root_seed and m.seeds; returns its complete form.
json resolve_seeds(const json& doc, manifest& m, const manifest_checker& check) {
  const json_pointer where("/seeds");
  if (!doc.contains("seeds"))
    check.fail(
        "manifest.missing_key", where,
        R"(required key is missing; expected a seed count or {"count": N, "root": R} or {"list": [...], "root": R})");
  const auto& seeds = doc["seeds"];
  if (seeds.is_number()) {
    const auto count = check.checked_value(seed_count_spec, seeds, where).get<std::int64_t>();
    for (std::int64_t i = 0; i < count; ++i)
      m.seeds.push_back(static_cast<std::uint64_t>(i));
    return {{"count", count}, {"root", 0}};
  }
  if (!seeds.is_object())
    check.fail(
        "manifest.type", where,
        fmt::format(R"(expected a seed count or {{"count": N, "root": R}} or {{"list": [...], "root": R}}, found {})",
                    describe_value(seeds)));
  check.check_keys(seeds, where, seeds_keys, "unknown key of seeds");
  if (seeds.contains("count") && seeds.contains("list"))
    check.fail("manifest.conflict", where, "give either count (how many seeds) or list (which seed indices), not both");
  if (seeds.contains("root")) m.root_seed = seed_index(seeds["root"], where / "root", check);
  json complete{{"root", m.root_seed}};

  if (seeds.contains("count")) {
    const auto count = check.checked_value(seed_count_spec, seeds["count"], where / "count").get<std::int64_t>();
    for (std::int64_t i = 0; i < count; ++i)
      m.seeds.push_back(static_cast<std::uint64_t>(i));
    complete["count"] = count;
    return complete;
  }
  if (!seeds.contains("list"))
    check.fail("manifest.missing_key", where,
               "expected count (how many seeds) or list (which seed indices) beside root");
  const auto& list = seeds["list"];
  if (!list.is_array() || list.empty())
    check.fail("manifest.type", where / "list",
               fmt::format("expected a non-empty array of seed indices, found {}", describe_value(list)));
  std::vector<std::size_t> positions; // of each of m.seeds in the list
  bool ok = true;
  for (std::size_t i = 0; i < list.size(); ++i) {
    ok &= check.part([&] {
      const auto index = seed_index(list[i], where / "list" / i, check);
      const auto earlier = std::find(m.seeds.begin(), m.seeds.end(), index);
      if (earlier != m.seeds.end())
        check.fail(
            "manifest.duplicate", where / "list" / i,
            fmt::format("seed index {} appears twice (also at {})", index,
                        (where / "list" / positions[static_cast<std::size_t>(earlier - m.seeds.begin())]).to_string()));
      m.seeds.push_back(index);
      positions.push_back(i);
    });
  }
  if (!ok) check.abandon();
  complete["list"] = m.seeds;
  return complete;
}

bool valid_variant_name(std::string_view name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '-';
  });
}

/// One variant's name and patch: see check_variants.
void check_variant(const std::string& name, const json& patch, const json_pointer& at,
                   const std::vector<std::string>& changeable, const manifest_checker& check) {
  if (name == "base") check.fail("manifest.variant", at, "'base' names the base manifest and cannot name a variant");
  if (!valid_variant_name(name))
    check.fail(
        "manifest.variant", at,
        fmt::format("a variant name uses letters, digits, '_', '.' and '-' (and is not . or ..), found \"{}\"", name));
  check_folder_name_length("manifest.variant", "the variant name", name, at, check);
  if (!patch.is_object())
    check.fail("manifest.type", at,
               fmt::format("expected a merge patch over the base (an object), found {}", describe_value(patch)));
  bool ok = true;
  for (const auto& item : patch.items()) {
    const auto& key = item.key();
    if (std::find(changeable.begin(), changeable.end(), key) != changeable.end()) continue;
    ok &= check.part([&] {
      if (std::find(top_level_keys.begin(), top_level_keys.end(), key) != top_level_keys.end())
        check.fail("manifest.variant", at / key,
                   fmt::format("a variant cannot change {}, which applies to the whole manifest; a variant may "
                               "change {}",
                               key, fmt::join(experiment_keys, ", ")));
      const auto close = did_you_mean(key, changeable);
      check.fail("manifest.unknown_key", at / key,
                 close ? fmt::format("unknown key of a variant; did you mean '{}'?", *close)
                       : fmt::format("unknown key of a variant; expected one of {}", fmt::join(experiment_keys, ", ")));
    });
  }
  if (!ok) check.abandon();
}

/// Checks the shape of `variants`: names, and that each patch is an object changing only
/// experiment keys. Returns the variants that have that shape, each to be resolved.
json check_variants(const json& variants, const manifest_checker& check) {
  const json_pointer where("/variants");
  if (!variants.is_object())
    check.fail(
        "manifest.type", where,
        fmt::format("expected an object mapping variant names to merge patches, found {}", describe_value(variants)));
  const std::vector<std::string> changeable(experiment_keys.begin(), experiment_keys.end());
  json well_formed = json::object();
  for (const auto& item : variants.items()) {
    if (check.part([&] { check_variant(item.key(), item.value(), where / item.key(), changeable, check); }))
      well_formed[item.key()] = item.value();
  }
  return well_formed;
}

/// The top-level `name`, which names the default run directory runs/<name>: a name, not a path.
std::string resolve_name(const json& doc, const manifest_checker& check) {
  const json_pointer where("/name");
  if (!doc.contains("name"))
    check.fail("manifest.missing_key", where, "required key is missing; expected a non-empty string");
  const json& given = doc["name"];
  if (!given.is_string() || given.get_ref<const std::string&>().empty())
    check.fail("manifest.type", where, fmt::format("expected a non-empty string, found {}", describe_value(given)));
  const std::string& name = given.get_ref<const std::string&>();
  const char* broken = nullptr;
  if (name.find_first_of("/\\") != std::string::npos) {
    broken = "a path separator";
  } else if (name.find("..") != std::string::npos) {
    broken = "'..'";
  } else if (name.front() == '.') {
    broken = "a leading dot";
  } else if (std::any_of(name.begin(), name.end(),
                         [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    broken = "a control character";
  } else {
    for (std::size_t i = 0; i < name.size() && broken == nullptr; ++i)
      if (unicode_control_at(name, i) != 0) broken = "a Unicode control or bidirectional formatting character";
  }
  if (broken != nullptr)
    check.fail("manifest.name", where,
               fmt::format("{} contains {}: the name names the default run directory runs/<name>, so it may hold no "
                           "path separator, '..', leading dot or control character; choose the run directory with "
                           "\"output\" (or --out) instead",
                           describe_value(given), broken));
  check_folder_name_length("manifest.name", "the name", name, where, check);
  return name;
}

/// The top-level string at `key`, or `fallback` when absent.
std::string optional_string(const json& doc, const char* key, std::string fallback, bool non_empty,
                            const manifest_checker& check) {
  if (!doc.contains(key)) return fallback;
  const auto& value = doc[key];
  if (!value.is_string() || (non_empty && value.get_ref<const std::string&>().empty()))
    check.fail("manifest.type", json_pointer() / key,
               fmt::format("expected a {}string, found {}", non_empty ? "non-empty " : "", describe_value(value)));
  return value.get<std::string>();
}

/// A manifest's `plugin_path`, relative entries taken from the manifest's folder.
std::vector<fs::path> resolve_plugin_path(const json& entries, const manifest_source& source,
                                          const manifest_checker& check) {
  const json_pointer where("/plugin_path");
  if (!entries.is_array())
    check.fail("manifest.type", where,
               fmt::format("expected an array of folder paths, found {}", describe_value(entries)));
  std::vector<fs::path> dirs;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (!entries[i].is_string() || entries[i].get_ref<const std::string&>().empty())
      check.fail("manifest.type", where / i,
                 fmt::format("expected a folder path (a non-empty string), found {}", describe_value(entries[i])));
    dirs.push_back(fs::absolute(source.base_dir / entries[i].get<std::string>()).lexically_normal());
  }
  return dirs;
}

/// Records where parsing failed. It accepts every value: only the failure matters.
class parse_failure_locator final : public json::json_sax_t {
public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string&, const json::exception& e) override {
    byte = position;
    reason = e.what();
    return false;
  }

  std::size_t byte = 0;
  std::string reason;
};

/// nlohmann-json's message without its "[json.exception...] parse error at line 1, column 2: ".
std::string parse_failure_reason(std::string_view what) {
  if (const auto id_end = what.find("] "); what.starts_with("[json.exception") && id_end != std::string_view::npos)
    what.remove_prefix(id_end + 2);
  if (const auto colon = what.find(": "); what.starts_with("parse error") && colon != std::string_view::npos)
    what.remove_prefix(colon + 2);
  return std::string(what);
}

/// The top-level `occupancy`: which features the late steps are counted by, and from when.
occupancy_settings resolve_occupancy(const json& doc, const manifest_checker& check) {
  occupancy_settings settings;
  if (!doc.contains("occupancy")) return settings;
  const json_pointer where("/occupancy");
  const json& given = doc["occupancy"];
  const std::string shape = R"(an object {"features": [<feature name>, ...], "from": <fraction of the run>})";
  if (!given.is_object())
    check.fail("manifest.type", where, fmt::format("expected {}, found {}", shape, describe_value(given)));
  check.check_keys(given, where, occupancy_keys, "unknown key of occupancy");
  if (!given.contains("features"))
    check.fail("manifest.missing_key", where / "features",
               "required key is missing; expected an array of the environment's feature names");
  const json& features = given["features"];
  if (!features.is_array())
    check.fail("manifest.type", where / "features",
               fmt::format("expected an array of the environment's feature names, found {}", describe_value(features)));
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (!features[i].is_string() || features[i].get_ref<const std::string&>().empty())
      check.fail("manifest.type", where / "features" / i,
                 fmt::format("expected a feature name (a non-empty string), found {}", describe_value(features[i])));
    const std::string name = features[i].get<std::string>();
    const auto earlier = std::find(settings.features.begin(), settings.features.end(), name);
    if (earlier != settings.features.end())
      check.fail("manifest.duplicate", where / "features" / i,
                 fmt::format("feature '{}' appears twice (also at {})", name,
                             (where / "features" / static_cast<std::size_t>(earlier - settings.features.begin()))
                                 .to_string()));
    settings.features.push_back(name);
  }
  if (given.contains("from"))
    settings.from = check.checked_value(occupancy_from_spec, given["from"], where / "from").get<double>();
  return settings;
}

/// The top-level `baseline`: a variant that runs ("base" for the base manifest), or "" when absent.
std::string resolve_baseline(const json& doc, const std::vector<std::string>& names, const manifest_checker& check) {
  if (!doc.contains("baseline")) return "";
  const json_pointer where("/baseline");
  const json& given = doc["baseline"];
  if (!given.is_string())
    check.fail("manifest.type", where,
               fmt::format("expected the name of a variant that runs, found {}", describe_value(given)));
  const std::string name = given.get<std::string>();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    const auto close = did_you_mean(name, names);
    check.fail("manifest.variant", where,
               close ? fmt::format("'{}' is not a variant that runs; did you mean '{}'?", name, *close)
                     : fmt::format("'{}' is not a variant that runs; expected one of {}", name, fmt::join(names, ", ")));
  }
  return name;
}

} // namespace

std::string spec_difference(const environment_spec& first, const environment_spec& other) {
  const auto names = [](const std::vector<std::string>& list) {
    return list.empty() ? std::string("none") : fmt::format("{}", fmt::join(list, ", "));
  };
  const auto features = [&](const environment_spec& spec) {
    std::vector<std::string> out;
    for (const feature_spec& f : spec.features) out.push_back(fmt::format("{} in [{}, {}]", f.name, f.low, f.high));
    return names(out);
  };
  if (other.state_count != first.state_count)
    return fmt::format("{} states, not {}", other.state_count, first.state_count);
  if (other.action_count != first.action_count || other.action_names != first.action_names)
    return fmt::format("actions {}, not {}", names(other.action_names), names(first.action_names));
  if (features(other) != features(first)) return fmt::format("features {}, not {}", features(other), features(first));
  if (other.events != first.events) return fmt::format("events {}, not {}", names(other.events), names(first.events));
  if (other.sparse_features != first.sparse_features)
    return fmt::format("{} sparse features, not {}", other.sparse_features, first.sparse_features);
  return "";
}

std::optional<std::string> representation_reads_problem(std::string_view layer, std::uint32_t reads,
                                                        std::string_view world, std::uint32_t world_yields) {
  if (reads == observation_parts::none || (reads & world_yields) != 0) return std::nullopt;
  return fmt::format("representation {} {}: choose an environment that yields them, or a representation that reads {}",
                     layer, unmet_reads(reads, fmt::format("environment {}", world)), parts_text(world_yields));
}

manifest_source read_manifest_file(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = fs::status(path, error);
  if (!fs::exists(status))
    throw user_error("manifest.unreadable",
                     fmt::format("cannot read manifest '{}': there is no such file", path.string()));
  if (fs::is_directory(status))
    throw user_error("manifest.unreadable", fmt::format("cannot read manifest '{}': it is a folder", path.string()));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw user_error("manifest.unreadable", fmt::format("cannot read manifest '{}': {}", path.string(),
                                                        std::generic_category().message(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw user_error("manifest.unreadable", fmt::format("cannot read manifest '{}': reading failed", path.string()));
  return {path.string(), std::move(text).str(), fs::absolute(path).parent_path()};
}

json parse_manifest(const manifest_source& source) {
  if (const auto deep = nesting_beyond(source.text, max_manifest_depth)) {
    const auto at = position_of_byte(source.text, *deep + 1);
    throw user_error("manifest.too_deep",
                     fmt::format("{}:{}:{}: the manifest nests arrays and objects more than {} deep; no manifest needs "
                                 "that (a real one nests about six): is the file damaged?",
                                 source.name, at.line, at.column, max_manifest_depth));
  }
  json doc;
  try {
    doc = json::parse(source.text);
  } catch (const json::exception&) {
    // Parse errors carry their byte offset, but a number too large for a double arrives as an
    // out_of_range without one; the SAX interface reports the offset for both.
    parse_failure_locator locator;
    json::sax_parse(source.text, &locator);
    const auto at = position_of_byte(source.text, locator.byte);
    throw user_error("manifest.syntax", fmt::format("{}:{}:{}: {}", source.name, at.line, at.column,
                                                    parse_failure_reason(locator.reason)));
  }
  // What the parser accepts without a word but a manifest must not say: a key twice, a real read as 0.
  if (const auto problem = first_text_problem(source.text))
    throw text_problem_error(fmt::format("{}:{}", source.name, problem->line), *problem, true);
  return doc;
}

void apply_override(json& doc, std::string_view assignment) {
  const auto equals = assignment.find('=');
  if (equals == std::string_view::npos)
    throw user_error("manifest.override",
                     fmt::format("override '{}' has no '=': write /json/pointer=value, e.g. /learner/params/alpha=0.05",
                                 assignment));
  const std::string pointer_text(assignment.substr(0, equals));
  const std::string value_text(assignment.substr(equals + 1));

  json_pointer pointer;
  try {
    pointer = json_pointer(pointer_text);
  } catch (const json::parse_error&) {
    throw user_error("manifest.override",
                     fmt::format("override '{}': '{}' is not a JSON pointer; a pointer starts with '/' and writes "
                                 "'~' in a key as '~0' and '/' as '~1', e.g. /learner/params/alpha",
                                 assignment, pointer_text));
  }
  if (pointer.empty())
    throw user_error(
        "manifest.override",
        fmt::format("override '{}' names no key: the part before '=' is a path such as /steps", assignment));

  if (static_cast<std::size_t>(std::count(pointer_text.begin(), pointer_text.end(), '/')) > max_manifest_depth ||
      nesting_beyond(value_text, max_manifest_depth))
    throw user_error("manifest.override",
                     fmt::format("override '{}...': its pointer or its value nests more than {} deep",
                                 assignment.substr(0, 40), max_manifest_depth));
  json value = json::parse(value_text, nullptr, false);
  if (value.is_discarded()) {
    value = value_text;
  } else if (auto problem = first_text_problem(value_text)) {
    problem->pointer = pointer / problem->pointer;
    throw text_problem_error(fmt::format("override '{}'", assignment), *problem, false);
  }

  json* node = &doc;
  json_pointer walked;
  const auto name_of = [](const json_pointer& p) { return p.empty() ? std::string("the manifest") : p.to_string(); };
  for (const auto& token : pointer_tokens(pointer)) {
    if (node->is_null()) *node = json::object();
    if (node->is_object()) {
      node = &(*node)[token];
    } else if (node->is_array()) {
      const long long index = token == "-" ? static_cast<long long>(node->size()) : array_index_of(token);
      if (index < 0)
        throw user_error("manifest.override",
                         fmt::format("override '{}': {} is an array, and '{}' is not an index (0, 1, ... or '-' "
                                     "to append)",
                                     assignment, name_of(walked), token));
      if (static_cast<std::size_t>(index) > node->size())
        throw user_error("manifest.override",
                         fmt::format("override '{}': {} is an array of {}, so index {} is past its end (to append, "
                                     "use index {} or '-')",
                                     assignment, name_of(walked), node->size(), index, node->size()));
      if (static_cast<std::size_t>(index) == node->size()) node->push_back(nullptr);
      node = &(*node)[static_cast<std::size_t>(index)];
    } else {
      throw user_error("manifest.override", fmt::format("override '{}': {} is {}, which has no member '{}'", assignment,
                                                        name_of(walked), describe_value(*node), token));
    }
    walked /= token;
  }
  *node = std::move(value);
}

namespace {

/// Every part of the manifest `doc` into `m` and `resolved`, each error recorded by `check`.
void resolve_parts(const json& doc, const manifest_source& source, plugin_resolver& resolver,
                   const manifest_checker& check, manifest& m, json& resolved) {
  check.check_keys(doc, json_pointer(), top_level_keys, "unknown top-level key");

  // Each top-level key is checked even when another failed, so that one pass reports every error
  // (check.report() at the end); a part that needs another's result is skipped when it failed.
  check.part([&] { m.name = resolve_name(doc, check); });
  resolved["name"] = m.name;
  check.part([&] { resolved["description"] = optional_string(doc, "description", "", false, check); });
  check.part([&] { resolved["seeds"] = resolve_seeds(doc, m, check); });

  check.part([&] {
    const std::string output = optional_string(doc, "output", "runs/" + m.name, true, check);
    resolved["output"] = output;
    // Relative to the current directory, as anyone typing a path on a command line expects.
    m.output = fs::absolute(output).lexically_normal();
  });

  const bool found_plugins = check.part([&] {
    resolved["plugin_path"] = doc.contains("plugin_path") ? doc["plugin_path"] : json::array();
    m.plugin_path = resolve_plugin_path(resolved["plugin_path"], source, check);
  });

  bool run_base = true;
  check.part([&] {
    if (doc.contains("run_base")) {
      if (!doc["run_base"].is_boolean())
        check.fail("manifest.type", json_pointer("/run_base"),
                   fmt::format("expected true or false, found {}", describe_value(doc["run_base"])));
      run_base = doc["run_base"].get<bool>();
    }
  });
  resolved["run_base"] = run_base;

  json variants = json::object();
  check.part([&] {
    const json given = doc.contains("variants") ? doc["variants"] : json::object();
    variants = check_variants(given, check);
    if (!run_base && given.is_object() && given.empty())
      check.fail("manifest.nothing_to_run", json_pointer("/run_base"),
                 "run_base is false and there are no variants, so nothing would run");
    resolved["variants"] = given;
  });
  sweep_plan sweep;
  check.part([&] {
    sweep = read_sweep(doc, experiment_keys, check);
    m.sweep_points = sweep.points.size();
    if (!sweep.points.empty()) resolved.update(sweep.resolved);
  });

  if (found_plugins && !m.plugin_path.empty()) resolver.append_search_path(m.plugin_path);
  plugin_cache plugins(resolver);

  // The base is a complete experiment even when it does not run: variants patch it, and the
  // resolved manifest must be able to repeat any run.
  std::optional<experiment> base;
  check.part([&] {
    base = resolve_experiment(doc, "base", check, plugins);
    resolved.update(experiment_json(*base));
  });

  json base_doc = doc;
  base_doc.erase("variants");
  const json no_patch = json::object();
  // Each variant that runs without a sweep; with one, each is combined with every point instead.
  std::vector<std::pair<std::string, const json*>> runs;
  if (run_base) runs.emplace_back("base", &no_patch);
  for (const auto& item : variants.items()) runs.emplace_back(item.key(), &item.value());
  std::vector<std::string> runnable; // the names the baseline may take
  for (const auto& run : runs) {
    // Named apart, not as a structured binding: lambdas capture those only from clang 16 on.
    const std::string& name = run.first;
    const json* patch = run.second;
    const manifest_checker variant_check = patch == &no_patch ? check : check.for_variant(name, *patch);
    json merged = base_doc;
    merged.merge_patch(*patch);
    if (sweep.points.empty()) {
      runnable.push_back(name);
      check.part([&] {
        if (patch != &no_patch) {
          m.variants.push_back(resolve_experiment(merged, name, variant_check, plugins));
        } else if (base) {
          m.variants.push_back(*base);
        }
      });
      continue;
    }
    for (const sweep_point& point : sweep.points) {
      const std::string point_name = point_variant_name(name, point);
      runnable.push_back(point_name);
      check.part([&] {
        const manifest_checker point_check = variant_check.for_point(point_name, point.sources());
        check_folder_name_length("manifest.sweep", "the variant name of this point", point_name,
                                 json_pointer("/sweep"), point_check);
        experiment e = resolve_experiment(with_point(merged, point, point_check), point_name, point_check, plugins);
        e.over = name;
        e.point = point.values;
        m.variants.push_back(std::move(e));
      });
    }
  }

  check.part([&] {
    const occupancy_settings occupancy = resolve_occupancy(doc, check);
    for (experiment& e : m.variants)
      e.occupancy = occupancy;
    resolved["occupancy"] = {{"features", occupancy.features}, {"from", occupancy.from}};
  });
  check.part([&] {
    m.baseline = resolve_baseline(doc, runnable, check);
    resolved["baseline"] = m.baseline;
  });
}

} // namespace

std::vector<phase_settings> phases_of(const experiment& e) {
  if (!e.phases.empty()) return e.phases;
  return {{std::string(single_phase_name), e.steps, e.environment, e.motivation, false, e.evaluation, e.task}};
}

manifest resolve_manifest(const json& doc, const manifest_source& source, plugin_resolver& resolver) {
  const manifest_checker check(source);
  if (!doc.is_object()) {
    check.part([&] {
      check.fail("manifest.type", json_pointer(),
                 fmt::format("expected the manifest to be an object, found {}", describe_value(doc)));
    });
    check.report();
  }
  manifest m;
  json resolved = json::object();
  // A check that fails outside any part of its own abandons the rest; the errors found so far are
  // still reported.
  check.part([&] { resolve_parts(doc, source, resolver, check, m, resolved); });
  check.report();
  m.resolved = std::move(resolved);
  return m;
}

} // namespace imrl::runtime
