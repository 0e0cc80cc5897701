#include "continuous_playworld.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using imrl::action_id;
using imrl::event_set;
using imrl::step_result;
using world_t = imrl::continuous_playworld::continuous_playworld;
using json = nlohmann::json;

constexpr double pi = std::numbers::pi;
constexpr double exact = 1e-12;

// With the default parameters: two 5 m x 5 m rooms side by side (the left x in [0, 5], the right
// x in [5, 10]), the door in the shared wall x = 5 for y in [2, 3], the light panel on the north
// wall at (1.5, 5), the door panel on the south wall at (3.5, 0), the charger on the east wall at
// (10, 2.5); the robot keeps 0.2 m from every wall, moves 0.5 m and turns pi/4.

json default_params() {
  json params = json::object();
  for (const auto& p : imrl::continuous_playworld::descriptor().params)
    params[p.name] = json::parse(p.default_json);
  return params;
}

json without_noise(json patch = json::object()) {
  patch["position_noise"] = 0.0;
  patch["rotation_noise"] = 0.0;
  return patch;
}

json start_at(double x, double y, double heading, json patch = without_noise()) {
  patch["start"] = "fixed";
  patch["start_x"] = x;
  patch["start_y"] = y;
  patch["start_heading"] = heading;
  return patch;
}

std::unique_ptr<imrl::environment> make(const json& patch) {
  json params = default_params();
  params.merge_patch(patch);
  return imrl::continuous_playworld::descriptor().make_environment(params);
}

/// A world and its last observation's features.
class world {
public:
  explicit world(const json& patch) : env_(make(patch)) { copy(env_->reset(7).features); }

  step_result act(action_id action) {
    step_result r = env_->step(action);
    copy(r.obs.features);
    return r;
  }
  void act(std::initializer_list<action_id> actions) {
    for (action_id a : actions)
      act(a);
  }
  [[nodiscard]] double at(std::size_t feature) const { return features_.at(feature); }
  [[nodiscard]] double x() const { return at(world_t::feature_x); }
  [[nodiscard]] double y() const { return at(world_t::feature_y); }
  [[nodiscard]] double hx() const { return at(world_t::feature_heading_cos); }
  [[nodiscard]] double hy() const { return at(world_t::feature_heading_sin); }
  [[nodiscard]] bool sees(world_t::object o) const { return at(world_t::feature_visible(o)) == 1.0; }
  imrl::environment& env() { return *env_; }

private:
  void copy(std::span<const double> f) { features_.assign(f.begin(), f.end()); }
  std::unique_ptr<imrl::environment> env_;
  std::vector<double> features_;
};

event_set only(imrl::event_id e) {
  event_set s;
  s.insert(e);
  return s;
}

TEST(ContinuousPlayworld, SpecDeclaresNoStatesAndTheIssuesFeatures) {
  const auto env = make(json::object());
  const auto& spec = env->spec();
  EXPECT_EQ(spec.state_count, 0);
  EXPECT_EQ(spec.action_count, 9);
  EXPECT_EQ(spec.action_names.at(1), "rotate_left");
  EXPECT_EQ(spec.events, (std::vector<std::string>{"light_on", "light_off", "door_open", "door_close", "bell"}));
  ASSERT_EQ(spec.features.size(), 18U);
  EXPECT_EQ(spec.features[2].name, "heading_cos");
  EXPECT_EQ(spec.features[world_t::feature_bearing(world_t::charger)].name, "charger_bearing");
  EXPECT_DOUBLE_EQ(spec.features[world_t::feature_distance(world_t::door)].high, std::hypot(10.0, 5.0));
  EXPECT_EQ(imrl::continuous_playworld::descriptor().yields, imrl::observation_parts::dense_features);

  const auto tv = make({{"tv", true}, {"tv_features", 3}});
  ASSERT_EQ(tv->spec().features.size(), 22U);
  EXPECT_EQ(tv->spec().features[world_t::feature_faces_tv].name, "faces_tv");
  EXPECT_EQ(tv->spec().features[21].name, "tv_2");
}

TEST(ContinuousPlayworld, BearingAngleMatchesAtan2EverywhereWithinItsBound) {
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double a = -pi + 2 * pi * i / 1999.0;
    for (double r : {1e-3, 0.7, 12.0}) {
      const double y = r * std::sin(a);
      const double x = r * std::cos(a);
      worst = std::max(worst, std::abs(imrl::continuous_playworld::bearing_angle(y, x) - std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(imrl::continuous_playworld::bearing_angle(0.0, 0.0), 0.0);
  EXPECT_NEAR(imrl::continuous_playworld::bearing_angle(0.0, -1.0), pi, 1e-9);
  EXPECT_NEAR(imrl::continuous_playworld::bearing_angle(-1.0, 0.0), -pi / 2, 1e-9);
}

TEST(ContinuousPlayworld, FeaturesOfAFixedStartInTheDark) {
  const world w(start_at(1.0, 1.0, 0.0));
  EXPECT_EQ(w.x(), 1.0);
  EXPECT_EQ(w.y(), 1.0);
  EXPECT_EQ(w.hx(), 1.0);
  EXPECT_EQ(w.hy(), 0.0);
  EXPECT_EQ(w.at(world_t::feature_light), 0.0);
  // Only the glowing light panel shows: at (1.5, 5), 4.031 m away, atan2(4, 0.5) to the left.
  EXPECT_TRUE(w.sees(world_t::light_panel));
  EXPECT_NEAR(w.at(world_t::feature_distance(world_t::light_panel)), std::sqrt(16.25), exact);
  EXPECT_NEAR(w.at(world_t::feature_bearing(world_t::light_panel)), std::atan2(4.0, 0.5), 1e-9);
  for (auto o : {world_t::door_panel, world_t::door, world_t::charger}) {
    EXPECT_FALSE(w.sees(o));
    EXPECT_EQ(w.at(world_t::feature_distance(o)), 0.0);
    EXPECT_EQ(w.at(world_t::feature_bearing(o)), 0.0);
  }
}

TEST(ContinuousPlayworld, ForwardMovesAStepAndStopsAtWalls) {
  world w(start_at(1.0, 1.0, 0.0));
  w.act(world_t::forward);
  EXPECT_NEAR(w.x(), 1.5, exact);
  EXPECT_EQ(w.y(), 1.0);
  w.act({world_t::forward, world_t::forward, world_t::forward, world_t::forward, world_t::forward, world_t::forward,
         world_t::forward, world_t::forward});
  EXPECT_EQ(w.x(), 4.8); // the shared wall at 5, less the radius
  // Heading north-east from (4.3, 4.5): the north face (y 4.8) is met at (4.6, 4.8), and the robot
  // slides east along it for the rest of the move's east component, to 4.3 + 0.5 cos(pi/4).
  world corner(start_at(4.3, 4.5, pi / 4));
  corner.act(world_t::forward);
  EXPECT_NEAR(corner.x(), 4.3 + 0.5 * std::sqrt(0.5), 1e-12);
  EXPECT_EQ(corner.y(), 4.8);
}

TEST(ContinuousPlayworld, TheClosedDoorBlocksAndTheOpenDoorLetsThrough) {
  world closed(start_at(4.5, 2.5, 0.0));
  closed.act(world_t::forward);
  EXPECT_EQ(closed.x(), 4.8);

  // Open the door from the panel, walk back to the door's front and through it.
  world w(start_at(3.5, 0.6, -pi / 2, without_noise({{"step_length", 1.0}})));
  EXPECT_EQ(w.act(world_t::push).events, only(world_t::door_open));
  w.act(world_t::approach_door); // dark: the door is not visible, nothing happens
  EXPECT_NEAR(w.y(), 0.6, exact);
  w.act({world_t::push, world_t::push}); // close, open again
  w.act(world_t::rotate_left);
  w.act(world_t::rotate_left); // heading east now, at (3.5, 0.6)
  EXPECT_NEAR(w.hx(), 1.0, 1e-12);
  w.act(world_t::rotate_left);
  w.act(world_t::rotate_left); // north
  w.act(world_t::forward);
  w.act(world_t::forward); // (3.5, 2.6)
  w.act(world_t::rotate_right);
  w.act(world_t::rotate_right); // east
  EXPECT_NEAR(w.y(), 2.6, 1e-12);
  w.act(world_t::forward); // (4.5, 2.6)
  w.act(world_t::forward); // through the doorway to (5.5, 2.6)
  EXPECT_NEAR(w.x(), 5.5, 1e-12);
  EXPECT_TRUE(w.sees(world_t::charger));
}

TEST(ContinuousPlayworld, TheDoorFrameStopsAMoveBesideTheDoorway) {
  // The door panel on the shared wall at (5, 3.6), above the door (y in [2, 3]); the robot starts
  // facing it and opens the door.
  world w(start_at(4.6, 3.6, 0.0, without_noise({{"door_panel_wall", "east"}, {"door_panel_offset", 3.6}})));
  EXPECT_EQ(w.act(world_t::push).events, only(world_t::door_open));
  w.act({world_t::rotate_right, world_t::rotate_right, world_t::forward}); // south to (4.6, 3.1)
  w.act({world_t::rotate_left, world_t::rotate_left, world_t::forward});   // east: the wall above the door
  EXPECT_EQ(w.x(), 4.8);
  EXPECT_NEAR(w.y(), 3.1, 1e-12);
  w.act({world_t::rotate_right, world_t::rotate_right, world_t::forward}); // south to (4.8, 2.6)
  EXPECT_NEAR(w.y(), 2.6, 1e-12);
  w.act({world_t::rotate_left, world_t::rotate_left, world_t::forward}); // east, through the doorway
  EXPECT_NEAR(w.x(), 5.3, 1e-12);
  EXPECT_NEAR(w.y(), 2.6, 1e-12);
  w.act({world_t::rotate_left, world_t::rotate_left, world_t::forward}); // north: the right room's free space
  EXPECT_NEAR(w.y(), 3.1, 1e-12);
}

TEST(ContinuousPlayworld, RotationsTurnByTheAngle) {
  world w(start_at(1.0, 1.0, 0.0));
  w.act(world_t::rotate_left);
  EXPECT_NEAR(w.hx(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(w.hy(), std::sqrt(0.5), 1e-12);
  w.act({world_t::rotate_right, world_t::rotate_right});
  EXPECT_NEAR(w.hx(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(w.hy(), -std::sqrt(0.5), 1e-12);
}

TEST(ContinuousPlayworld, TheSixStepsToTheBell) {
  world w(start_at(1.0, 1.0, 0.0));
  step_result r = w.act(world_t::approach_light_panel);
  EXPECT_NEAR(w.x(), 1.5, exact);
  EXPECT_NEAR(w.y(), 4.5, exact);
  EXPECT_NEAR(w.hy(), 1.0, exact);
  EXPECT_TRUE(r.events.empty());
  EXPECT_DOUBLE_EQ(r.reward_ext, -0.01);
  r = w.act(world_t::push);
  EXPECT_EQ(r.events, only(world_t::light_on));
  EXPECT_TRUE(w.sees(world_t::door_panel));
  EXPECT_TRUE(w.sees(world_t::door));
  EXPECT_FALSE(w.sees(world_t::charger)); // the door is closed
  EXPECT_NEAR(w.at(world_t::feature_bearing(world_t::door_panel)), std::atan2(-2.0, -4.5), 1e-9);
  w.act(world_t::approach_door_panel);
  EXPECT_NEAR(w.x(), 3.5, exact);
  EXPECT_NEAR(w.y(), 0.5, exact);
  EXPECT_EQ(w.act(world_t::push).events, only(world_t::door_open));
  EXPECT_TRUE(w.sees(world_t::charger));
  w.act(world_t::approach_charger); // through the door in one step
  EXPECT_NEAR(w.x(), 9.5, exact);
  EXPECT_NEAR(w.y(), 2.5, exact);
  r = w.act(world_t::charge);
  EXPECT_EQ(r.events, only(world_t::bell));
  EXPECT_DOUBLE_EQ(r.reward_ext, 0.99);
  EXPECT_NEAR(w.at(world_t::feature_distance(world_t::charger)), 0.5, exact);
  EXPECT_NEAR(w.at(world_t::feature_bearing(world_t::charger)), 0.0, 1e-9);
  // From the right room the light panel is still approachable, and switches the light off.
  w.act(world_t::approach_light_panel);
  EXPECT_EQ(w.act(world_t::push).events, only(world_t::light_off));
}

TEST(ContinuousPlayworld, ApproachingTheDoorEndsOnTheRobotsSide) {
  world w(start_at(3.5, 0.6, -pi / 2));
  w.act({world_t::approach_light_panel, world_t::push, world_t::approach_door_panel, world_t::push,
         world_t::approach_door});
  EXPECT_NEAR(w.x(), 4.5, exact);
  EXPECT_NEAR(w.y(), 2.5, exact);
  EXPECT_NEAR(w.hx(), 1.0, exact);
  w.act({world_t::forward, world_t::approach_door}); // in the doorway (5, 2.5): nothing happens
  EXPECT_NEAR(w.x(), 5.0, exact);
  w.act({world_t::forward, world_t::approach_door}); // in the right room at (5.5, 2.5)
  EXPECT_NEAR(w.x(), 5.5, exact);
  EXPECT_NEAR(w.hx(), -1.0, exact);
}

TEST(ContinuousPlayworld, PushAndChargeNeedTheObjectInReachAndInFront) {
  // In the dark, by touch: the door panel below (3.5, 0.6) opens the door.
  world touch(start_at(3.5, 0.6, -pi / 2));
  EXPECT_EQ(touch.act(world_t::push).events, only(world_t::door_open));
  // Facing away from it, or too far: nothing.
  world away(start_at(3.5, 0.6, pi / 2));
  EXPECT_TRUE(away.act(world_t::push).events.empty());
  world far(start_at(3.5, 0.8, -pi / 2));
  EXPECT_TRUE(far.act(world_t::push).events.empty());
  EXPECT_TRUE(far.act(world_t::charge).events.empty());
  // 0.45 rad off the heading is within the facing angle of 0.5; 0.55 rad is not.
  world slanted(start_at(3.5 - 0.6 * std::sin(0.45), 0.6 * std::cos(0.45), -pi / 2));
  EXPECT_EQ(slanted.act(world_t::push).events, only(world_t::door_open));
  world too_slanted(start_at(3.5 - 0.6 * std::sin(0.55), 0.6 * std::cos(0.55), -pi / 2));
  EXPECT_TRUE(too_slanted.act(world_t::push).events.empty());
}

TEST(ContinuousPlayworld, NoiseStaysWithinItsHalfWidths) {
  world w(start_at(1.0, 1.0, 0.0, json::object()));
  for (int i = 0; i < 50; ++i) {
    w.act(world_t::approach_light_panel);
    EXPECT_LE(std::abs(w.x() - 1.5), 0.05);
    EXPECT_LE(std::abs(w.y() - 4.5), 0.05 + 1e-12);
    EXPECT_LE(w.y(), 4.8);
    EXPECT_LE(std::abs(w.hx()), std::sin(0.05) + 1e-9);
    EXPECT_NEAR(w.hx() * w.hx() + w.hy() * w.hy(), 1.0, 1e-12);
    w.act(world_t::rotate_left);
    const double turned = std::atan2(w.hy(), w.hx());
    EXPECT_GE(turned, pi / 2 + pi / 4 - 0.1 - 1e-9);
    EXPECT_LE(turned, pi / 2 + pi / 4 + 0.1 + 1e-9);
  }
}

TEST(ContinuousPlayworld, SameSeedSameRolloutAndStartsAreSpread) {
  auto a = make(json::object());
  auto b = make(json::object());
  a->reset(3);
  b->reset(3);
  for (int i = 0; i < 200; ++i) {
    const auto action = static_cast<action_id>((i * 7) % 9);
    const auto ra = a->step(action);
    const auto rb = b->step(action);
    ASSERT_TRUE(std::equal(ra.obs.features.begin(), ra.obs.features.end(), rb.obs.features.begin()));
  }
  double low = 10;
  double high = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const auto obs = a->reset(seed);
    EXPECT_GE(obs.features[world_t::feature_x], 0.2);
    EXPECT_LE(obs.features[world_t::feature_x], 4.8);
    low = std::min(low, obs.features[world_t::feature_x]);
    high = std::max(high, obs.features[world_t::feature_x]);
  }
  EXPECT_LT(low, 1.5);
  EXPECT_GT(high, 3.5);
}

TEST(ContinuousPlayworld, KidnappedAfterThePeriodAndStepsOnlyWhenRunning) {
  auto env = make({{"kidnap_period", 3}});
  EXPECT_THROW(env->step(0), std::logic_error);
  env->reset(1);
  EXPECT_FALSE(env->step(0).truncated);
  EXPECT_FALSE(env->step(1).truncated);
  EXPECT_TRUE(env->step(2).truncated);
  EXPECT_THROW(env->step(0), std::logic_error);
  const auto obs = env->reset();
  EXPECT_EQ(obs.features[world_t::feature_light], 0.0);
  try {
    env->step(9);
    FAIL() << "action 9 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("action 9"), std::string::npos);
  }
}

TEST(ContinuousPlayworld, TheScreenShowsFreshNoiseOnlyWhileFaced) {
  // At the charger's front (9.5, 2.5), turned north: the screen at (9.5, 5) is straight ahead.
  world w(start_at(1.0, 1.0, 0.0, without_noise({{"tv", true}, {"tv_offset", 4.5}})));
  EXPECT_EQ(w.at(world_t::feature_faces_tv), 0.0);
  w.act({world_t::approach_light_panel, world_t::push, world_t::approach_door_panel, world_t::push,
         world_t::approach_charger});
  EXPECT_EQ(w.at(world_t::feature_faces_tv), 0.0); // facing the charger, east
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(w.at(world_t::feature_tv_first + k), 0.0);
  w.act({world_t::rotate_left, world_t::rotate_left});
  EXPECT_EQ(w.at(world_t::feature_faces_tv), 1.0);
  const double first = w.at(world_t::feature_tv_first);
  w.act(world_t::charge); // no effect, but a new step: new noise
  EXPECT_NE(w.at(world_t::feature_tv_first), first);
  for (int k = 0; k < 4; ++k) {
    EXPECT_GE(w.at(world_t::feature_tv_first + k), 0.0);
    EXPECT_LT(w.at(world_t::feature_tv_first + k), 1.0);
  }
}

void expect_refused(const json& patch, const std::string& words) {
  try {
    make(patch);
    FAIL() << "accepted " << patch.dump();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ContinuousPlayworld, TheFactoryRefusesInconsistentLayouts) {
  expect_refused({{"door_width", 0.3}}, "door_width");
  expect_refused({{"door_y", 4.8}}, "door_y");
  expect_refused({{"light_panel_wall", "east"}, {"light_panel_offset", 2.5}}, "light_panel_wall east");
  expect_refused({{"charger_wall", "west"}, {"charger_offset", 2.2}}, "charger_wall west");
  expect_refused({{"door_panel_wall", "north"}, {"door_panel_offset", 2.0}}, "within reach");
  expect_refused({{"light_panel_offset", 6.0}}, "light_panel_offset");
  expect_refused(start_at(5.5, 1.0, 0.0), "fixed start");
  expect_refused({{"robot_radius", 2.5}}, "robot_radius");
  expect_refused({{"rotation_noise", 0.6}}, "rotation_noise");
}

} // namespace
