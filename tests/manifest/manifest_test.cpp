#include <imrl/environment.hpp>
#include <imrl/plugin.hpp>
#include <imrl/runtime/manifest.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using imrl::param_spec;
using imrl::param_type;
using imrl::plugin_descriptor;
using imrl::plugin_kind;
using imrl::runtime::manifest;
using imrl::runtime::manifest_source;
using imrl::runtime::user_error;
using nlohmann::json;

/// A world as small as a spec: resolving a manifest makes a world only to read its spec (its events
/// for a task, whether it yields the state ids a tabular reader needs) and never steps it.
class spec_only_world final : public imrl::environment {
public:
  spec_only_world() {
    spec_.state_count = 1;
    spec_.action_count = 1;
  }
  [[nodiscard]] const imrl::environment_spec& spec() const noexcept override { return spec_; }
  imrl::observation reset(std::optional<std::uint64_t>) override { throw std::logic_error("never stepped"); }
  imrl::step_result step(imrl::action_id) override { throw std::logic_error("never stepped"); }

private:
  imrl::environment_spec spec_;
};

// Resolving a manifest creates no learner, signal or layer, so these factories are never called; a
// descriptor needs the one matching its kind to pass the loader's checks.
std::unique_ptr<imrl::environment> make_spec_only_world(const json&) { return std::make_unique<spec_only_world>(); }
std::unique_ptr<imrl::learner> no_learner(const json&, const imrl::learner_context&) { return nullptr; }
std::unique_ptr<imrl::motivation> no_motivation(const json&, const imrl::motivation_context&) { return nullptr; }
std::unique_ptr<imrl::representation> no_representation(const json&, const imrl::representation_context&) {
  return nullptr;
}

// A world whose event catalogue a task is checked against: resolving a manifest with a task makes
// one, once per distinct params.
int bell_worlds_made = 0;
const std::array<param_spec, 1> bell_params{{
    {.name = "quiet", .type = param_type::boolean, .default_json = "false"},
}};
class bell_world final : public imrl::environment {
public:
  explicit bell_world(bool quiet) {
    spec_.state_count = 1;
    spec_.action_count = 1;
    if (!quiet) spec_.events = {"bell", "door_close", "door_open", "light_on"};
  }
  const imrl::environment_spec& spec() const noexcept override { return spec_; }
  imrl::observation reset(std::optional<std::uint64_t>) override { return {}; }
  imrl::step_result step(imrl::action_id) override { return {}; }

private:
  imrl::environment_spec spec_;
};
std::unique_ptr<imrl::environment> make_bell_world(const json& params) {
  ++bell_worlds_made;
  return std::make_unique<bell_world>(params.at("quiet").get<bool>());
}

const std::array<param_spec, 5> grid_params{{
    {.name = "size", .type = param_type::integer, .default_json = "5", .min = 2, .max = 50, .unit = "cells"},
    {.name = "slip", .type = param_type::real, .default_json = "0", .min = 0, .max = 1},
    {.name = "layout", .type = param_type::string, .default_json = "\"open\"", .choices = "open|rooms"},
    {.name = "walls", .type = param_type::boolean, .default_json = "false"},
    {.name = "goals", .type = param_type::array, .default_json = "[[4, 4]]"},
}};
const std::array<param_spec, 3> q_learning_params{{
    {.name = "alpha", .type = param_type::real, .default_json = "0.1", .min = 0, .max = 1},
    {.name = "gamma", .type = param_type::real, .default_json = "0.9", .min = 0, .max = 1},
    {.name = "epsilon", .type = param_type::real, .default_json = "0.1", .min = 0, .max = 1},
}};
const std::array<param_spec, 2> options_params{{
    {.name = "alpha", .type = param_type::real, .default_json = "0.1", .min = 0, .max = 1},
    {.name = "tau", .type = param_type::real, .default_json = "1", .min = 0},
}};
const std::array<param_spec, 1> count_params{{
    {.name = "beta", .type = param_type::real, .default_json = "0.1", .min = 0},
}};
const std::array<param_spec, 1> novelty_params{{
    {.name = "tau", .type = param_type::real, .default_json = "1", .min = 0},
}};
const std::array<param_spec, 1> cells_params{{
    {.name = "cells", .type = param_type::integer, .default_json = "10", .min = 1},
}};
const std::array<param_spec, 2> scripted_params{{
    {.name = "module", .type = param_type::string, .default_json = "\"\"", .unit = "path"},
    {.name = "args", .type = param_type::object, .default_json = "{}"},
}};
const std::array<const char*, 2> options_provides{imrl::predictor_capability, imrl::skill_policy_capability};
const std::array<const char*, 1> novelty_needs{imrl::predictor_capability};
const std::array<const char*, 1> map_capability{"test.map"};

plugin_descriptor make_descriptor(plugin_kind kind, const char* id, std::span<const param_spec> params) {
  plugin_descriptor d;
  d.kind = kind;
  d.id = id;
  d.version = "1.0.0";
  d.summary = "A stand-in for resolving manifests";
  d.params = params;
  if (kind == plugin_kind::environment) d.make_environment = make_spec_only_world;
  if (kind == plugin_kind::learner) d.make_learner = no_learner;
  if (kind == plugin_kind::motivation) d.make_motivation = no_motivation;
  if (kind == plugin_kind::representation) d.make_representation = no_representation;
  return d;
}

const std::vector<plugin_descriptor>& fake_plugins() {
  static const std::vector<plugin_descriptor> plugins = [] {
    std::vector<plugin_descriptor> all;
    all.push_back(make_descriptor(plugin_kind::environment, "test/grid-v1", grid_params));
    all.push_back(make_descriptor(plugin_kind::learner, "test/q-learning-v1", q_learning_params));
    auto options = make_descriptor(plugin_kind::learner, "test/options-v1", options_params);
    options.provides = options_provides;
    all.push_back(options);
    all.push_back(make_descriptor(plugin_kind::motivation, "test/count-v1", count_params));
    auto novelty = make_descriptor(plugin_kind::motivation, "test/novelty-v1", novelty_params);
    novelty.needs = novelty_needs;
    all.push_back(novelty);
    all.push_back(make_descriptor(plugin_kind::motivation, "test/none-v1", {}));
    all.push_back(make_descriptor(plugin_kind::motivation, "test/scripted-v1", scripted_params));
    auto mapped = make_descriptor(plugin_kind::environment, "test/mapped-grid-v1", {});
    mapped.provides = map_capability;
    all.push_back(mapped);
    auto needy = make_descriptor(plugin_kind::learner, "test/needy-v1", {});
    needy.needs = map_capability;
    all.push_back(needy);
    // A world without state ids, layers that make them or sparse features, and readers of each.
    auto continuous = make_descriptor(plugin_kind::environment, "test/continuous-v1", {});
    continuous.yields = imrl::observation_parts::dense_features;
    all.push_back(continuous);
    auto table = make_descriptor(plugin_kind::environment, "test/table-v1", {});
    table.yields = imrl::observation_parts::state_ids;
    all.push_back(table);
    auto cells = make_descriptor(plugin_kind::representation, "test/cells-v1", cells_params);
    cells.reads = imrl::observation_parts::dense_features;
    cells.yields = imrl::observation_parts::state_ids;
    all.push_back(cells);
    auto tiles = make_descriptor(plugin_kind::representation, "test/tiles-v1", {});
    tiles.reads = imrl::observation_parts::dense_features;
    tiles.yields = imrl::observation_parts::sparse_features;
    all.push_back(tiles);
    auto linear = make_descriptor(plugin_kind::learner, "test/linear-v1", {});
    linear.reads = imrl::observation_parts::dense_features | imrl::observation_parts::sparse_features;
    all.push_back(linear);
    auto bells = make_descriptor(plugin_kind::environment, "test/bell-world-v1", bell_params);
    bells.make_environment = make_bell_world;
    all.push_back(bells);
    auto blind = make_descriptor(plugin_kind::motivation, "test/blind-v1", {});
    blind.reads = imrl::observation_parts::none;
    all.push_back(blind);
    return all;
  }();
  return plugins;
}

/// Resolves the fake plugins above; any other id is unknown, as a registry would say.
class fake_resolver final : public imrl::runtime::plugin_resolver {
public:
  void append_search_path(const std::vector<fs::path>& dirs) override {
    search_path.insert(search_path.end(), dirs.begin(), dirs.end());
  }

  std::shared_ptr<const imrl::runtime::loaded_plugin> resolve(std::string_view id) override {
    if (resolved_ids.empty()) search_path_at_first_resolve = search_path;
    resolved_ids.emplace_back(id);
    for (const auto& d : fake_plugins())
      if (id == d.id) return imrl::runtime::loaded_plugin::from_descriptor(d);
    throw user_error("registry.unknown_id", "no plugin with id '" + std::string(id) + "' is installed");
  }

  std::vector<fs::path> search_path;
  std::vector<fs::path> search_path_at_first_resolve;
  std::vector<std::string> resolved_ids;
};

const fs::path manifest_dir = fs::temp_directory_path() / "imrl-manifests" / "grid";

manifest_source source_of(std::string text) { return {"manifest.json", std::move(text), manifest_dir}; }

manifest resolve_text(const std::string& text, fake_resolver& resolver) {
  const auto source = source_of(text);
  return imrl::runtime::resolve_manifest(imrl::runtime::parse_manifest(source), source, resolver);
}

manifest resolve_text(const std::string& text) {
  fake_resolver resolver;
  return resolve_text(text, resolver);
}

/// The message of the user_error that parsing and resolving `text` throws.
std::string error_of(const std::string& text) {
  try {
    (void)resolve_text(text);
  } catch (const user_error& e) {
    return e.what();
  }
  return "(no error)";
}

/// The first of the errors a manifest is refused with (every error is reported in one pass).
std::string first_error_of(const std::string& text) {
  const std::string all = error_of(text);
  return all.substr(0, all.find('\n'));
}

/// `text` with its one occurrence of `from` replaced by `to`.
std::string edit(std::string text, std::string_view from, std::string_view to) {
  const auto at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
    throw std::logic_error("edit: '" + std::string(from) + "' does not occur exactly once");
  return text.replace(at, from.size(), to);
}

// Line numbers in the expected messages below count from the opening brace, line 1.
const std::string valid_manifest = R"({
  "name": "gridworld-count",
  "environment": {"plugin": "test/grid-v1", "params": {"size": 7}},
  "learner": {"plugin": "test/q-learning-v1", "params": {"alpha": 0.2, "gamma": 0.99}},
  "motivation": [{"plugin": "test/count-v1", "params": {"beta": 0.5}, "weight": 2}],
  "steps": 25000,
  "seeds": {"count": 3, "root": 1},
  "plugin_path": ["plugins", "../shared/plugins"],
  "variants": {
    "fast": {"learner": {"params": {"alpha": 0.5}}},
    "extrinsic-only": {"motivation": []}
  }
})";

// --- resolution -------------------------------------------------------------------------------

TEST(ManifestResolve, FillsEveryDefaultIntoTheResolvedManifest) {
  const auto m = resolve_text(valid_manifest);
  // Normalised types matter (a real param given or defaulted as an integer becomes a real), so
  // the dumps are compared, not the JSON values, which would compare 0 and 0.0 equal.
  const auto expected = json::parse(R"({
    "name": "gridworld-count",
    "description": "",
    "environment": {"plugin": "test/grid-v1",
                    "params": {"size": 7, "slip": 0.0, "layout": "open", "walls": false, "goals": [[4, 4]]}},
    "learner": {"plugin": "test/q-learning-v1", "params": {"alpha": 0.2, "gamma": 0.99, "epsilon": 0.1}},
    "motivation": [{"plugin": "test/count-v1", "params": {"beta": 0.5}, "weight": 2.0, "normalize": "none",
                    "decay": {"schedule": "constant", "time_scale": 10000.0}}],
    "steps": 25000,
    "seeds": {"count": 3, "root": 1},
    "evaluation": {"enabled": true, "every": 250, "horizon": 150, "policy": "behavior", "epsilon": 0.0},
    "output": "runs/gridworld-count",
    "plugin_path": ["plugins", "../shared/plugins"],
    "run_base": true,
    "variants": {"fast": {"learner": {"params": {"alpha": 0.5}}}, "extrinsic-only": {"motivation": []}},
    "baseline": "",
    "occupancy": {"features": [], "from": 0.75}
  })");
  EXPECT_EQ(m.resolved.dump(), expected.dump());
}

TEST(ManifestResolve, ReadsTheBaselineAndTheOccupancyFeaturesForEveryVariant) {
  auto doc = json::parse(valid_manifest);
  doc["baseline"] = "extrinsic-only";
  doc["occupancy"] = {{"features", {"x", "y"}}, {"from", 0.5}};
  fake_resolver resolver;
  const auto m = resolve_manifest(doc, source_of(doc.dump(2)), resolver);
  EXPECT_EQ(m.baseline, "extrinsic-only");
  for (const auto& e : m.variants) {
    EXPECT_EQ(e.occupancy.features, (std::vector<std::string>{"x", "y"})) << e.variant;
    EXPECT_EQ(e.occupancy.from, 0.5) << e.variant;
  }
  EXPECT_EQ(m.resolved["occupancy"].dump(), R"({"features":["x","y"],"from":0.5})");
  EXPECT_EQ(m.resolved["baseline"], "extrinsic-only");
}

/// The message resolving `valid_manifest` with `key` set to `value` (as JSON text) is refused with.
std::string top_level_error(const std::string& key, const std::string& value) {
  auto doc = json::parse(valid_manifest);
  doc[key] = json::parse(value);
  fake_resolver resolver;
  try {
    (void)resolve_manifest(doc, source_of(doc.dump()), resolver);
  } catch (const imrl::runtime::user_error& e) {
    return e.what();
  }
  return "resolved";
}

TEST(ManifestErrors, ABaselineMustNameAVariantThatRuns) {
  EXPECT_EQ(top_level_error("baseline", R"("extrinsic-onyl")"),
            "[imrl.manifest.variant] manifest.json:1: /baseline: 'extrinsic-onyl' is not a variant that runs; did you "
            "mean 'extrinsic-only'?");
  EXPECT_EQ(top_level_error("baseline", R"("plain")"),
            "[imrl.manifest.variant] manifest.json:1: /baseline: 'plain' is not a variant that runs; expected one of "
            "base, extrinsic-only, fast");
  EXPECT_EQ(top_level_error("baseline", "3"),
            "[imrl.manifest.type] manifest.json:1: /baseline: expected the name of a variant that runs, found 3");
}

TEST(ManifestErrors, BadOccupancySettingsNameTheirPointer) {
  EXPECT_EQ(top_level_error("occupancy", R"(["station"])"),
            "[imrl.manifest.type] manifest.json:1: /occupancy: expected an object {\"features\": [<feature name>, "
            "...], \"from\": <fraction of the run>}, found an array");
  EXPECT_EQ(top_level_error("occupancy", R"({"features": ["station", "station"]})"),
            "[imrl.manifest.duplicate] manifest.json:1: /occupancy/features/1: feature 'station' appears twice (also "
            "at /occupancy/features/0)");
  EXPECT_EQ(top_level_error("occupancy", R"({"features": ["station"], "from": 1.5})"),
            "[imrl.manifest.range] manifest.json:1: /occupancy/from: 1.5 is outside [0, 1]");
  EXPECT_EQ(top_level_error("occupancy", R"({"feature": ["station"]})"),
            "[imrl.manifest.unknown_key] manifest.json:1: /occupancy/feature: unknown key of occupancy; did you mean "
            "'features'?");
}

TEST(ManifestResolve, ReadsEachSignalsNormalisationAndDecay) {
  auto doc = json::parse(valid_manifest);
  doc["motivation"][0]["normalize"] = "running_std";
  doc["motivation"][0]["decay"] = {{"schedule", "exponential"}, {"time_scale", 500}};
  fake_resolver resolver;
  const auto m = resolve_manifest(doc, source_of(doc.dump(2)), resolver);
  const auto& signal = m.variants[0].motivation[0];
  EXPECT_EQ(signal.normalize, imrl::runtime::normalization::running_std);
  EXPECT_EQ(signal.decay.schedule, imrl::runtime::decay_schedule::kind::exponential);
  EXPECT_EQ(signal.decay.time_scale, 500.0);
  EXPECT_EQ(m.resolved["motivation"][0]["decay"].dump(), R"({"schedule":"exponential","time_scale":500.0})");
}

TEST(ManifestErrors, ABadDecayScheduleIsAChoiceErrorWithASuggestion) {
  auto doc = json::parse(valid_manifest);
  doc["motivation"][0]["decay"] = {{"schedule", "exponental"}};
  fake_resolver resolver;
  try {
    (void)resolve_manifest(doc, source_of(doc.dump(2)), resolver);
    FAIL() << "expected a manifest.choice error";
  } catch (const imrl::runtime::user_error& e) {
    EXPECT_EQ(e.id(), "manifest.choice");
    EXPECT_NE(std::string(e.what()).find("/motivation/0/decay/schedule"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean 'exponential'?"), std::string::npos) << e.what();
  }
}

TEST(ManifestResolve, BuildsTheBaseExperimentWithCompleteParamsAndPlugins) {
  const auto m = resolve_text(valid_manifest);
  EXPECT_EQ(m.name, "gridworld-count");
  ASSERT_EQ(m.variants.size(), 3U);
  const auto& base = m.variants[0];
  EXPECT_EQ(base.variant, "base");
  EXPECT_EQ(base.environment.plugin, "test/grid-v1");
  EXPECT_EQ(base.environment.library->id(), "test/grid-v1");
  EXPECT_EQ(base.environment.params["size"], 7);
  EXPECT_EQ(base.environment.params["layout"], "open");
  EXPECT_EQ(base.learner.library->id(), "test/q-learning-v1");
  EXPECT_EQ(base.learner.params["epsilon"], 0.1);
  ASSERT_EQ(base.motivation.size(), 1U);
  EXPECT_EQ(base.motivation[0].library->id(), "test/count-v1");
  EXPECT_EQ(base.motivation[0].params["beta"], 0.5);
  EXPECT_EQ(base.motivation[0].weight, 2.0);
  EXPECT_EQ(base.steps, 25000);
  EXPECT_TRUE(base.evaluation.enabled);
  EXPECT_EQ(base.evaluation.every, 250);
  EXPECT_EQ(base.evaluation.horizon, 150);
  EXPECT_EQ(base.evaluation.policy, imrl::policy_request::kind::behavior);
  EXPECT_EQ(base.evaluation.epsilon, 0.0);
}

TEST(ManifestResolve, OutputIsRelativeToTheCurrentDirectoryAndPluginPathToTheManifest) {
  fake_resolver resolver;
  const auto m = resolve_text(valid_manifest, resolver);
  EXPECT_EQ(m.output, fs::current_path() / "runs" / "gridworld-count");
  const std::vector<fs::path> plugin_path{manifest_dir / "plugins",
                                          fs::temp_directory_path() / "imrl-manifests" / "shared" / "plugins"};
  EXPECT_EQ(m.plugin_path, plugin_path);
  // The search path is extended before any id is resolved, and each id is resolved once.
  EXPECT_EQ(resolver.search_path_at_first_resolve, plugin_path);
  EXPECT_EQ(resolver.resolved_ids, (std::vector<std::string>{"test/grid-v1", "test/q-learning-v1", "test/count-v1"}));
}

TEST(ManifestResolve, KeepsAnAbsoluteOutputAndAcceptsEvaluationSettings) {
  const auto out = fs::temp_directory_path() / "imrl-runs" / "x";
  const auto text = edit(
      valid_manifest, R"("steps": 25000,)",
      R"("steps": 25000, "output": )" + json(out.string()).dump() +
          R"(, "evaluation": {"enabled": false, "every": 100, "horizon": 60, "policy": "skill", "epsilon": 0.05},)");
  const auto m = resolve_text(edit(edit(text, "test/q-learning-v1", "test/options-v1"), R"(, "gamma": 0.99)", ""));
  EXPECT_EQ(m.output, out);
  const auto& evaluation = m.variants[0].evaluation;
  EXPECT_FALSE(evaluation.enabled);
  EXPECT_EQ(evaluation.every, 100);
  EXPECT_EQ(evaluation.horizon, 60);
  EXPECT_EQ(evaluation.policy, imrl::policy_request::kind::skill);
  EXPECT_EQ(evaluation.epsilon, 0.05);
}

TEST(ManifestResolve, AcceptsARealWithoutFractionForAnIntegerAndAnIntegerForAReal) {
  const auto text = edit(edit(valid_manifest, R"("size": 7)", R"("size": 7.0)"), R"("alpha": 0.2)", R"("alpha": 1)");
  const auto m = resolve_text(text);
  EXPECT_TRUE(m.variants[0].environment.params["size"].is_number_integer());
  EXPECT_EQ(m.variants[0].environment.params["size"], 7);
  EXPECT_TRUE(m.variants[0].learner.params["alpha"].is_number_float());
  EXPECT_EQ(m.resolved["environment"]["params"]["size"].dump(), "7");
  EXPECT_EQ(m.resolved["learner"]["params"]["alpha"].dump(), "1.0");
}

TEST(ManifestResolve, MotivationAndEvaluationAreOptional) {
  const auto text = R"({"name": "bare", "environment": {"plugin": "test/grid-v1"},
                        "learner": {"plugin": "test/q-learning-v1"}, "steps": 10, "seeds": 1})";
  const auto m = resolve_text(text);
  ASSERT_EQ(m.variants.size(), 1U);
  EXPECT_TRUE(m.variants[0].motivation.empty());
  EXPECT_EQ(m.resolved["motivation"], json::array());
  EXPECT_EQ(m.resolved["variants"], json::object());
  EXPECT_EQ(m.variants[0].environment.params["size"], 5);
  EXPECT_EQ(m.output, fs::current_path() / "runs" / "bare");
}

TEST(ManifestResolve, NeededCapabilityProvidedByTheLearnerIsAccepted) {
  const auto text =
      edit(edit(valid_manifest, "test/q-learning-v1", "test/options-v1"),
           R"({"plugin": "test/count-v1", "params": {"beta": 0.5}, "weight": 2})", R"({"plugin": "test/novelty-v1"})");
  const auto m = resolve_text(edit(text, R"(, "gamma": 0.99)", ""));
  EXPECT_EQ(m.variants[0].motivation[0].plugin, "test/novelty-v1");
  EXPECT_EQ(m.variants[0].motivation[0].weight, 1.0);
  EXPECT_EQ(m.variants[0].motivation[0].params["tau"].dump(), "1.0");
}

// --- seeds ------------------------------------------------------------------------------------

manifest with_seeds(std::string_view seeds) {
  return resolve_text(edit(valid_manifest, R"({"count": 3, "root": 1})", seeds));
}

TEST(ManifestSeeds, ACountMeansIndicesFromZeroWithRootZero) {
  const auto m = with_seeds("4");
  EXPECT_EQ(m.seeds, (std::vector<std::uint64_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.root_seed, 0U);
  EXPECT_EQ(m.resolved["seeds"], json::parse(R"({"count": 4, "root": 0})"));
}

TEST(ManifestSeeds, AnObjectWithCountAndRoot) {
  const auto m = with_seeds(R"({"count": 2, "root": 99})");
  EXPECT_EQ(m.seeds, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(m.root_seed, 99U);
  EXPECT_EQ(m.resolved["seeds"], json::parse(R"({"count": 2, "root": 99})"));
}

TEST(ManifestSeeds, AListKeepsItsOrderAndRootDefaultsToZero) {
  const auto m = with_seeds(R"({"list": [7, 3, 12]})");
  EXPECT_EQ(m.seeds, (std::vector<std::uint64_t>{7, 3, 12}));
  EXPECT_EQ(m.root_seed, 0U);
  EXPECT_EQ(m.resolved["seeds"], json::parse(R"({"list": [7, 3, 12], "root": 0})"));
}

// --- variants ---------------------------------------------------------------------------------

TEST(ManifestVariants, MergeOverTheBaseInKeyOrderAfterTheBase) {
  const auto m = resolve_text(valid_manifest);
  ASSERT_EQ(m.variants.size(), 3U);
  EXPECT_EQ(m.variants[0].variant, "base");
  // Text order is fast, extrinsic-only; the runs follow key order.
  const auto& extrinsic = m.variants[1];
  EXPECT_EQ(extrinsic.variant, "extrinsic-only");
  EXPECT_TRUE(extrinsic.motivation.empty());
  EXPECT_EQ(extrinsic.learner.params["alpha"], 0.2);
  const auto& fast = m.variants[2];
  EXPECT_EQ(fast.variant, "fast");
  EXPECT_EQ(fast.learner.params["alpha"], 0.5);
  EXPECT_EQ(fast.learner.params["gamma"], 0.99);  // from the base
  EXPECT_EQ(fast.learner.params["epsilon"], 0.1); // the default
  ASSERT_EQ(fast.motivation.size(), 1U);
  EXPECT_EQ(fast.motivation[0].weight, 2.0);
  EXPECT_EQ(fast.environment.params["size"], 7);
}

TEST(ManifestVariants, RunBaseFalseRunsOnlyTheVariants) {
  const auto m = resolve_text(edit(valid_manifest, R"("steps": 25000,)", R"("steps": 25000, "run_base": false,)"));
  ASSERT_EQ(m.variants.size(), 2U);
  EXPECT_EQ(m.variants[0].variant, "extrinsic-only");
  EXPECT_EQ(m.variants[1].variant, "fast");
  EXPECT_EQ(m.resolved["run_base"], false);
  // The base is resolved all the same: the resolved manifest can repeat any run.
  EXPECT_EQ(m.resolved["learner"]["params"]["epsilon"], 0.1);
}

TEST(ManifestVariants, AVariantCanSwapAPluginAndDeleteKeysWithNull) {
  const auto text =
      edit(valid_manifest, R"("extrinsic-only": {"motivation": []})",
           R"("options": {"learner": {"plugin": "test/options-v1", "params": {"gamma": null}}, "motivation": null})");
  const auto m = resolve_text(text);
  const auto& options = m.variants[2];
  EXPECT_EQ(options.variant, "options");
  EXPECT_EQ(options.learner.library->id(), "test/options-v1");
  EXPECT_EQ(options.learner.params.dump(), R"({"alpha":0.2,"tau":1.0})");
  EXPECT_TRUE(options.motivation.empty());
}

TEST(ManifestVariants, AnErrorInAPatchPointsIntoTheVariant) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("alpha": 0.5)", R"("alpha": 1.5)")),
            "[imrl.manifest.range] manifest.json:10: /variants/fast/learner/params/alpha: 1.5 is outside [0, 1]");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("motivation": []})", "\n      \"motivation\": [{\"plugin\": 3}]}")),
            "[imrl.manifest.type] manifest.json:12: /variants/extrinsic-only/motivation/0/plugin: expected a plugin "
            "id (a string), found 3");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"learner": {"params": {"alpha": 0.5}}})", R"({"steps": null})")),
            "[imrl.manifest.missing_key] manifest.json:10: /variants/fast/steps: required key is missing; expected "
            "an integer >= 1");
}

TEST(ManifestVariants, ABaseValueThatABadVariantRejectsIsMarkedWithTheVariant) {
  const auto text = edit(valid_manifest, R"("extrinsic-only": {"motivation": []})",
                         R"("options": {"learner": {"plugin": "test/options-v1"}})");
  EXPECT_EQ(error_of(text), "[imrl.manifest.unknown_key] manifest.json:4: /learner/params/gamma (in variant "
                            "'options'): unknown parameter of test/options-v1; expected one of alpha, tau");
}

TEST(ManifestVariants, NamesAndPatchesAreChecked) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("fast":)", R"("fast run":)")),
            "[imrl.manifest.variant] manifest.json:10: /variants/fast run: a variant name uses letters, digits, "
            "'_', '.' and '-' (and is not . or ..), found \"fast run\"");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("fast":)", R"("base":)")),
            "[imrl.manifest.variant] manifest.json:10: /variants/base: 'base' names the base manifest and cannot "
            "name a variant");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"motivation": []})", "[]")),
            "[imrl.manifest.type] manifest.json:11: /variants/extrinsic-only: expected a merge patch over the base "
            "(an object), found an array");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"motivation": []})", R"({"seeds": 5})")),
            "[imrl.manifest.variant] manifest.json:11: /variants/extrinsic-only/seeds: a variant cannot change "
            "seeds, which applies to the whole manifest; a variant may change environment, representation, learner, "
            "motivation, steps, evaluation, task, phases");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"motivation": []})", R"({"motivaton": []})")),
            "[imrl.manifest.unknown_key] manifest.json:11: /variants/extrinsic-only/motivaton: unknown key of a "
            "variant; did you mean 'motivation'?");
}

TEST(ManifestVariants, AVariantNameLongerThanAFolderNameMayBeIsRefused) {
  const std::string longest(255, 'v');
  EXPECT_NO_THROW((void)resolve_text(edit(valid_manifest, R"("fast":)", "\"" + longest + "\":")));
  EXPECT_EQ(first_error_of(edit(valid_manifest, R"("fast":)", "\"" + longest + "v\":")),
            "[imrl.manifest.variant] manifest.json:10: /variants/" + longest +
                "v: the variant name \"vvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvv...\" is 256 bytes long, but it names a "
                "folder, and a folder's name has at most 255 bytes; choose a shorter one");
}

TEST(ManifestVariants, NothingToRunIsAnError) {
  const auto text =
      R"({"name": "n", "environment": {"plugin": "test/grid-v1"}, "learner": {"plugin": "test/q-learning-v1"},
    "steps": 10, "seeds": 1, "run_base": false})";
  EXPECT_EQ(error_of(text), "[imrl.manifest.nothing_to_run] manifest.json:2: /run_base: run_base is false and "
                            "there are no variants, so nothing would run");
}

// --- errors -----------------------------------------------------------------------------------

TEST(ManifestErrors, UnknownTopLevelKey) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("steps":)", R"("stpes":)")),
            "[imrl.manifest.unknown_key] manifest.json:6: /stpes: unknown top-level key; did you mean 'steps'?");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("steps": 25000,)", R"("steps": 25000, "colour": 1,)")),
            "[imrl.manifest.unknown_key] manifest.json:6: /colour: unknown top-level key; expected one of name, "
            "description, environment, representation, learner, motivation, steps, seeds, evaluation, task, output, "
            "plugin_path, run_base, variants, baseline, occupancy, sweep, sweep_mode, phases");
}

TEST(ManifestErrors, UnknownParameter) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("alpha": 0.2)", R"("alpah": 0.2)")),
            "[imrl.manifest.unknown_key] manifest.json:4: /learner/params/alpah: unknown parameter of "
            "test/q-learning-v1; did you mean 'alpha'?");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("alpha": 0.2)", R"("lambda": 0.2)")),
            "[imrl.manifest.unknown_key] manifest.json:4: /learner/params/lambda: unknown parameter of "
            "test/q-learning-v1; expected one of alpha, gamma, epsilon");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("plugin": "test/count-v1", "params": {"beta": 0.5})",
                          R"("plugin": "test/none-v1", "params": {"beta": 0.5})")),
            "[imrl.manifest.unknown_key] manifest.json:5: /motivation/0/params/beta: test/none-v1 has no parameters");
}

TEST(ManifestErrors, UnknownComponentAndEvaluationKeys) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("params": {"size": 7})", R"("param": {"size": 7})")),
            "[imrl.manifest.unknown_key] manifest.json:3: /environment/param: unknown key of the environment; did "
            "you mean 'params'?");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("weight": 2)", R"("wieght": 2)")),
            "[imrl.manifest.unknown_key] manifest.json:5: /motivation/0/wieght: unknown key of a motivation signal; "
            "did you mean 'weight'?");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("steps": 25000,)", R"("steps": 25000, "evaluation": {"horizn": 9},)")),
            "[imrl.manifest.unknown_key] manifest.json:6: /evaluation/horizn: unknown key of evaluation; did you "
            "mean 'horizon'?");
}

TEST(ManifestErrors, WrongTypes) {
  EXPECT_EQ(error_of(edit(valid_manifest, "25000", R"("many")")),
            "[imrl.manifest.type] manifest.json:6: /steps: expected an integer >= 1, found \"many\"");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("alpha": 0.2)", R"("alpha": "fast")")),
            "[imrl.manifest.type] manifest.json:4: /learner/params/alpha: expected a real number in [0, 1], found "
            "\"fast\"");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("size": 7)", R"("size": 7.5)")),
            "[imrl.manifest.type] manifest.json:3: /environment/params/size: expected an integer in [2, 50], "
            "found 7.5");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("size": 7)", R"("walls": "yes")")),
            "[imrl.manifest.type] manifest.json:3: /environment/params/walls: expected true or false, found \"yes\"");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("size": 7)", R"("goals": {"x": 1})")),
            "[imrl.manifest.type] manifest.json:3: /environment/params/goals: expected an array, found an object");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("size": 7)", R"("layout": 3)")),
            "[imrl.manifest.type] manifest.json:3: /environment/params/layout: expected a string, found 3");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("weight": 2)", R"("weight": true)")),
            "[imrl.manifest.type] manifest.json:5: /motivation/0/weight: expected a real number, found true");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("name": "gridworld-count")", R"("name": "")")),
            "[imrl.manifest.type] manifest.json:2: /name: expected a non-empty string, found \"\"");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"plugin": "test/grid-v1", "params": {"size": 7}})", "\"grid\"")),
            "[imrl.manifest.type] manifest.json:3: /environment: expected an object {\"plugin\": <id>, \"params\": "
            "{...}}, found \"grid\"");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"size": 7})", "[7]")),
            "[imrl.manifest.type] manifest.json:3: /environment/params: expected an object of parameters, found an "
            "array");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("plugin_path": ["plugins", )", R"("plugin_path": [7, )")),
            "[imrl.manifest.type] manifest.json:8: /plugin_path/0: expected a folder path (a non-empty string), "
            "found 7");
}

TEST(ManifestErrors, OutOfRange) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("alpha": 0.2)", R"("alpha": 1.5)")),
            "[imrl.manifest.range] manifest.json:4: /learner/params/alpha: 1.5 is outside [0, 1]");
  EXPECT_EQ(error_of(edit(valid_manifest, "25000", "0")),
            "[imrl.manifest.range] manifest.json:6: /steps: 0 is below the minimum 1");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("beta": 0.5)", R"("beta": -0.25)")),
            "[imrl.manifest.range] manifest.json:5: /motivation/0/params/beta: -0.25 is below the minimum 0");
  EXPECT_EQ(error_of(edit(valid_manifest, "25000", "9223372036854775808")),
            "[imrl.manifest.range] manifest.json:6: /steps: 9223372036854775808 does not fit a 64-bit integer");
}

TEST(ManifestErrors, BadChoice) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("size": 7)", R"("layout": "room")")),
            "[imrl.manifest.choice] manifest.json:3: /environment/params/layout: expected one of open|rooms, found "
            "\"room\"; did you mean 'rooms'?");
  EXPECT_EQ(
      error_of(edit(valid_manifest, R"("steps": 25000,)", R"("steps": 25000, "evaluation": {"policy": "behaviour"},)")),
      "[imrl.manifest.choice] manifest.json:6: /evaluation/policy: expected one of behavior|skill, found "
      "\"behaviour\"; did you mean 'behavior'?");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("size": 7)", R"("layout": "maze")")),
            "[imrl.manifest.choice] manifest.json:3: /environment/params/layout: expected one of open|rooms, found "
            "\"maze\"");
}

TEST(ManifestErrors, MissingRequiredKey) {
  EXPECT_EQ(error_of(edit(valid_manifest, "  \"steps\": 25000,\n", "")),
            "[imrl.manifest.missing_key] manifest.json:1: /steps: required key is missing; expected an integer >= 1");
  EXPECT_EQ(error_of(edit(valid_manifest, R"("plugin": "test/grid-v1", )", "")),
            "[imrl.manifest.missing_key] manifest.json:3: /environment/plugin: required key is missing; expected a "
            "plugin id");
  EXPECT_EQ(error_of(edit(valid_manifest, "  \"name\": \"gridworld-count\",\n", "")),
            "[imrl.manifest.missing_key] manifest.json:1: /name: required key is missing; expected a non-empty "
            "string");
  EXPECT_EQ(error_of(edit(valid_manifest, "  \"seeds\": {\"count\": 3, \"root\": 1},\n", "")),
            "[imrl.manifest.missing_key] manifest.json:1: /seeds: required key is missing; expected a seed count or "
            "{\"count\": N, \"root\": R} or {\"list\": [...], \"root\": R}");
}

TEST(ManifestErrors, KindMismatch) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("plugin": "test/grid-v1")", R"("plugin": "test/count-v1")")),
            "[imrl.manifest.kind] manifest.json:3: /environment/plugin: test/count-v1 is a motivation plugin, not "
            "an environment plugin");
}

TEST(ManifestErrors, UnknownPluginIdIsReportedWhereItIsWritten) {
  EXPECT_EQ(error_of(edit(valid_manifest, "test/q-learning-v1", "test/q-learnin-v1")),
            "[imrl.registry.unknown_id] manifest.json:4: /learner/plugin: no plugin with id 'test/q-learnin-v1' is "
            "installed");
}

TEST(ManifestErrors, MissingCapability) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("plugin": "test/count-v1", "params": {"beta": 0.5})",
                          R"("plugin": "test/novelty-v1")")),
            "[imrl.manifest.capability] manifest.json:5: /motivation/0/plugin: test/novelty-v1 needs capability "
            "imrl.predictor, which learner test/q-learning-v1 does not provide");
  EXPECT_EQ(
      error_of(edit(valid_manifest, R"("steps": 25000,)", R"("steps": 25000, "evaluation": {"policy": "skill"},)")),
      "[imrl.manifest.capability] manifest.json:6: /evaluation/policy: evaluation policy \"skill\" needs "
      "capability imrl.skill-policy, which learner test/q-learning-v1 does not provide");
  // With evaluation off the skill policy is never asked for.
  EXPECT_NO_THROW((void)resolve_text(edit(valid_manifest, R"("steps": 25000,)",
                                          R"("steps": 25000, "evaluation": {"policy": "skill", "enabled": false},)")));
}

TEST(ManifestErrors, ACapabilityMayComeFromAnyOtherComponent) {
  const auto needy = [](const char* environment) {
    return "{\"name\": \"n\", \"environment\": {\"plugin\": \"" + std::string(environment) +
           "\"},\n \"learner\": {\"plugin\": \"test/needy-v1\"}, \"steps\": 10, \"seeds\": 1}";
  };
  EXPECT_EQ(error_of(needy("test/grid-v1")),
            "[imrl.manifest.capability] manifest.json:2: /learner/plugin: test/needy-v1 needs capability test.map, "
            "which no other component of the experiment provides");
  const auto m = resolve_text(needy("test/mapped-grid-v1"));
  EXPECT_EQ(m.variants[0].learner.plugin, "test/needy-v1");
}

const std::string layered_manifest = R"({
  "name": "layered",
  "environment": {"plugin": "test/continuous-v1"},
  "representation": {"plugin": "test/cells-v1", "params": {"cells": 4}},
  "learner": {"plugin": "test/q-learning-v1"},
  "motivation": [{"plugin": "test/count-v1"}, {"plugin": "test/blind-v1"}],
  "steps": 100,
  "seeds": 1,
  "variants": {
    "tiles": {"representation": {"plugin": "test/tiles-v1", "params": null}, "learner": {"plugin": "test/linear-v1"},
              "motivation": [{"plugin": "test/blind-v1"}]},
    "raw": {"representation": null, "learner": {"plugin": "test/linear-v1"}, "motivation": []}
  }
})";

TEST(ManifestResolve, ReadsTheRepresentationWhichAVariantMayChangeOrRemove) {
  const auto m = resolve_text(layered_manifest);
  ASSERT_EQ(m.variants.size(), 3U);
  ASSERT_TRUE(m.variants[0].representation.has_value());
  EXPECT_EQ(m.variants[0].representation->plugin, "test/cells-v1");
  EXPECT_EQ(m.variants[0].representation->library->id(), "test/cells-v1");
  EXPECT_EQ(m.variants[0].representation->params.dump(), R"({"cells":4})");
  EXPECT_EQ(m.resolved["representation"].dump(), R"({"params":{"cells":4},"plugin":"test/cells-v1"})");
  ASSERT_TRUE(m.variants[2].representation.has_value());
  EXPECT_EQ(m.variants[2].variant, "tiles");
  EXPECT_EQ(m.variants[2].representation->plugin, "test/tiles-v1");
  EXPECT_EQ(m.variants[1].variant, "raw");
  EXPECT_FALSE(m.variants[1].representation.has_value());
  // Without a layer the resolved manifest has no representation key, as before layers existed.
  EXPECT_FALSE(resolve_text(valid_manifest).resolved.contains("representation"));
}

TEST(ManifestErrors, ARepresentationIsCheckedLikeTheOtherComponents) {
  EXPECT_EQ(error_of(edit(layered_manifest, R"("plugin": "test/cells-v1")", R"("plugin": "test/count-v1")")),
            "[imrl.manifest.kind] manifest.json:4: /representation/plugin: test/count-v1 is a motivation plugin, "
            "not a representation plugin");
  EXPECT_EQ(error_of(edit(layered_manifest, R"("cells": 4)", R"("cels": 4)")),
            "[imrl.manifest.unknown_key] manifest.json:4: /representation/params/cels: unknown parameter of "
            "test/cells-v1; did you mean 'cells'?");
}

TEST(ManifestErrors, AReaderGivenNoneOfWhatItReadsIsRefusedNamingBothPlugins) {
  const std::string no_layer =
      edit(layered_manifest, R"(  "representation": {"plugin": "test/cells-v1", "params": {"cells": 4}},
)",
           "");
  EXPECT_EQ(error_of(no_layer),
            "[imrl.manifest.reads] manifest.json:4: /learner/plugin: learner test/q-learning-v1 reads state ids, "
            "which environment test/continuous-v1 does not yield: add a representation that yields them (for example "
            "imrl/grid-v1)");
  const std::string tiles = edit(layered_manifest, R"({"plugin": "test/cells-v1", "params": {"cells": 4}})",
                                 R"({"plugin": "test/tiles-v1"})");
  EXPECT_EQ(error_of(tiles),
            "[imrl.manifest.reads] manifest.json:5: /learner/plugin: learner test/q-learning-v1 reads state ids, "
            "which representation test/tiles-v1 does not yield: choose a representation that yields them (for example "
            "imrl/grid-v1), or a learner that reads sparse features");
  EXPECT_EQ(error_of(edit(tiles, R"("learner": {"plugin": "test/q-learning-v1"})",
                          R"("learner": {"plugin": "test/linear-v1"})")),
            "[imrl.manifest.reads] manifest.json:6: /motivation/0/plugin: motivation signal test/count-v1 reads state "
            "ids, which neither environment test/continuous-v1 nor representation test/tiles-v1 yields: choose a "
            "representation that yields them (for example imrl/grid-v1), or a signal that reads dense features or "
            "sparse features");
  EXPECT_EQ(first_error_of(edit(layered_manifest, R"("plugin": "test/continuous-v1")", R"("plugin": "test/table-v1")")),
            "[imrl.manifest.reads] manifest.json:4: /representation/plugin: representation test/cells-v1 reads dense "
            "features, which environment test/table-v1 does not yield: choose an environment that yields them, or a "
            "representation that reads state ids");
}

TEST(ManifestErrors, BadSeeds) {
  const auto seeds_error = [](std::string_view seeds) {
    return error_of(edit(valid_manifest, R"({"count": 3, "root": 1})", seeds));
  };
  EXPECT_EQ(seeds_error(R"({"list": [4, 1, 4]})"),
            "[imrl.manifest.duplicate] manifest.json:7: /seeds/list/2: seed index 4 appears twice (also at "
            "/seeds/list/0)");
  EXPECT_EQ(seeds_error(R"({"list": [1, -2]})"),
            "[imrl.manifest.range] manifest.json:7: /seeds/list/1: -2 is below the minimum 0");
  EXPECT_EQ(seeds_error(R"({"list": []})"),
            "[imrl.manifest.type] manifest.json:7: /seeds/list: expected a non-empty array of seed indices, found "
            "an array");
  EXPECT_EQ(seeds_error(R"({"count": 2, "list": [1]})"),
            "[imrl.manifest.conflict] manifest.json:7: /seeds: give either count (how many seeds) or list (which "
            "seed indices), not both");
  EXPECT_EQ(seeds_error(R"({"root": 2})"),
            "[imrl.manifest.missing_key] manifest.json:7: /seeds: expected count (how many seeds) or list (which "
            "seed indices) beside root");
  EXPECT_EQ(seeds_error(R"({"cout": 2})"),
            "[imrl.manifest.unknown_key] manifest.json:7: /seeds/cout: unknown key of seeds; did you mean 'count'?");
  EXPECT_EQ(seeds_error("0"), "[imrl.manifest.range] manifest.json:7: /seeds: 0 is outside [1, 100000]");
  EXPECT_EQ(seeds_error(R"("all")"),
            "[imrl.manifest.type] manifest.json:7: /seeds: expected a seed count or {\"count\": N, \"root\": R} or "
            "{\"list\": [...], \"root\": R}, found \"all\"");
}

TEST(ManifestErrors, NotAnObject) {
  EXPECT_EQ(error_of("\n[1, 2]"), "[imrl.manifest.type] manifest.json:2: expected the manifest to be an object, "
                                  "found an array");
}

TEST(ManifestErrors, LongStringsAreShortenedInMessages) {
  EXPECT_EQ(error_of(edit(valid_manifest, "25000", R"("twenty-five thousand steps, or thereabouts")")),
            "[imrl.manifest.type] manifest.json:6: /steps: expected an integer >= 1, found \"twenty-five thousand "
            "steps, or ther...\"");
}

// --- parsing and reading ----------------------------------------------------------------------

std::string syntax_error_of(const std::string& text) {
  try {
    (void)imrl::runtime::parse_manifest(source_of(text));
  } catch (const user_error& e) {
    EXPECT_EQ(e.id(), "manifest.syntax");
    return e.what();
  }
  return "(no error)";
}

TEST(ManifestParse, SyntaxErrorsNameLineAndColumn) {
  // The missing comma is found on reading the next key, whose closing quote is line 4, column 9.
  EXPECT_EQ(syntax_error_of("{\n  \"name\": \"x\",\n  \"steps\": 10\n  \"seeds\": 1\n}"),
            "[imrl.manifest.syntax] manifest.json:4:9: syntax error while parsing object - unexpected string "
            "literal; expected '}'");
  // The bad literal is found on reading the newline after it, which belongs to line 2.
  EXPECT_EQ(syntax_error_of("{\n  \"steps\": tru\n}"),
            "[imrl.manifest.syntax] manifest.json:2:15: syntax error while parsing value - invalid literal; last "
            "read: '\"steps\": tru<U+000A>'");
  EXPECT_EQ(syntax_error_of(""), "[imrl.manifest.syntax] manifest.json:1:1: syntax error while parsing value - "
                                 "unexpected end of input; expected '[', '{', or a literal");
}

TEST(ManifestParse, ANumberTooLargeForADoubleIsASyntaxError) {
  EXPECT_EQ(syntax_error_of("{\n  \"steps\": 1e999\n}"),
            "[imrl.manifest.syntax] manifest.json:2:16: number overflow parsing '1e999'");
}

TEST(ManifestParse, AKeyGivenTwiceIsAnErrorNamingBothLines) {
  EXPECT_EQ(error_of(edit(valid_manifest, R"("steps": 25000,)", "\"steps\": 25000,\n  \"steps\": 2000,")),
            "[imrl.manifest.duplicate] manifest.json:7: /steps: the key 'steps' appears twice in one object, at "
            "lines 6 and 7; JSON would keep only the last without a word, so give it once");
  // Keys are compared as the parser reads them, escapes decoded, in objects at any depth.
  EXPECT_EQ(error_of(edit(valid_manifest, R"("alpha": 0.2,)", R"("alpha": 0.2, "\u0061lpha": 0.3,)")),
            "[imrl.manifest.duplicate] manifest.json:4: /learner/params/alpha: the key 'alpha' appears twice in one "
            "object, at lines 4 and 4; JSON would keep only the last without a word, so give it once");
  // The same key in two objects is two keys.
  EXPECT_NO_THROW((void)resolve_text(valid_manifest));
}

TEST(ManifestParse, ARealThatUnderflowsToZeroIsARangeErrorAtItsPointer) {
  EXPECT_EQ(error_of(edit(valid_manifest, "0.99", "1e-400")),
            "[imrl.manifest.range] manifest.json:4: /learner/params/gamma: 1e-400 is too small for a double, which "
            "would read it as 0; write 0, or a number of magnitude at least 2.2e-308");
  EXPECT_EQ(error_of(edit(valid_manifest, R"({"beta": 0.5})", R"({"beta": [0, -5E-999]})")),
            "[imrl.manifest.range] manifest.json:5: /motivation/0/params/beta/1: -5E-999 is too small for a double, "
            "which would read it as 0; write 0, or a number of magnitude at least 2.2e-308");
  // Zero written with an exponent is zero, not an underflow.
  EXPECT_EQ(resolve_text(edit(valid_manifest, "0.99", "0e-400")).variants[0].learner.params["gamma"], 0.0);
}

TEST(ManifestParse, AnOverrideWithADuplicateKeyOrAnUnderflowIsRefusedAtItsPointer) {
  json doc = imrl::runtime::parse_manifest(source_of(valid_manifest));
  try {
    imrl::runtime::apply_override(doc, "/learner/params/gamma=1e-400");
    ADD_FAILURE() << "an underflowing override was applied";
  } catch (const user_error& e) {
    EXPECT_STREQ(e.what(), "[imrl.manifest.range] override '/learner/params/gamma=1e-400': /learner/params/gamma: "
                           "1e-400 is too small for a double, which would read it as 0; write 0, or a number of "
                           "magnitude at least 2.2e-308");
  }
  try {
    imrl::runtime::apply_override(doc, R"(/learner/params={"alpha": 0.1, "alpha": 0.2})");
    ADD_FAILURE() << "an override with a key given twice was applied";
  } catch (const user_error& e) {
    EXPECT_STREQ(e.what(), "[imrl.manifest.duplicate] override '/learner/params={\"alpha\": 0.1, \"alpha\": 0.2}': "
                           "/learner/params/alpha: the key 'alpha' appears twice in one object; JSON would keep only "
                           "the last without a word, so give it once");
  }
}

TEST(ManifestParse, ReadsAFileAndTakesItsFolderAsBase) {
  const auto dir = fs::temp_directory_path() / ("imrl-manifest-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto path = dir / "m.json";
  std::ofstream(path) << valid_manifest;
  const auto source = imrl::runtime::read_manifest_file(path);
  EXPECT_EQ(source.name, path.string());
  EXPECT_EQ(source.text, valid_manifest);
  EXPECT_EQ(source.base_dir, dir);
  EXPECT_EQ(imrl::runtime::parse_manifest(source)["steps"], 25000);
  fs::remove_all(dir);

  try {
    (void)imrl::runtime::read_manifest_file(path);
    ADD_FAILURE() << "a missing file was read";
  } catch (const user_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "[imrl.manifest.unreadable] cannot read manifest '" + path.string() + "': there is no such file");
  }
}

// --- line_of ----------------------------------------------------------------------------------

TEST(ManifestLineOf, FindsValuesInNestedObjectsAndArrays) {
  const std::string text = R"({
  "a": {
    "b": [10,
          {"c": "x\"}]y"},
          [1, 2, {"d": null}]],
    "e~f/g": true
  },
  "h\u0069": 3,
  "h": 4
})";
  const auto line = [&](const char* pointer) { return imrl::runtime::line_of(text, json::json_pointer(pointer)); };
  EXPECT_EQ(line(""), 1);
  EXPECT_EQ(line("/a"), 2);
  EXPECT_EQ(line("/a/b"), 3);
  EXPECT_EQ(line("/a/b/0"), 3);
  EXPECT_EQ(line("/a/b/1"), 4);
  EXPECT_EQ(line("/a/b/1/c"), 4);
  EXPECT_EQ(line("/a/b/2/2/d"), 5);
  EXPECT_EQ(line("/a/e~0f~1g"), 6);
  EXPECT_EQ(line("/hi"), 8);
  EXPECT_EQ(line("/h"), 9);
}

TEST(ManifestLineOf, IsZeroForWhatIsNotThere) {
  const std::string text = "{\"a\": [1, {\"b\": 2}], \"c\": {}}";
  const auto line = [&](const char* pointer) { return imrl::runtime::line_of(text, json::json_pointer(pointer)); };
  EXPECT_EQ(line("/x"), 0);
  EXPECT_EQ(line("/a/2"), 0);
  EXPECT_EQ(line("/a/01"), 0);
  EXPECT_EQ(line("/a/0/b"), 0);
  EXPECT_EQ(line("/a/1/c"), 0);
  EXPECT_EQ(line("/c/d"), 0);
  EXPECT_EQ(line("/a/1/b"), 1);
}

TEST(ManifestLineOf, TheLastOfDuplicateKeysCountsAsItDoesForTheParser) {
  EXPECT_EQ(imrl::runtime::line_of("{\"k\": 1,\n \"k\": 2}", json::json_pointer("/k")), 2);
}

// --- sweep ------------------------------------------------------------------------------------

const std::string swept_manifest = R"({
  "name": "grid-sweep",
  "environment": {"plugin": "test/grid-v1", "params": {"size": 7}},
  "learner": {"plugin": "test/q-learning-v1", "params": {"alpha": 0.2, "gamma": 0.99}},
  "motivation": [{"plugin": "test/count-v1", "params": {"beta": 0.5}}],
  "steps": 1000,
  "seeds": 2,
  "sweep": {"/motivation/0/params/beta": [1, 2, 0.25],
            "/learner/params/gamma": [0.5, 0.9]},
  "variants": {"fast": {"learner": {"params": {"alpha": 0.5}}}}
})";

std::vector<std::string> variant_names(const manifest& m) {
  std::vector<std::string> names;
  for (const auto& e : m.variants) names.push_back(e.variant);
  return names;
}

TEST(ManifestSweep, ProductOverTheBaseAndEachNamedVariantInCanonicalOrder) {
  const auto m = resolve_text(swept_manifest);
  // Pointers sorted as text (/learner... before /motivation...), the first varying slowest; each
  // list in its own order; the base's points, then each named variant's.
  const std::vector<std::string> expected{
      "gamma=0.5,beta=1",      "gamma=0.5,beta=2",      "gamma=0.5,beta=0.25",      "gamma=0.9,beta=1",
      "gamma=0.9,beta=2",      "gamma=0.9,beta=0.25",   "fast,gamma=0.5,beta=1",    "fast,gamma=0.5,beta=2",
      "fast,gamma=0.5,beta=0.25", "fast,gamma=0.9,beta=1", "fast,gamma=0.9,beta=2", "fast,gamma=0.9,beta=0.25"};
  EXPECT_EQ(variant_names(m), expected);
  EXPECT_EQ(m.sweep_points, 6U);
  const auto& point = m.variants[5];
  EXPECT_EQ(point.learner.params["gamma"], 0.9);
  EXPECT_EQ(point.learner.params["alpha"], 0.2);
  EXPECT_EQ(point.motivation.at(0).params["beta"].dump(), "0.25");
  EXPECT_EQ(point.over, "base");
  EXPECT_EQ(point.point.dump(), R"({"/learner/params/gamma":0.9,"/motivation/0/params/beta":0.25})");
  const auto& over_fast = m.variants[7];
  EXPECT_EQ(over_fast.learner.params["alpha"], 0.5); // the named variant's patch, then the point
  EXPECT_EQ(over_fast.learner.params["gamma"], 0.5);
  EXPECT_EQ(over_fast.motivation.at(0).params["beta"].dump(), "2.0"); // normalised to a real
  EXPECT_EQ(over_fast.over, "fast");
  // The resolved manifest keeps the sweep as given, so that it repeats the same variants.
  EXPECT_EQ(m.resolved["sweep"], json::parse(swept_manifest)["sweep"]);
  EXPECT_EQ(m.resolved["sweep_mode"], "product");
  EXPECT_EQ(m.resolved["variants"].dump(), R"({"fast":{"learner":{"params":{"alpha":0.5}}}})");
}

TEST(ManifestSweep, ZipPairsListsOfEqualLengthAndRunBaseFalseLeavesOnlyTheNamedVariants) {
  auto doc = json::parse(swept_manifest);
  doc["sweep"] = {{"/learner/params/gamma", {0.5, 0.9}}, {"/motivation/0/params/beta", {1, 2}}};
  doc["sweep_mode"] = "zip";
  doc["run_base"] = false;
  fake_resolver resolver;
  const auto m = resolve_manifest(doc, source_of(doc.dump(2)), resolver);
  EXPECT_EQ(variant_names(m), (std::vector<std::string>{"fast,gamma=0.5,beta=1", "fast,gamma=0.9,beta=2"}));
  EXPECT_EQ(m.sweep_points, 2U);
  EXPECT_EQ(m.resolved["sweep_mode"], "zip");

  doc["sweep"]["/motivation/0/params/beta"] = {1, 2, 3};
  EXPECT_EQ(error_of(doc.dump(2)),
            "[imrl.manifest.sweep] manifest.json:32: /sweep/~1motivation~10~1params~1beta: sweep_mode \"zip\" pairs "
            "lists of equal length, but /motivation/0/params/beta has 3 values and /learner/params/gamma has 2");
}

TEST(ManifestSweep, NamesEachValueSafelyAndTellsPointersWithTheSameLastKeyApart) {
  const std::string text = R"({
  "name": "names",
  "environment": {"plugin": "test/grid-v1"},
  "learner": {"plugin": "test/options-v1"},
  "motivation": [{"plugin": "test/novelty-v1"}],
  "steps": 10,
  "seeds": 1,
  "sweep": {"/learner/params/tau": [0.5], "/motivation/0/params/tau": [2],
            "/environment/params/layout": ["rooms"], "/environment/params/goals": [[[1, 1]], [[2, 2], [3, 3]]]}
})";
  const auto m = resolve_text(text);
  EXPECT_EQ(variant_names(m), (std::vector<std::string>{"goals=#1,layout=rooms,learner.params.tau=0.5,0.params.tau=2",
                                                        "goals=#2,layout=rooms,learner.params.tau=0.5,0.params.tau=2"}));
  EXPECT_EQ(m.variants[1].environment.params["goals"].dump(), "[[2,2],[3,3]]");
}

TEST(ManifestSweep, APointWhoseVariantNameIsLongerThanAFolderNameMayBeIsRefused) {
  const std::string text = edit(swept_manifest, R"("/learner/params/gamma": [0.5, 0.9])",
                                R"("/environment/params/layout": [")" + std::string(250, 'r') + R"("])");
  const std::string error = first_error_of(text);
  EXPECT_TRUE(error.starts_with("[imrl.manifest.sweep] manifest.json:8: /sweep (in variant 'layout=rrr")) << error;
  EXPECT_NE(error.find("is 264 bytes long, but it names a folder, and a folder's name has at most 255 bytes"),
            std::string::npos)
      << error;
}

TEST(ManifestSweep, ABadPointIsReportedWhereTheSweepListsItWithThePointsName) {
  // Every point that takes the bad value is refused, each naming its variant.
  EXPECT_TRUE(error_of(edit(swept_manifest, "[0.5, 0.9]", "[0.5, 1.5]")).ends_with("\nmanifest.json: 4 errors"));
  EXPECT_EQ(first_error_of(edit(swept_manifest, "[0.5, 0.9]", "[0.5, 1.5]")),
            "[imrl.manifest.range] manifest.json:9: /sweep/~1learner~1params~1gamma/1 (in variant "
            "'gamma=1.5,beta=1'): 1.5 is outside [0, 1]");
  EXPECT_EQ(first_error_of(edit(swept_manifest, "/learner/params/gamma", "/learner/params/gama")),
            "[imrl.manifest.unknown_key] manifest.json:9: /sweep/~1learner~1params~1gama/0 (in variant "
            "'gama=0.5,beta=1'): unknown parameter of test/q-learning-v1; did you mean 'gamma'?");
  // A value the point does not set is reported where it is, naming the point's variant.
  EXPECT_EQ(first_error_of(edit(swept_manifest, R"("alpha": 0.5)", R"("alpha": 5)")),
            "[imrl.manifest.range] manifest.json:10: /variants/fast/learner/params/alpha (in variant "
            "'fast,gamma=0.5,beta=1'): 5 is outside [0, 1]");
  EXPECT_EQ(first_error_of(edit(swept_manifest, "/motivation/0/params/beta", "/motivation/1/params/beta")),
            "[imrl.manifest.sweep] manifest.json:8: /sweep/~1motivation~11~1params~1beta/0 (in variant "
            "'gamma=0.5,beta=1'): /motivation is an array of 1, which has no element '1' for this point to set");
  EXPECT_EQ(first_error_of(edit(swept_manifest, "/learner/params/gamma", "/seeds/count")),
            "[imrl.manifest.sweep] manifest.json:9: /sweep/~1seeds~1count: a sweep may change only what a "
            "variant may change, environment, representation, learner, motivation, steps, evaluation, task, phases; "
            "'/seeds/count' points elsewhere");
  EXPECT_EQ(first_error_of(edit(swept_manifest, "[1, 2, 0.25]", "[1, 2, 1.0]")),
            "[imrl.manifest.duplicate] manifest.json:8: /sweep/~1motivation~10~1params~1beta/2: 1.0 appears twice "
            "in the list of /motivation/0/params/beta (also at index 0)");
  EXPECT_EQ(first_error_of(edit(swept_manifest, "[1, 2, 0.25]", "[]")),
            "[imrl.manifest.type] manifest.json:8: /sweep/~1motivation~10~1params~1beta: expected a non-empty list "
            "of values for /motivation/0/params/beta, found an array");
  EXPECT_EQ(first_error_of(edit(swept_manifest, R"("seeds": 2,)", R"("seeds": 2, "sweep_mode": "grid",)")),
            "[imrl.manifest.choice] manifest.json:7: /sweep_mode: expected one of product|zip, found \"grid\"");
}

TEST(ManifestSweep, AnOverrideReplacesASweepsList) {
  auto doc = json::parse(swept_manifest);
  imrl::runtime::apply_override(doc, "/sweep/~1learner~1params~1gamma=[0.7]");
  imrl::runtime::apply_override(doc, "/sweep/~1motivation~10~1params~1beta=[3]");
  fake_resolver resolver;
  const auto m = resolve_manifest(doc, source_of(doc.dump(2)), resolver);
  EXPECT_EQ(variant_names(m), (std::vector<std::string>{"gamma=0.7,beta=3", "fast,gamma=0.7,beta=3"}));
}

TEST(ManifestSweep, AnEmptySweepChangesNothing) {
  const auto m = resolve_text(edit(valid_manifest, R"("steps": 25000,)", R"("steps": 25000, "sweep": {},)"));
  EXPECT_EQ(variant_names(m), (std::vector<std::string>{"base", "extrinsic-only", "fast"}));
  EXPECT_EQ(m.sweep_points, 0U);
  EXPECT_FALSE(m.resolved.contains("sweep"));
}

// --- apply_override ---------------------------------------------------------------------------

TEST(ManifestOverride, CreatesMissingParents) {
  json doc = json::object();
  imrl::runtime::apply_override(doc, "/learner/params/alpha=0.05");
  EXPECT_EQ(doc.dump(), R"({"learner":{"params":{"alpha":0.05}}})");
}

TEST(ManifestOverride, ParsesJsonValuesAndTakesAnythingElseAsAString) {
  json doc = json::parse(R"({"steps": 10, "motivation": [{"weight": 1}]})");
  imrl::runtime::apply_override(doc, "/steps=250");
  imrl::runtime::apply_override(doc, "/evaluation/policy=skill");
  imrl::runtime::apply_override(doc, "/name=\"42\"");
  imrl::runtime::apply_override(doc, "/description=two words");
  imrl::runtime::apply_override(doc, "/output=");
  imrl::runtime::apply_override(doc, "/run_base=false");
  imrl::runtime::apply_override(doc, "/variants/x/motivation=[]");
  imrl::runtime::apply_override(doc, "/motivation/0/weight=0.5");
  imrl::runtime::apply_override(doc, "/motivation/-={\"plugin\": \"test/count-v1\"}");
  imrl::runtime::apply_override(doc, "/motivation/2/plugin=test/none-v1");
  imrl::runtime::apply_override(doc, "/a~1b=1=2");
  EXPECT_TRUE(doc["steps"].is_number_integer());
  EXPECT_EQ(doc.dump(), R"({"a/b":"1=2","description":"two words","evaluation":{"policy":"skill"},)"
                        R"("motivation":[{"weight":0.5},{"plugin":"test/count-v1"},{"plugin":"test/none-v1"}],)"
                        R"("name":"42","output":"","run_base":false,"steps":250,"variants":{"x":{"motivation":[]}}})");
}

std::string override_error_of(json doc, std::string_view assignment) {
  try {
    imrl::runtime::apply_override(doc, assignment);
  } catch (const user_error& e) {
    EXPECT_EQ(e.id(), "manifest.override");
    return e.what();
  }
  return "(no error)";
}

TEST(ManifestOverride, RefusesWhatIsNotAnAssignment) {
  const json doc = json::parse(R"({"steps": 10, "motivation": [{}]})");
  EXPECT_EQ(override_error_of(doc, "steps"),
            "[imrl.manifest.override] override 'steps' has no '=': write /json/pointer=value, e.g. "
            "/learner/params/alpha=0.05");
  EXPECT_EQ(override_error_of(doc, "learner/alpha=1"),
            "[imrl.manifest.override] override 'learner/alpha=1': 'learner/alpha' is not a JSON pointer; a pointer "
            "starts with '/' and writes '~' in a key as '~0' and '/' as '~1', e.g. /learner/params/alpha");
  EXPECT_EQ(override_error_of(doc, "/a~2=1"),
            "[imrl.manifest.override] override '/a~2=1': '/a~2' is not a JSON pointer; a pointer starts with '/' "
            "and writes '~' in a key as '~0' and '/' as '~1', e.g. /learner/params/alpha");
  EXPECT_EQ(override_error_of(doc, "=5"),
            "[imrl.manifest.override] override '=5' names no key: the part before '=' is a path such as /steps");
  EXPECT_EQ(override_error_of(doc, "/steps/every=5"),
            "[imrl.manifest.override] override '/steps/every=5': /steps is 10, which has no member 'every'");
  EXPECT_EQ(override_error_of(doc, "/motivation/3/weight=2"),
            "[imrl.manifest.override] override '/motivation/3/weight=2': /motivation is an array of 1, so index 3 "
            "is past its end (to append, use index 1 or '-')");
  EXPECT_EQ(override_error_of(doc, "/motivation/first/weight=2"),
            "[imrl.manifest.override] override '/motivation/first/weight=2': /motivation is an array, and 'first' "
            "is not an index (0, 1, ... or '-' to append)");
}

// --- did_you_mean -----------------------------------------------------------------------------

TEST(ManifestDidYouMean, SuggestsCloseWordsOnly) {
  using imrl::runtime::did_you_mean;
  const std::vector<std::string> keys{"alpha", "gamma", "epsilon"};
  EXPECT_EQ(did_you_mean("alpah", keys), "alpha"); // a swap counts as one edit
  EXPECT_EQ(did_you_mean("gama", keys), "gamma");
  EXPECT_EQ(did_you_mean("epsilno", keys), "epsilon");
  EXPECT_EQ(did_you_mean("eps", keys), std::nullopt); // 4 edits, limit max(1, 3/3) = 1
  EXPECT_EQ(did_you_mean("beta", keys), std::nullopt);
  EXPECT_EQ(did_you_mean("alpha", {}), std::nullopt);
  EXPECT_EQ(did_you_mean("behaviour", {"behavior", "skill"}), "behavior");
  EXPECT_EQ(did_you_mean("behav", {"behavior", "skill"}), std::nullopt); // 3 edits, limit 1
  // Of two candidates at the same distance the first is taken.
  EXPECT_EQ(did_you_mean("ab", {"ax", "ay"}), "ax");
}

} // namespace

// --- every error in one pass ------------------------------------------------------------------

namespace {

/// The errors of the user_errors that resolving `text` throws, as "[imrl.<id>] <message>" lines.
std::vector<std::string> errors_of(const std::string& text, std::string* summary = nullptr) {
  try {
    (void)resolve_text(text);
  } catch (const imrl::runtime::user_errors& e) {
    std::vector<std::string> lines;
    for (const user_error& each : e.errors())
      lines.emplace_back(each.what());
    if (summary != nullptr) *summary = e.summary();
    return lines;
  } catch (const user_error& e) {
    return {std::string("one error only: ") + e.what()};
  }
  return {"(no error)"};
}

// --- task -------------------------------------------------------------------------------------

const std::string task_manifest = R"({
  "name": "bell-task",
  "environment": {"plugin": "test/bell-world-v1"},
  "learner": {"plugin": "test/q-learning-v1"},
  "steps": 100,
  "seeds": 1,
  "task": {"reward_events": {"door_close": 0.5, "bell": 1}},
  "variants": {"replaced": {"task": {"replace_world_reward": true, "end_episode_on_reward": true}},
               "untasked": {"task": null}}
})";

TEST(ManifestTask, ResolvesWithItsDefaultsAndAVariantMayChangeOrDropIt) {
  const auto m = resolve_text(task_manifest);
  EXPECT_EQ(
      m.resolved.at("task").dump(),
      R"({"end_episode_on_reward":false,"replace_world_reward":false,"reward_events":{"bell":1.0,"door_close":0.5}})");
  ASSERT_EQ(m.variants.size(), 3U);
  ASSERT_TRUE(m.variants[0].task);
  const imrl::runtime::task_settings& base = *m.variants[0].task;
  using reward = std::pair<std::string, double>;
  EXPECT_EQ(base.reward_events, (std::vector<reward>{{"bell", 1.0}, {"door_close", 0.5}}));
  EXPECT_FALSE(base.end_episode_on_reward);
  EXPECT_FALSE(base.replace_world_reward);
  EXPECT_EQ(m.variants[1].variant, "replaced");
  ASSERT_TRUE(m.variants[1].task);
  EXPECT_EQ(m.variants[1].task->reward_events, base.reward_events) << "a merge patch keeps what it does not set";
  EXPECT_TRUE(m.variants[1].task->end_episode_on_reward);
  EXPECT_TRUE(m.variants[1].task->replace_world_reward);
  EXPECT_EQ(m.variants[2].variant, "untasked");
  EXPECT_FALSE(m.variants[2].task);
  EXPECT_FALSE(resolve_text(valid_manifest).resolved.contains("task")) << "absent without one";
}

TEST(ManifestTask, AnUnknownEventIsNamedWithDidYouMeanInTheSamePassAsOtherErrors) {
  const std::string text = edit(edit(task_manifest, R"("door_close": 0.5)", R"("door_clsoe": 0.5, "gong": 2)"),
                                R"("steps": 100)", R"("steps": 0)");
  EXPECT_EQ(error_of(text),
            "[imrl.manifest.range] manifest.json:5: /steps: 0 is below the minimum 1\n"
            "[imrl.manifest.unknown_key] manifest.json:7: /task/reward_events/door_clsoe: environment "
            "test/bell-world-v1 has no salient event 'door_clsoe'; did you mean 'door_close'?\n"
            "[imrl.manifest.unknown_key] manifest.json:7: /task/reward_events/gong: environment test/bell-world-v1 "
            "has no salient event 'gong'; its events are bell, door_close, door_open, light_on\n"
            "manifest.json: 3 errors");
  EXPECT_EQ(error_of(edit(task_manifest, R"("environment": {"plugin": "test/bell-world-v1"})",
                          R"("environment": {"plugin": "test/bell-world-v1", "params": {"quiet": true}})")),
            "[imrl.manifest.unknown_key] manifest.json:7: /task/reward_events/bell: environment test/bell-world-v1 "
            "has no salient events, so a task cannot reward any\n"
            "[imrl.manifest.unknown_key] manifest.json:7: /task/reward_events/door_close: environment "
            "test/bell-world-v1 has no salient events, so a task cannot reward any\n"
            "manifest.json: 2 errors");
}

TEST(ManifestTask, ItsShapeIsChecked) {
  const auto task_error = [](std::string_view task) {
    return error_of(edit(task_manifest, R"({"reward_events": {"door_close": 0.5, "bell": 1}})", task));
  };
  EXPECT_EQ(task_error(R"({"reward_events": {}})"),
            "[imrl.manifest.type] manifest.json:7: /task/reward_events: expected a non-empty object mapping salient "
            "events of the environment to reward weights, found an empty object");
  EXPECT_EQ(task_error(R"({"reward_events": {"bell": "a lot", "door_close": true}})"),
            "[imrl.manifest.type] manifest.json:7: /task/reward_events/bell: expected a real number, found \"a lot\"\n"
            "[imrl.manifest.type] manifest.json:7: /task/reward_events/door_close: expected a real number, found "
            "true\nmanifest.json: 2 errors");
  EXPECT_EQ(task_error(R"({"end_episode_on_reward": 1, "replace_world_rewrd": true})"),
            "[imrl.manifest.unknown_key] manifest.json:7: /task/replace_world_rewrd: unknown key of task; did you mean "
            "'replace_world_reward'?\n"
            "[imrl.manifest.missing_key] manifest.json:7: /task/reward_events: required key is missing; expected an "
            "object mapping salient events of the environment to reward weights, e.g. {\"door_close\": 1.0}\n"
            "[imrl.manifest.type] manifest.json:7: /task/end_episode_on_reward: expected true or false, found 1\n"
            "manifest.json: 3 errors");
  // The variant's patch over an array makes an object without reward_events: a second error.
  EXPECT_EQ(first_error_of(edit(task_manifest, R"({"reward_events": {"door_close": 0.5, "bell": 1}})", R"(["bell"])")),
            "[imrl.manifest.type] manifest.json:7: /task: expected an object {\"reward_events\": {<event>: <weight>, "
            "...}, \"end_episode_on_reward\": <bool>, \"replace_world_reward\": <bool>}, found an array");
}

TEST(ManifestTask, AVariantsAndASweepsEventsAreCheckedWhereTheyAreWritten) {
  EXPECT_EQ(error_of(edit(task_manifest, R"({"replace_world_reward": true, "end_episode_on_reward": true})",
                          R"({"reward_events": {"light_of": 1}})")),
            "[imrl.manifest.unknown_key] manifest.json:8: /variants/replaced/task/reward_events/light_of: "
            "environment test/bell-world-v1 has no salient event 'light_of'; did you mean 'light_on'?");
  auto doc = json::parse(task_manifest);
  doc.erase("variants");
  doc["sweep"] = {{"/task/reward_events/bell", {0.5, 2}}, {"/task/reward_events/light_on", {1}}};
  bell_worlds_made = 0;
  fake_resolver resolver;
  const auto m = resolve_manifest(doc, source_of(doc.dump(2)), resolver);
  EXPECT_EQ(bell_worlds_made, 1) << "one world per distinct params, for every point";
  ASSERT_EQ(m.variants.size(), 2U);
  using reward = std::pair<std::string, double>;
  EXPECT_EQ(m.variants[0].task->reward_events,
            (std::vector<reward>{{"bell", 0.5}, {"door_close", 0.5}, {"light_on", 1.0}}));
  EXPECT_EQ(m.variants[1].task->reward_events,
            (std::vector<reward>{{"bell", 2.0}, {"door_close", 0.5}, {"light_on", 1.0}}));
  doc["sweep"] = {{"/task/reward_events/bel", {1}}};
  EXPECT_NE(error_of(doc.dump(2))
                .find("/sweep/~1task~1reward_events~1bel/0 (in variant 'bel=1'): environment "
                      "test/bell-world-v1 has no salient event 'bel'; did you mean 'bell'?"),
            std::string::npos)
      << error_of(doc.dump(2));
}

} // namespace

TEST(ManifestErrors, AMisspeltParameterAndAnOutOfRangeValueAreReportedTogether) {
  const std::string text =
      edit(edit(valid_manifest, R"("alpha": 0.2)", R"("alpah": 0.2)"), R"("size": 7)", R"("size": 70)");
  std::string summary;
  const auto errors = errors_of(text, &summary);
  EXPECT_EQ(errors, (std::vector<std::string>{
                        "[imrl.manifest.range] manifest.json:3: /environment/params/size: 70 is outside [2, 50]",
                        "[imrl.manifest.unknown_key] manifest.json:4: /learner/params/alpah: unknown parameter of "
                        "test/q-learning-v1; did you mean 'alpha'?"}));
  EXPECT_EQ(summary, "manifest.json: 2 errors");
}

TEST(ManifestErrors, EveryPartIsCheckedAndABaseErrorIsReportedOnceForAllVariants) {
  // Errors in the top-level keys, a signal, the steps, the evaluation and a variant's patch; the
  // base's bad size would fail both variants too, and is reported once.
  std::string text = edit(valid_manifest, R"("size": 7)", R"("size": 1)");
  text = edit(text, R"("steps": 25000)", R"("steps": 0, "evaluation": {"every": 0, "policy": "greedy"})");
  text = edit(text, R"("weight": 2)", R"("weight": "heavy")");
  text = edit(text, R"("count": 3)", R"("count": 0)");
  text = edit(text, R"({"alpha": 0.5})", R"({"alpha": 5})");
  text = edit(text, R"("name": "gridworld-count")", R"("name": "", "colour": 1)");
  std::string summary;
  const auto errors = errors_of(text, &summary);
  const std::vector<std::string> ids{"unknown_key", "type",  "range",  "range", "type",
                                     "range",       "range", "choice", "range"};
  ASSERT_EQ(errors.size(), ids.size()) << ::testing::PrintToString(errors);
  for (std::size_t i = 0; i < ids.size(); ++i)
    EXPECT_TRUE(errors[i].starts_with("[imrl.manifest." + ids[i] + "]")) << i << ": " << errors[i];
  EXPECT_NE(errors[0].find("/colour"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("/name"), std::string::npos) << errors[1];
  EXPECT_NE(errors[2].find("/seeds/count"), std::string::npos) << errors[2];
  EXPECT_NE(errors[3].find("/environment/params/size"), std::string::npos) << errors[3];
  EXPECT_NE(errors[4].find("/motivation/0/weight"), std::string::npos) << errors[4];
  EXPECT_NE(errors[5].find("/steps"), std::string::npos) << errors[5];
  EXPECT_NE(errors[6].find("/evaluation/every"), std::string::npos) << errors[6];
  EXPECT_NE(errors[7].find("/evaluation/policy"), std::string::npos) << errors[7];
  EXPECT_NE(errors[8].find("/variants/fast/learner/params/alpha"), std::string::npos) << errors[8];
  for (const auto& e : errors)
    EXPECT_EQ(e.find("(in variant"), std::string::npos) << e;
  EXPECT_EQ(summary, "manifest.json: 9 errors");
}

TEST(ManifestErrors, StopsAfterTwentyErrorsSayingSo) {
  json doc = json::parse(valid_manifest);
  for (int i = 0; i < 30; ++i)
    doc["learner"]["params"][std::string("unknown_") + (i < 10 ? "0" : "") + std::to_string(i)] = i;
  std::string summary;
  const auto errors = errors_of(doc.dump(2), &summary);
  ASSERT_EQ(errors.size(), 20U);
  EXPECT_NE(errors.front().find("/learner/params/unknown_00"), std::string::npos) << errors.front();
  EXPECT_NE(errors.back().find("/learner/params/unknown_19"), std::string::npos) << errors.back();
  EXPECT_EQ(summary, "manifest.json: stopped after the first 20 errors; fix these and check again for the rest");
}

TEST(ManifestErrors, OneErrorIsReportedAsBefore) {
  const std::string text = edit(valid_manifest, R"("size": 7)", R"("size": 70)");
  EXPECT_EQ(error_of(text), "[imrl.manifest.range] manifest.json:3: /environment/params/size: 70 is outside [2, 50]");
}

// --- the name ---------------------------------------------------------------------------------

TEST(ManifestName, IsANameNotAPath) {
  for (const std::string name : {"../../etc", "a/b", "a\\\\b", "..", "x..y", ".hidden"}) {
    const std::string error = error_of(edit(valid_manifest, R"("gridworld-count")", "\"" + name + "\""));
    EXPECT_TRUE(error.starts_with("[imrl.manifest.name] manifest.json:2: /name: ")) << name << ": " << error;
    EXPECT_NE(error.find("choose the run directory with \"output\" (or --out) instead"), std::string::npos) << error;
  }
  const std::string control = error_of(edit(valid_manifest, R"("gridworld-count")", R"("grid\u0007world")"));
  EXPECT_NE(control.find("contains a control character"), std::string::npos) << control;
  EXPECT_NE(error_of(edit(valid_manifest, R"("gridworld-count")", R"("../../etc")")).find("contains a path separator"),
            std::string::npos);
  EXPECT_NE(error_of(edit(valid_manifest, R"("gridworld-count")", R"(".hidden")")).find("contains a leading dot"),
            std::string::npos);
  // The output key stays free, and names such as these are fine.
  const auto m = resolve_text(edit(valid_manifest, R"("name": "gridworld-count")",
                                   R"json("name": "grid.world_v-2 (draft)", "output": "../elsewhere/x")json"));
  EXPECT_EQ(m.name, "grid.world_v-2 (draft)");
  EXPECT_EQ(m.output, (fs::current_path().parent_path() / "elsewhere" / "x").lexically_normal());
}

TEST(ManifestName, RefusesInvisibleAndReorderingCharactersAndShowsThemEscaped) {
  // C1 controls, and the bidirectional embeddings, overrides and isolates, at both ends of their
  // ranges; each is shown as its escape, so the message itself can neither hide nor reorder text.
  for (const auto& [written, shown] : std::vector<std::pair<std::string, std::string>>{{"\u0080", "\\u0080"},
                                                                                      {"\u009f", "\\u009f"},
                                                                                      {"\u202a", "\\u202a"},
                                                                                      {"\u202e", "\\u202e"},
                                                                                      {"\u2066", "\\u2066"},
                                                                                      {"\u2069", "\\u2069"}}) {
    EXPECT_EQ(error_of(edit(valid_manifest, R"("gridworld-count")", "\"grid" + written + "world\"")),
              "[imrl.manifest.name] manifest.json:2: /name: \"grid" + shown +
                  "world\" contains a Unicode control or bidirectional formatting character: the name names the "
                  "default run directory runs/<name>, so it may hold no path separator, '..', leading dot or control "
                  "character; choose the run directory with \"output\" (or --out) instead");
  }
  EXPECT_EQ(error_of(edit(valid_manifest, R"("gridworld-count")", R"("grid\u007fworld")")),
            "[imrl.manifest.name] manifest.json:2: /name: \"grid\\u007fworld\" contains a control character: the "
            "name names the default run directory runs/<name>, so it may hold no path separator, '..', leading dot "
            "or control character; choose the run directory with \"output\" (or --out) instead");
  // Letters beside them in the same blocks are names like any other.
  EXPECT_EQ(resolve_text(edit(valid_manifest, R"("gridworld-count")", "\"gr\u00e9-\u2070\"")).name, "gr\u00e9-\u2070");
}

TEST(ManifestName, ANameLongerThanAFolderNameMayBeIsRefused) {
  EXPECT_EQ(resolve_text(edit(valid_manifest, R"("gridworld-count")", "\"" + std::string(255, 'n') + "\"")).name,
            std::string(255, 'n'));
  EXPECT_EQ(error_of(edit(valid_manifest, R"("gridworld-count")", "\"" + std::string(256, 'n') + "\"")),
            "[imrl.manifest.name] manifest.json:2: /name: the name \"nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn...\" is 256 "
            "bytes long, but it names a folder, and a folder's name has at most 255 bytes; choose a shorter one");
}

// --- object parameters and paths beside the manifest ----------------------------------------------

std::string with_scripted_signal(std::string_view params) {
  return edit(valid_manifest, R"({"plugin": "test/count-v1", "params": {"beta": 0.5}, "weight": 2})",
              R"({"plugin": "test/scripted-v1", "params": )" + std::string(params) + "}");
}

TEST(ManifestResolve, AnObjectParameterTakesAnObjectAndDefaultsToItsDefault) {
  const auto m = resolve_text(with_scripted_signal(R"({"args": {"scale": 0.25, "names": ["a"]}})"));
  EXPECT_EQ(m.variants.front().motivation.front().params["args"], json::parse(R"({"scale": 0.25, "names": ["a"]})"));
  EXPECT_EQ(resolve_text(with_scripted_signal("{}")).variants.front().motivation.front().params["args"],
            json::object());
  EXPECT_EQ(error_of(with_scripted_signal(R"({"args": [1]})")),
            "[imrl.manifest.type] manifest.json:5: /motivation/0/params/args: expected an object, found an array");
}

TEST(ManifestResolve, APathParameterNamingAFileBesideTheManifestBecomesAbsolute) {
  fs::create_directories(manifest_dir / "signals");
  { std::ofstream(manifest_dir / "signals" / "mine.py") << "class Mine: pass\n"; }
  const auto module_of = [](std::string_view value) {
    return resolve_text(with_scripted_signal(R"({"module": ")" + std::string(value) + R"("})"))
        .variants.front()
        .motivation.front()
        .params["module"]
        .get<std::string>();
  };
  EXPECT_EQ(module_of("signals/mine.py"), (manifest_dir / "signals" / "mine.py").string());
  EXPECT_EQ(module_of("./signals/../signals/mine.py"), (manifest_dir / "signals" / "mine.py").string());
  // What is not a file beside the manifest (a module name, a file elsewhere) passes as written.
  EXPECT_EQ(module_of("my_package.signals"), "my_package.signals");
  EXPECT_EQ(module_of("/nowhere/mine.py"), "/nowhere/mine.py");
  EXPECT_EQ(module_of(""), "");
  fs::remove_all(manifest_dir / "signals");
}
