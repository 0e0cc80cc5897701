#include "playworld.hpp"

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
using env = imrl::playworld::playworld_environment;
using json = nlohmann::json;

// Headings as the feature reports them.
constexpr int north = 0;
constexpr int east = 1;
constexpr int south = 2;
constexpr int west = 3;

// With the default parameters (two 5x5 rooms, door in row 2): the light panel hangs on the north
// wall above (1, 0), the door panel on the south wall below (3, 4), the charger on the east wall of
// the right room beside (10, 2); the doorway is (5, 2).

json default_params() {
  json params = json::object();
  for (const auto& p : imrl::playworld::descriptor().params)
    params[p.name] = json::parse(p.default_json);
  return params;
}

std::unique_ptr<imrl::environment> make(const json& patch = json::object()) {
  json params = default_params();
  params.merge_patch(patch);
  return imrl::playworld::descriptor().make_environment(params);
}

json fixed_start(int x, int y, const char* heading) {
  return {{"start", "fixed"}, {"start_x", x}, {"start_y", y}, {"start_heading", heading}};
}

json merged(json base, const json& patch) {
  base.merge_patch(patch);
  return base;
}

event_set events_of(std::initializer_list<event_id> ids) {
  event_set set;
  for (event_id e : ids) set.insert(e);
  return set;
}

/// An environment and its last observation, for walking through the world.
class world {
public:
  explicit world(const json& patch = json::object()) : env_(make(patch)) { obs_ = env_->reset(1); }

  step_result act(action_id action) {
    step_result r = env_->step(action);
    obs_ = r.obs;
    return r;
  }
  void act(std::initializer_list<action_id> actions) {
    for (action_id a : actions) act(a);
  }

  [[nodiscard]] std::tuple<int, int, int> pose() const {
    return {at(env::feature_x), at(env::feature_y), at(env::feature_heading)};
  }
  [[nodiscard]] int at(std::size_t feature) const {
    return static_cast<int>(obs_.features[feature]);
  }
  /// light panel, door panel, door, charger
  [[nodiscard]] std::array<int, 4> visible() const {
    return {at(env::feature_light_panel_visible), at(env::feature_door_panel_visible),
            at(env::feature_door_visible), at(env::feature_charger_visible)};
  }
  [[nodiscard]] state_id state() const { return obs_.state; }
  [[nodiscard]] const observation& obs() const { return obs_; }
  imrl::environment& environment() { return *env_; }

private:
  std::unique_ptr<imrl::environment> env_;
  observation obs_;
};

// From (2, 2) facing north: light on, then the door open; the robot ends at the door panel.
constexpr std::initializer_list<action_id> light_then_door{
    env::approach_light_panel, env::push, env::approach_door_panel, env::push};

TEST(Playworld, DescriptorAndSpec) {
  const auto& d = imrl::playworld::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::environment);
  EXPECT_STREQ(d.id, "imrl/playworld-v1");
  ASSERT_NE(d.make_environment, nullptr);
  EXPECT_EQ(d.make_learner, nullptr);
  EXPECT_EQ(d.make_motivation, nullptr);
  for (const auto& p : d.params) EXPECT_STRNE(p.description, "") << p.name;

  const auto e = make();
  const auto& spec = e->spec();
  // 16 * 25 left-room states (cell, heading, light, door) + 8 * 26 with the door open (doorway and
  // right-room cells, heading, light).
  EXPECT_EQ(spec.state_count, 608);
  EXPECT_EQ(spec.action_count, 9);
  EXPECT_EQ(spec.action_names,
            (std::vector<std::string>{"forward", "rotate_clockwise", "rotate_counterclockwise",
                                      "approach_light_panel", "approach_door_panel",
                                      "approach_door", "approach_charger", "push", "charge"}));
  EXPECT_EQ(spec.events,
            (std::vector<std::string>{"light_on", "light_off", "door_open", "door_close", "bell"}));
  std::vector<std::string> names;
  for (const auto& f : spec.features) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "heading", "light", "door",
                                             "light_panel_visible", "door_panel_visible",
                                             "door_visible", "charger_visible", "alarm_sound",
                                             "bell_sound"}));
  ASSERT_EQ(spec.features.size(), env::feature_count);
  EXPECT_EQ(spec.features[env::feature_x].high, 10.0);
  EXPECT_EQ(spec.features[env::feature_y].high, 4.0);
  EXPECT_EQ(spec.features[env::feature_heading].high, 3.0);
}

TEST(Playworld, ResetStartsInTheDarkLeftRoomUniformly) {
  auto e = make();
  e->reset(11);
  std::set<std::tuple<int, int, int>> starts;
  for (int i = 0; i < 5000; ++i) {
    const observation o = e->reset();
    const auto f = o.features;
    const int x = static_cast<int>(f[env::feature_x]);
    const int y = static_cast<int>(f[env::feature_y]);
    const int h = static_cast<int>(f[env::feature_heading]);
    ASSERT_LT(x, 5);
    EXPECT_EQ(f[env::feature_light], 0.0);
    EXPECT_EQ(f[env::feature_door], 0.0);
    // In the dark only the glowing light panel is visible.
    EXPECT_EQ(f[env::feature_light_panel_visible], 1.0);
    EXPECT_EQ(f[env::feature_door_panel_visible], 0.0);
    EXPECT_EQ(f[env::feature_door_visible], 0.0);
    EXPECT_EQ(f[env::feature_charger_visible], 0.0);
    EXPECT_EQ(f[env::feature_alarm_sound], 0.0);
    EXPECT_EQ(f[env::feature_bell_sound], 0.0);
    // Left room, dark, closed: ((cell * 4 + heading) * 2 + 0) * 2 + 0.
    EXPECT_EQ(o.state, ((y * 5 + x) * 4 + h) * 4);
    starts.insert({x, y, h});
  }
  // 25 cells x 4 headings; missing one in 5000 uniform draws has probability below 1e-19.
  EXPECT_EQ(starts.size(), 100U);
}

TEST(Playworld, VisibilityInTheLeftRoom) {
  world w(fixed_start(2, 2, "north"));
  EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 0, 0, 0}));
  w.act({env::approach_light_panel, env::push});
  EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 1, 1, 0})) << "the lamp shows door panel and door";
  w.act({env::approach_door_panel, env::push});
  EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 1, 1, 1})) << "the charger shows through the door";
  w.act({env::approach_light_panel, env::push});
  EXPECT_EQ(w.at(env::feature_light), 0);
  EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 0, 0, 1})) << "in the dark only what glows";
}

TEST(Playworld, VisibilityInTheDoorwayAndTheRightRoom) {
  world w(fixed_start(2, 2, "north"));
  w.act(light_then_door);
  w.act({env::approach_door, env::forward});
  EXPECT_EQ(w.pose(), std::make_tuple(5, 2, east));
  EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 1, 1, 1}));
  w.act(env::forward);
  EXPECT_EQ(w.pose(), std::make_tuple(6, 2, east));
  EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 1, 1, 1}));

  world dark(fixed_start(2, 2, "north"));
  dark.act(light_then_door);
  dark.act({env::approach_light_panel, env::push, env::approach_charger});
  EXPECT_EQ(dark.pose(), std::make_tuple(10, 2, east));
  EXPECT_EQ(dark.at(env::feature_light), 0);
  EXPECT_EQ(dark.visible(), (std::array<int, 4>{1, 0, 0, 1}));
}

TEST(Playworld, RightRoomLightingAndChargerGlowAreParameters) {
  // Charger not glowing, right room lit by the lamp: the charger shows only in the light.
  {
    world w(merged(fixed_start(2, 2, "north"), {{"charger_glows", false}}));
    w.act(light_then_door);
    EXPECT_EQ(w.visible()[3], 1);
    w.act({env::approach_charger, env::approach_light_panel, env::push});
    EXPECT_EQ(w.visible()[3], 0);
    const state_id before = w.state();
    w.act(env::approach_charger);
    EXPECT_EQ(w.state(), before) << "an invisible charger cannot be approached";
  }
  // Right room always lit: the door and the charger show from the right room in the dark, and the
  // charger through the open door from the dark left room.
  {
    world w(merged(fixed_start(2, 2, "north"),
                   {{"charger_glows", false}, {"right_room_light", "always"}}));
    w.act(light_then_door);
    w.act({env::approach_light_panel, env::push});
    EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 0, 0, 1}));
    w.act(env::approach_charger);
    EXPECT_EQ(w.pose(), std::make_tuple(10, 2, east));
    EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 0, 1, 1}));
    w.act({env::approach_door, env::forward});
    EXPECT_EQ(w.pose(), std::make_tuple(5, 2, west));
    EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 0, 1, 1})) << "the doorway sees the lit side";
  }
  // Right room never lit: from there the door is never visible, even with the lamp on.
  {
    world w(merged(fixed_start(2, 2, "north"), {{"right_room_light", "never"}}));
    w.act(light_then_door);
    w.act(env::approach_charger);
    EXPECT_EQ(w.pose(), std::make_tuple(10, 2, east));
    EXPECT_EQ(w.visible(), (std::array<int, 4>{1, 1, 0, 1}));
    const state_id before = w.state();
    w.act(env::approach_door);
    EXPECT_EQ(w.state(), before);
  }
}

TEST(Playworld, ForwardMovesUnlessAWallOrTheClosedDoorIsAhead) {
  world w(fixed_start(0, 0, "north"));
  const state_id corner = w.state();
  step_result r = w.act(env::forward);
  EXPECT_EQ(w.pose(), std::make_tuple(0, 0, north)) << "north wall";
  EXPECT_EQ(r.obs.state, corner);
  EXPECT_TRUE(r.events.empty());
  EXPECT_DOUBLE_EQ(r.reward_ext, -0.01);
  w.act({env::rotate_counterclockwise, env::forward});
  EXPECT_EQ(w.pose(), std::make_tuple(0, 0, west)) << "west wall";
  w.act({env::rotate_counterclockwise, env::forward});
  EXPECT_EQ(w.pose(), std::make_tuple(0, 1, south));

  world d(fixed_start(2, 2, "north"));
  d.act(env::forward);
  EXPECT_EQ(d.pose(), std::make_tuple(2, 1, north));
  d.act({env::approach_light_panel, env::push, env::approach_door});
  EXPECT_EQ(d.pose(), std::make_tuple(4, 2, east));
  r = d.act(env::forward);
  EXPECT_EQ(d.pose(), std::make_tuple(4, 2, east)) << "the closed door";
  EXPECT_TRUE(r.events.empty());
  d.act({env::approach_door_panel, env::push, env::approach_door, env::rotate_counterclockwise,
         env::forward, env::rotate_clockwise, env::forward});
  EXPECT_EQ(d.pose(), std::make_tuple(4, 1, east)) << "the shared wall beside the open door";
  d.act({env::approach_door, env::forward});
  EXPECT_EQ(d.pose(), std::make_tuple(5, 2, east)) << "into the open doorway";
  d.act({env::rotate_counterclockwise, env::forward});
  EXPECT_EQ(d.pose(), std::make_tuple(5, 2, north)) << "the door frame";
  d.act({env::rotate_clockwise, env::forward});
  EXPECT_EQ(d.pose(), std::make_tuple(6, 2, east)) << "into the right room";
  d.act({env::forward, env::forward, env::forward, env::forward, env::forward});
  EXPECT_EQ(d.pose(), std::make_tuple(10, 2, east)) << "stopped by the east wall";
  d.act({env::rotate_clockwise, env::rotate_clockwise});
  for (int i = 0; i < 5; ++i) d.act(env::forward);
  EXPECT_EQ(d.pose(), std::make_tuple(5, 2, west));
  d.act(env::forward);
  EXPECT_EQ(d.pose(), std::make_tuple(4, 2, west)) << "back into the left room";
}

TEST(Playworld, RotationsTurnInPlace) {
  world w(fixed_start(2, 2, "north"));
  for (int heading : {east, south, west, north}) {
    const step_result r = w.act(env::rotate_clockwise);
    EXPECT_EQ(w.pose(), std::make_tuple(2, 2, heading));
    EXPECT_TRUE(r.events.empty());
  }
  for (int heading : {west, south, east, north}) {
    w.act(env::rotate_counterclockwise);
    EXPECT_EQ(w.pose(), std::make_tuple(2, 2, heading));
  }
}

TEST(Playworld, ApproachInTheDarkReachesOnlyTheLightPanel) {
  world w(fixed_start(4, 4, "south"));
  for (action_id a : {env::approach_door_panel, env::approach_door, env::approach_charger}) {
    const state_id before = w.state();
    const step_result r = w.act(a);
    EXPECT_EQ(r.obs.state, before) << "action " << a << " is a no-op in the dark";
    EXPECT_DOUBLE_EQ(r.reward_ext, -0.01) << "a no-op still costs a step";
  }
  w.act(env::approach_light_panel);
  EXPECT_EQ(w.pose(), std::make_tuple(1, 0, north));
  const state_id there = w.state();
  w.act(env::approach_light_panel);
  EXPECT_EQ(w.state(), there);
}

TEST(Playworld, ApproachInTheLightAndThroughTheOpenDoor) {
  world w(fixed_start(0, 4, "west"));
  w.act({env::approach_light_panel, env::push});
  const state_id lit = w.state();
  w.act(env::approach_charger);
  EXPECT_EQ(w.state(), lit) << "the charger is behind the closed door";
  w.act(env::approach_door);
  EXPECT_EQ(w.pose(), std::make_tuple(4, 2, east));
  w.act(env::approach_door_panel);
  EXPECT_EQ(w.pose(), std::make_tuple(3, 4, south));
  w.act({env::push, env::approach_charger});
  EXPECT_EQ(w.pose(), std::make_tuple(10, 2, east)) << "through the open door";
  w.act(env::approach_door);
  EXPECT_EQ(w.pose(), std::make_tuple(6, 2, west)) << "the door from the right room's side";
  w.act(env::approach_door_panel);
  EXPECT_EQ(w.pose(), std::make_tuple(3, 4, south));
  w.act({env::approach_charger, env::approach_light_panel});
  EXPECT_EQ(w.pose(), std::make_tuple(1, 0, north));

  w.act({env::approach_door, env::forward});
  EXPECT_EQ(w.pose(), std::make_tuple(5, 2, east));
  const state_id in_doorway = w.state();
  w.act(env::approach_door);
  EXPECT_EQ(w.state(), in_doorway) << "standing in the door";
  w.act(env::approach_charger);
  EXPECT_EQ(w.pose(), std::make_tuple(10, 2, east));

  // In the dark right room the door and the door panel do not show; the glowing panel does.
  w.act({env::approach_light_panel, env::push, env::approach_charger});
  const state_id dark_right = w.state();
  w.act(env::approach_door);
  w.act(env::approach_door_panel);
  EXPECT_EQ(w.state(), dark_right);
  w.act(env::approach_light_panel);
  EXPECT_EQ(w.pose(), std::make_tuple(1, 0, north));
}

TEST(Playworld, PushTogglesTheLightBothWays) {
  world w(fixed_start(1, 0, "north"));
  step_result r = w.act(env::push);
  EXPECT_EQ(r.events, events_of({env::light_on}));
  EXPECT_EQ(w.at(env::feature_light), 1);
  EXPECT_EQ(w.at(env::feature_alarm_sound), 0);
  r = w.act(env::push);
  EXPECT_EQ(r.events, events_of({env::light_off}));
  EXPECT_EQ(w.at(env::feature_light), 0);
  w.act(env::rotate_clockwise);
  r = w.act(env::push);
  EXPECT_TRUE(r.events.empty()) << "beside the panel but not facing it";
  EXPECT_EQ(w.at(env::feature_light), 0);
}

TEST(Playworld, PushTogglesTheDoorAndOpeningRingsTheAlarm) {
  world w(fixed_start(2, 2, "north"));
  w.act({env::approach_light_panel, env::push, env::approach_door_panel});
  step_result r = w.act(env::push);
  EXPECT_EQ(r.events, events_of({env::door_open}));
  EXPECT_EQ(w.at(env::feature_door), 1);
  EXPECT_EQ(w.at(env::feature_alarm_sound), 1);
  r = w.act(env::push);
  EXPECT_EQ(r.events, events_of({env::door_close}));
  EXPECT_EQ(w.at(env::feature_door), 0);
  EXPECT_EQ(w.at(env::feature_alarm_sound), 0) << "closing is silent";

  // A panel works by touch: in the dark, facing the door panel, a push opens the door.
  world dark(fixed_start(3, 4, "south"));
  r = dark.act(env::push);
  EXPECT_EQ(r.events, events_of({env::door_open}));
  EXPECT_EQ(dark.at(env::feature_light), 0);
}

TEST(Playworld, PushFacingNothingTheDoorOrTheChargerDoesNothing) {
  world w(fixed_start(2, 2, "north"));
  const state_id before = w.state();
  step_result r = w.act(env::push);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(r.obs.state, before);
  w.act(light_then_door);
  w.act(env::approach_door);
  EXPECT_EQ(w.pose(), std::make_tuple(4, 2, east));
  const state_id at_door = w.state();
  r = w.act(env::push);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(r.obs.state, at_door);
  w.act(env::approach_charger);
  const state_id at_charger = w.state();
  r = w.act(env::push);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(r.obs.state, at_charger);
}

TEST(Playworld, ChargeRingsTheBellOnlyFacingTheCharger) {
  world w(fixed_start(2, 2, "north"));
  step_result r = w.act(env::charge);
  EXPECT_TRUE(r.events.empty());
  EXPECT_DOUBLE_EQ(r.reward_ext, -0.01);
  w.act(light_then_door);
  w.act({env::approach_door, env::forward});
  r = w.act(env::charge);
  EXPECT_TRUE(r.events.empty()) << "in the doorway, facing the charger from afar";
  w.act(env::approach_charger);
  r = w.act(env::charge);
  EXPECT_EQ(r.events, events_of({env::bell}));
  EXPECT_DOUBLE_EQ(r.reward_ext, 1.0 - 0.01);
  EXPECT_EQ(w.at(env::feature_bell_sound), 1);
  r = w.act(env::charge);
  EXPECT_EQ(r.events, events_of({env::bell})) << "charging repeats";
  r = w.act(env::rotate_counterclockwise);
  EXPECT_EQ(w.at(env::feature_bell_sound), 0);
  EXPECT_DOUBLE_EQ(r.reward_ext, -0.01);
  r = w.act(env::charge);
  EXPECT_TRUE(r.events.empty()) << "beside the charger, facing north";
  EXPECT_DOUBLE_EQ(r.reward_ext, -0.01);
}

TEST(Playworld, RewardsFollowTheParameters) {
  world w(merged(fixed_start(2, 2, "north"), {{"cost_of_living", -0.5}, {"charge_reward", 3.0}}));
  for (action_id a : light_then_door) EXPECT_DOUBLE_EQ(w.act(a).reward_ext, -0.5);
  EXPECT_DOUBLE_EQ(w.act(env::approach_charger).reward_ext, -0.5);
  EXPECT_DOUBLE_EQ(w.act(env::charge).reward_ext, 2.5);
}

/// The events of each step of `actions` from (2, 2) facing north, in order, and the return.
std::pair<std::vector<event_id>, double> run_from_centre(std::initializer_list<action_id> actions) {
  world w(fixed_start(2, 2, "north"));
  std::vector<event_id> seen;
  double total = 0.0;
  for (action_id a : actions) {
    const step_result r = w.act(a);
    r.events.for_each([&](event_id e) { seen.push_back(e); });
    total += r.reward_ext;
    EXPECT_FALSE(r.truncated);
    EXPECT_FALSE(r.terminated);
  }
  return {seen, total};
}

TEST(Playworld, ShortestSequencesRingLightDoorBellInOrder) {
  const std::vector<event_id> expected{env::light_on, env::door_open, env::bell};
  // Walking through the door.
  const auto [walked, walked_return] =
      run_from_centre({env::approach_light_panel, env::push, env::approach_door_panel, env::push,
                       env::approach_door, env::forward, env::approach_charger, env::charge});
  EXPECT_EQ(walked, expected);
  EXPECT_DOUBLE_EQ(walked_return, 8 * -0.01 + 1.0);
  // Approaching the charger through the open door saves the two steps to the doorway.
  const auto [shortcut, shortcut_return] =
      run_from_centre({env::approach_light_panel, env::push, env::approach_door_panel, env::push,
                       env::approach_charger, env::charge});
  EXPECT_EQ(shortcut, expected);
  EXPECT_DOUBLE_EQ(shortcut_return, 6 * -0.01 + 1.0);
}

TEST(Playworld, KidnapTruncatesAtExactlyThePeriodAndResetsToTheDarkLeftRoom) {
  world w(fixed_start(2, 2, "north"));
  w.act(light_then_door);
  w.act(env::approach_charger);
  for (int step = 6; step < 250; ++step) ASSERT_FALSE(w.act(env::rotate_clockwise).truncated);
  const step_result last = w.act(env::rotate_clockwise);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_EQ(std::get<0>(w.pose()), 10) << "the truncated step still reports where the robot is";
  EXPECT_THROW(w.environment().step(env::forward), std::logic_error);

  const observation o = w.environment().reset();
  EXPECT_EQ(o.features[env::feature_x], 2.0);
  EXPECT_EQ(o.features[env::feature_y], 2.0);
  EXPECT_EQ(o.features[env::feature_light], 0.0);
  EXPECT_EQ(o.features[env::feature_door], 0.0);

  auto e = make({{"kidnap_period", 3}});
  for (int episode = 0; episode < 3; ++episode) {
    const observation start = e->reset();
    EXPECT_LT(start.features[env::feature_x], 5.0);
    EXPECT_EQ(start.features[env::feature_light], 0.0);
    EXPECT_EQ(start.features[env::feature_door], 0.0);
    EXPECT_FALSE(e->step(env::approach_light_panel).truncated);
    EXPECT_FALSE(e->step(env::push).truncated);
    EXPECT_TRUE(e->step(env::push).truncated);
  }
  e->reset();
  e->step(env::forward);
  e->step(env::forward);
  e->reset();
  EXPECT_FALSE(e->step(env::forward).truncated) << "reset restarts the count";
}

struct exploration {
  std::size_t states = 0;
  std::array<int, 5> first_event_step{-1, -1, -1, -1, -1};
};

using situation_key = std::array<int, 5>; // x, y, heading, light, door

/// Breadth-first search over everything reachable from a fixed start, replaying each path from a
/// reset. Checks on the way that every state id is in range and names one situation, that every
/// situation has one id, and that every feature lies within its declared bounds.
exploration explore(const json& patch) {
  auto e = make(merged(patch, {{"kidnap_period", 100000}}));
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
      e->reset();
      for (action_id p : path) e->step(p);
      const step_result r = e->step(a);
      std::vector<action_id> longer = path;
      longer.push_back(a);
      r.events.for_each([&](event_id ev) {
        auto& first = result.first_event_step[static_cast<std::size_t>(ev)];
        if (first < 0) first = static_cast<int>(longer.size());
      });
      visit(r.obs, longer);
    }
  }
  result.states = situation_of.size();
  return result;
}

TEST(Playworld, StateIdsAreUniqueDenseAndFeaturesBounded) {
  const exploration x = explore(fixed_start(2, 2, "north"));
  EXPECT_EQ(x.states, 608U) << "every state id is reachable";
  // Fewest steps from (2, 2) facing north: light_on by approach + push, light_off one push later,
  // door_open by approach + push after the light, door_close one push later, bell by approaching
  // the charger through the open door and charging.
  EXPECT_EQ(x.first_event_step, (std::array<int, 5>{2, 3, 4, 5, 6}));

  const json narrow = {{"room_width", 7}, {"room_height", 3}, {"door_row", 0},
                       {"charger_offset", 1}};
  const auto e = make(narrow);
  EXPECT_EQ(e->spec().state_count, 24 * 21 + 8);
  EXPECT_EQ(e->spec().features[env::feature_x].high, 14.0);
  EXPECT_EQ(explore(merged(narrow, fixed_start(2, 2, "north"))).states, 24U * 21U + 8U);
}

TEST(Playworld, StateIdsFollowTheDocumentedEncoding) {
  world w(fixed_start(0, 0, "north"));
  EXPECT_EQ(w.state(), 0);
  w.act({env::approach_light_panel, env::push});
  EXPECT_EQ(w.state(), ((1 * 4 + north) * 2 + 1) * 2 + 0);
  w.act({env::approach_door_panel, env::push});
  EXPECT_EQ(w.state(), ((23 * 4 + south) * 2 + 1) * 2 + 1);
  w.act({env::approach_door, env::forward});
  EXPECT_EQ(w.state(), 400 + (0 * 4 + east) * 2 + 1);
  w.act(env::approach_charger);
  EXPECT_EQ(w.state(), 400 + ((1 + 2 * 5 + 4) * 4 + east) * 2 + 1);
}

TEST(Playworld, FeaturesLiveInTheEnvironment) {
  world w(fixed_start(2, 2, "north"));
  const double* storage = w.obs().features.data();
  const step_result r = w.act(env::forward);
  EXPECT_EQ(r.obs.features.data(), storage);
  EXPECT_EQ(r.obs.features.size(), env::feature_count);
}

TEST(Playworld, DeterministicUnderASeed) {
  auto a = make();
  auto b = make();
  a->reset(42);
  b->reset(42);
  imrl::rng actions(5);
  for (int i = 0; i < 3000; ++i) {
    const auto act = static_cast<action_id>(actions.below(env::action_count));
    const step_result ra = a->step(act);
    const step_result rb = b->step(act);
    ASSERT_EQ(ra.obs.state, rb.obs.state);
    ASSERT_EQ(ra.events, rb.events);
    ASSERT_EQ(ra.reward_ext, rb.reward_ext);
    ASSERT_EQ(ra.truncated, rb.truncated);
    for (std::size_t f = 0; f < env::feature_count; ++f)
      ASSERT_EQ(ra.obs.features[f], rb.obs.features[f]);
    if (ra.truncated) {
      ASSERT_EQ(a->reset().state, b->reset().state);
    }
  }

  // reset(seed) restarts the stream; reset() goes on with it.
  auto c = make();
  std::vector<state_id> reseeded;
  std::vector<state_id> continued;
  for (int i = 0; i < 20; ++i) reseeded.push_back(c->reset(7).state);
  continued.push_back(c->reset(7).state);
  for (int i = 1; i < 20; ++i) continued.push_back(c->reset().state);
  EXPECT_EQ(std::set<state_id>(reseeded.begin(), reseeded.end()).size(), 1U);
  EXPECT_EQ(continued.front(), reseeded.front());
  EXPECT_GT(std::set<state_id>(continued.begin(), continued.end()).size(), 1U);
  auto d = make();
  std::vector<state_id> again{d->reset(7).state};
  for (int i = 1; i < 20; ++i) again.push_back(d->reset().state);
  EXPECT_EQ(again, continued);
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

TEST(Playworld, StepOutsideAnEpisodeAndInvalidActionsThrow) {
  auto e = make({{"kidnap_period", 1}});
  EXPECT_NE(message_of<std::logic_error>([&] { e->step(env::forward); }).find("before reset()"),
            std::string::npos);
  e->reset();
  for (action_id bad : {-1, 9}) {
    const std::string m = message_of<std::invalid_argument>([&] { e->step(bad); });
    EXPECT_NE(m.find("action " + std::to_string(bad)), std::string::npos) << m;
    EXPECT_NE(m.find("0 to 8"), std::string::npos) << m;
  }
  EXPECT_TRUE(e->step(env::forward).truncated) << "an invalid action is not a step";
  const std::string m = message_of<std::logic_error>([&] { e->step(env::forward); });
  EXPECT_NE(m.find("kidnapped"), std::string::npos) << m;
  EXPECT_NE(m.find("call reset()"), std::string::npos) << m;
}

TEST(Playworld, FactoryRejectsInconsistentParameters) {
  const std::vector<std::pair<json, std::string>> cases{
      {{{"light_panel_offset", 5}}, "light_panel_offset 5 places the light panel outside"},
      {{{"door_panel_wall", "west"}, {"door_panel_offset", 5}}, "door_panel_offset"},
      {{{"charger_offset", 7}}, "charger_offset 7 places the charger outside the right room"},
      {{{"door_row", 5}}, "door_row 5"},
      {{{"room_height", 2}}, "door_row 2"},
      {{{"light_panel_wall", "east"}, {"light_panel_offset", 2}}, "light panel on the door"},
      {{{"door_panel_wall", "east"}, {"door_panel_offset", 2}}, "door panel on the door"},
      {{{"charger_wall", "west"}, {"charger_offset", 2}}, "charger on the door"},
      {{{"door_panel_wall", "north"}, {"door_panel_offset", 1}}, "where the light panel is"},
      {{{"start_x", 5}}, "start_x 5"},
      {{{"start_y", 5}}, "start_y 5"},
      {{{"room_width", 1}}, "'room_width' is 1, outside [2, 64]"},
      {{{"kidnap_period", 0}}, "'kidnap_period' is 0; it must be at least 1"},
      {{{"kidnap_period", 1.5}}, "'kidnap_period' must be an integer, not 1.5"},
      {{{"room_width", "5"}}, "'room_width' must be an integer"},
      {{{"cost_of_living", "cheap"}}, "'cost_of_living' must be a number"},
      {{{"charger_glows", 1}}, "'charger_glows' must be true or false"},
      {{{"right_room_light", "dim"}},
       "'right_room_light' is \"dim\"; expected one of lamp|always|never"},
      {{{"charge_reward", nullptr}}, "'charge_reward' is missing"},
  };
  for (const auto& [patch, expected] : cases) {
    // Named apart: lambdas capture structured bindings only from clang 16 on.
    const nlohmann::json& given = patch;
    const std::string m = message_of<std::invalid_argument>([&] { make(given); });
    EXPECT_NE(m.find(expected), std::string::npos) << "patch " << patch.dump() << ": " << m;
  }
  // Panels may hang on the shared wall away from the door.
  EXPECT_NO_THROW(make({{"light_panel_wall", "east"}, {"light_panel_offset", 0}}));
}

} // namespace
