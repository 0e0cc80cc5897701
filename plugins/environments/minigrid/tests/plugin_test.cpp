// The plugin's parameters (env, layout, layout_seeds, max_steps, max_states), its spec, and the
// state ids of fixed layouts.

#include "families.hpp"
#include "layout.hpp"
#include "minigrid.hpp"
#include "traces.hpp"

#include <imrl/random.hpp>

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

namespace imrl::minigrid {
namespace {

using nlohmann::json;

json params(json overrides = json::object()) {
  json p{{"env", "DoorKey-8x8"}, {"layout", json::object()}, {"layout_seeds", json::array()},
         {"max_steps", 0},       {"max_states", 1000000}};
  p.merge_patch(overrides);
  return p;
}

json first_doorkey_layout() {
  return testing::read_trace_file(testing::trace_folder() / "DoorKey-8x8.jsonl.gz").front().at("layout");
}

std::string refusal(const json& p) {
  try {
    const minigrid_environment env(config_from_json(p));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Plugin, TheEnvChoicesAreEveryFamilyInOrder) {
  std::string names;
  for (const family& f : families()) {
    if (!names.empty()) names += '|';
    names += f.name;
  }
  const plugin_descriptor& d = descriptor();
  EXPECT_EQ(d.params[0].choices, names);
  EXPECT_EQ(families().size(), 41U);
}

TEST(Plugin, TheSpecIsTheViewThenTheDirectionWithTheirBounds) {
  minigrid_environment env(config_from_json(params()));
  const environment_spec& s = env.spec();
  ASSERT_EQ(s.features.size(), 148U);
  EXPECT_EQ(s.features[0].name, "view_0_0_object");
  EXPECT_EQ(s.features[0].high, 10.0);
  EXPECT_EQ(s.features[4].name, "view_0_1_color");
  EXPECT_EQ(s.features[146].name, "view_6_6_state");
  EXPECT_EQ(s.features[146].high, 2.0);
  EXPECT_EQ(s.features[147].name, "direction");
  EXPECT_EQ(s.action_count, 7);
  EXPECT_EQ(s.state_count, 0) << "a new layout each episode has no state ids";
}

TEST(Plugin, TaskSuccessIsAnEventOnlyWhereSuccessIsNotTheGoal) {
  const auto events_of = [](const char* env) {
    return minigrid_environment(config_from_json(params({{"env", env}}))).spec().events;
  };
  const std::vector<std::string> door_key = events_of("DoorKey-8x8");
  EXPECT_EQ(door_key.size(), 12U);
  EXPECT_EQ(door_key.back(), "lava");
  EXPECT_EQ(events_of("KeyCorridorS3R1").back(), "task_success");
  EXPECT_EQ(events_of("Unlock").back(), "task_success");
  // The goal step of a goal world reports goal alone.
  minigrid_environment env(config_from_json(params({{"env", "Empty-5x5"}})));
  env.reset(1);
  env.step(2);
  env.step(2);
  env.step(1);
  env.step(2);
  const step_result last = env.step(2);
  ASSERT_TRUE(last.terminated);
  EXPECT_EQ(last.events.bits(), std::uint64_t{1} << reached_goal);
}

TEST(Plugin, ABadLayoutIsRefusedNamingWhereItIsWrong) {
  json layout = first_doorkey_layout();
  layout["agent"] = {0, 0, 0};
  EXPECT_NE(refusal(params({{"layout", layout}})).find("layout/agent: the agent stands on a cell it cannot enter"),
            std::string::npos);
  layout = first_doorkey_layout();
  layout["grid"][3][4] = {12, 0, 0};
  EXPECT_NE(refusal(params({{"layout", layout}})).find("layout/grid/3/4/0"), std::string::npos);
  layout = first_doorkey_layout();
  layout["task"] = {{"kind", "pickup"}, {"at", {0, 0}}};
  EXPECT_NE(refusal(params({{"layout", layout}})).find("layout/task/at"), std::string::npos);
  layout = first_doorkey_layout();
  layout["extra"] = 1;
  EXPECT_NE(refusal(params({{"layout", layout}})).find("layout/extra: unknown key"), std::string::npos);
  EXPECT_NE(refusal(params({{"layout", first_doorkey_layout()}, {"layout_seeds", {1}}})).find("not both"),
            std::string::npos);
  EXPECT_NE(refusal(params({{"layout_seeds", {1, -2}}})).find("layout_seeds/1"), std::string::npos);
}

TEST(Plugin, AFixedLayoutStartsEveryEpisodeAndGivesStateIds) {
  minigrid_environment env(config_from_json(params({{"layout", first_doorkey_layout()}})));
  ASSERT_GT(env.spec().state_count, 0);
  const observation start = env.reset(3);
  const std::vector<double> first(start.features.begin(), start.features.end());
  rng actions(11);
  std::set<state_id> seen{start.state};
  for (int episode = 0; episode < 20; ++episode) {
    for (;;) {
      const step_result r = env.step(static_cast<action_id>(actions.below(7)));
      ASSERT_GE(r.obs.state, 0);
      ASSERT_LT(r.obs.state, env.spec().state_count);
      seen.insert(r.obs.state);
      if (r.terminated || r.truncated) break;
    }
    const observation again = env.reset();
    EXPECT_EQ(std::vector<double>(again.features.begin(), again.features.end()), first);
    EXPECT_EQ(again.state, start.state);
  }
  EXPECT_GT(seen.size(), 100U);
}

TEST(Plugin, StateIdsTellApartStatesThatDifferInAnyPart) {
  json layout = first_doorkey_layout();
  minigrid_environment env(config_from_json(params({{"layout", layout}})));
  const state_id start = env.reset(1).state;
  EXPECT_NE(env.step(1).obs.state, start) << "the heading";
  // A full state walk: equal ids exactly for equal worlds (cells, agent, heading, carrying).
  std::map<state_id, json> layouts;
  rng actions(5);
  env.reset(1);
  for (int t = 0; t < 20000; ++t) {
    const step_result r = env.step(static_cast<action_id>(actions.below(6)));
    json now = layout_of(env.current());
    now.erase("max_steps");
    const auto [at, fresh] = layouts.emplace(r.obs.state, now);
    if (!fresh) {
      ASSERT_EQ(at->second, now) << "two states share id " << r.obs.state;
    }
    if (r.terminated || r.truncated) env.reset();
  }
  std::set<std::string> distinct;
  for (const auto& [id, state] : layouts) distinct.insert(state.dump());
  EXPECT_EQ(distinct.size(), layouts.size()) << "one state, two ids";
}

TEST(Plugin, LayoutSeedsAreCycledInOrderFromWhereTheResetSeedSays) {
  minigrid_environment env(config_from_json(params({{"layout_seeds", {4, 9, 5}}})));
  rng four(4);
  rng nine(9);
  rng five(5);
  const world a = generate(*find_family("DoorKey-8x8"), four);
  const world b = generate(*find_family("DoorKey-8x8"), nine);
  const world c = generate(*find_family("DoorKey-8x8"), five);
  ASSERT_NE(a, b);
  env.reset(0);
  EXPECT_EQ(env.current(), a);
  env.reset();
  EXPECT_EQ(env.current(), b);
  env.reset();
  EXPECT_EQ(env.current(), c);
  env.reset();
  EXPECT_EQ(env.current(), a);
  env.reset(7); // 7 mod 3: the second
  EXPECT_EQ(env.current(), b);
  env.reset();
  EXPECT_EQ(env.current(), c);
}

TEST(Plugin, TooManyStatesAreRefusedWithTheirCount) {
  const std::string why = refusal(params({{"env", "DoorKey-16x16"}, {"layout_seeds", {1}}, {"max_states", 1000}}));
  EXPECT_NE(why.find("more than max_states 1000"), std::string::npos) << why;
  EXPECT_NE(why.find("the fixed layouts have "), std::string::npos) << why;
  EXPECT_EQ(refusal(params({{"env", "DoorKey-5x5"}, {"layout_seeds", {1}}, {"max_states", 1000000}})), "(accepted)");
}

TEST(Plugin, MaxStepsReplacesTheFamilysLimit) {
  minigrid_environment env(config_from_json(params({{"env", "Empty-8x8"}, {"max_steps", 3}})));
  env.reset(1);
  EXPECT_FALSE(env.step(0).truncated);
  EXPECT_FALSE(env.step(0).truncated);
  EXPECT_TRUE(env.step(0).truncated);
}

TEST(Plugin, TheSameSeedGivesTheSameEpisodesOfNewLayouts) {
  minigrid_environment one(config_from_json(params({{"env", "MultiRoom-N6"}})));
  minigrid_environment two(config_from_json(params({{"env", "MultiRoom-N6"}})));
  one.reset(42);
  two.reset(42);
  EXPECT_EQ(one.current(), two.current());
  one.reset();
  two.reset();
  EXPECT_EQ(one.current(), two.current());
  two.reset(43);
  EXPECT_NE(one.current(), two.current());
}

} // namespace
} // namespace imrl::minigrid
