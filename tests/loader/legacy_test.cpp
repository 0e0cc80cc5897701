// A world, a learner and a signal built against the SDK as released at ABI 1.0 (sdk-1.0/), loaded
// by this host: their descriptors, and every field of what they return, read as 1.1.
#include <imrl/runtime/loader.hpp>
#include <imrl/runtime/runner.hpp>

#include <gtest/gtest.h>

namespace {

using namespace imrl;
using namespace imrl::runtime;

component component_of(const std::shared_ptr<const loaded_plugin>& plugin,
                       nlohmann::json params = nlohmann::json::object()) {
  component c;
  c.plugin = std::string(plugin->id());
  c.params = std::move(params);
  c.library = plugin;
  return c;
}

TEST(Legacy, ADescriptorOfABI10TakesTheDefaultsOfTheFieldsItLacks) {
  for (const char* path : {FIXTURE_LEGACY_WORLD, FIXTURE_LEGACY_LEARNER, FIXTURE_LEGACY_SIGNAL}) {
    const auto plugin = loaded_plugin::load(path);
    const plugin_descriptor& d = plugin->descriptor();
    EXPECT_EQ(d.abi_major, 1U);
    EXPECT_EQ(d.abi_minor, 0U);
    EXPECT_EQ(d.reads, observation_parts::state_ids) << path;
    EXPECT_EQ(d.yields, observation_parts::state_ids | observation_parts::dense_features) << path;
    EXPECT_EQ(d.make_representation, nullptr) << path;
    EXPECT_EQ(std::string_view(d.version), "1.0.0");
  }
  const auto learner = loaded_plugin::load(FIXTURE_LEGACY_LEARNER);
  EXPECT_EQ(learner->id(), "legacy/learner-v1");
  EXPECT_EQ(learner->kind(), plugin_kind::learner);
  ASSERT_EQ(learner->descriptor().params.size(), 1U);
  EXPECT_EQ(std::string_view(learner->descriptor().params[0].default_json), "0.25");
}

TEST(Legacy, AWorldOfABI10IsReadAs11) {
  const auto world = loaded_plugin::load(FIXTURE_LEGACY_WORLD)->make_environment(nlohmann::json::object());
  const environment_spec& spec = world->spec();
  EXPECT_EQ(spec.state_count, 6);
  EXPECT_EQ(spec.action_count, 3);
  EXPECT_EQ(spec.action_names, (std::vector<std::string>{"left", "right", "stay"}));
  ASSERT_EQ(spec.features.size(), 2U);
  EXPECT_EQ(spec.features[1].name, "twice");
  EXPECT_EQ(spec.features[1].high, 10.0);
  EXPECT_EQ(spec.events, (std::vector<std::string>{"moved", "end"}));
  EXPECT_EQ(spec.sparse_features, 0U);

  const observation first = world->reset(7);
  EXPECT_EQ(first.state, 0);
  EXPECT_EQ(std::vector<double>(first.features.begin(), first.features.end()), (std::vector<double>{0.0, 0.0}));
  EXPECT_TRUE(first.active.empty());

  step_result r = world->step(1);
  EXPECT_EQ(r.obs.state, 1);
  EXPECT_EQ(std::vector<double>(r.obs.features.begin(), r.obs.features.end()), (std::vector<double>{1.0, 2.0}));
  EXPECT_TRUE(r.obs.active.empty());
  EXPECT_EQ(r.reward_ext, 1.5);
  EXPECT_EQ(r.events.bits(), 0b01U) << "moved";
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
  for (int i = 0; i < 4; ++i)
    r = world->step(1);
  EXPECT_EQ(r.obs.state, 5);
  EXPECT_EQ(r.reward_ext, 5.5);
  EXPECT_EQ(r.events.bits(), 0b11U) << "moved and end";
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);

  (void)world->reset();
  for (int i = 0; i < 7; ++i)
    r = world->step(2);
  EXPECT_EQ(r.obs.state, 0);
  EXPECT_EQ(r.reward_ext, 0.5);
  EXPECT_TRUE(r.events.empty());
  EXPECT_FALSE(r.terminated);
  EXPECT_TRUE(r.truncated) << "after 7 steps";
  EXPECT_THROW((void)world->step(0), std::logic_error) << "the episode was cut";
  (void)world->reset();
  EXPECT_THROW((void)world->step(3), std::invalid_argument);
}

TEST(Legacy, AWorldLearnerAndSignalOfABI10TrainTogetherWithEveryFieldInPlace) {
  experiment e;
  e.variant = "base";
  e.environment = component_of(loaded_plugin::load(FIXTURE_LEGACY_WORLD));
  e.learner = component_of(loaded_plugin::load(FIXTURE_LEGACY_LEARNER), {{"reward_int", 0.25}});
  e.motivation.push_back(component_of(loaded_plugin::load(FIXTURE_LEGACY_SIGNAL)));
  e.steps = 500;
  e.evaluation.every = 50;
  e.evaluation.horizon = 10;
  // The learner and the signal throw on any field that is not what the world's rules make it.
  const run_result r = run_one(e, 1, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.steps_done, 500);
  EXPECT_EQ(r.event_names, (std::vector<std::string>{"moved", "end"}));
  ASSERT_FALSE(r.intrinsic.empty());
  for (const intrinsic_row& row : r.intrinsic)
    EXPECT_EQ(row.reward, 0.25);
  // Right three times, then left: some episodes reach the end (terminated), the others are cut
  // after 7 steps (truncated), so both flags travel.
  ASSERT_FALSE(r.episodes.empty());
  std::size_t ends = 0;
  for (const intrinsic_row& row : r.intrinsic)
    ends += row.event == 1 ? 1 : 0;
  for (const episode_row& episode : r.episodes)
    EXPECT_LE(episode.steps, 7);
  EXPECT_GT(ends, 0U);
  EXPECT_LT(ends, r.episodes.size()) << "some episodes are cut";
  // The evaluation policy goes right: the end in 5 steps.
  ASSERT_FALSE(r.evaluation.empty());
  for (const evaluation_row& row : r.evaluation) {
    EXPECT_TRUE(row.achieved);
    EXPECT_EQ(row.steps, row.event == 0 ? 1 : 5);
  }

  // A learner told to expect another reward_int than the signal's refuses its first transition,
  // which shows that the check can fail.
  e.learner.params["reward_int"] = 0.5;
  const run_result refused = run_one(e, 1, 0);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("reward_int is 0.25, expected 0.5"), std::string::npos) << refused.error;
}

TEST(Legacy, ALearnerOfABI10ReportsAndMakesPoliciesAsBefore) {
  const auto world = loaded_plugin::load(FIXTURE_LEGACY_WORLD)->make_environment(nlohmann::json::object());
  const auto agent = loaded_plugin::load(FIXTURE_LEGACY_LEARNER)
                         ->make_learner({{"reward_int", 0.0}}, learner_context{world->spec(), 3});
  EXPECT_EQ(agent->get_predictor(), nullptr);
  EXPECT_EQ(agent->report().dump(), R"({"checked":0})");
  const auto pi = agent->make_policy(policy_request{});
  ASSERT_NE(pi, nullptr);
  const observation first = world->reset();
  pi->begin_episode(first);
  EXPECT_EQ(pi->act(first), 1);
  agent->begin_episode(first);
  EXPECT_EQ(agent->act(first), 1);
}

} // namespace
