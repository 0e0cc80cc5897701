#include "distractor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <initializer_list>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace {

using imrl::action_id;
using imrl::event_id;
using imrl::event_set;
using imrl::observation;
using imrl::state_id;
using imrl::step_result;
using env = imrl::distractor::distractor_environment;
using json = nlohmann::json;

// With the default parameters: a 5x5 room, the random station at (0, 0), the learnable one at
// (4, 0), the trivial one at (0, 4), four sounds each. P = 25 + 4 + 2 = 31 places per counter
// value, so state ids are counter * 31 + place, 124 in all.
constexpr state_id places = 31;

json default_params() {
  json params = json::object();
  for (const auto& p : imrl::distractor::descriptor().params)
    params[p.name] = json::parse(p.default_json);
  return params;
}

json merged(json base, const json& patch) {
  base.merge_patch(patch);
  return base;
}

std::unique_ptr<imrl::environment> make(const json& patch = json::object()) {
  return imrl::distractor::descriptor().make_environment(merged(default_params(), patch));
}

json fixed_start(int x, int y) { return {{"start", "fixed"}, {"start_x", x}, {"start_y", y}}; }

event_set events_of(std::initializer_list<event_id> ids) {
  event_set set;
  for (event_id e : ids) set.insert(e);
  return set;
}

/// An environment and its last observation, for walking through the room.
class world {
public:
  explicit world(const json& patch = fixed_start(2, 2), std::uint64_t seed = 1)
      : env_(make(patch)) {
    obs_ = env_->reset(seed);
  }

  step_result act(action_id action) {
    step_result r = env_->step(action);
    obs_ = r.obs;
    return r;
  }
  void act(std::initializer_list<action_id> actions) {
    for (action_id a : actions) act(a);
  }

  [[nodiscard]] int at(std::size_t feature) const {
    return static_cast<int>(obs_.features[feature]);
  }
  [[nodiscard]] std::pair<int, int> cell() const { return {at(env::feature_x), at(env::feature_y)}; }
  [[nodiscard]] state_id state() const { return obs_.state; }
  [[nodiscard]] const observation& obs() const { return obs_; }
  imrl::environment& environment() { return *env_; }

private:
  std::unique_ptr<imrl::environment> env_;
  observation obs_;
};

// From the fixed start (2, 2) to each station.
constexpr std::initializer_list<action_id> to_random{env::west, env::west, env::north, env::north};
constexpr std::initializer_list<action_id> to_learnable{env::east, env::east, env::north,
                                                        env::north};
constexpr std::initializer_list<action_id> to_trivial{env::west, env::west, env::south,
                                                      env::south};

TEST(Distractor, DescriptorAndSpec) {
  const auto& d = imrl::distractor::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::environment);
  EXPECT_STREQ(d.id, "imrl/distractor-v1");
  ASSERT_NE(d.make_environment, nullptr);
  EXPECT_EQ(d.make_learner, nullptr);
  EXPECT_EQ(d.make_motivation, nullptr);
  for (const auto& p : d.params) EXPECT_STRNE(p.description, "") << p.name;

  const auto e = make();
  const auto& spec = e->spec();
  EXPECT_EQ(spec.state_count, 4 * places);
  EXPECT_EQ(spec.action_count, 5);
  EXPECT_EQ(spec.action_names,
            (std::vector<std::string>{"north", "east", "south", "west", "press"}));
  EXPECT_EQ(spec.events,
            (std::vector<std::string>{"random_sound", "learnable_sound", "trivial_sound"}));
  std::vector<std::string> names;
  for (const auto& f : spec.features) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "station", "counter", "sound_source",
                                             "sound"}));
  ASSERT_EQ(spec.features.size(), env::feature_count);
  EXPECT_EQ(spec.features[env::feature_x].high, 4.0);
  EXPECT_EQ(spec.features[env::feature_y].high, 4.0);
  EXPECT_EQ(spec.features[env::feature_station].high, 3.0);
  EXPECT_EQ(spec.features[env::feature_counter].high, 3.0);
  EXPECT_EQ(spec.features[env::feature_sound].high, 3.0);

  const auto wide = make({{"width", 7}, {"height", 3}, {"random_sounds", 6},
                          {"learnable_sounds", 3}, {"trivial_y", 2}, {"learnable_x", 6}});
  EXPECT_EQ(wide->spec().state_count, 3 * (21 + 6 + 2));
  EXPECT_EQ(wide->spec().features[env::feature_counter].high, 2.0);
  EXPECT_EQ(wide->spec().features[env::feature_sound].high, 5.0);
}

TEST(Distractor, ResetStartsInSilenceAtAUniformCell) {
  auto e = make();
  e->reset(3);
  std::map<std::pair<int, int>, int> starts;
  for (int i = 0; i < 5000; ++i) {
    const observation o = e->reset();
    const int x = static_cast<int>(o.features[env::feature_x]);
    const int y = static_cast<int>(o.features[env::feature_y]);
    EXPECT_EQ(o.state, y * 5 + x) << "counter 0, silence";
    EXPECT_EQ(o.features[env::feature_counter], 0.0);
    EXPECT_EQ(o.features[env::feature_sound_source], 0.0);
    EXPECT_EQ(o.features[env::feature_sound], 0.0);
    ++starts[{x, y}];
  }
  ASSERT_EQ(starts.size(), 25U);
  // 200 expected per cell, standard deviation 14: a count outside [130, 270] is a bug.
  for (const auto& [c, n] : starts) {
    EXPECT_GT(n, 130) << c.first << "," << c.second;
    EXPECT_LT(n, 270) << c.first << "," << c.second;
  }
}

TEST(Distractor, MovesStopAtTheWalls) {
  world w(fixed_start(0, 0));
  for (action_id a : {env::north, env::west}) {
    const step_result r = w.act(a);
    EXPECT_EQ(w.cell(), std::make_pair(0, 0));
    EXPECT_TRUE(r.events.empty());
    EXPECT_EQ(r.reward_ext, 0.0);
  }
  w.act(env::east);
  EXPECT_EQ(w.cell(), std::make_pair(1, 0));
  EXPECT_EQ(w.state(), 1);
  w.act(env::south);
  EXPECT_EQ(w.cell(), std::make_pair(1, 1));
  EXPECT_EQ(w.state(), 6);
  w.act({env::south, env::south, env::south, env::south});
  EXPECT_EQ(w.cell(), std::make_pair(1, 4)) << "south wall";
  w.act({env::east, env::east, env::east, env::east});
  EXPECT_EQ(w.cell(), std::make_pair(4, 4)) << "east wall";
  EXPECT_EQ(w.state(), 24);
}

TEST(Distractor, PressAwayFromTheStationsDoesNothing) {
  world w;
  const state_id before = w.state();
  const step_result r = w.act(env::press);
  EXPECT_EQ(r.obs.state, before);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(w.at(env::feature_station), env::no_station);
  EXPECT_EQ(w.at(env::feature_sound_source), env::no_station);
}

TEST(Distractor, TheStationFeatureSaysWhereTheAgentStands) {
  world w;
  EXPECT_EQ(w.at(env::feature_station), env::no_station);
  w.act(to_random);
  EXPECT_EQ(w.cell(), std::make_pair(0, 0));
  EXPECT_EQ(w.at(env::feature_station), env::random_station);
  EXPECT_EQ(w.at(env::feature_sound_source), env::no_station) << "walking in is silent";
  w.act(env::press);
  EXPECT_EQ(w.at(env::feature_station), env::random_station);
  w.act({env::east, env::east, env::east, env::east});
  EXPECT_EQ(w.at(env::feature_station), env::learnable_station);
  w.act(env::press);
  EXPECT_EQ(w.at(env::feature_station), env::learnable_station);
  w.act({env::west, env::west, env::west, env::west, env::south, env::south, env::south,
         env::south});
  EXPECT_EQ(w.at(env::feature_station), env::trivial_station);
  w.act(env::press);
  EXPECT_EQ(w.at(env::feature_station), env::trivial_station);
  w.act(env::east);
  EXPECT_EQ(w.at(env::feature_station), env::no_station);
}

TEST(Distractor, TheTrivialStationAlwaysPlaysTheSameSound) {
  world w;
  w.act(to_trivial);
  EXPECT_EQ(w.state(), 20) << "silent at (0, 4)";
  for (int i = 0; i < 5; ++i) {
    const step_result r = w.act(env::press);
    EXPECT_EQ(r.events, events_of({env::trivial_sound}));
    EXPECT_EQ(r.obs.state, 25 + 4 + 1);
    EXPECT_EQ(w.at(env::feature_sound_source), env::trivial_station);
    EXPECT_EQ(w.at(env::feature_sound), 0);
    EXPECT_EQ(w.at(env::feature_counter), 0) << "only the learnable station counts";
  }
  const step_result r = w.act(env::east);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(w.state(), 21) << "silence again at (1, 4)";
  EXPECT_EQ(w.at(env::feature_sound_source), env::no_station);
  w.act(env::west);
  EXPECT_EQ(w.state(), 20);
  w.act(env::west);
  EXPECT_EQ(w.state(), 20) << "bumping the wall at the station is silent";
}

TEST(Distractor, TheLearnableStationCyclesThroughItsSounds) {
  world w;
  w.act(to_learnable);
  EXPECT_EQ(w.state(), 4);
  // Press n plays sound (n - 1) mod 4 and leaves the counter at n mod 4.
  for (int press = 1; press <= 9; ++press) {
    const step_result r = w.act(env::press);
    EXPECT_EQ(r.events, events_of({env::learnable_sound}));
    EXPECT_EQ(w.at(env::feature_sound_source), env::learnable_station);
    EXPECT_EQ(w.at(env::feature_sound), (press - 1) % 4) << "press " << press;
    EXPECT_EQ(w.at(env::feature_counter), press % 4);
    EXPECT_EQ(r.obs.state, (press % 4) * places + 25 + 4);
  }
  // The counter goes along wherever the agent walks.
  w.act({env::south, env::west});
  EXPECT_EQ(w.cell(), std::make_pair(3, 1));
  EXPECT_EQ(w.at(env::feature_counter), 1);
  EXPECT_EQ(w.state(), 1 * places + 1 * 5 + 3);
  EXPECT_EQ(w.at(env::feature_sound_source), env::no_station);
  w.act({env::east, env::north, env::press});
  EXPECT_EQ(w.at(env::feature_sound), 1);
  EXPECT_EQ(w.at(env::feature_counter), 2);
}

TEST(Distractor, TheRandomStationsSoundIsUniformAndUnpredictableFromTheState) {
  world w(fixed_start(0, 0), 17);
  constexpr int presses = 40000;
  std::array<int, 4> counts{};
  std::array<std::array<int, 4>, 4> after{}; // [previous sound][sound]
  int previous = -1;
  for (int i = 0; i < presses; ++i) {
    if (i % 400 == 399) {
      // Stay within the time limit: start again, at the station.
      w.environment().reset();
      previous = -1;
    }
    const step_result r = w.act(env::press);
    ASSERT_EQ(r.events, events_of({env::random_sound}));
    const int sound = w.at(env::feature_sound);
    ASSERT_GE(sound, 0);
    ASSERT_LT(sound, 4);
    ASSERT_EQ(r.obs.state, 25 + sound) << "the sound is part of the state";
    ASSERT_EQ(w.at(env::feature_sound_source), env::random_station);
    ++counts[static_cast<std::size_t>(sound)];
    if (previous >= 0)
      ++after[static_cast<std::size_t>(previous)][static_cast<std::size_t>(sound)];
    previous = sound;
  }
  // Each sound: about 10,000 of 40,000 presses, standard deviation 87.
  for (int n : counts) {
    EXPECT_GT(n, 9500);
    EXPECT_LT(n, 10500);
  }
  // Whatever was heard before (the state the press starts from), the next sound is uniform: each
  // cell holds about 2,500, standard deviation 43.
  for (const auto& row : after)
    for (int n : row) {
      EXPECT_GT(n, 2200);
      EXPECT_LT(n, 2800);
    }
}

TEST(Distractor, EveryOutcomeButTheRandomSoundIsAFunctionOfStateAndAction) {
  auto e = make({{"time_limit", 1000000}});
  e->reset(9);
  imrl::rng actions(4);
  std::map<std::pair<state_id, action_id>, std::set<state_id>> next;
  state_id s = e->reset().state;
  for (int i = 0; i < 1000000; ++i) {
    const auto a = static_cast<action_id>(actions.below(env::action_count));
    const step_result r = e->step(a);
    next[{s, a}].insert(r.obs.state);
    s = r.obs.state;
  }
  int random_presses = 0;
  for (const auto& [key, outcomes] : next) {
    const auto [state, action] = key;
    const state_id place = state % places;
    const bool at_random_station = place == 0 || (place >= 25 && place < 29);
    if (action == env::press && at_random_station) {
      ++random_presses;
      EXPECT_EQ(outcomes.size(), 4U) << "state " << state << ": every sound follows";
    } else {
      EXPECT_EQ(outcomes.size(), 1U) << "state " << state << " action " << action;
    }
  }
  // Five random-station places (silent, and one per sound) times four counter values.
  EXPECT_EQ(random_presses, 20);
}

using situation_key = std::array<int, 6>; // every feature

TEST(Distractor, StateIdsAreUniqueDenseAndFeaturesBounded) {
  for (const json& patch : {json::object(), json{{"width", 3}, {"height", 2}, {"learnable_x", 2},
                                                 {"trivial_x", 1}, {"trivial_y", 1},
                                                 {"random_sounds", 3}, {"learnable_sounds", 2}}}) {
    auto e = make(merged(patch, {{"time_limit", 1000000}}));
    const auto& spec = e->spec();
    std::map<state_id, situation_key> situation_of;
    std::map<situation_key, state_id> id_of;
    imrl::rng actions(8);
    observation o = e->reset(5);
    for (int i = 0; i < 100000; ++i) {
      ASSERT_GE(o.state, 0);
      ASSERT_LT(o.state, spec.state_count);
      ASSERT_EQ(o.features.size(), spec.features.size());
      situation_key key{};
      for (std::size_t f = 0; f < key.size(); ++f) {
        ASSERT_GE(o.features[f], spec.features[f].low) << spec.features[f].name;
        ASSERT_LE(o.features[f], spec.features[f].high) << spec.features[f].name;
        key[f] = static_cast<int>(o.features[f]);
      }
      EXPECT_EQ(situation_of.emplace(o.state, key).first->second, key)
          << "state " << o.state << " names two situations";
      EXPECT_EQ(id_of.emplace(key, o.state).first->second, o.state)
          << "one situation has two state ids";
      o = e->step(static_cast<action_id>(actions.below(env::action_count))).obs;
    }
    EXPECT_EQ(situation_of.size(), static_cast<std::size_t>(spec.state_count))
        << "every state id is reachable; patch " << patch.dump();
  }
}

TEST(Distractor, RewardsFollowTheParameters) {
  world quiet;
  quiet.act(to_random);
  EXPECT_EQ(quiet.act(env::press).reward_ext, 0.0) << "no extrinsic reward by default";

  const json paid = merged(fixed_start(2, 2), {{"cost_of_living", -0.5},
                                               {"random_reward", 1.0},
                                               {"learnable_reward", 2.0},
                                               {"trivial_reward", 4.0}});
  world w(paid);
  EXPECT_DOUBLE_EQ(w.act(env::press).reward_ext, -0.5) << "nothing to press";
  for (action_id a : to_random) EXPECT_DOUBLE_EQ(w.act(a).reward_ext, -0.5);
  EXPECT_DOUBLE_EQ(w.act(env::press).reward_ext, 0.5);
  w.act({env::east, env::east, env::east, env::east});
  EXPECT_DOUBLE_EQ(w.act(env::press).reward_ext, 1.5);
  w.act({env::west, env::west, env::west, env::west, env::south, env::south, env::south,
         env::south});
  EXPECT_DOUBLE_EQ(w.act(env::press).reward_ext, 3.5);
}

TEST(Distractor, TimeLimitTruncatesExactlyAndResetRestartsTheWorld) {
  world w(merged(fixed_start(2, 2), {{"time_limit", 6}}));
  w.act(to_learnable);
  EXPECT_FALSE(w.act(env::press).truncated);
  const step_result last = w.act(env::press);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_EQ(w.at(env::feature_counter), 2) << "the truncated step still reports the world";
  EXPECT_THROW(w.environment().step(env::press), std::logic_error);

  const observation o = w.environment().reset();
  EXPECT_EQ(o.state, 12) << "(2, 2), counter back to 0, silence";
  EXPECT_EQ(o.features[env::feature_counter], 0.0);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(w.environment().step(env::north).truncated);
  EXPECT_TRUE(w.environment().step(env::north).truncated);

  auto never = make({{"time_limit", 1000000}});
  never->reset(1);
  for (int i = 0; i < 10000; ++i) {
    const step_result r = never->step(env::press);
    ASSERT_FALSE(r.terminated) << "the room never terminates";
    ASSERT_FALSE(r.truncated);
  }
}

TEST(Distractor, FeaturesLiveInTheEnvironment) {
  world w;
  const step_result r = w.act(env::north);
  EXPECT_EQ(r.obs.features.size(), env::feature_count);
  const double* row = r.obs.features.data();
  w.act(env::south);
  w.act(env::north);
  EXPECT_EQ(w.obs().features.data(), row) << "one stored row per state";
}

TEST(Distractor, DeterministicUnderASeedAndSeedsDiffer) {
  const auto run = [](std::uint64_t seed) {
    auto e = make({{"time_limit", 50}});
    std::vector<state_id> states{e->reset(seed).state};
    imrl::rng actions(5);
    for (int i = 0; i < 5000; ++i) {
      // Mostly presses, so the random station's draws show.
      const action_id a =
          actions.bernoulli(0.5) ? env::press : static_cast<action_id>(actions.below(4));
      const step_result r = e->step(a);
      states.push_back(r.obs.state);
      states.push_back(static_cast<state_id>(r.events.bits()));
      if (r.truncated) states.push_back(e->reset().state);
    }
    return states;
  };
  EXPECT_EQ(run(42), run(42));
  EXPECT_NE(run(42), run(43));

  // reset(seed) restarts the stream; reset() goes on with it.
  auto e = make();
  const state_id first = e->reset(7).state;
  EXPECT_EQ(e->reset(7).state, first);
  std::set<state_id> starts{first};
  for (int i = 0; i < 20; ++i) starts.insert(e->reset().state);
  EXPECT_GT(starts.size(), 1U);
}

template <class Exception, class F> std::string message_of(F&& f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

TEST(Distractor, StepOutsideAnEpisodeAndInvalidActionsThrow) {
  auto e = make({{"time_limit", 1}});
  EXPECT_NE(message_of<std::logic_error>([&] { e->step(env::press); }).find("before reset()"),
            std::string::npos);
  e->reset();
  for (action_id bad : {-1, 5}) {
    const std::string m = message_of<std::invalid_argument>([&] { e->step(bad); });
    EXPECT_NE(m.find("action " + std::to_string(bad)), std::string::npos) << m;
    EXPECT_NE(m.find("0 to 4"), std::string::npos) << m;
  }
  EXPECT_TRUE(e->step(env::press).truncated) << "an invalid action is not a step";
  const std::string m = message_of<std::logic_error>([&] { e->step(env::press); });
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  EXPECT_NE(m.find("call reset()"), std::string::npos) << m;
}

TEST(Distractor, FactoryRejectsInconsistentParameters) {
  const std::vector<std::pair<json, std::string>> cases{
      {{{"random_x", 5}}, "random_x 5 places the random station outside the room"},
      {{{"learnable_y", 5}}, "learnable_y 5 places the learnable station outside"},
      {{{"height", 4}}, "trivial_y 4 places the trivial station outside the room: with height 4"},
      {{{"start", "fixed"}, {"start_x", 7}}, "start_x 7 places the fixed start outside"},
      {{{"learnable_x", 0}}, "learnable station on the random station's cell (0, 0)"},
      {{{"trivial_y", 0}}, "trivial station on the random station's cell"},
      {{{"trivial_x", 4}, {"trivial_y", 0}}, "trivial station on the learnable station's cell"},
      {{{"width", 1}}, "'width' is 1, outside [2, 32]"},
      {{{"random_sounds", 1}}, "'random_sounds' is 1, outside [2, 32]"},
      {{{"learnable_sounds", 33}}, "'learnable_sounds' is 33, outside [2, 32]"},
      {{{"time_limit", 0}}, "'time_limit' is 0; it must be at least 1"},
      {{{"time_limit", 2.5}}, "'time_limit' must be an integer, not 2.5"},
      {{{"random_reward", "lots"}}, "'random_reward' must be a number"},
      {{{"start", "middle"}}, "'start' is \"middle\"; expected one of random_cell|fixed"},
      {{{"cost_of_living", nullptr}}, "'cost_of_living' is missing"},
  };
  for (const auto& [patch, expected] : cases) {
    // Named apart: lambdas capture structured bindings only from clang 16 on.
    const nlohmann::json& given = patch;
    const std::string m = message_of<std::invalid_argument>([&] { make(given); });
    EXPECT_NE(m.find(expected), std::string::npos) << "patch " << patch.dump() << ": " << m;
  }
  EXPECT_NO_THROW(make({{"start_x", 7}})) << "the fixed start matters only with start fixed";
  EXPECT_NE(message_of<std::invalid_argument>([] {
              imrl::distractor::descriptor().make_environment(json::array());
            }).find("must be a JSON object"),
            std::string::npos);
}

} // namespace
