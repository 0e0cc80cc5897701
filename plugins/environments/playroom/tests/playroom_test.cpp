#include "playroom.hpp"

#include <gtest/gtest.h>

#include <array>
#include <deque>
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
using env = imrl::playroom::playroom_environment;
using json = nlohmann::json;

// The walkthroughs play in a 4 x 4 room, which leaves the eye more room to move than the default
// 3 x 3 one. Cell index y * 4 + x:
//        x  0    1    2    3
//   y 0     sw   .    .    bb       sw light switch (0, 0) = cell 0, bb blue block (3, 0) = 3
//     1     .    ba   .    .        ba ball (1, 1) = 5
//     2     .    .    mk   .        mk toy monkey (2, 2) = 10
//     3     rb   .    .    be       rb red block (0, 3) = 12, be bell (3, 3) = 15
// State id: eye * 1024 + hand * 64 + marker * 4 + light * 2 + music.
const json four_by_four{{"width", 4},       {"height", 4},      {"light_switch_x", 0},
                        {"light_switch_y", 0}, {"ball_x", 1},    {"ball_y", 1},
                        {"bell_x", 3},      {"bell_y", 3},      {"blue_block_x", 3},
                        {"blue_block_y", 0}, {"red_block_x", 0}, {"red_block_y", 3},
                        {"toy_monkey_x", 2}, {"toy_monkey_y", 2}};
constexpr state_id eye_stride = 1024;
constexpr state_id hand_stride = 64;
constexpr state_id marker_stride = 4;

// Object features: 1 + toy, 0 for nothing, 7 for a block in the dark.
constexpr int sees_switch = 1;
constexpr int sees_ball = 2;
constexpr int sees_bell = 3;
constexpr int sees_blue = 4;
constexpr int sees_red = 5;
constexpr int sees_monkey = 6;

json default_params() {
  json params = json::object();
  for (const auto& p : imrl::playroom::descriptor().params)
    params[p.name] = json::parse(p.default_json);
  return params;
}

json merged(json base, const json& patch) {
  base.merge_patch(patch);
  return base;
}

std::unique_ptr<imrl::environment> make(const json& patch = json::object()) {
  return imrl::playroom::descriptor().make_environment(merged(default_params(), patch));
}

json fixed_start(int x, int y) { return {{"start", "fixed"}, {"start_x", x}, {"start_y", y}}; }

/// The 4 x 4 room with eye, hand and marker starting on (1, 2), patched.
json in_four(const json& patch = json::object()) {
  return merged(merged(four_by_four, fixed_start(1, 2)), patch);
}

event_set events_of(std::initializer_list<event_id> ids) {
  event_set set;
  for (event_id e : ids) set.insert(e);
  return set;
}

using xy = std::pair<int, int>;

/// An environment and its last observation, for playing in the room.
class room {
public:
  explicit room(const json& patch = in_four(), std::uint64_t seed = 1)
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
  [[nodiscard]] xy eye() const { return {at(env::feature_eye_x), at(env::feature_eye_y)}; }
  [[nodiscard]] xy hand() const { return {at(env::feature_hand_x), at(env::feature_hand_y)}; }
  [[nodiscard]] xy marker() const { return {at(env::feature_marker_x), at(env::feature_marker_y)}; }
  [[nodiscard]] state_id state() const { return obs_.state; }
  [[nodiscard]] const observation& obs() const { return obs_; }
  imrl::environment& environment() { return *env_; }

private:
  std::unique_ptr<imrl::environment> env_;
  observation obs_;
};

// In the 4 x 4 room from (1, 2), where eye, hand and marker all start.
constexpr std::initializer_list<action_id> light_switch_on{env::eye_north, env::eye_north,
                                                           env::eye_west, env::hand_to_eye,
                                                           env::act};
// Then, from the switch: the blue block in the light.
constexpr std::initializer_list<action_id> then_music_on{env::eye_east, env::eye_east,
                                                         env::eye_east, env::hand_to_eye,
                                                         env::act};

TEST(Playroom, DescriptorAndSpec) {
  const auto& d = imrl::playroom::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::environment);
  EXPECT_STREQ(d.id, "imrl/playroom-v1");
  ASSERT_NE(d.make_environment, nullptr);
  EXPECT_EQ(d.make_learner, nullptr);
  EXPECT_EQ(d.make_motivation, nullptr);
  for (const auto& p : d.params) EXPECT_STRNE(p.description, "") << p.name;

  const auto e = make();
  const auto& spec = e->spec();
  EXPECT_EQ(spec.state_count, 9 * 9 * 9 * 4) << "the default 3 x 3 room";
  EXPECT_EQ(spec.action_count, 10);
  EXPECT_EQ(spec.action_names,
            (std::vector<std::string>{"eye_to_hand", "eye_to_marker", "eye_north", "eye_south",
                                      "eye_east", "eye_west", "eye_to_random_toy", "hand_to_eye",
                                      "marker_to_eye", "act"}));
  EXPECT_EQ(spec.events, (std::vector<std::string>{"light_on", "light_off", "music_on",
                                                   "music_off", "bell", "monkey"}));
  std::vector<std::string> names;
  for (const auto& f : spec.features) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"eye_x", "eye_y", "hand_x", "hand_y", "marker_x",
                                             "marker_y", "light", "music", "eye_object",
                                             "hand_object", "marker_object", "bell_sound",
                                             "monkey_sound"}));
  ASSERT_EQ(spec.features.size(), env::feature_count);
  EXPECT_EQ(spec.features[env::feature_eye_x].high, 2.0);
  EXPECT_EQ(spec.features[env::feature_marker_y].high, 2.0);
  EXPECT_EQ(spec.features[env::feature_eye_object].high, 7.0);

  const auto wide = make({{"width", 6}, {"height", 2}, {"bell_y", 1}, {"red_block_y", 1},
                          {"toy_monkey_y", 0}, {"toy_monkey_x", 5}});
  EXPECT_EQ(wide->spec().state_count, 12 * 12 * 12 * 4);
  EXPECT_EQ(wide->spec().features[env::feature_hand_x].high, 5.0);
  EXPECT_EQ(wide->spec().features[env::feature_hand_y].high, 1.0);
}

TEST(Playroom, ResetStartsInTheDarkWithoutMusicEyeHandAndMarkerUniform) {
  // The default 3 x 3 room: state id eye * 324 + hand * 36 + marker * 4 + light * 2 + music.
  auto e = make();
  e->reset(21);
  std::array<std::map<int, int>, 3> cells; // eye, hand, marker
  for (int i = 0; i < 8000; ++i) {
    const observation o = e->reset();
    const auto f = o.features;
    const int eye = static_cast<int>(f[env::feature_eye_y] * 3 + f[env::feature_eye_x]);
    const int hand = static_cast<int>(f[env::feature_hand_y] * 3 + f[env::feature_hand_x]);
    const int marker = static_cast<int>(f[env::feature_marker_y] * 3 + f[env::feature_marker_x]);
    EXPECT_EQ(o.state, eye * 324 + hand * 36 + marker * 4);
    EXPECT_EQ(f[env::feature_light], 0.0);
    EXPECT_EQ(f[env::feature_music], 0.0);
    EXPECT_EQ(f[env::feature_bell_sound], 0.0);
    EXPECT_EQ(f[env::feature_monkey_sound], 0.0);
    ++cells[0][eye];
    ++cells[1][hand];
    ++cells[2][marker];
  }
  // 889 expected per cell, standard deviation 28: a count outside [750, 1030] is a bug.
  for (const auto& counts : cells) {
    ASSERT_EQ(counts.size(), 9U);
    for (const auto& [c, n] : counts) {
      EXPECT_GT(n, 750) << "cell " << c;
      EXPECT_LT(n, 1030) << "cell " << c;
    }
  }
}

TEST(Playroom, TheEyeStepsAcrossTheGridAndStopsAtItsEdges) {
  room r;
  EXPECT_EQ(r.state(), 9 * eye_stride + 9 * hand_stride + 9 * marker_stride);
  step_result s = r.act(env::eye_north);
  EXPECT_EQ(r.eye(), xy(1, 1));
  EXPECT_EQ(r.hand(), xy(1, 2)) << "the hand stays";
  EXPECT_EQ(r.marker(), xy(1, 2)) << "the marker stays";
  EXPECT_EQ(s.obs.state, 5 * eye_stride + 9 * hand_stride + 9 * marker_stride);
  EXPECT_TRUE(s.events.empty());
  EXPECT_EQ(s.reward_ext, 0.0);
  r.act({env::eye_north, env::eye_north});
  EXPECT_EQ(r.eye(), xy(1, 0)) << "the north edge";
  r.act({env::eye_west, env::eye_west});
  EXPECT_EQ(r.eye(), xy(0, 0)) << "the west edge";
  r.act({env::eye_south, env::eye_south, env::eye_south, env::eye_south});
  EXPECT_EQ(r.eye(), xy(0, 3)) << "the south edge";
  r.act({env::eye_east, env::eye_east, env::eye_east, env::eye_east});
  EXPECT_EQ(r.eye(), xy(3, 3)) << "the east edge";
  EXPECT_EQ(r.state(), 15 * eye_stride + 9 * hand_stride + 9 * marker_stride);
}

TEST(Playroom, HandAndMarkerMoveToTheEyeAndTheEyeJumpsToThem) {
  room r;
  r.act({env::eye_east, env::hand_to_eye});
  EXPECT_EQ(r.hand(), xy(2, 2));
  EXPECT_EQ(r.at(env::feature_hand_object), sees_monkey);
  r.act({env::eye_south, env::marker_to_eye});
  EXPECT_EQ(r.marker(), xy(2, 3));
  EXPECT_EQ(r.at(env::feature_marker_object), 0);
  r.act({env::eye_north, env::eye_north, env::eye_north});
  EXPECT_EQ(r.eye(), xy(2, 0));
  r.act(env::eye_to_hand);
  EXPECT_EQ(r.eye(), xy(2, 2));
  EXPECT_EQ(r.at(env::feature_eye_object), sees_monkey);
  r.act(env::eye_to_marker);
  EXPECT_EQ(r.eye(), xy(2, 3));
  EXPECT_EQ(r.state(), 14 * eye_stride + 10 * hand_stride + 14 * marker_stride);
}

TEST(Playroom, TheEyeJumpsToAUniformlyRandomToy) {
  room r(in_four(), 33);
  std::map<xy, int> landed;
  for (int i = 0; i < 60000; ++i) {
    const step_result s = r.act(env::eye_to_random_toy);
    ASSERT_TRUE(s.events.empty());
    ASSERT_EQ(r.hand(), xy(1, 2));
    ASSERT_EQ(r.marker(), xy(1, 2));
    ASSERT_NE(r.at(env::feature_eye_object), 0) << "always on a toy";
    ++landed[r.eye()];
    if (i % 900 == 899) r.environment().reset();
  }
  EXPECT_EQ(landed.size(), 6U);
  for (const xy& toy : {xy(0, 0), xy(1, 1), xy(3, 3), xy(3, 0), xy(0, 3), xy(2, 2)}) {
    // 10,000 expected, standard deviation 91.
    EXPECT_GT(landed[toy], 9500) << toy.first << "," << toy.second;
    EXPECT_LT(landed[toy], 10500) << toy.first << "," << toy.second;
  }
}

TEST(Playroom, TheSwitchTogglesTheLightWithEyeAndHandOnIt) {
  room r;
  r.act({env::eye_north, env::eye_north, env::eye_west});
  EXPECT_EQ(r.at(env::feature_eye_object), sees_switch);
  const state_id before = r.state();
  step_result s = r.act(env::act);
  EXPECT_TRUE(s.events.empty()) << "the hand is not on the switch";
  EXPECT_EQ(s.obs.state, before);
  r.act(env::hand_to_eye);
  s = r.act(env::act);
  EXPECT_EQ(s.events, events_of({env::light_on}));
  EXPECT_EQ(r.at(env::feature_light), 1);
  EXPECT_EQ(s.obs.state, 0 * eye_stride + 0 * hand_stride + 9 * marker_stride + 2);
  s = r.act(env::act);
  EXPECT_EQ(s.events, events_of({env::light_off}));
  EXPECT_EQ(r.at(env::feature_light), 0);
  EXPECT_EQ(s.obs.state, 9 * marker_stride);

  // The hand on the switch without the eye does nothing either.
  r.act(env::eye_east);
  s = r.act(env::act);
  EXPECT_TRUE(s.events.empty());
  EXPECT_EQ(r.at(env::feature_light), 0);
}

TEST(Playroom, TheBlocksSwitchTheMusicInTheLight) {
  room r;
  // In the dark the blue block looks like any block and cannot be told apart to be pushed.
  r.act({env::eye_north, env::eye_north, env::eye_east, env::eye_east});
  EXPECT_EQ(r.eye(), xy(3, 0));
  EXPECT_EQ(r.at(env::feature_eye_object), env::sees_unlit_block);
  r.act(env::hand_to_eye);
  EXPECT_EQ(r.at(env::feature_hand_object), env::sees_unlit_block);
  const state_id dark = r.state();
  step_result s = r.act(env::act);
  EXPECT_TRUE(s.events.empty());
  EXPECT_EQ(s.obs.state, dark);

  room lit;
  lit.act(light_switch_on);
  EXPECT_EQ(lit.at(env::feature_light), 1);
  lit.act({env::eye_east, env::eye_east, env::eye_east, env::hand_to_eye});
  EXPECT_EQ(lit.at(env::feature_eye_object), sees_blue);
  s = lit.act(env::act);
  EXPECT_EQ(s.events, events_of({env::music_on}));
  EXPECT_EQ(lit.at(env::feature_music), 1);
  EXPECT_EQ(s.obs.state, 3 * eye_stride + 3 * hand_stride + 9 * marker_stride + 2 + 1);
  s = lit.act(env::act);
  EXPECT_TRUE(s.events.empty()) << "the music is on already";
  EXPECT_EQ(lit.at(env::feature_music), 1);

  // The red block (0, 3) turns it off, once.
  lit.act({env::eye_to_marker, env::eye_west, env::eye_south, env::hand_to_eye});
  EXPECT_EQ(lit.at(env::feature_eye_object), sees_red);
  s = lit.act(env::act);
  EXPECT_EQ(s.events, events_of({env::music_off}));
  EXPECT_EQ(lit.at(env::feature_music), 0);
  s = lit.act(env::act);
  EXPECT_TRUE(s.events.empty()) << "the music is off already";

  // The red block in the dark: nothing, the music plays on.
  lit.act({env::eye_to_marker, env::eye_north, env::eye_north, env::eye_east, env::eye_east,
           env::hand_to_eye, env::act});
  ASSERT_EQ(lit.at(env::feature_music), 1);
  lit.act({env::eye_west, env::eye_west, env::eye_west, env::hand_to_eye, env::act});
  ASSERT_EQ(lit.at(env::feature_light), 0);
  lit.act({env::eye_south, env::eye_south, env::eye_south, env::hand_to_eye});
  EXPECT_EQ(lit.at(env::feature_eye_object), env::sees_unlit_block);
  s = lit.act(env::act);
  EXPECT_TRUE(s.events.empty());
  EXPECT_EQ(lit.at(env::feature_music), 1);
}

TEST(Playroom, BlocksCanBeMadeToWorkInTheDark) {
  room r(in_four({{"blocks_work_in_dark", true}}));
  r.act({env::eye_north, env::eye_north, env::eye_east, env::eye_east, env::hand_to_eye});
  step_result s = r.act(env::act);
  EXPECT_EQ(s.events, events_of({env::music_on}));
  EXPECT_EQ(r.at(env::feature_light), 0);
  EXPECT_EQ(r.at(env::feature_eye_object), env::sees_unlit_block) << "it still looks gray";
  r.act({env::eye_west, env::eye_west, env::eye_west, env::eye_south, env::eye_south,
         env::eye_south, env::hand_to_eye});
  s = r.act(env::act);
  EXPECT_EQ(s.events, events_of({env::music_off}));
}

TEST(Playroom, KickingTheBallAtTheBellRingsItAndFrightensTheMonkeyInTheDarkWithMusic) {
  // From (1, 2): eye and hand on the ball, the marker on the bell, the eye back on the ball.
  const std::initializer_list<action_id> aim{env::eye_north,  env::hand_to_eye, env::eye_south,
                                             env::eye_south,  env::eye_east,    env::eye_east,
                                             env::marker_to_eye, env::eye_to_hand};
  {
    room r;
    r.act({env::eye_north, env::hand_to_eye});
    step_result s = r.act(env::act);
    EXPECT_TRUE(s.events.empty()) << "the marker is not on the bell";
    r.act({env::eye_south, env::eye_south, env::eye_east, env::eye_east, env::marker_to_eye});
    EXPECT_EQ(r.at(env::feature_marker_object), sees_bell);
    r.act(env::eye_to_hand);
    EXPECT_EQ(r.at(env::feature_eye_object), sees_ball);
    s = r.act(env::act);
    EXPECT_EQ(s.events, events_of({env::bell_rings})) << "dark, but no music";
    EXPECT_EQ(r.at(env::feature_bell_sound), 1);
    EXPECT_EQ(r.at(env::feature_monkey_sound), 0);
    EXPECT_EQ(s.reward_ext, 0.0);
    EXPECT_FALSE(s.terminated);
    s = r.act(env::act);
    EXPECT_EQ(s.events, events_of({env::bell_rings})) << "kicked again";
    s = r.act(env::eye_north);
    EXPECT_EQ(r.at(env::feature_bell_sound), 0) << "the sound is of the last step only";
  }
  {
    // Light on, music on: the bell rings, the monkey stays calm.
    room r;
    r.act(light_switch_on);
    r.act(then_music_on);
    r.act({env::eye_to_marker});
    r.act(aim);
    const step_result s = r.act(env::act);
    EXPECT_EQ(s.events, events_of({env::bell_rings}));
    EXPECT_FALSE(s.terminated);
  }
  {
    // Light off again with the music on: the monkey cries out.
    room r;
    r.act(light_switch_on);
    r.act(then_music_on);
    r.act({env::eye_west, env::eye_west, env::eye_west, env::hand_to_eye, env::act});
    ASSERT_EQ(r.at(env::feature_light), 0);
    ASSERT_EQ(r.at(env::feature_music), 1);
    r.act({env::eye_to_marker});
    r.act(aim);
    const step_result s = r.act(env::act);
    EXPECT_EQ(s.events, events_of({env::bell_rings, env::monkey_cries}));
    EXPECT_EQ(s.reward_ext, 1.0);
    EXPECT_TRUE(s.terminated);
    EXPECT_FALSE(s.truncated);
    EXPECT_EQ(r.at(env::feature_bell_sound), 1);
    EXPECT_EQ(r.at(env::feature_monkey_sound), 1);
    EXPECT_EQ(s.obs.state, 5 * eye_stride + 5 * hand_stride + 15 * marker_stride + 1);
    EXPECT_THROW(r.environment().step(env::act), std::logic_error);
  }
}

TEST(Playroom, TheMonkeyCanCryAgainWhenItDoesNotEndTheEpisode) {
  room r(in_four({{"monkey_ends_episode", false}, {"monkey_reward", 5.0},
                 {"cost_of_living", -0.25}}));
  r.act(light_switch_on);
  r.act(then_music_on);
  r.act({env::eye_west, env::eye_west, env::eye_west, env::hand_to_eye, env::act, env::eye_east,
         env::eye_south, env::eye_south, env::eye_south, env::eye_east, env::eye_east,
         env::marker_to_eye, env::eye_to_hand, env::eye_east, env::eye_south, env::hand_to_eye});
  for (int kick = 0; kick < 3; ++kick) {
    const step_result s = r.act(env::act);
    EXPECT_EQ(s.events, events_of({env::bell_rings, env::monkey_cries}));
    EXPECT_DOUBLE_EQ(s.reward_ext, 5.0 - 0.25);
    EXPECT_FALSE(s.terminated);
  }
  EXPECT_DOUBLE_EQ(r.act(env::eye_north).reward_ext, -0.25);
}

TEST(Playroom, ActingOnTheBellTheMonkeyOrNothingDoesNothing) {
  room r;
  for (const std::initializer_list<action_id> place :
       {std::initializer_list<action_id>{}, {env::eye_east}, {env::eye_east, env::eye_south}}) {
    r.act(place);
    r.act(env::hand_to_eye);
    const state_id before = r.state();
    const step_result s = r.act(env::act);
    EXPECT_TRUE(s.events.empty());
    EXPECT_EQ(s.obs.state, before);
  }
  EXPECT_EQ(r.eye(), xy(3, 3)) << "the last place was the bell";
}

/// Fewest steps from the fixed start ((1, 2) unless the patch says otherwise) to the first occurrence of each event, by breadth-
/// first search over the deterministic actions (all but eye_to_random_toy), replaying each path
/// from a reset. Checks on the way that every state id is in range and names one situation, that
/// every situation has one id, and that every feature lies within its declared bounds.
struct exploration {
  std::size_t states = 0;
  std::array<int, 6> first_event_step{-1, -1, -1, -1, -1, -1};
  std::vector<action_id> monkey_path;
};

using situation_key = std::array<int, 8>; // eye, hand and marker x and y, light, music

exploration explore(const json& patch) {
  auto e = make(merged(merged(fixed_start(1, 2), patch),
                       {{"monkey_ends_episode", false}, {"time_limit", 1000000}}));
  const auto& spec = e->spec();
  std::map<state_id, situation_key> situation_of;
  std::map<situation_key, state_id> id_of;
  exploration result;
  std::deque<std::vector<action_id>> frontier;

  const auto visit = [&](const observation& o, const std::vector<action_id>& path) {
    EXPECT_GE(o.state, 0);
    EXPECT_LT(o.state, spec.state_count);
    EXPECT_EQ(o.features.size(), spec.features.size());
    for (std::size_t i = 0; i < o.features.size(); ++i) {
      EXPECT_GE(o.features[i], spec.features[i].low) << spec.features[i].name;
      EXPECT_LE(o.features[i], spec.features[i].high) << spec.features[i].name;
    }
    situation_key key{};
    for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<int>(o.features[i]);
    const auto [at_id, new_id] = situation_of.emplace(o.state, key);
    EXPECT_EQ(at_id->second, key) << "state " << o.state << " names two situations";
    EXPECT_EQ(id_of.emplace(key, o.state).first->second, o.state)
        << "one situation has two state ids";
    if (new_id) frontier.push_back(path);
  };

  visit(e->reset(), {});
  while (!frontier.empty()) {
    const std::vector<action_id> path = frontier.front();
    frontier.pop_front();
    for (action_id a = 0; a < spec.action_count; ++a) {
      if (a == env::eye_to_random_toy) continue;
      e->reset();
      for (action_id p : path) e->step(p);
      const step_result r = e->step(a);
      std::vector<action_id> longer = path;
      longer.push_back(a);
      r.events.for_each([&](event_id ev) {
        auto& first = result.first_event_step[static_cast<std::size_t>(ev)];
        if (first < 0) {
          first = static_cast<int>(longer.size());
          if (ev == env::monkey_cries) result.monkey_path = longer;
        }
      });
      visit(r.obs, longer);
    }
  }
  result.states = situation_of.size();
  return result;
}

TEST(Playroom, StateIdsAreUniqueDenseAndFeaturesBounded) {
  // The default 3 x 3 room:
  //        x  0    1    2
  //   y 0     sw   .    bb
  //     1     .    ba   mk
  //     2     rb   .    be
  const exploration d = explore(json::object());
  EXPECT_EQ(d.states, 9U * 9U * 9U * 4U) << "every state id is reachable";
  // Fewest steps from (1, 2), worked out by hand:
  //  light_on   5: north, north, west to the switch, hand to eye, act.
  //  light_off  6: one more act.
  //  music_on   9: light_on, then east x2 to the blue block, hand to eye, act.
  //  music_off 13: music_on, then eye to the marker (still at (1, 2)), west to the red block,
  //                hand to eye, act.
  //  bell       6: east to the bell, marker to eye, eye to the hand (still at the start), north
  //                to the ball, hand to eye, act.
  //  monkey    20: east to the bell, marker to eye (2); west x2, north x2 to the switch, hand to
  //                eye, act: light on (8); east x2 to the blue block, hand to eye, act: music on
  //                (12); west x2, hand to eye, act: light off (16); east, south to the ball, hand
  //                to eye, act (20).
  EXPECT_EQ(d.first_event_step, (std::array<int, 6>{5, 6, 9, 13, 6, 20}));
  room r(fixed_start(1, 2));
  for (action_id a : d.monkey_path) {
    const step_result s = r.act(a);
    EXPECT_EQ(s.terminated, s.events.contains(env::monkey_cries));
  }
  EXPECT_EQ(r.at(env::feature_monkey_sound), 1) << "the path found cries out";

  const exploration x = explore(four_by_four);
  EXPECT_EQ(x.states, 16U * 16U * 16U * 4U);
  // In the 4 x 4 room:
  //  light_on   5: north, north, west to the switch, hand to eye, act.
  //  light_off  6: one more act.
  //  music_on  10: light_on, then east x3 to the blue block, hand to eye, act.
  //  music_off 15: music_on, then eye to the marker (still at (1, 2)), west, south to the red
  //                block, hand to eye, act.
  //  bell       8: east, east, south to the bell, marker to eye, eye to the hand (still at the
  //                start), north to the ball, hand to eye, act.
  //  monkey    24: music_on (10); south x3 to the bell, marker to eye (14); eye to the hand on
  //                the blue block, west x3 to the switch, hand to eye, act: light off (20); east,
  //                south to the ball, hand to eye, act (24).
  EXPECT_EQ(x.first_event_step, (std::array<int, 6>{5, 6, 10, 15, 8, 24}));

  const json small{{"width", 3}, {"height", 2}, {"light_switch_x", 0}, {"light_switch_y", 0},
                   {"ball_x", 1}, {"ball_y", 0}, {"bell_x", 2}, {"bell_y", 0},
                   {"blue_block_x", 0}, {"blue_block_y", 1}, {"red_block_x", 1},
                   {"red_block_y", 1}, {"toy_monkey_x", 2}, {"toy_monkey_y", 1},
                   {"start_x", 1}, {"start_y", 1}};
  EXPECT_EQ(make(small)->spec().state_count, 6 * 6 * 6 * 4);
  const exploration s = explore(small);
  EXPECT_EQ(s.states, 6U * 6U * 6U * 4U);
}

TEST(Playroom, TheRandomLayoutPutsEveryToyOnItsOwnCellAtEachReset) {
  auto e = make({{"layout", "random"}, {"time_limit", 100000}});
  e->reset(12);
  std::map<int, std::set<int>> cells_of; // toy feature value -> cells it was seen on
  for (int episode = 0; episode < 400; ++episode) {
    e->reset();
    std::map<int, int> toy_at; // cell -> what the eye sees there
    for (int look = 0; look < 80; ++look) {
      const observation o = e->step(env::eye_to_random_toy).obs;
      const int cell = static_cast<int>(o.features[env::feature_eye_y] * 3 +
                                        o.features[env::feature_eye_x]);
      const int seen = static_cast<int>(o.features[env::feature_eye_object]);
      ASSERT_NE(seen, 0) << "the eye lands on a toy";
      const auto [it, fresh] = toy_at.emplace(cell, seen);
      ASSERT_EQ(it->second, seen) << "one toy per cell within an episode";
    }
    // Six toys; in the dark both blocks show as 7. Missing one in 80 looks: below 1e-5.
    ASSERT_EQ(toy_at.size(), 6U);
    std::multiset<int> seen;
    for (const auto& [cell, toy] : toy_at) {
      seen.insert(toy);
      cells_of[toy].insert(cell);
    }
    EXPECT_EQ(seen, (std::multiset<int>{sees_switch, sees_ball, sees_bell, sees_monkey,
                                        env::sees_unlit_block, env::sees_unlit_block}));
  }
  for (const int toy : {sees_switch, sees_ball, sees_bell, sees_monkey})
    EXPECT_EQ(cells_of[toy].size(), 9U) << "toy " << toy << " visits every cell";
}

TEST(Playroom, RewardsFollowTheParameters) {
  room r(in_four({{"cost_of_living", -0.5}, {"monkey_reward", 3.0}}));
  for (action_id a : light_switch_on) EXPECT_DOUBLE_EQ(r.act(a).reward_ext, -0.5);
  r.act(then_music_on);
  r.act({env::eye_south, env::eye_south, env::eye_south, env::marker_to_eye, env::eye_to_hand,
         env::eye_west, env::eye_west, env::eye_west, env::hand_to_eye, env::act, env::eye_east,
         env::eye_south, env::hand_to_eye});
  const step_result s = r.act(env::act);
  ASSERT_TRUE(s.events.contains(env::monkey_cries));
  EXPECT_DOUBLE_EQ(s.reward_ext, 2.5);
}

TEST(Playroom, TimeLimitTruncatesExactlyAndResetRestartsTheRoom) {
  room r(in_four({{"time_limit", 7}}));
  r.act(light_switch_on);
  EXPECT_FALSE(r.act(env::eye_east).truncated);
  const step_result last = r.act(env::eye_east);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_EQ(r.at(env::feature_light), 1) << "the truncated step still reports the room";
  const std::string m = [&] {
    try {
      r.environment().step(env::act);
    } catch (const std::logic_error& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  }();
  EXPECT_NE(m.find("call reset()"), std::string::npos) << m;

  const observation o = r.environment().reset();
  EXPECT_EQ(o.state, 9 * eye_stride + 9 * hand_stride + 9 * marker_stride) << "dark, silent";
  for (int i = 0; i < 6; ++i) EXPECT_FALSE(r.environment().step(env::eye_north).truncated);
  EXPECT_TRUE(r.environment().step(env::eye_north).truncated);

  // The step that makes the monkey cry at the time limit terminates; it is not also truncated.
  room edge(in_four({{"time_limit", 24}}));
  edge.act(light_switch_on);
  edge.act(then_music_on);
  edge.act({env::eye_south, env::eye_south, env::eye_south, env::marker_to_eye, env::eye_to_hand,
            env::eye_west, env::eye_west, env::eye_west, env::hand_to_eye, env::act,
            env::eye_east, env::eye_south, env::hand_to_eye});
  const step_result cry = edge.act(env::act);
  EXPECT_TRUE(cry.terminated);
  EXPECT_FALSE(cry.truncated);
}

TEST(Playroom, FeaturesLiveInTheEnvironment) {
  room r;
  const double* storage = r.obs().features.data();
  const step_result s = r.act(env::eye_north);
  EXPECT_EQ(s.obs.features.data(), storage);
  EXPECT_EQ(s.obs.features.size(), env::feature_count);
}

TEST(Playroom, DeterministicUnderASeedAndSeedsDiffer) {
  const auto run = [](std::uint64_t seed, const json& patch) {
    auto e = make(merged(patch, {{"time_limit", 60}}));
    std::vector<double> trace{static_cast<double>(e->reset(seed).state)};
    imrl::rng actions(5);
    for (int i = 0; i < 20000; ++i) {
      const auto a = static_cast<action_id>(actions.below(env::action_count));
      const step_result r = e->step(a);
      trace.push_back(static_cast<double>(r.obs.state));
      trace.push_back(static_cast<double>(r.events.bits()));
      trace.push_back(r.reward_ext);
      trace.insert(trace.end(), r.obs.features.begin(), r.obs.features.end());
      if (r.truncated || r.terminated) trace.push_back(static_cast<double>(e->reset().state));
    }
    return trace;
  };
  for (const json& patch : {json::object(), json{{"layout", "random"}}}) {
    EXPECT_EQ(run(42, patch), run(42, patch)) << patch.dump();
    EXPECT_NE(run(42, patch), run(43, patch)) << patch.dump();
  }

  // reset(seed) restarts the stream, whatever came before; reset() goes on with it.
  auto e = make({{"layout", "random"}});
  const state_id first = e->reset(7).state;
  const double first_eye_object = e->step(env::eye_to_random_toy).obs.features[env::feature_eye_object];
  for (int i = 0; i < 5; ++i) e->reset();
  EXPECT_EQ(e->reset(7).state, first);
  EXPECT_EQ(e->step(env::eye_to_random_toy).obs.features[env::feature_eye_object],
            first_eye_object);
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

TEST(Playroom, StepOutsideAnEpisodeAndInvalidActionsThrow) {
  auto e = make({{"time_limit", 1}});
  EXPECT_NE(message_of<std::logic_error>([&] { e->step(env::act); }).find("before reset()"),
            std::string::npos);
  e->reset();
  for (action_id bad : {-1, 10}) {
    const std::string m = message_of<std::invalid_argument>([&] { e->step(bad); });
    EXPECT_NE(m.find("action " + std::to_string(bad)), std::string::npos) << m;
    EXPECT_NE(m.find("0 to 9"), std::string::npos) << m;
  }
  EXPECT_TRUE(e->step(env::act).truncated) << "an invalid action is not a step";
  const std::string m = message_of<std::logic_error>([&] { e->step(env::act); });
  EXPECT_NE(m.find("ended"), std::string::npos) << m;
  EXPECT_NE(m.find("call reset()"), std::string::npos) << m;
}

TEST(Playroom, FactoryRejectsInconsistentParameters) {
  const std::vector<std::pair<json, std::string>> cases{
      {{{"width", 2}, {"height", 2}}, "a 2 x 2 grid has 4 cells, too few for the six toys"},
      {{{"bell_x", 4}}, "bell_x 4 places the bell outside the grid: with width 3"},
      {{{"height", 2}}, "bell_y 2 places the bell outside the grid: with height 2"},
      {{{"ball_x", 0}, {"ball_y", 0}}, "put the ball on the cell of the light switch (0, 0)"},
      {{{"toy_monkey_y", 2}}, "put the toy monkey on the cell of the bell (2, 2)"},
      {{{"start", "fixed"}, {"start_y", 4}}, "start_y 4 places the fixed start outside"},
      {{{"width", 9}}, "'width' is 9, outside [2, 8]"},
      {{{"time_limit", 0}}, "'time_limit' is 0; it must be at least 1"},
      {{{"time_limit", 1.5}}, "'time_limit' must be an integer, not 1.5"},
      {{{"monkey_reward", "big"}}, "'monkey_reward' must be a number"},
      {{{"monkey_ends_episode", 1}}, "'monkey_ends_episode' must be true or false"},
      {{{"layout", "messy"}}, "'layout' is \"messy\"; expected one of fixed|random"},
      {{{"cost_of_living", nullptr}}, "'cost_of_living' is missing"},
  };
  for (const auto& [patch, expected] : cases) {
    // Named apart: lambdas capture structured bindings only from clang 16 on.
    const nlohmann::json& given = patch;
    const std::string m = message_of<std::invalid_argument>([&] { make(given); });
    EXPECT_NE(m.find(expected), std::string::npos) << "patch " << patch.dump() << ": " << m;
  }
  // Places that are not used are not checked.
  EXPECT_NO_THROW(make({{"start_x", 7}}));
  EXPECT_NO_THROW(make({{"layout", "random"}, {"width", 3}, {"height", 2}}));
}

} // namespace
