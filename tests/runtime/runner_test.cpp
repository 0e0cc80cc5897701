#include <imrl/runtime/runner.hpp>

#include <count_novelty.hpp>
#include <gridworld.hpp>
#include <q_learning.hpp>

#include <gtest/gtest.h>

#include <cmath>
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
  const auto visited = [](const learner_report& x) { return nlohmann::json::parse(x.json).at("states_visited"); };
  EXPECT_LE(visited(r.reports.front()), visited(r.reports.back()));
  EXPECT_GT(visited(r.reports.back()), 1);
  // An evaluation on the last step gives the report at the end, once.
  e.evaluation.every = 100;
  EXPECT_EQ(run_one(e, 0, 0).reports.size(), 40U);
  // Without evaluation: the end only.
  const run_result unevaluated = run_one(gridworld_experiment(false, false), 0, 0);
  ASSERT_EQ(unevaluated.reports.size(), 1U);
  EXPECT_EQ(unevaluated.reports[0].step, 4000);
  EXPECT_EQ(unevaluated.reports[0].json, r.reports.back().json);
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

} // namespace
