#include "playworld.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace imrl::playworld {

namespace {

constexpr const char* direction_choices = "north|east|south|west";

// The room sizes are capped so that the state table stays small enough for tabular learners
// (24 * 64 * 64 + 8 = 98,312 states at the cap).
constexpr double max_room_side = 64;

const std::array<param_spec, 18> schema{{
    {"room_width", param_type::integer, "5", 2, max_room_side, "", "cells",
     "Columns of each room"},
    {"room_height", param_type::integer, "5", 2, max_room_side, "", "cells", "Rows of each room"},
    {"door_row", param_type::integer, "2", 0, max_room_side - 1, "", "cells",
     "Row of the one-cell door in the shared wall, 0 at the top; below room_height"},
    {"light_panel_wall", param_type::string, "\"north\"", -unbounded, unbounded,
     direction_choices, "", "Wall of the left room that holds the light panel"},
    {"light_panel_offset", param_type::integer, "1", 0, max_room_side - 1, "", "cells",
     "Place of the light panel along its wall: the column on a north or south wall, the row on a "
     "west or east wall, from the room's top-left cell"},
    {"door_panel_wall", param_type::string, "\"south\"", -unbounded, unbounded, direction_choices,
     "", "Wall of the left room that holds the door panel"},
    {"door_panel_offset", param_type::integer, "3", 0, max_room_side - 1, "", "cells",
     "Place of the door panel along its wall, counted as for light_panel_offset"},
    {"charger_wall", param_type::string, "\"east\"", -unbounded, unbounded, direction_choices, "",
     "Wall of the right room that holds the charger"},
    {"charger_offset", param_type::integer, "2", 0, max_room_side - 1, "", "cells",
     "Place of the charger along its wall, counted from the right room's top-left cell"},
    {"right_room_light", param_type::string, "\"lamp\"", -unbounded, unbounded,
     "lamp|always|never", "",
     "What lights the right room: the lamp of the light panel, always, or never"},
    {"charger_glows", param_type::boolean, "true", -unbounded, unbounded, "", "",
     "The charger is visible in the dark, as the light panel is"},
    {"cost_of_living", param_type::real, "-0.01", -unbounded, unbounded, "", "reward",
     "Extrinsic reward of every step"},
    {"charge_reward", param_type::real, "1", -unbounded, unbounded, "", "reward",
     "Extrinsic reward added to the cost of living on a step that charges"},
    {"kidnap_period", param_type::integer, "250", 1, unbounded, "", "steps",
     "Steps from a reset to the step that is truncated by a kidnap"},
    {"start", param_type::string, "\"left_room\"", -unbounded, unbounded, "left_room|fixed", "",
     "Start of every episode: a uniformly random cell and heading of the left room, or the "
     "fixed start_x, start_y, start_heading"},
    {"start_x", param_type::integer, "0", 0, max_room_side - 1, "", "cells",
     "Left-room column of the fixed start"},
    {"start_y", param_type::integer, "0", 0, max_room_side - 1, "", "cells",
     "Left-room row of the fixed start"},
    {"start_heading", param_type::string, "\"north\"", -unbounded, unbounded, direction_choices, "",
     "Heading of the fixed start"},
}};

[[noreturn]] void reject(const std::string& message) {
  throw std::invalid_argument("playworld: " + message);
}

const char* direction_name(direction d) {
  constexpr std::array<const char*, 4> names{"north", "east", "south", "west"};
  return names[static_cast<std::size_t>(d)];
}

wall_place read_place(const param_reader& read, const char* wall_name,
                      const char* offset_name) {
  return {static_cast<direction>(read.choice(wall_name)),
          read.small_integer(offset_name)};
}

bool along_row(direction wall) { return wall == direction::north || wall == direction::south; }

void check_inside(const playworld_config& c, wall_place place, const char* offset_name,
                  const char* object, const char* room) {
  const std::int32_t length = along_row(place.wall) ? c.room_width : c.room_height;
  if (place.offset >= length)
    reject(std::string(offset_name) + " " + std::to_string(place.offset) + " places the " + object +
           " outside the " + room + ": along its " + direction_name(place.wall) +
           " wall the offset must be in [0, " + std::to_string(length - 1) + "]");
}

enum class region : std::uint8_t { left_room, doorway, right_room };

enum object : std::uint8_t { light_panel, door_panel, door, charger, object_count };

} // namespace

/// The geometry and the rules of one configuration, applied on every step. Columns 0 .. W-1 are
/// the left room, column W is the wall with the doorway at door_row, columns W+1 .. 2W are the
/// right room.
class world_rules {
public:
  explicit world_rules(const playworld_config& c)
      : c_(c), left_room_states_(16 * c.room_width * c.room_height),
        light_panel_front_(front_of(c.light_panel, 0)),
        door_panel_front_(front_of(c.door_panel, 0)),
        charger_front_(front_of(c.charger, c.room_width + 1)),
        door_front_left_{c.room_width - 1, c.door_row, direction::east},
        door_front_right_{c.room_width + 1, c.door_row, direction::west} {}

  /// Left room: ((cell * 4 + heading) * 2 + light) * 2 + door, cell = y * W + x. Beyond the left
  /// room the door is necessarily open (it is closed only from the door panel, which is in the left
  /// room, and every start is in the left room), so those states leave the door out:
  /// 16 W H + (place * 4 + heading) * 2 + light, place 0 the doorway and 1 + y * W + (x - W - 1)
  /// a right-room cell.
  [[nodiscard]] state_id state_count() const { return left_room_states_ + 8 * (cells() + 1); }

  [[nodiscard]] state_id encode(const situation& s) const {
    const std::int32_t w = c_.room_width;
    const auto heading = static_cast<state_id>(s.at.facing);
    if (s.at.x < w) {
      const state_id cell = s.at.y * w + s.at.x;
      return ((cell * 4 + heading) * 2 + s.light) * 2 + s.door_open;
    }
    const state_id place = s.at.x == w ? 0 : 1 + s.at.y * w + (s.at.x - w - 1);
    return left_room_states_ + (place * 4 + heading) * 2 + s.light;
  }

  /// Bit o set when object o is visible in s.
  [[nodiscard]] std::uint8_t visible(const situation& s) const {
    const region r = region_of(s.at.x);
    // The left room is in view from everywhere, since beyond it the door is always open; the right
    // room from the left room only through the open door.
    const bool sees_right_room = r != region::left_room || s.door_open;
    const bool left_lit = s.light;
    const bool right_lit = c_.right_room_light == right_room_lighting::always ||
                           (c_.right_room_light == right_room_lighting::lamp && s.light);
    const bool door_seen = r == region::left_room    ? left_lit
                           : r == region::right_room ? right_lit
                                                     : left_lit || right_lit;
    std::uint8_t bits = bit(light_panel);
    if (left_lit) bits |= bit(door_panel);
    if (door_seen) bits |= bit(door);
    if (sees_right_room && (c_.charger_glows || right_lit)) bits |= bit(charger);
    return bits;
  }

  /// The situation after `action` in `s`, and the events it caused.
  [[nodiscard]] std::pair<situation, std::uint8_t> apply(situation s, action_id action) const {
    using env = playworld_environment;
    std::uint8_t events = 0;
    switch (action) {
    case env::forward: {
      const auto [dx, dy] = step_of(s.at.facing);
      if (passable(s.at.x + dx, s.at.y + dy, s.door_open)) {
        s.at.x += dx;
        s.at.y += dy;
      }
      break;
    }
    case env::rotate_clockwise:
      s.at.facing = static_cast<direction>((static_cast<int>(s.at.facing) + 1) % 4);
      break;
    case env::rotate_counterclockwise:
      s.at.facing = static_cast<direction>((static_cast<int>(s.at.facing) + 3) % 4);
      break;
    case env::approach_light_panel:
    case env::approach_door_panel:
    case env::approach_door:
    case env::approach_charger: {
      const auto target = static_cast<object>(action - env::approach_light_panel);
      // An object's room can be entered exactly when it can be seen into (the other room only
      // through the open door), so every visible object is reachable, except the door for a robot
      // standing in it.
      const bool in_doorway = region_of(s.at.x) == region::doorway;
      if ((visible(s) & bit(target)) != 0 && !(target == door && in_doorway))
        s.at = front_of(target, region_of(s.at.x));
      break;
    }
    case env::push:
      if (s.at == light_panel_front_) {
        s.light = !s.light;
        events |= event_bit(s.light ? env::light_on : env::light_off);
      } else if (s.at == door_panel_front_) {
        s.door_open = !s.door_open;
        events |= event_bit(s.door_open ? env::door_open : env::door_close);
      }
      break;
    case env::charge:
      if (s.at == charger_front_) events |= event_bit(env::bell);
      break;
    }
    return {s, events};
  }

private:
  [[nodiscard]] std::int32_t cells() const { return c_.room_width * c_.room_height; }

  [[nodiscard]] region region_of(std::int32_t x) const {
    return x < c_.room_width    ? region::left_room
           : x == c_.room_width ? region::doorway
                                : region::right_room;
  }

  [[nodiscard]] bool passable(std::int32_t x, std::int32_t y, bool door_open) const {
    const std::int32_t w = c_.room_width;
    if (y < 0 || y >= c_.room_height || x < 0 || x > 2 * w) return false;
    return x != w || (y == c_.door_row && door_open);
  }

  /// The cell in front of a wall place and the heading that faces it.
  [[nodiscard]] pose front_of(wall_place place, std::int32_t room_left) const {
    if (place.wall == direction::north) return {room_left + place.offset, 0, place.wall};
    if (place.wall == direction::south)
      return {room_left + place.offset, c_.room_height - 1, place.wall};
    if (place.wall == direction::west) return {room_left, place.offset, place.wall};
    return {room_left + c_.room_width - 1, place.offset, place.wall};
  }

  /// Where approaching `o` leads from region `from`; the door is approached from the robot's side.
  [[nodiscard]] pose front_of(object o, region from) const {
    if (o == light_panel) return light_panel_front_;
    if (o == door_panel) return door_panel_front_;
    if (o == door) return from == region::left_room ? door_front_left_ : door_front_right_;
    return charger_front_;
  }

  static std::pair<std::int32_t, std::int32_t> step_of(direction d) {
    constexpr std::array<std::int32_t, 4> dx{0, 1, 0, -1};
    constexpr std::array<std::int32_t, 4> dy{-1, 0, 1, 0};
    return {dx[static_cast<std::size_t>(d)], dy[static_cast<std::size_t>(d)]};
  }

  static constexpr std::uint8_t bit(object o) { return static_cast<std::uint8_t>(1U << o); }
  static constexpr std::uint8_t event_bit(event_id e) {
    return static_cast<std::uint8_t>(1U << static_cast<unsigned>(e));
  }

  playworld_config c_;
  state_id left_room_states_;
  pose light_panel_front_;
  pose door_panel_front_;
  pose charger_front_;
  pose door_front_left_;
  pose door_front_right_;
};

namespace {

environment_spec make_spec(const playworld_config& c, state_id state_count) {
  environment_spec spec;
  spec.state_count = state_count;
  spec.action_count = playworld_environment::action_count;
  spec.action_names = {"forward",
                       "rotate_clockwise",
                       "rotate_counterclockwise",
                       "approach_light_panel",
                       "approach_door_panel",
                       "approach_door",
                       "approach_charger",
                       "push",
                       "charge"};
  spec.features = {{"x", 0.0, 2.0 * c.room_width},
                   {"y", 0.0, c.room_height - 1.0},
                   {"heading", 0.0, 3.0},
                   {"light", 0.0, 1.0},
                   {"door", 0.0, 1.0},
                   {"light_panel_visible", 0.0, 1.0},
                   {"door_panel_visible", 0.0, 1.0},
                   {"door_visible", 0.0, 1.0},
                   {"charger_visible", 0.0, 1.0},
                   {"alarm_sound", 0.0, 1.0},
                   {"bell_sound", 0.0, 1.0}};
  spec.events = {"light_on", "light_off", "door_open", "door_close", "bell"};
  return spec;
}

} // namespace

playworld_config config_from_json(const nlohmann::json& params) {
  const param_reader read("playworld", schema, params);
  playworld_config c{};
  c.room_width = read.small_integer("room_width");
  c.room_height = read.small_integer("room_height");
  c.door_row = read.small_integer("door_row");
  c.light_panel = read_place(read, "light_panel_wall", "light_panel_offset");
  c.door_panel = read_place(read, "door_panel_wall", "door_panel_offset");
  c.charger = read_place(read, "charger_wall", "charger_offset");
  c.right_room_light = static_cast<right_room_lighting>(read.choice("right_room_light"));
  c.charger_glows = read.boolean("charger_glows");
  c.cost_of_living = read.real("cost_of_living");
  c.charge_reward = read.real("charge_reward");
  c.kidnap_period = read.integer("kidnap_period");
  c.start = static_cast<start_mode>(read.choice("start"));
  c.start_x = read.small_integer("start_x");
  c.start_y = read.small_integer("start_y");
  c.start_heading = static_cast<direction>(read.choice("start_heading"));

  if (c.door_row >= c.room_height)
    reject("door_row " + std::to_string(c.door_row) +
           " is below the shared wall: with room_height " + std::to_string(c.room_height) +
           " it must be in [0, " + std::to_string(c.room_height - 1) + "]");
  check_inside(c, c.light_panel, "light_panel_offset", "light panel", "left room");
  check_inside(c, c.door_panel, "door_panel_offset", "door panel", "left room");
  check_inside(c, c.charger, "charger_offset", "charger", "right room");
  // The left room's east wall and the right room's west wall are the shared wall with the door.
  if (c.light_panel.wall == direction::east && c.light_panel.offset == c.door_row)
    reject("light_panel_wall east with light_panel_offset " + std::to_string(c.door_row) +
           " puts the light panel on the door (door_row " + std::to_string(c.door_row) + ")");
  if (c.door_panel.wall == direction::east && c.door_panel.offset == c.door_row)
    reject("door_panel_wall east with door_panel_offset " + std::to_string(c.door_row) +
           " puts the door panel on the door (door_row " + std::to_string(c.door_row) + ")");
  if (c.charger.wall == direction::west && c.charger.offset == c.door_row)
    reject("charger_wall west with charger_offset " + std::to_string(c.door_row) +
           " puts the charger on the door (door_row " + std::to_string(c.door_row) + ")");
  if (c.door_panel.wall == c.light_panel.wall && c.door_panel.offset == c.light_panel.offset)
    reject("door_panel_wall and door_panel_offset put the door panel where the light panel is "
           "(light_panel_wall " + std::string(direction_name(c.light_panel.wall)) +
           ", light_panel_offset " + std::to_string(c.light_panel.offset) + ")");
  if (c.start_x >= c.room_width)
    reject("start_x " + std::to_string(c.start_x) + " is outside the left room: with room_width " +
           std::to_string(c.room_width) + " it must be in [0, " +
           std::to_string(c.room_width - 1) + "]");
  if (c.start_y >= c.room_height)
    reject("start_y " + std::to_string(c.start_y) +
           " is outside the left room: with room_height " + std::to_string(c.room_height) +
           " it must be in [0, " + std::to_string(c.room_height - 1) + "]");
  return c;
}

playworld_environment::playworld_environment(const playworld_config& config)
    : config_(config), rules_(std::make_unique<const world_rules>(config)),
      spec_(make_spec(config, rules_->state_count())) {}

playworld_environment::~playworld_environment() = default;

observation playworld_environment::enter(const situation& next, bool alarm, bool bell_rang) noexcept {
  // From `next`, not from now_ just stored: reading back a struct just written stalls the load.
  now_ = next;
  state_ = rules_->encode(next);
  const std::uint8_t seen = rules_->visible(next);
  features_[feature_x] = next.at.x;
  features_[feature_y] = next.at.y;
  features_[feature_heading] = static_cast<double>(next.at.facing);
  features_[feature_light] = next.light ? 1.0 : 0.0;
  features_[feature_door] = next.door_open ? 1.0 : 0.0;
  for (std::size_t o = 0; o < object_count; ++o)
    features_[feature_light_panel_visible + o] = ((seen >> o) & 1U) != 0 ? 1.0 : 0.0;
  features_[feature_alarm_sound] = alarm ? 1.0 : 0.0;
  features_[feature_bell_sound] = bell_rang ? 1.0 : 0.0;
  return observation{state_, features_};
}

observation playworld_environment::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.reseed(*seed);
  const std::int64_t cells = std::int64_t{config_.room_width} * config_.room_height;
  // One uniform draw picks the cell and the heading together.
  std::int64_t cell_and_heading = 0;
  if (config_.start == start_mode::left_room) {
    cell_and_heading = static_cast<std::int64_t>(rng_.below(static_cast<std::uint64_t>(4 * cells)));
  } else {
    const std::int64_t cell = std::int64_t{config_.start_y} * config_.room_width + config_.start_x;
    cell_and_heading = cell * 4 + static_cast<std::int64_t>(config_.start_heading);
  }
  const auto cell = static_cast<std::int32_t>(cell_and_heading / 4);
  const situation start{pose{cell % config_.room_width, cell / config_.room_width,
                             static_cast<direction>(cell_and_heading % 4)},
                        false, false};
  episode_steps_ = 0;
  phase_ = phase::running;
  return enter(start, false, false);
}

step_result playworld_environment::step(action_id action) {
  if (phase_ != phase::running) throw_not_running();
  if (action < 0 || action >= action_count) throw_invalid_action(action);
  const auto [next, events] = rules_->apply(now_, action);
  ++episode_steps_;

  step_result result;
  result.events = event_set{events};
  const bool charged = result.events.contains(bell);
  result.reward_ext = charged ? config_.cost_of_living + config_.charge_reward
                              : config_.cost_of_living;
  result.obs = enter(next, result.events.contains(door_open), charged);
  if (episode_steps_ >= config_.kidnap_period) {
    result.truncated = true;
    phase_ = phase::kidnapped;
  }
  return result;
}

void playworld_environment::throw_not_running() const {
  if (phase_ == phase::before_reset)
    throw std::logic_error("playworld: step() was called before reset(); call reset() to start "
                           "an episode");
  throw std::logic_error("playworld: step() was called after the robot was kidnapped (the step "
                         "returned truncated=true, every " + std::to_string(config_.kidnap_period) +
                         " steps); call reset() before stepping again");
}

void playworld_environment::throw_invalid_action(action_id action) {
  throw std::invalid_argument("playworld: action " + std::to_string(action) +
                              " is not valid; actions are 0 to " +
                              std::to_string(action_count - 1) +
                              " (forward, rotate_clockwise, rotate_counterclockwise, "
                              "approach_light_panel, approach_door_panel, approach_door, "
                              "approach_charger, push, charge)");
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "imrl/playworld-v1";
    p.version = "1.0.0";
    p.summary = "The two-room playworld of Stout, Konidaris & Barto (2005): light, door, charger";
    p.params = schema;
    p.make_environment = [](const nlohmann::json& params) -> std::unique_ptr<environment> {
      return std::make_unique<playworld_environment>(config_from_json(params));
    };
    return p;
  }();
  return d;
}

} // namespace imrl::playworld
