// The updates of the options learner, one by one, against values worked out by hand.
// Unless a test says otherwise the parameters are the schema defaults: alpha 0.1, gamma 0.9,
// terminal value 1, Q_B starting at 1 (primitives and options), Q_o at 0.
#include "options.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using imrl::action_id;
using imrl::event_id;
using imrl::state_id;
using imrl::options::options_learner;

constexpr action_id left = 0;
constexpr action_id right = 1;
constexpr double tol = 1e-12;

nlohmann::json default_params() {
  nlohmann::json p = nlohmann::json::object();
  for (const auto& spec : imrl::options::descriptor().params)
    p[spec.name] = nlohmann::json::parse(spec.default_json);
  return p;
}

imrl::environment_spec chain_spec(state_id states, std::vector<std::string> events) {
  imrl::environment_spec spec;
  spec.state_count = states;
  spec.action_count = 2;
  spec.action_names = {"left", "right"};
  spec.events = std::move(events);
  return spec;
}

options_learner make_learner(const imrl::environment_spec& spec, const nlohmann::json& overrides = {}) {
  nlohmann::json p = default_params();
  if (!overrides.is_null()) p.merge_patch(overrides);
  return options_learner(imrl::options::config_from_json(p), spec, 7);
}

struct step_spec {
  state_id s;
  action_id a;
  state_id next;
  double reward_ext = 0.0;
  double reward_int = 0.0;
  imrl::event_set events{};
  bool terminated = false;
  bool truncated = false;
  std::int64_t step = 0;
};

void observe(options_learner& learner, const step_spec& x) {
  imrl::transition t;
  t.obs.state = x.s;
  t.action = x.a;
  t.next_obs.state = x.next;
  t.reward_ext = x.reward_ext;
  t.reward_int = x.reward_int;
  t.events = x.events;
  t.terminated = x.terminated;
  t.truncated = x.truncated;
  t.step = x.step;
  learner.observe(t);
}

imrl::event_set only(event_id e) {
  imrl::event_set set;
  set.insert(e);
  return set;
}

// -------------------------------------------------------------------------------------------------

TEST(OptionsDescriptor, DeclaresIdCapabilitiesAndValidDefaults) {
  const auto& d = imrl::options::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::learner);
  EXPECT_STREQ(d.id, "imrl/options-v1");
  ASSERT_NE(d.make_learner, nullptr);
  std::vector<std::string> provides(d.provides.begin(), d.provides.end());
  EXPECT_EQ(provides, (std::vector<std::string>{imrl::predictor_capability, imrl::skill_policy_capability}));
  EXPECT_TRUE(d.needs.empty());
  for (const auto& spec : d.params) {
    SCOPED_TRACE(spec.name);
    const auto value = nlohmann::json::parse(spec.default_json);
    if (spec.type == imrl::param_type::real) {
      EXPECT_GE(value.get<double>(), spec.min);
      EXPECT_LE(value.get<double>(), spec.max);
    }
    EXPECT_STRNE(spec.description, "");
  }
  const auto c = imrl::options::config_from_json(default_params());
  EXPECT_EQ(c.alpha, 0.1);
  EXPECT_EQ(c.gamma, 0.9);
  EXPECT_EQ(c.epsilon, 0.1);
  EXPECT_EQ(c.terminal_value, 1.0);
  EXPECT_EQ(c.initial_behavior_value, 1.0);
  EXPECT_EQ(c.initial_option_behavior_value, 1.0);
  EXPECT_EQ(c.initial_option_value, 0.0);
  EXPECT_TRUE(c.option_extrinsic_reward);
  EXPECT_TRUE(c.initiation_from_termination);
}

TEST(OptionsFactory, RefusesAnEnvironmentWithoutStatesOrActions) {
  const auto& d = imrl::options::descriptor();
  auto no_states = chain_spec(0, {"end"});
  EXPECT_THROW((void)d.make_learner(default_params(), imrl::learner_context{no_states, 1}), std::invalid_argument);
  auto no_actions = chain_spec(4, {"end"});
  no_actions.action_count = 0;
  EXPECT_THROW((void)d.make_learner(default_params(), imrl::learner_context{no_actions, 1}), std::invalid_argument);
  const auto fine = chain_spec(4, {"end"});
  const auto learner = d.make_learner(default_params(), imrl::learner_context{fine, 1});
  ASSERT_NE(learner, nullptr);
  EXPECT_NE(learner->get_predictor(), nullptr);
}

TEST(OptionsLearner, RefusesStatesActionsAndEventsOutsideTheSpec) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec);
  EXPECT_THROW(observe(learner, {.s = 4, .a = right, .next = 3}), std::invalid_argument);
  EXPECT_THROW(observe(learner, {.s = 0, .a = 2, .next = 1}), std::invalid_argument);
  EXPECT_THROW(observe(learner, {.s = 0, .a = right, .next = 1, .events = only(1)}), std::invalid_argument);
  EXPECT_THROW((void)learner.act(imrl::observation{-1, {}}), std::invalid_argument);
}

TEST(OptionsLearner, BehaviourValueLearnsFromExtrinsicPlusIntrinsicReward) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec);
  // 0.9 * 1 + 0.1 * (0.5 + 0.25 + 0.9 * max Q_B(1, .) = 1) = 1.065
  observe(learner, {.s = 0, .a = right, .next = 1, .reward_ext = 0.5, .reward_int = 0.25});
  EXPECT_NEAR(learner.behavior_value(0, right), 1.065, tol);
  EXPECT_EQ(learner.behavior_value(0, left), 1.0);
  // Terminated: nothing beyond s_t+1. 0.9 * 1 + 0.1 * 0.75 = 0.975
  observe(learner, {.s = 1, .a = right, .next = 2, .reward_ext = 0.5, .reward_int = 0.25, .terminated = true});
  EXPECT_NEAR(learner.behavior_value(1, right), 0.975, tol);
  // Truncated: s_t+1 keeps its value, max(1, 0.975) = 1. 0.9 * 1 + 0.1 * 0.9 = 0.99
  observe(learner, {.s = 2, .a = left, .next = 1, .truncated = true});
  EXPECT_NEAR(learner.behavior_value(2, left), 0.99, tol);
}

TEST(OptionsLearner, FirstOccurrenceCreatesTheOption) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec);
  const imrl::predictor& predictor = *learner.get_predictor();
  EXPECT_FALSE(learner.has_option(0));
  EXPECT_EQ(predictor.event_probability(0, 2, 3), 0.0);
  EXPECT_EQ(learner.make_policy({.what = imrl::policy_request::kind::skill, .event = 0}), nullptr);

  observe(learner, {.s = 2, .a = right, .next = 3, .reward_int = 1.0, .events = only(0)});

  ASSERT_TRUE(learner.has_option(0));
  for (state_id s = 0; s < 4; ++s)
    EXPECT_EQ(learner.in_initiation_set(0, s), s == 2) << s;
  EXPECT_EQ(std::vector<state_id>(learner.termination_states(0).begin(), learner.termination_states(0).end()),
            std::vector<state_id>{3});
  // The option just created learns no model from the step that created it.
  EXPECT_EQ(learner.model_probability(0, 2, 3), 0.0);
  EXPECT_EQ(learner.model_reward(0, 2), 0.0);
  // SMDP planning: 0.9 * 1 + 0.1 * (R = 0 + P = 0) = 0.9
  EXPECT_NEAR(learner.behavior_option_value(2, 0), 0.9, tol);
  // The option's policy: 0.1 * (0 + 0.9 * terminal value 1) = 0.09; intrinsic reward is not its.
  EXPECT_NEAR(learner.option_value(0, 2, right), 0.09, tol);
  EXPECT_EQ(learner.option_value(0, 2, left), 0.0);
  // Behaviour: 0.9 * 1 + 0.1 * (0 + 1 + 0.9 * 1) = 1.09
  EXPECT_NEAR(learner.behavior_value(2, right), 1.09, tol);
  EXPECT_NE(learner.make_policy({.what = imrl::policy_request::kind::skill, .event = 0}), nullptr);

  const auto report = learner.report();
  EXPECT_EQ(report["option_count"], 1);
  ASSERT_EQ(report["options"].size(), 1U);
  EXPECT_EQ(report["options"][0]["event"], "end");
  EXPECT_EQ(report["options"][0]["initiation_set_size"], 1);
  EXPECT_EQ(report["options"][0]["termination_states"], 1);
}

TEST(OptionsLearner, ModelLearnsFromStepsTheOptionWouldTake) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec);
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_int = 1.0, .events = only(0)});
  // right is greedy for the option in 2 (0.09 > 0): P(3|2) <- 0.1 * gamma = 0.09, R(2) <- 0.
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_int = 0.9, .events = only(0)});
  EXPECT_NEAR(learner.model_probability(0, 2, 3), 0.09, tol);
  EXPECT_EQ(learner.model_reward(0, 2), 0.0);
  EXPECT_NEAR(learner.get_predictor()->event_probability(0, 2, 3), 0.09, tol);
  // SMDP: 0.9 * 0.9 + 0.1 * (0 + 0.09 * max Q_B(3, .) = 1) = 0.819
  EXPECT_NEAR(learner.behavior_option_value(2, 0), 0.819, tol);
  // Option policy: 0.9 * 0.09 + 0.1 * 0.9 = 0.171
  EXPECT_NEAR(learner.option_value(0, 2, right), 0.171, tol);
  // Behaviour: 0.9 * 1.09 + 0.1 * (0 + 0.9 + 0.9 * 1) = 1.161
  EXPECT_NEAR(learner.behavior_value(2, right), 1.161, tol);
  // With extrinsic reward: R(2) <- 0.1 * 0.5 = 0.05; P(3|2) <- 0.9 * 0.09 + 0.1 * 0.9 = 0.171.
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_ext = 0.5, .events = only(0)});
  EXPECT_NEAR(learner.model_reward(0, 2), 0.05, tol);
  EXPECT_NEAR(learner.model_probability(0, 2, 3), 0.171, tol);
  EXPECT_EQ(learner.report()["options"][0]["model_updates"], 2);
}

TEST(OptionsLearner, InitiationSetGrowsBackwardsAndModelBootstraps) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec);
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)}); // P(3|2) = 0.09, Q_o(2, right) = 0.171
  // s_t+1 = 2 is in I, so 1 joins. Tie in Q_o(1, .) = 0: right is greedy.
  observe(learner, {.s = 1, .a = right, .next = 2});
  EXPECT_TRUE(learner.in_initiation_set(0, 1));
  // P(3|1) <- 0.1 * gamma * P(3|2) = 0.1 * 0.9 * 0.09 = 0.0081
  EXPECT_NEAR(learner.model_probability(0, 1, 3), 0.0081, tol);
  EXPECT_EQ(learner.model_reward(0, 1), 0.0);
  // Q_o(1, right) <- 0.1 * 0.9 * max Q_o(2, .) = 0.1 * 0.9 * 0.171 = 0.01539
  EXPECT_NEAR(learner.option_value(0, 1, right), 0.01539, tol);
  // Planned at once, as 1 is now in I: 0.9 * 1 + 0.1 * (0 + 0.0081 * 1) = 0.90081
  EXPECT_NEAR(learner.behavior_option_value(1, 0), 0.90081, tol);
  // 0 -> 0: the successor is not in I, so nothing joins; 0 -> 1 then brings 0 in.
  observe(learner, {.s = 0, .a = left, .next = 0});
  EXPECT_FALSE(learner.in_initiation_set(0, 0));
  observe(learner, {.s = 0, .a = right, .next = 1});
  EXPECT_TRUE(learner.in_initiation_set(0, 0));
  EXPECT_EQ(learner.report()["options"][0]["initiation_set_size"], 3);
}

TEST(OptionsLearner, StepThatIsNotGreedyForTheOptionLeavesItsModel) {
  const auto spec = chain_spec(4, {"end"});
  for (const bool extrinsic : {true, false}) {
    SCOPED_TRACE(extrinsic);
    auto learner = make_learner(spec, {{"option_extrinsic_reward", extrinsic}});
    observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
    observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
    observe(learner, {.s = 1, .a = right, .next = 2}); // Q_o(1, right) = 0.01539 > Q_o(1, left) = 0
    observe(learner, {.s = 1, .a = left, .next = 0, .reward_ext = -0.1});
    EXPECT_NEAR(learner.model_probability(0, 1, 3), 0.0081, tol);
    EXPECT_EQ(learner.model_reward(0, 1), 0.0);
    EXPECT_EQ(learner.report()["options"][0]["model_updates"], 2);
    // The policy still learns, off-policy: 0.1 * (r_ext + 0.9 * max Q_o(0, .) = 0), with r_ext
    // -0.1 when option policies see extrinsic reward and 0 when they do not.
    EXPECT_NEAR(learner.option_value(0, 1, left), extrinsic ? -0.01 : 0.0, tol);
  }
}

TEST(OptionsLearner, OptionPolicyLearnsTheTerminalValueNeverTheIntrinsicReward) {
  const auto spec = chain_spec(4, {"end"});
  const auto created_value = [&](const nlohmann::json& overrides) {
    auto learner = make_learner(spec, overrides);
    observe(learner, {.s = 2, .a = right, .next = 3, .reward_ext = 0.5, .reward_int = 5.0, .events = only(0)});
    return learner.option_value(0, 2, right);
  };
  EXPECT_NEAR(created_value({}), 0.1 * (0.5 + 0.9 * 1.0), tol);
  EXPECT_NEAR(created_value({{"option_extrinsic_reward", false}}), 0.1 * (0.9 * 1.0), tol);
  EXPECT_NEAR(created_value({{"option_extrinsic_reward", false}, {"terminal_value", 2.0}}), 0.1 * (0.9 * 2.0), tol);
}

TEST(OptionsLearner, StateBeforeATerminationStateJoinsUnlessThePapersRuleIsAsked) {
  const auto spec = chain_spec(4, {"end"});
  for (const bool from_termination : {true, false}) {
    SCOPED_TRACE(from_termination);
    auto learner = make_learner(spec, {{"initiation_from_termination", from_termination}});
    observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
    observe(learner, {.s = 3, .a = right, .next = 3}); // against the wall, into the termination state
    EXPECT_EQ(learner.in_initiation_set(0, 3), from_termination);
    observe(learner, {.s = 1, .a = right, .next = 2}); // both rules grow from a state in I
    EXPECT_TRUE(learner.in_initiation_set(0, 1));
  }
}

TEST(OptionsLearner, NewEventStateBecomesATerminationState) {
  const auto spec = chain_spec(5, {"end"});
  auto learner = make_learner(spec);
  const imrl::predictor& predictor = *learner.get_predictor();
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  // Before the event is seen in state 4, the model predicts nothing there: full novelty.
  EXPECT_EQ(predictor.event_probability(0, 1, 4), 0.0);
  observe(learner, {.s = 1, .a = left, .next = 4, .events = only(0)});
  EXPECT_EQ(std::vector<state_id>(learner.termination_states(0).begin(), learner.termination_states(0).end()),
            (std::vector<state_id>{3, 4}));
  // The existing option learns from this step (tie in Q_o(1, .)): P(4|1) <- 0.1 * 0.9, P(3|1) stays 0.
  EXPECT_NEAR(predictor.event_probability(0, 1, 4), 0.09, tol);
  EXPECT_EQ(predictor.event_probability(0, 1, 3), 0.0);
  EXPECT_TRUE(learner.in_initiation_set(0, 1));
  // Adding a termination state keeps what the model knew of the others.
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  EXPECT_NEAR(predictor.event_probability(0, 2, 3), 0.09, tol);
  EXPECT_EQ(predictor.event_probability(0, 2, 4), 0.0);
}

TEST(OptionsLearner, SmdpPlanningUsesRewardModelProbabilitiesAndValuesAtTermination) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec, {{"initial_behavior_value", 0.0}, {"initial_option_behavior_value", 0.0}});
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_int = 1.0, .events = only(0)});
  EXPECT_NEAR(learner.behavior_value(2, right), 0.1, tol);
  EXPECT_EQ(learner.behavior_option_value(2, 0), 0.0);
  // Into the termination state from 3 itself, paying 2: Q_B(3, right) = 0.1 * 2 = 0.2; 3 joins I;
  // the option's model there: P(3|3) = 0.09, R(3) = 0.2; Q_B(3, o) = 0.1 * (0.2 + 0.09 * 0) = 0.02.
  observe(learner, {.s = 3, .a = right, .next = 3, .reward_ext = 2.0});
  EXPECT_NEAR(learner.behavior_value(3, right), 0.2, tol);
  EXPECT_NEAR(learner.model_probability(0, 3, 3), 0.09, tol);
  EXPECT_NEAR(learner.model_reward(0, 3), 0.2, tol);
  EXPECT_NEAR(learner.behavior_option_value(3, 0), 0.02, tol);
  EXPECT_NEAR(learner.option_value(0, 3, right), 0.1 * (2.0 + 0.9 * 1.0), tol);
  // The event again, paying 1: R(2) = 0.1, P(3|2) = 0.09, and max Q_B(3, .) = 0.2, so
  // Q_B(2, o) = 0.1 * (0.1 + 0.09 * 0.2) = 0.0118 and Q_B(2, right) = 0.09 + 0.1 * (1 + 0.5 + 0.18).
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_ext = 1.0, .reward_int = 0.5, .events = only(0)});
  EXPECT_NEAR(learner.model_reward(0, 2), 0.1, tol);
  EXPECT_NEAR(learner.behavior_option_value(2, 0), 0.0118, tol);
  EXPECT_NEAR(learner.behavior_value(2, right), 0.258, tol);
}

TEST(OptionsLearner, BootstrapMaxRangesOverTheOptionsAvailableInTheNextState) {
  const auto spec = chain_spec(4, {"end"});
  auto learner = make_learner(spec, {{"initial_behavior_value", 0.0}, {"initial_option_behavior_value", 5.0}});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  EXPECT_NEAR(learner.behavior_option_value(2, 0), 0.9 * 5.0, tol);
  // 1 is not in I yet: its untouched option entry (5) is no choice there and is not bootstrapped.
  observe(learner, {.s = 0, .a = right, .next = 1});
  EXPECT_EQ(learner.behavior_value(0, right), 0.0);
  // 2 is in I: max Q_B(2, .) = Q_B(2, o) = 4.5, so Q_B(1, right) = 0.1 * 0.9 * 4.5.
  observe(learner, {.s = 1, .a = right, .next = 2});
  EXPECT_NEAR(learner.behavior_value(1, right), 0.405, tol);
}

TEST(OptionsLearner, OptionPolicyValuesCallingAnotherOptionThroughItsModel) {
  // "mid" occurs on entering 2 from 1, "end" on entering 3 from 2.
  const auto spec = chain_spec(4, {"mid", "end"});
  constexpr event_id mid = 0;
  constexpr event_id end = 1;
  auto learner = make_learner(spec);
  observe(learner, {.s = 1, .a = right, .next = 2, .events = only(mid)});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(end)});
  // 2 is in I^end, and end's model is still empty: Q_mid(2, end) <- 0.1 * 0.
  EXPECT_EQ(learner.option_call_value(mid, 2, end), 0.0);
  EXPECT_NEAR(learner.option_value(end, 2, right), 0.09, tol);
  observe(learner, {.s = 1, .a = right, .next = 2, .events = only(mid)});
  // mid's model: P^mid(2|1) = 0.09. 1 joins I^end, as 2 is in it.
  EXPECT_NEAR(learner.model_probability(mid, 1, 2), 0.09, tol);
  EXPECT_TRUE(learner.in_initiation_set(end, 1));
  // end's policy in 1: the primitive, 0.1 * 0.9 * max Q_end(2, .) = 0.1 * 0.9 * 0.09 = 0.0081, and
  // calling mid, through mid's model: 0.1 * (R^mid(1) + P^mid(2|1) * max Q_end(2, .))
  // = 0.1 * 0.09 * 0.09 = 0.00081 (2 does not end "end", so its value there counts, not the
  // terminal value).
  EXPECT_NEAR(learner.option_value(end, 1, right), 0.0081, tol);
  EXPECT_NEAR(learner.option_call_value(end, 1, mid), 0.00081, tol);
  EXPECT_NEAR(learner.option_value(mid, 1, right), 0.171, tol);
  EXPECT_EQ(learner.option_call_value(mid, 1, end), 0.0);
}

TEST(OptionsLearner, CallingAnOptionThatEndsWhereTheCallerEndsEarnsTheTerminalValue) {
  // Two events on the same step: their options share the termination state 3.
  const auto spec = chain_spec(4, {"bell", "light"});
  imrl::event_set both;
  both.insert(0);
  both.insert(1);
  auto learner = make_learner(spec, {{"terminal_value", 2.0}});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = both});
  EXPECT_NEAR(learner.option_value(0, 2, right), 0.1 * 0.9 * 2.0, tol);
  EXPECT_EQ(learner.option_call_value(0, 2, 1), 0.0);
  observe(learner, {.s = 2, .a = right, .next = 3, .events = both});
  // P^light(3|2) = 0.09 and 3 ends "bell": 0.1 * (0 + 0.09 * terminal value 2) = 0.018.
  EXPECT_NEAR(learner.option_call_value(0, 2, 1), 0.018, tol);
  EXPECT_NEAR(learner.option_call_value(1, 2, 0), 0.018, tol);
  EXPECT_NEAR(learner.option_value(0, 2, right), 0.9 * 0.18 + 0.1 * 1.8, tol);
}

TEST(OptionsLearner, OptionCallsAreLearnedOnlyWhereTheCalleeCanStart) {
  const auto spec = chain_spec(4, {"bell", "light"});
  imrl::event_set both;
  both.insert(0);
  both.insert(1);
  auto learner = make_learner(spec, {{"initial_option_value", 0.5}});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = both});
  // 2 is in I^light: 0.9 * 0.5 + 0.1 * (R = 0 + P = 0) = 0.45.
  EXPECT_NEAR(learner.option_call_value(0, 2, 1), 0.45, tol);
  observe(learner, {.s = 0, .a = right, .next = 1});
  // 0 is in no initiation set: calling "light" there is no choice, its value is not touched.
  EXPECT_EQ(learner.option_call_value(0, 0, 1), 0.5);
  EXPECT_NEAR(learner.option_value(0, 0, right), 0.9 * 0.5 + 0.1 * 0.9 * 0.5, tol);
}

TEST(OptionsLearner, PredictorIsZeroWhereTheModelHasNothing) {
  const auto spec = chain_spec(4, {"end", "other"});
  auto learner = make_learner(spec);
  const imrl::predictor& predictor = *learner.get_predictor();
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  EXPECT_NEAR(predictor.event_probability(0, 2, 3), 0.09, tol);
  EXPECT_EQ(predictor.event_probability(0, 2, 2), 0.0); // not a termination state
  EXPECT_EQ(predictor.event_probability(1, 2, 3), 0.0); // no option for "other" yet
  EXPECT_EQ(predictor.event_probability(5, 2, 3), 0.0); // not in the catalogue
  EXPECT_EQ(predictor.event_probability(0, 9, 3), 0.0); // not a state
}

TEST(OptionsLearner, ChosenOptionRunsUntilItTerminatesOrLeavesItsInitiationSet) {
  const auto spec = chain_spec(4, {"end"});
  auto learner =
      make_learner(spec, {{"epsilon", 0.0}, {"initial_behavior_value", 0.0}, {"initial_option_behavior_value", 10.0}});
  observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
  observe(learner, {.s = 1, .a = right, .next = 2}); // I = {1, 2}; Q_B(1, o) = 9 >> Q_B(1, right) = 0.81
  const auto invocations = [&] { return learner.report()["options"][0]["invocations"].get<int>(); };
  learner.begin_episode(imrl::observation{1, {}});
  EXPECT_EQ(learner.act(imrl::observation{1, {}}), right); // starts the option: Q_o(1, right) = 0.0081 > 0
  EXPECT_EQ(invocations(), 1);
  EXPECT_EQ(learner.act(imrl::observation{2, {}}), right); // still running: Q_o(2, right) = 0.09
  EXPECT_EQ(invocations(), 1);
  (void)learner.act(imrl::observation{3, {}}); // 3 ends it, and the option is no choice in 3
  EXPECT_EQ(invocations(), 1);
  EXPECT_EQ(learner.act(imrl::observation{1, {}}), right); // chosen afresh
  EXPECT_EQ(invocations(), 2);
  (void)learner.act(imrl::observation{0, {}}); // 0 is outside I: the option ends
  EXPECT_EQ(learner.act(imrl::observation{1, {}}), right);
  EXPECT_EQ(invocations(), 3);
  // A new episode drops the running option: 1 chooses it again.
  learner.begin_episode(imrl::observation{2, {}});
  EXPECT_EQ(learner.act(imrl::observation{2, {}}), right);
  EXPECT_EQ(invocations(), 4);
}

TEST(OptionsLearner, ExplorationEndsTheRunningOption) {
  const auto spec = chain_spec(4, {"end"});
  const auto invocations_over_run = [&](double epsilon) {
    auto learner = make_learner(
        spec, {{"epsilon", epsilon}, {"initial_behavior_value", 0.0}, {"initial_option_behavior_value", 10.0}});
    observe(learner, {.s = 2, .a = right, .next = 3, .events = only(0)});
    observe(learner, {.s = 1, .a = right, .next = 2});
    learner.begin_episode(imrl::observation{1, {}});
    // 1 and 2 are in I and end nothing: only a random action stops the option once it runs.
    for (int i = 0; i < 200; ++i)
      (void)learner.act(imrl::observation{1 + i % 2, {}});
    return learner.report()["options"][0]["invocations"].get<int>();
  };
  EXPECT_EQ(invocations_over_run(0.0), 1);
  // About one decision in four follows a random one (1/2 * 1/2) and starts the option afresh.
  const int restarted = invocations_over_run(0.5);
  EXPECT_GT(restarted, 20);
  EXPECT_LT(restarted, 100);
}

// -------------------------------------------------------------------------------------------------
// The report's counts and the ablation parameters, on one short script over the chain 0-1-2-3 with
// two events: "mid" on entering 2 from 1, "end" on entering 3 from 2. The steps from 1 end their
// episode (terminated), so that the primitive "right" is worth nothing to "end" in 1 while "mid",
// whose model still reaches its termination state 2, is worth calling there.

constexpr event_id mid = 0;
constexpr event_id end = 1;

const nlohmann::json script_params = {
    {"epsilon", 0.0}, {"initial_behavior_value", 0.0}, {"initial_option_behavior_value", 10.0}};

imrl::environment_spec script_spec() { return chain_spec(4, {"mid", "end"}); }

void run_script(options_learner& learner, double intrinsic = 0.0) {
  observe(learner,
          {.s = 1, .a = right, .next = 2, .reward_int = intrinsic, .events = only(mid), .terminated = true, .step = 0});
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_int = intrinsic, .events = only(end), .step = 1});
  observe(learner, {.s = 2, .a = right, .next = 3, .reward_int = intrinsic, .events = only(end), .step = 2});
  observe(learner,
          {.s = 1, .a = right, .next = 2, .reward_int = intrinsic, .events = only(mid), .terminated = true, .step = 3});
}

/// Everything the options learned for themselves: initiation sets, models, policies and calls.
nlohmann::json option_tables(const options_learner& learner) {
  nlohmann::json t;
  for (const event_id e : {mid, end}) {
    for (state_id s = 0; s < 4; ++s) {
      t["initiation"].push_back(learner.in_initiation_set(e, s));
      t["reward"].push_back(learner.model_reward(e, s));
      for (state_id x = 0; x < 4; ++x)
        t["probability"].push_back(learner.model_probability(e, s, x));
      for (action_id a = 0; a < 2; ++a)
        t["q_option"].push_back(learner.option_value(e, s, a));
      t["q_call"].push_back(learner.option_call_value(e, s, e == mid ? end : mid));
    }
  }
  return t;
}

/// The behaviour's values: Q_B over primitives and options in every state.
nlohmann::json behavior_tables(const options_learner& learner) {
  nlohmann::json t;
  for (state_id s = 0; s < 4; ++s) {
    for (action_id a = 0; a < 2; ++a)
      t.push_back(learner.behavior_value(s, a));
    for (const event_id e : {mid, end})
      t.push_back(learner.behavior_option_value(s, e));
  }
  return t;
}

/// Acts in 1, 2, 3, 1, 0: the states a run through the chain and back would visit.
void act_through(options_learner& learner) {
  learner.begin_episode(imrl::observation{1, {}});
  for (const state_id s : {1, 2, 3, 1, 0})
    (void)learner.act(imrl::observation{s, {}});
}

nlohmann::json calls_of(const nlohmann::json& report, const std::string& caller, const std::string& callee) {
  for (const auto& row : report.at("option_calls"))
    if (row.at("caller") == caller && row.at("callee") == callee) return row.at("calls");
  return nullptr;
}

TEST(OptionsReport, CountsMatchAHandTracedRun) {
  const auto spec = script_spec();
  auto learner = make_learner(spec, script_params);
  run_script(learner);
  // Traced by hand: Q_B(1, end) = 10 - 0.1 * 10 = 9, planned once (1 joins I^end on the last step);
  // Q_B(1, mid) = 9 + 0.1 * (0.09 * max Q_B(2, .) = 8.1 - 9) = 8.1729, planned twice. In 1, "end"
  // calls "mid": Q_end(1, mid) = 0.1 * 0.09 * 0.171 > 0 = Q_end(1, left) = Q_end(1, right).
  ASSERT_NEAR(learner.behavior_option_value(1, end), 9.0, tol);
  ASSERT_NEAR(learner.behavior_option_value(1, mid), 8.1729, tol);
  ASSERT_NEAR(learner.option_call_value(end, 1, mid), 0.1 * 0.09 * 0.171, tol);
  ASSERT_EQ(learner.option_value(end, 1, right), 0.0);
  ASSERT_NEAR(learner.option_value(end, 2, right), 0.171, tol);
  act_through(learner);
  // 1: the behaviour decides (1) and starts "end" (1), which calls "mid" (1), which takes right.
  // 2: "mid" ends in its termination state; "end" runs on and takes right.
  // 3: "end" ends; the behaviour decides (2), among primitives only.
  // 1: the behaviour decides (3): "end" (2) calls "mid" (2) again.
  // 0: outside I^end: both end; the behaviour decides (4).
  const nlohmann::json r = learner.report();
  EXPECT_EQ(r["steps"], 4);
  EXPECT_EQ(r["episodes"], 1);
  EXPECT_EQ(r["decisions"], 4);
  EXPECT_EQ(r["option_count"], 2);
  ASSERT_EQ(r["options"].size(), 2U);
  const nlohmann::json& m = r["options"][0];
  const nlohmann::json& e = r["options"][1];
  EXPECT_EQ(m["event"], "mid");
  EXPECT_EQ(m["event_id"], 0);
  EXPECT_EQ(m["created_at_step"], 0);
  EXPECT_EQ(m["initiation_set_size"], 1); // {1}
  EXPECT_EQ(m["termination_states"], 1);  // {2}
  EXPECT_EQ(m["invocations"], 0);
  EXPECT_EQ(m["calls"], 2);
  EXPECT_EQ(m["steps_executed"], 2); // the two steps from 1
  // Every step after the one that created it: right is greedy for "mid" in 2, where all its
  // values are still 0 (a tie), and in 1.
  EXPECT_EQ(m["model_updates"], 3);
  EXPECT_EQ(e["event"], "end");
  EXPECT_EQ(e["created_at_step"], 1);
  EXPECT_EQ(e["initiation_set_size"], 2); // {2, 1}
  EXPECT_EQ(e["termination_states"], 1);  // {3}
  EXPECT_EQ(e["invocations"], 2);
  EXPECT_EQ(e["calls"], 0);
  EXPECT_EQ(e["steps_executed"], 3);       // from 1, 2 and 1
  EXPECT_EQ(e["model_updates"], 2);        // the third and the last step
  ASSERT_EQ(r["option_calls"].size(), 4U); // the behaviour and the other option, per option
  EXPECT_EQ(calls_of(r, "behavior", "mid"), 0);
  EXPECT_EQ(calls_of(r, "end", "mid"), 2);
  EXPECT_EQ(calls_of(r, "behavior", "end"), 2);
  EXPECT_EQ(calls_of(r, "mid", "end"), 0);
}

TEST(OptionsReport, EvaluationPoliciesCountNothing) {
  const auto spec = script_spec();
  auto learner = make_learner(spec, script_params);
  run_script(learner);
  const nlohmann::json before = learner.report();
  for (const auto what : {imrl::policy_request::kind::behavior, imrl::policy_request::kind::skill}) {
    auto policy = learner.make_policy({.what = what, .event = end});
    ASSERT_NE(policy, nullptr);
    policy->begin_episode(imrl::observation{1, {}});
    for (const state_id s : {1, 2, 3, 1, 0})
      (void)policy->act(imrl::observation{s, {}});
  }
  EXPECT_EQ(learner.report(), before);
}

TEST(OptionsAblation, BehaviourWithoutOptionsLeavesTheOptionsAsTheyAre) {
  const auto spec = script_spec();
  auto paper = make_learner(spec, script_params);
  nlohmann::json flat_params = script_params;
  flat_params["behavior_chooses_options"] = false;
  auto flat = make_learner(spec, flat_params);
  run_script(paper);
  run_script(flat);
  EXPECT_EQ(option_tables(flat), option_tables(paper));
  // No planning: Q_B(s, o) keeps its initial value, and Q_B(s, a) bootstraps over primitives only.
  EXPECT_NEAR(paper.behavior_option_value(1, end), 9.0, tol);
  EXPECT_EQ(flat.behavior_option_value(1, end), 10.0);
  EXPECT_EQ(flat.behavior_option_value(2, end), 10.0);
  observe(paper, {.s = 0, .a = right, .next = 1});
  observe(flat, {.s = 0, .a = right, .next = 1});
  EXPECT_NEAR(paper.behavior_value(0, right), 0.1 * 0.9 * 9.0, tol);
  EXPECT_EQ(flat.behavior_value(0, right), 0.0);
  EXPECT_EQ(option_tables(flat), option_tables(paper));
  // Acting: every decision is a primitive, though Q_B(1, end) = 10 is the largest value in 1.
  act_through(paper);
  act_through(flat);
  const nlohmann::json r = flat.report();
  EXPECT_EQ(r["decisions"], 5);
  for (const auto& o : r["options"]) {
    EXPECT_EQ(o["invocations"], 0);
    EXPECT_EQ(o["steps_executed"], 0);
  }
  EXPECT_EQ(paper.report()["options"][1]["invocations"], 2);
  EXPECT_EQ(flat.make_policy({.what = imrl::policy_request::kind::skill, .event = end}) != nullptr, true);
}

TEST(OptionsAblation, OptionsThatCallNoOptionsLearnNoCallValues) {
  const auto spec = script_spec();
  auto paper = make_learner(spec, script_params);
  nlohmann::json flat_params = script_params;
  flat_params["options_call_options"] = false;
  auto flat = make_learner(spec, flat_params);
  run_script(paper);
  run_script(flat);
  // On this script no call ever attains an option's maximum before the step is judged, so the
  // models, the primitive values and the behaviour's values come out the same; only the calls differ.
  EXPECT_EQ(behavior_tables(flat), behavior_tables(paper));
  for (state_id s = 0; s < 4; ++s) {
    for (const event_id e : {mid, end}) {
      EXPECT_EQ(flat.model_reward(e, s), paper.model_reward(e, s));
      for (action_id a = 0; a < 2; ++a)
        EXPECT_EQ(flat.option_value(e, s, a), paper.option_value(e, s, a));
      for (state_id x = 0; x < 4; ++x)
        EXPECT_EQ(flat.model_probability(e, s, x), paper.model_probability(e, s, x));
    }
  }
  EXPECT_GT(paper.option_call_value(end, 1, mid), 0.0);
  EXPECT_EQ(flat.option_call_value(end, 1, mid), 0.0); // initial_option_value, never updated
  act_through(paper);
  act_through(flat);
  const nlohmann::json r = flat.report();
  EXPECT_EQ(calls_of(paper.report(), "end", "mid"), 2);
  EXPECT_EQ(calls_of(r, "end", "mid"), 0);
  EXPECT_EQ(r["options"][0]["steps_executed"], 0); // "mid" never runs
  EXPECT_EQ(r["options"][1]["invocations"], 2);    // the behaviour still starts "end" in 1
}

TEST(OptionsAblation, IntrinsicRewardModelChangesOnlyThePlannedValues) {
  const auto spec = script_spec();
  auto paper = make_learner(spec, script_params);
  nlohmann::json with_params = script_params;
  with_params["reward_model_intrinsic"] = true;
  auto with = make_learner(spec, with_params);
  run_script(paper, 0.5);
  run_script(with, 0.5);
  EXPECT_EQ(option_tables(with), option_tables(paper));
  EXPECT_EQ(paper.model_intrinsic_reward(end, 2), 0.0);
  // The third step reaches end's termination state with r_int 0.5: its intrinsic model in 2 is
  // 0.1 * 0.5, planned into Q_B(2, end) = 9 + 0.1 * (0.05 + 0.09 * 0 - 9) = 8.105 instead of 8.1.
  EXPECT_NEAR(with.model_intrinsic_reward(end, 2), 0.05, tol);
  EXPECT_NEAR(paper.behavior_option_value(2, end), 8.1, tol);
  EXPECT_NEAR(with.behavior_option_value(2, end), 8.105, tol);
  // The last step: mid's intrinsic model in 1 is 0.05 too, and Q_B(1, mid) = 9 + 0.1 * (0.05 +
  // 0.09 * max Q_B(2, .) - 9), with max Q_B(2, .) = 8.105.
  EXPECT_NEAR(with.model_intrinsic_reward(mid, 1), 0.05, tol);
  EXPECT_NEAR(with.behavior_option_value(1, mid), 9.0 + 0.1 * (0.05 + 0.09 * 8.105 - 9.0), tol);
  EXPECT_NEAR(paper.behavior_option_value(1, mid), 8.1729, tol);
  // The primitives' behaviour values learn from r_int as before.
  EXPECT_EQ(with.behavior_value(2, right), paper.behavior_value(2, right));
}

} // namespace
