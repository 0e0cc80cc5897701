#include <imrl/runtime/runner.hpp>

#include <count_novelty.hpp>
#include <gridworld.hpp>
#include <q_learning.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

namespace {

using namespace imrl;
using namespace imrl::runtime;

nlohmann::json defaults_of(const plugin_descriptor& d) {
  nlohmann::json params = nlohmann::json::object();
  for (const param_spec& p : d.params) params[p.name] = nlohmann::json::parse(p.default_json);
  return params;
}

component component_of(const plugin_descriptor& d, double weight = 1.0) {
  component c;
  c.plugin = d.id;
  c.params = defaults_of(d);
  c.weight = weight;
  c.library = loaded_plugin::from_descriptor(d);
  return c;
}

experiment gridworld_experiment(bool with_novelty, bool evaluate) {
  experiment e;
  e.variant = "base";
  e.environment = component_of(gridworld::descriptor());
  e.learner = component_of(q_learning::descriptor());
  if (with_novelty) e.motivation.push_back(component_of(count_novelty::descriptor(), 0.5));
  e.steps = 4000;
  e.evaluation.enabled = evaluate;
  e.evaluation.every = 100;
  e.evaluation.horizon = 30;
  return e;
}

bool same_training(const run_result& a, const run_result& b) {
  if (a.episodes.size() != b.episodes.size() || a.intrinsic.size() != b.intrinsic.size()) return false;
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    const episode_row &x = a.episodes[i], &y = b.episodes[i];
    if (x.start_step != y.start_step || x.steps != y.steps || x.return_ext != y.return_ext || x.return_int != y.return_int)
      return false;
  }
  for (std::size_t i = 0; i < a.intrinsic.size(); ++i) {
    const intrinsic_row &x = a.intrinsic[i], &y = b.intrinsic[i];
    if (x.step != y.step || x.event != y.event || x.reward != y.reward) return false;
  }
  return true;
}

TEST(Runner, EvaluationOnOrOffLeavesTrainingBitIdentical) {
  const run_result with = run_one(gridworld_experiment(true, true), 3, 1);
  const run_result without = run_one(gridworld_experiment(true, false), 3, 1);
  ASSERT_TRUE(with.ok) << with.error;
  ASSERT_TRUE(without.ok) << without.error;
  EXPECT_EQ(with.evaluation.size(), 40U * 2U) << "40 evaluations x 2 events";
  EXPECT_TRUE(without.evaluation.empty());
  ASSERT_GT(with.episodes.size(), 10U);
  EXPECT_TRUE(same_training(with, without));
}

TEST(Runner, SeedsChangeTheTrajectoryAndRepeatsDoNot) {
  const run_result a = run_one(gridworld_experiment(true, true), 3, 1);
  const run_result again = run_one(gridworld_experiment(true, true), 3, 1);
  const run_result other = run_one(gridworld_experiment(true, true), 3, 2);
  EXPECT_TRUE(same_training(a, again));
  EXPECT_FALSE(same_training(a, other));
  EXPECT_NE(run_seed(3, 1), run_seed(3, 2));
  EXPECT_NE(run_seed(3, 1), run_seed(4, 1));
}

TEST(Runner, RecordsEpisodesAndTheWeightedIntrinsicRewardOfEachEventOccurrence) {
  const run_result r = run_one(gridworld_experiment(true, false), 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.event_names, (std::vector<std::string>{"goal", "switch"}));
  std::int64_t steps = 0;
  for (const episode_row& e : r.episodes) {
    EXPECT_EQ(e.start_step, steps);
    steps += e.steps;
    EXPECT_GT(e.return_int, 0.0) << "count novelty rewards every step";
  }
  EXPECT_EQ(steps, 4000);
  ASSERT_FALSE(r.intrinsic.empty());
  for (const intrinsic_row& x : r.intrinsic) {
    EXPECT_GT(x.reward, 0.0);
    EXPECT_LE(x.reward, 0.5 * 0.1) << "weight 0.5 times beta / sqrt(N) <= beta";
  }
}

// A world that misbehaves at a chosen step, to check how the runner reports plugin failures.
class faulty_world final : public environment {
public:
  explicit faulty_world(std::string mode) : mode_(std::move(mode)) {
    spec_.state_count = 2;
    spec_.action_count = 2;
    spec_.action_names = {"a", "b"};
    spec_.events = {"ping"};
  }
  const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t>) override { return {0, {}}; }
  step_result step(action_id) override {
    if (++t_ == 42) {
      if (mode_ == "throw") throw std::runtime_error("the world ended");
      if (mode_ == "nan") return {{1, {}}, std::nan(""), {}, false, false};
    }
    return {{1, {}}, 0.0, {}, false, false};
  }

private:
  std::string mode_;
  environment_spec spec_;
  int t_ = 0;
};

const plugin_descriptor& faulty_descriptor() {
  static const param_spec params[] = {{"mode", param_type::string, "\"throw\"", -unbounded, unbounded, "throw|nan", "",
                                       "how to fail at step 42"}};
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "test/faulty-v1";
    p.version = "1.0.0";
    p.summary = "fails at step 42";
    p.params = params;
    p.make_environment = [](const nlohmann::json& j) -> std::unique_ptr<environment> {
      return std::make_unique<faulty_world>(j.at("mode").get<std::string>());
    };
    return p;
  }();
  return d;
}

experiment faulty_experiment(const char* mode) {
  experiment e = gridworld_experiment(false, false);
  e.environment = component_of(faulty_descriptor());
  e.environment.params["mode"] = mode;
  return e;
}

TEST(Runner, AnExceptionFromAPluginFailsTheRunNamingPluginCallAndStep) {
  const run_result r = run_one(faulty_experiment("throw"), 0, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "[imrl.plugin.exception] plugin test/faulty-v1 threw from step() at step 41: the world ended");
  EXPECT_EQ(r.steps_done, 41);
}

TEST(Runner, ANonFiniteRewardFailsTheRun) {
  const run_result r = run_one(faulty_experiment("nan"), 0, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("test/faulty-v1"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("non-finite reward"), std::string::npos) << r.error;
}

// A world whose one feature, "phase", is the number of steps taken mod 3, and whose "half" feature
// is a real: occupancy counts are then known in advance.
class clock_world final : public environment {
public:
  clock_world() {
    spec_.state_count = 3;
    spec_.action_count = 1;
    spec_.action_names = {"tick"};
    spec_.features = {{"half", 0.0, 1.0}, {"phase", 0.0, 2.0}};
  }
  const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t>) override { return view(); }
  step_result step(action_id) override {
    ++t_;
    return {view(), 0.0, {}, false, false};
  }

private:
  observation view() {
    features_ = {0.5, static_cast<double>(t_ % 3)};
    return {static_cast<state_id>(t_ % 3), features_};
  }
  environment_spec spec_;
  std::vector<double> features_;
  int t_ = 0;
};

const plugin_descriptor& clock_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "test/clock-v1";
    p.version = "1.0.0";
    p.summary = "counts its steps mod 3";
    p.make_environment = [](const nlohmann::json&) -> std::unique_ptr<environment> {
      return std::make_unique<clock_world>();
    };
    return p;
  }();
  return d;
}

experiment clock_experiment(std::vector<std::string> features) {
  experiment e = gridworld_experiment(false, false);
  e.environment = component_of(clock_descriptor());
  e.steps = 11;
  e.occupancy.features = std::move(features);
  e.occupancy.from = 0.5;
  return e;
}

TEST(Runner, CountsTheLateStepsAtEachValueOfARecordedFeature) {
  // Steps 5..10 (from floor(0.5 * 11) = 5) end at phases 0, 1, 2, 0, 1, 2.
  const run_result r = run_one(clock_experiment({"phase"}), 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.occupancy.size(), 3U);
  for (std::int64_t value = 0; value < 3; ++value) {
    const occupancy_row& row = r.occupancy[static_cast<std::size_t>(value)];
    EXPECT_EQ(row.feature, 0U);
    EXPECT_EQ(row.value, value);
    EXPECT_EQ(row.steps, 2);
  }
  EXPECT_TRUE(run_one(clock_experiment({}), 0, 0).occupancy.empty());
}

TEST(Runner, AnOccupancyFeatureTheWorldLacksOrCannotCountFailsTheRunSayingWhy) {
  const run_result missing = run_one(clock_experiment({"station"}), 0, 0);
  EXPECT_FALSE(missing.ok);
  EXPECT_EQ(missing.error, "[imrl.run.occupancy] occupancy feature 'station' is not a feature of test/clock-v1; its "
                           "features are half, phase");
  const run_result real = run_one(clock_experiment({"half"}), 0, 0);
  EXPECT_FALSE(real.ok);
  EXPECT_EQ(real.error, "[imrl.plugin.exception] plugin test/clock-v1 threw from step() at step 5: returned "
                        "feature 0 = 0.5, which is not an integer inside its declared bounds");
}

// A layer that learns: it numbers the world's states in the order it first encodes them, yields
// that number as the state id and as the one active sparse feature, and the count of states known
// so far as a dense feature. Frozen, an unknown state gets the number encode() would give it,
// without keeping it. `mode` breaks its output on purpose.
class first_visit_layer final : public representation {
public:
  first_visit_layer(const environment_spec& world, std::string mode)
      : mode_(std::move(mode)), ids_(static_cast<std::size_t>(world.state_count), -1) {
    spec_.state_count = world.state_count;
    spec_.features = {{"known", 0.0, static_cast<double>(world.state_count)}};
    spec_.sparse_features = static_cast<feature_index>(world.state_count);
  }
  const encoding_spec& spec() const noexcept override { return spec_; }
  observation encode(const observation& world_obs) override {
    state_id& id = ids_[static_cast<std::size_t>(world_obs.state)];
    if (id < 0) id = known_++;
    return view(id);
  }
  observation encode_frozen(const observation& world_obs) const override {
    const state_id id = ids_[static_cast<std::size_t>(world_obs.state)];
    return view(id < 0 ? known_ : id);
  }
  void reset() override {
    std::fill(ids_.begin(), ids_.end(), -1);
    known_ = 0;
  }

private:
  observation view(state_id id) const {
    known_feature_[0] = static_cast<double>(known_);
    active_[0] = static_cast<feature_index>(id);
    active_[1] = static_cast<feature_index>(id) + 1;
    if (mode_ == "outside" && known_ == 5) return {spec_.state_count, known_feature_, {active_.data(), 1}};
    if (mode_ == "unordered" && known_ == 5) {
      active_[1] = active_[0];
      return {id, known_feature_, active_};
    }
    return {id, known_feature_, {active_.data(), 1}};
  }

  std::string mode_;
  encoding_spec spec_;
  std::vector<state_id> ids_;
  state_id known_ = 0;
  mutable std::array<double, 1> known_feature_{};
  mutable std::array<feature_index, 2> active_{};
};

const plugin_descriptor& first_visit_descriptor() {
  static const param_spec params[] = {{"mode", param_type::string, "\"ok\"", -unbounded, unbounded,
                                       "ok|outside|unordered", "", "how to break the output"}};
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::representation;
    p.id = "test/first-visit-v1";
    p.version = "1.0.0";
    p.summary = "numbers states in the order first seen";
    p.params = params;
    p.reads = observation_parts::state_ids;
    p.yields = observation_parts::state_ids | observation_parts::dense_features | observation_parts::sparse_features;
    p.make_representation = [](const nlohmann::json& j,
                               const representation_context& ctx) -> std::unique_ptr<representation> {
      return std::make_unique<first_visit_layer>(ctx.env, j.at("mode").get<std::string>());
    };
    return p;
  }();
  return d;
}

// A signal that keeps what it is given, to compare the layer's view with the world's.
struct seen_by_signal {
  environment_spec env, world; // copies: the run's own end with it
  std::vector<state_id> states, world_states;
  std::vector<std::vector<feature_index>> active;
  std::vector<std::vector<double>> features, world_features;
};
seen_by_signal& recorded() {
  static seen_by_signal r;
  return r;
}

class recording_signal final : public motivation {
public:
  double reward(const transition& t) override {
    seen_by_signal& r = recorded();
    r.states.push_back(t.next_obs.state);
    r.world_states.push_back(t.world_next_obs.state);
    r.active.emplace_back(t.next_obs.active.begin(), t.next_obs.active.end());
    r.features.emplace_back(t.next_obs.features.begin(), t.next_obs.features.end());
    r.world_features.emplace_back(t.world_next_obs.features.begin(), t.world_next_obs.features.end());
    return 0.0;
  }
  void reset() override {}
};

const plugin_descriptor& recording_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "test/recording-v1";
    p.version = "1.0.0";
    p.summary = "records what it is given";
    p.reads = observation_parts::state_ids | observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json&, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      recorded() = seen_by_signal{};
      recorded().env = ctx.env;
      if (ctx.world != nullptr) recorded().world = *ctx.world;
      return std::make_unique<recording_signal>();
    };
    return p;
  }();
  return d;
}

experiment layered_experiment(bool evaluate, const char* mode = "ok") {
  experiment e = gridworld_experiment(true, evaluate);
  e.representation = component_of(first_visit_descriptor());
  e.representation->params["mode"] = mode;
  return e;
}

TEST(Runner, EvaluationOnOrOffLeavesTrainingBitIdenticalWithALayerThatLearns) {
  const run_result with = run_one(layered_experiment(true), 3, 1);
  const run_result without = run_one(layered_experiment(false), 3, 1);
  ASSERT_TRUE(with.ok) << with.error;
  ASSERT_TRUE(without.ok) << without.error;
  EXPECT_EQ(with.evaluation.size(), 40U * 2U);
  ASSERT_GT(with.episodes.size(), 10U);
  EXPECT_TRUE(same_training(with, without));
}

TEST(Runner, TheLearnerAndTheSignalsReadTheLayerAndTheSignalsAlsoTheWorld) {
  experiment e = layered_experiment(false);
  e.steps = 50;
  e.motivation = {component_of(recording_descriptor())};
  const run_result r = run_one(e, 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  const seen_by_signal& seen = recorded();
  // The signal's spec is the layer's encoding with the world's actions and events.
  EXPECT_EQ(seen.env.state_count, seen.world.state_count);
  EXPECT_EQ(seen.env.sparse_features, static_cast<feature_index>(seen.world.state_count));
  ASSERT_EQ(seen.env.features.size(), 1U);
  EXPECT_EQ(seen.env.features[0].name, "known");
  EXPECT_EQ(seen.env.action_names, seen.world.action_names);
  EXPECT_EQ(seen.env.events, seen.world.events);
  ASSERT_EQ(seen.world.features.size(), 2U);
  EXPECT_EQ(seen.world.sparse_features, 0U);

  ASSERT_EQ(seen.states.size(), 50U);
  std::map<state_id, state_id> numbering{{0, 0}}; // the first reset is the grid's state 0
  for (std::size_t t = 0; t < seen.states.size(); ++t) {
    const state_id world = seen.world_states[t];
    ASSERT_EQ(seen.world_features[t].size(), 2U);
    EXPECT_EQ(world, static_cast<state_id>(seen.world_features[t][1] * 5 + seen.world_features[t][0]))
        << "the world's own observation, y * size + x";
    const auto known = numbering.emplace(world, static_cast<state_id>(numbering.size())).first->second;
    EXPECT_EQ(seen.states[t], known) << "at step " << t;
    EXPECT_EQ(seen.active[t], std::vector<feature_index>{static_cast<feature_index>(known)});
    EXPECT_EQ(seen.features[t], std::vector<double>{static_cast<double>(numbering.size())});
  }
}

TEST(Runner, ALayerOutputOutsideItsSpecFailsTheRunSayingWhat) {
  const run_result outside = run_one(layered_experiment(false, "outside"), 0, 0);
  EXPECT_FALSE(outside.ok);
  EXPECT_NE(outside.error.find("plugin test/first-visit-v1 threw from encode()"), std::string::npos) << outside.error;
  EXPECT_NE(outside.error.find("returned state 25, outside [0, 25)"), std::string::npos) << outside.error;
  const run_result unordered = run_one(layered_experiment(false, "unordered"), 0, 0);
  EXPECT_FALSE(unordered.ok);
  EXPECT_NE(unordered.error.find("returned active indices out of order"), std::string::npos) << unordered.error;
}

TEST(Runner, AWorldWhoseSpecContradictsItsYieldsFailsTheRun) {
  static const plugin_descriptor contradicting = [] {
    plugin_descriptor p = clock_descriptor();
    p.id = "test/clock-sparse-v1";
    p.yields = observation_parts::dense_features | observation_parts::sparse_features;
    return p;
  }();
  experiment e = clock_experiment({});
  e.environment = component_of(contradicting);
  const run_result r = run_one(e, 0, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "[imrl.plugin.exception] plugin test/clock-sparse-v1 threw from spec(): declares 3 states, but "
                     "its descriptor says it yields no state ids (state_count must be 0)");
}

// A learner that always takes action 0 and reports `report`, whatever it is.
class reporting_learner final : public learner {
public:
  explicit reporting_learner(nlohmann::json report) : report_(std::move(report)) {}
  void begin_episode(const observation&) override {}
  action_id act(const observation&) override { return 0; }
  void observe(const transition&) override {}
  std::unique_ptr<policy> make_policy(const policy_request&) const override { return nullptr; }
  nlohmann::json report() const override { return report_; }

private:
  nlohmann::json report_;
};

const param_spec reporting_params[] = {{"report", param_type::array, "[]"}};

const plugin_descriptor& reporting_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::learner;
    p.id = "test/reporting-v1";
    p.version = "1.0.0";
    p.summary = "reports params.report[0]";
    p.params = reporting_params;
    p.make_learner = [](const nlohmann::json& params, const learner_context&) -> std::unique_ptr<learner> {
      return std::make_unique<reporting_learner>(params.at("report").empty() ? nlohmann::json::object()
                                                                             : params.at("report")[0]);
    };
    return p;
  }();
  return d;
}

experiment reporting_experiment(const nlohmann::json& report) {
  experiment e = clock_experiment({});
  e.learner = component_of(reporting_descriptor());
  e.learner.params["report"] = nlohmann::json::array({report});
  return e;
}

TEST(Runner, RecordsTheLearnersReportAfterEveryEvaluationAndAtTheEnd) {
  experiment e = gridworld_experiment(false, true);
  e.evaluation.every = 300; // 13 evaluations in 4,000 steps, the last at 3,900
  const run_result r = run_one(e, 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.reports.size(), 14U);
  for (std::size_t i = 0; i < 13; ++i)
    EXPECT_EQ(r.reports[i].step, 300 * static_cast<std::int64_t>(i + 1));
  EXPECT_EQ(r.reports.back().step, 4000);
  // The scalars come first, as one row; this learner reports states_visited only.
  const auto visited = [](const learner_report& x) {
    EXPECT_EQ(x.tables.at(0).columns, std::vector<std::string>{"states_visited"});
    return std::stoll(x.tables.at(0).rows.at(0));
  };
  EXPECT_LE(visited(r.reports.front()), visited(r.reports.back()));
  EXPECT_GT(visited(r.reports.back()), 1);
  // An evaluation on the last step gives the report at the end, once.
  e.evaluation.every = 100;
  EXPECT_EQ(run_one(e, 0, 0).reports.size(), 40U);
  // Without evaluation: the end only.
  const run_result unevaluated = run_one(gridworld_experiment(false, false), 0, 0);
  ASSERT_EQ(unevaluated.reports.size(), 1U);
  EXPECT_EQ(unevaluated.reports[0].step, 4000);
  EXPECT_TRUE(unevaluated.reports[0].tables == r.reports.back().tables);
}

TEST(Runner, AnEmptyReportIsNotRecordedAndOneThatIsNotTablesFailsTheRun) {
  const run_result empty = run_one(reporting_experiment(nlohmann::json::object()), 0, 0);
  ASSERT_TRUE(empty.ok) << empty.error;
  EXPECT_TRUE(empty.reports.empty());
  const run_result fine =
      run_one(reporting_experiment({{"count", 2}, {"rows", {{{"name", "a"}, {"x", 1.5}, {"y", nullptr}}}}}), 0, 0);
  ASSERT_TRUE(fine.ok) << fine.error;
  ASSERT_EQ(fine.reports.size(), 1U);
  EXPECT_EQ(fine.reports[0].step, 11);
  const auto failure = [](const nlohmann::json& report) { return run_one(reporting_experiment(report), 0, 0).error; };
  EXPECT_EQ(failure({{"rows", {{{"x", {1, 2}}}}}}),
            "[imrl.plugin.exception] plugin test/reporting-v1 threw from report() at step 11: returned a report the "
            "host cannot write: table 'rows': column 'x' holds array; a cell is a number, a string, a boolean or null");
  EXPECT_NE(failure({{"nested", {{"a", 1}}}}).find("member 'nested' is an object"), std::string::npos);
  EXPECT_NE(failure({{"rows", {1, 2}}}).find("table 'rows' holds number"), std::string::npos);
  EXPECT_NE(failure({{"step", 3}}).find("member 'step' is a column the host writes itself"), std::string::npos);
  EXPECT_NE(failure({{"a-b", 3}}).find("member 'a-b' is not a name"), std::string::npos);
  EXPECT_NE(failure(nlohmann::json::array()).find("a report must be a JSON object, not array"), std::string::npos);
}

TEST(Runner, SweepOrdersResultsByVariantThenSeedWhateverTheJobs) {
  manifest m;
  m.root_seed = 5;
  m.seeds = {0, 1, 2};
  m.variants = {gridworld_experiment(true, true), gridworld_experiment(false, true)};
  m.variants[1].variant = "plain";
  for (unsigned jobs : {1U, 2U}) {
    std::size_t calls = 0;
    sweep_options o;
    o.jobs = jobs;
    o.on_run_done = [&](const run_result&, std::size_t done, std::size_t total) {
      EXPECT_EQ(done, ++calls);
      EXPECT_EQ(total, 6U);
    };
    const auto results = run_sweep(m, o);
    ASSERT_EQ(results.size(), 6U);
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_EQ(results[i].variant_index, i / 3);
      EXPECT_EQ(results[i].seed, i % 3);
      EXPECT_TRUE(same_training(results[i], run_one(m.variants[i / 3], 5, i % 3)));
    }
  }
}

// --- tasks ------------------------------------------------------------------------------------

// A world of episodes of six steps, whatever the action: each step pays 0.25, and step k of the
// episode (from 1) reports ping when k is even, bell when k is a multiple of 3 and pong at k = 5.
class chime_world final : public environment {
public:
  chime_world() {
    spec_.state_count = 7;
    spec_.action_count = 2;
    spec_.action_names = {"a", "b"};
    spec_.events = {"ping", "bell", "pong"};
  }
  const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t>) override {
    k_ = 0;
    return {0, {}};
  }
  step_result step(action_id) override {
    ++k_;
    event_set events;
    if (k_ % 2 == 0) events.insert(0);
    if (k_ % 3 == 0) events.insert(1);
    if (k_ == 5) events.insert(2);
    return {{k_, {}}, 0.25, events, false, k_ == 6};
  }

private:
  environment_spec spec_;
  state_id k_ = 0;
};

const plugin_descriptor& chime_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "test/chime-v1";
    p.version = "1.0.0";
    p.summary = "rings on a fixed schedule";
    p.make_environment = [](const nlohmann::json&) -> std::unique_ptr<environment> {
      return std::make_unique<chime_world>();
    };
    return p;
  }();
  return d;
}

// A signal that keeps each transition's extrinsic reward and end, and gives nothing.
struct seen_reward {
  double reward_ext;
  bool terminated;
  bool truncated;
  bool operator==(const seen_reward&) const = default;
};
std::vector<seen_reward>& seen_rewards() {
  static std::vector<seen_reward> seen;
  return seen;
}

class reward_recorder final : public motivation {
public:
  double reward(const transition& t) override {
    seen_rewards().push_back({t.reward_ext, t.terminated, t.truncated});
    return 0.0;
  }
  void reset() override {}
};

const plugin_descriptor& reward_recorder_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "test/reward-recorder-v1";
    p.version = "1.0.0";
    p.summary = "records the extrinsic reward it is given";
    p.make_motivation = [](const nlohmann::json&, const motivation_context&) -> std::unique_ptr<motivation> {
      seen_rewards().clear();
      return std::make_unique<reward_recorder>();
    };
    return p;
  }();
  return d;
}

experiment chime_experiment(std::optional<task_settings> task) {
  experiment e = gridworld_experiment(false, true);
  e.environment = component_of(chime_descriptor());
  e.motivation = {component_of(reward_recorder_descriptor())};
  e.steps = 12;
  e.evaluation.every = 12;
  e.evaluation.horizon = 10;
  e.task = std::move(task);
  return e;
}

std::vector<double> rewards_seen() {
  std::vector<double> rewards;
  for (const seen_reward& s : seen_rewards())
    rewards.push_back(s.reward_ext);
  return rewards;
}

std::vector<double> returns_of(const run_result& r) {
  std::vector<double> returns;
  for (const episode_row& e : r.episodes)
    returns.push_back(e.return_ext);
  return returns;
}

TEST(RunnerTask, WithoutATaskTheWorldsRewardIsTheExtrinsicReward) {
  const run_result r = run_one(chime_experiment(std::nullopt), 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(rewards_seen(), std::vector<double>(12, 0.25));
  EXPECT_EQ(returns_of(r), (std::vector<double>{1.5, 1.5}));
}

TEST(RunnerTask, AddsTheWeightsOfTheNamedEventsOfEachStepToTheWorldsReward) {
  // ping 0.5 and bell 1; pong is not named and earns nothing.
  const run_result r = run_one(chime_experiment(task_settings{{{"bell", 1.0}, {"ping", 0.5}}, false, false}), 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  // k:             1     2 ping 3 bell 4 ping 5 pong 6 ping+bell
  const std::vector<double> episode{0.25, 0.75, 1.25, 0.75, 0.25, 1.75};
  std::vector<double> both = episode;
  both.insert(both.end(), episode.begin(), episode.end());
  EXPECT_EQ(rewards_seen(), both) << "the signals (and the learner, given the same transition) read the task's";
  EXPECT_EQ(returns_of(r), (std::vector<double>{5.0, 5.0})) << "episodes.csv's return is the task's";
  ASSERT_EQ(r.episodes.size(), 2U);
  EXPECT_EQ(r.episodes[1].start_step, 6) << "the world's own episode ends stay";
  EXPECT_TRUE(
      std::none_of(seen_rewards().begin(), seen_rewards().end(), [](const seen_reward& s) { return s.terminated; }));
}

TEST(RunnerTask, ReplacesTheWorldsRewardWhenAsked) {
  const run_result r = run_one(chime_experiment(task_settings{{{"bell", 1.0}, {"ping", 0.5}}, false, true}), 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  const std::vector<double> episode{0.0, 0.5, 1.0, 0.5, 0.0, 1.5};
  std::vector<double> both = episode;
  both.insert(both.end(), episode.begin(), episode.end());
  EXPECT_EQ(rewards_seen(), both);
  EXPECT_EQ(returns_of(r), (std::vector<double>{3.5, 3.5}));
}

TEST(RunnerTask, EndsTheEpisodeOnAStepThatEarnsATaskRewardInTrainingAndEvaluation) {
  const run_result r = run_one(chime_experiment(task_settings{{{"bell", 2.0}}, true, false}), 0, 0);
  ASSERT_TRUE(r.ok) << r.error;
  // Each episode ends at its first bell (k = 3), terminated; the world is reset and counts anew.
  const std::vector<seen_reward> episode{{0.25, false, false}, {0.25, false, false}, {2.25, true, false}};
  std::vector<seen_reward> expected;
  for (int i = 0; i < 4; ++i)
    expected.insert(expected.end(), episode.begin(), episode.end());
  EXPECT_EQ(seen_rewards(), expected);
  ASSERT_EQ(r.episodes.size(), 4U);
  for (std::size_t i = 0; i < r.episodes.size(); ++i) {
    EXPECT_EQ(r.episodes[i].start_step, static_cast<std::int64_t>(3 * i));
    EXPECT_EQ(r.episodes[i].steps, 3);
    EXPECT_EQ(r.episodes[i].return_ext, 2.75);
  }
  // Evaluation's episode ends at the bell too: pong (at k = 5) is never reached, ping is at k = 2.
  ASSERT_EQ(r.evaluation.size(), 3U);
  EXPECT_EQ(r.evaluation[0].steps, 2);
  EXPECT_TRUE(r.evaluation[0].achieved);
  EXPECT_EQ(r.evaluation[1].steps, 3);
  EXPECT_TRUE(r.evaluation[1].achieved);
  EXPECT_FALSE(r.evaluation[2].achieved) << "pong";

  const run_result plain = run_one(chime_experiment(std::nullopt), 0, 0);
  ASSERT_TRUE(plain.ok) << plain.error;
  ASSERT_EQ(plain.evaluation.size(), 3U);
  EXPECT_EQ(plain.evaluation[2].steps, 5) << "without the task, the evaluation episode reaches pong";
  EXPECT_TRUE(plain.evaluation[2].achieved);
}

TEST(RunnerTask, AnEventTheWorldNoLongerDeclaresFailsTheRun) {
  const run_result r = run_one(chime_experiment(task_settings{{{"gong", 1.0}}, false, false}), 0, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "[imrl.plugin.exception] plugin test/chime-v1 threw from spec(): declares no salient event "
                     "'gong', which it declared when the manifest was resolved");
}

} // namespace
