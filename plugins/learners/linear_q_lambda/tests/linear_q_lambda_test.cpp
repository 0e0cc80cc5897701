#include "linear_q_lambda.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using imrl::feature_index;
using imrl::linear_q_lambda::linear_q_lambda_learner;

nlohmann::json params_with(const nlohmann::json& patch = nlohmann::json::object()) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : imrl::linear_q_lambda::descriptor().params)
    params[p.name] = nlohmann::json::parse(p.default_json);
  params.merge_patch(patch);
  return params;
}

imrl::environment_spec sparse_spec(feature_index features, imrl::action_id actions) {
  imrl::environment_spec spec;
  spec.action_count = actions;
  spec.sparse_features = features;
  return spec;
}

imrl::environment_spec dense_spec(int features, imrl::action_id actions) {
  imrl::environment_spec spec;
  spec.action_count = actions;
  for (int i = 0; i < features; ++i)
    spec.features.push_back({std::string(1, static_cast<char>('a' + i)), -10.0, 10.0});
  return spec;
}

std::unique_ptr<linear_q_lambda_learner> make(const imrl::environment_spec& spec,
                                              const nlohmann::json& patch = nlohmann::json::object(),
                                              std::uint64_t seed = 1) {
  auto made = imrl::linear_q_lambda::descriptor().make_learner(params_with(patch), imrl::learner_context{spec, seed});
  auto* concrete = dynamic_cast<linear_q_lambda_learner*>(made.get());
  if (concrete == nullptr) throw std::logic_error("the factory did not make a linear_q_lambda_learner");
  made.release();
  return std::unique_ptr<linear_q_lambda_learner>(concrete);
}

/// Observations whose storage outlives them: one per list of active indices or feature values.
struct observations {
  std::vector<std::vector<feature_index>> active;
  std::vector<std::vector<double>> dense;
  imrl::observation tiles(std::vector<feature_index> indices) {
    active.push_back(std::move(indices));
    return imrl::observation{0, {}, active.back()};
  }
  imrl::observation values(std::vector<double> v) {
    dense.push_back(std::move(v));
    return imrl::observation{0, dense.back()};
  }
  observations() {
    active.reserve(64);
    dense.reserve(64);
  }
};

imrl::transition step(imrl::observation s, imrl::action_id a, imrl::observation next, double reward_ext,
                      double reward_int = 0.0) {
  imrl::transition t;
  t.obs = s;
  t.action = a;
  t.next_obs = next;
  t.reward_ext = reward_ext;
  t.reward_int = reward_int;
  return t;
}

// alpha 0.5, gamma 0.9, lambda 0.8: gamma lambda = 0.72.
const nlohmann::json hand = {{"alpha", 0.5}, {"gamma", 0.9}, {"lambda", 0.8}, {"epsilon", 0.0}};

TEST(LinearQLambda, DescriptorReadsDenseOrSparseFeaturesAndNoStateIds) {
  const auto& d = imrl::linear_q_lambda::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::learner);
  EXPECT_STREQ(d.id, "imrl/linear-q-lambda-v1");
  EXPECT_EQ(d.reads, imrl::observation_parts::dense_features | imrl::observation_parts::sparse_features);
  EXPECT_TRUE(d.provides.empty());
  EXPECT_TRUE(d.needs.empty());
}

TEST(LinearQLambda, AutoInputIsSparseWhenTheSpecDeclaresSparseFeatures) {
  auto spec = dense_spec(2, 3);
  EXPECT_EQ(make(spec)->input(), imrl::linear_q_lambda::input_kind::dense);
  spec.sparse_features = 16;
  EXPECT_EQ(make(spec)->input(), imrl::linear_q_lambda::input_kind::sparse);
  EXPECT_EQ(make(spec, {{"input", "dense"}})->input(), imrl::linear_q_lambda::input_kind::dense);
  EXPECT_EQ(make(spec)->report(), (nlohmann::json{{"input", "sparse"}, {"features", 16}, {"active_traces", 0}}));
}

TEST(LinearQLambda, RefusesASpecWithoutWhatItReads) {
  EXPECT_THROW(make(dense_spec(2, 3), {{"input", "sparse"}}), std::invalid_argument);
  EXPECT_THROW(make(dense_spec(0, 3)), std::invalid_argument);
  EXPECT_THROW(make(sparse_spec(8, 0)), std::invalid_argument);
}

TEST(LinearQLambda, SparseUpdateMatchesHandComputedValues) {
  observations o;
  auto l = make(sparse_spec(4, 2), hand);
  l->begin_episode(o.tiles({0, 1}));
  // Step 1: delta = 1 - 0 + 0.9 * 0 = 1, step = 0.5 / 2 active * 1 = 0.25 on w(0,0) and w(1,0).
  l->observe(step(o.tiles({0, 1}), 0, o.tiles({2, 3}), 1.0));
  EXPECT_DOUBLE_EQ(l->weight(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(l->weight(1, 0), 0.25);
  EXPECT_DOUBLE_EQ(l->weight(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(l->trace(0, 0), 0.72);
  EXPECT_DOUBLE_EQ(l->value(o.tiles({0, 1}), 0), 0.5);
  // Step 2: max Q({0,1}, .) = 0.5, delta = 0.9 * 0.5 = 0.45, step = 0.1125; the old traces are 0.72.
  l->observe(step(o.tiles({2, 3}), 1, o.tiles({0, 1}), 0.0));
  EXPECT_DOUBLE_EQ(l->weight(2, 1), 0.1125);
  EXPECT_DOUBLE_EQ(l->weight(3, 1), 0.1125);
  EXPECT_DOUBLE_EQ(l->weight(0, 0), 0.25 + 0.1125 * 0.72);
  EXPECT_DOUBLE_EQ(l->trace(0, 0), 0.72 * 0.72);
  EXPECT_DOUBLE_EQ(l->trace(2, 1), 0.72);
  // Step 3, terminal: Q({0,2}, 0) = 0.331, delta = 2 - 0.331 = 1.669, step = 0.41725; replacing
  // sets e(0,0) back to 1 and starts e(2,0) at 1.
  auto last = step(o.tiles({0, 2}), 0, o.tiles({1, 3}), 2.0);
  last.terminated = true;
  l->observe(last);
  EXPECT_NEAR(l->weight(0, 0), 0.331 + 0.41725, 1e-12);
  EXPECT_NEAR(l->weight(1, 0), 0.331 + 0.41725 * 0.5184, 1e-12);
  EXPECT_NEAR(l->weight(2, 0), 0.41725, 1e-12);
  EXPECT_NEAR(l->weight(2, 1), 0.1125 + 0.41725 * 0.72, 1e-12);
  EXPECT_NEAR(l->weight(3, 1), 0.1125 + 0.41725 * 0.72, 1e-12);
  EXPECT_DOUBLE_EQ(l->trace(0, 0), 0.72);
  EXPECT_EQ(l->active_traces(), 5U);
}

TEST(LinearQLambda, AccumulatingTracesAddOneOnARevisit) {
  observations o;
  nlohmann::json patch = hand;
  patch["traces"] = "accumulating";
  auto l = make(sparse_spec(4, 2), patch);
  l->begin_episode(o.tiles({0, 1}));
  l->observe(step(o.tiles({0, 1}), 0, o.tiles({2, 3}), 1.0));
  l->observe(step(o.tiles({2, 3}), 1, o.tiles({0, 1}), 0.0));
  auto last = step(o.tiles({0, 2}), 0, o.tiles({1, 3}), 2.0);
  last.terminated = true;
  l->observe(last);
  // e(0,0) = 0.5184 + 1 when the step's update is made.
  EXPECT_NEAR(l->weight(0, 0), 0.331 + 0.41725 * 1.5184, 1e-12);
}

TEST(LinearQLambda, DenseUpdateDividesTheStepBySquaredNormAndReplacesOnlyNonzeroFeatures) {
  observations o;
  auto l = make(dense_spec(2, 2), hand);
  l->begin_episode(o.values({1.0, 2.0}));
  // delta = 1, |phi|^2 = 5, step = 0.1: w_0 = 0.1 * (1, 2); e_0 = (1, 2), then 0.72 * it.
  l->observe(step(o.values({1.0, 2.0}), 0, o.values({0.0, 1.0}), 1.0));
  EXPECT_DOUBLE_EQ(l->weight(0, 0), 0.1);
  EXPECT_DOUBLE_EQ(l->weight(1, 0), 0.2);
  EXPECT_DOUBLE_EQ(l->trace(1, 0), 1.44);
  // max Q((1, 0), .) = 0.1, delta = 0.09, |phi|^2 = 1, step = 0.045; e_1 = (0, 1): feature 0 is 0.
  l->observe(step(o.values({0.0, 1.0}), 1, o.values({1.0, 0.0}), 0.0));
  EXPECT_DOUBLE_EQ(l->weight(0, 0), 0.1 + 0.045 * 0.72);
  EXPECT_DOUBLE_EQ(l->weight(1, 0), 0.2 + 0.045 * 1.44);
  EXPECT_DOUBLE_EQ(l->weight(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(l->weight(1, 1), 0.045);
  EXPECT_EQ(l->active_traces(), 3U);
}

TEST(LinearQLambda, IntrinsicRewardCountsLikeExtrinsic) {
  observations o;
  auto a = make(sparse_spec(4, 2), hand);
  auto b = make(sparse_spec(4, 2), hand);
  a->observe(step(o.tiles({0}), 0, o.tiles({1}), 1.0, 0.0));
  b->observe(step(o.tiles({0}), 0, o.tiles({1}), 0.25, 0.75));
  EXPECT_DOUBLE_EQ(a->weight(0, 0), 0.5);
  EXPECT_DOUBLE_EQ(b->weight(0, 0), 0.5);
}

TEST(LinearQLambda, TruncatedStepBootstrapsAndTerminalDoesNot) {
  observations o;
  for (const bool terminated : {false, true}) {
    auto l = make(sparse_spec(2, 1), hand);
    l->observe(step(o.tiles({1}), 0, o.tiles({1}), 1.0)); // w(1) = 0.5
    auto t = step(o.tiles({0}), 0, o.tiles({1}), 0.0);
    t.truncated = !terminated;
    t.terminated = terminated;
    l->begin_episode(o.tiles({0}));
    l->observe(t);
    EXPECT_DOUBLE_EQ(l->weight(0, 0), terminated ? 0.0 : 0.5 * 0.9 * 0.5);
  }
}

TEST(LinearQLambda, ExploratoryActionCutsTracesAndGreedyOneKeepsThem) {
  observations o;
  // With epsilon 1 every action is random; once action 0 is better in {0}, a draw of 1 is exploratory.
  nlohmann::json patch = hand;
  patch["epsilon"] = 1.0;
  auto l = make(sparse_spec(4, 2), patch);
  l->observe(step(o.tiles({0}), 0, o.tiles({1}), 1.0));
  ASSERT_GT(l->active_traces(), 0U);
  bool cut = false, kept = false;
  for (int i = 0; i < 64 && !(cut && kept); ++i) {
    const std::size_t before = l->active_traces();
    const auto a = l->act(o.tiles({0}));
    if (a == 1) {
      EXPECT_EQ(l->active_traces(), 0U);
      cut = true;
      l->observe(step(o.tiles({0}), 0, o.tiles({1}), 1.0)); // a fresh trace for the next draw
    } else {
      EXPECT_EQ(l->active_traces(), before);
      kept = true;
    }
  }
  EXPECT_TRUE(cut);
  EXPECT_TRUE(kept);
}

TEST(LinearQLambda, TracesBelowTheThresholdAreDropped) {
  observations o;
  // gamma lambda = 0.5 and threshold 0.2: 1 -> 0.5 -> 0.25 -> 0.125 (dropped) after the third update.
  auto l = make(sparse_spec(8, 1), {{"gamma", 1.0}, {"lambda", 0.5}, {"trace_threshold", 0.2}, {"epsilon", 0.0}});
  l->observe(step(o.tiles({0}), 0, o.tiles({1}), 0.0));
  l->observe(step(o.tiles({1}), 0, o.tiles({2}), 0.0));
  EXPECT_DOUBLE_EQ(l->trace(0, 0), 0.25);
  l->observe(step(o.tiles({2}), 0, o.tiles({3}), 0.0));
  EXPECT_DOUBLE_EQ(l->trace(0, 0), 0.0);
  EXPECT_EQ(l->active_traces(), 2U);
}

TEST(LinearQLambda, GreedyActionFollowsTheLearnedValues) {
  observations o;
  auto l = make(sparse_spec(4, 3), hand);
  l->observe(step(o.tiles({2, 3}), 2, o.tiles({0}), 1.0));
  l->begin_episode(o.tiles({2, 3}));
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(l->act(o.tiles({2, 3})), 2);
}

TEST(LinearQLambda, EvaluationPolicyIsGreedyAndLeavesTheLearnerUntouched) {
  observations o;
  nlohmann::json patch = hand;
  patch["epsilon"] = 0.3;
  auto a = make(sparse_spec(4, 3), patch, 7);
  auto b = make(sparse_spec(4, 3), patch, 7);
  for (auto* l : {a.get(), b.get()})
    l->observe(step(o.tiles({1, 2}), 1, o.tiles({0}), 1.0));
  auto p = a->make_policy(imrl::policy_request{.epsilon = 0.0, .seed = 3});
  ASSERT_NE(p, nullptr);
  p->begin_episode(o.tiles({1, 2}));
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(p->act(o.tiles({1, 2})), 1);
  EXPECT_EQ(a->make_policy(imrl::policy_request{.what = imrl::policy_request::kind::skill}), nullptr);
  // Training goes on exactly as in the learner that never evaluated.
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(a->act(o.tiles({1, 2})), b->act(o.tiles({1, 2})));
  EXPECT_EQ(a->active_traces(), b->active_traces());
}

TEST(LinearQLambda, ActiveIndexOutsideTheSpecIsRefused) {
  observations o;
  auto l = make(sparse_spec(4, 2));
  EXPECT_THROW((void)l->act(o.tiles({4})), std::out_of_range);
}

} // namespace
