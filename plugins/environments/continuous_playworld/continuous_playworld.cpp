#include "continuous_playworld.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace imrl::continuous_playworld {

namespace {

constexpr const char* wall_choices = "north|east|south|west";
constexpr double pi = std::numbers::pi;
constexpr double max_length = 100;

const std::array<param_spec, 32> schema{{
    {"room_width", param_type::real, "5", 1, max_length, "", "m", "Width of each room, west to east"},
    {"room_height", param_type::real, "5", 1, max_length, "", "m", "Height of the rooms, south to north"},
    {"door_y", param_type::real, "2.5", 0, max_length, "", "m",
     "Centre of the door in the shared wall, from the south wall"},
    {"door_width", param_type::real, "1", 0.01, max_length, "", "m", "Width of the door; more than twice robot_radius"},
    {"robot_radius", param_type::real, "0.2", 0, 10, "", "m", "The robot's clearance from every wall and door frame"},
    {"light_panel_wall", param_type::string, "\"north\"", -unbounded, unbounded, wall_choices, "",
     "Wall of the left room that holds the light panel"},
    {"light_panel_offset", param_type::real, "1.5", 0, max_length, "", "m",
     "Place of the light panel along its wall, from the room's south-west corner (eastwards on a north or "
     "south wall, northwards on a west or east wall)"},
    {"door_panel_wall", param_type::string, "\"south\"", -unbounded, unbounded, wall_choices, "",
     "Wall of the left room that holds the door panel"},
    {"door_panel_offset", param_type::real, "3.5", 0, max_length, "", "m",
     "Place of the door panel along its wall, as for light_panel_offset"},
    {"charger_wall", param_type::string, "\"east\"", -unbounded, unbounded, wall_choices, "",
     "Wall of the right room that holds the charger"},
    {"charger_offset", param_type::real, "2.5", 0, max_length, "", "m",
     "Place of the charger along its wall, from the right room's south-west corner"},
    {"right_room_light", param_type::string, "\"lamp\"", -unbounded, unbounded, "lamp|always|never", "",
     "What lights the right room: the lamp of the light panel, always, or never"},
    {"charger_glows", param_type::boolean, "true", -unbounded, unbounded, "", "",
     "The charger is visible in the dark, as the light panel is"},
    {"step_length", param_type::real, "0.5", 0.001, max_length, "", "m", "Length of a forward move before noise"},
    {"rotate_angle", param_type::real, "0.7853981633974483", 0.001, pi, "", "rad",
     "Angle of a rotation before noise (default pi/4)"},
    {"position_noise", param_type::real, "0.05", 0, 10, "", "m",
     "Half-width of the uniform noise added to each coordinate where a forward move or an approach ends"},
    {"rotation_noise", param_type::real, "0.05", 0, 0.5, "", "rad",
     "Half-width of the uniform noise added to the heading a rotation or an approach gives"},
    {"approach_distance", param_type::real, "0.5", 0, max_length, "", "m",
     "Distance from an object to where approaching it ends, before noise"},
    {"reach", param_type::real, "0.75", 0, max_length, "", "m",
     "Push and charge work on an object at most this far from the robot"},
    {"facing_angle", param_type::real, "0.5", 0, pi, "", "rad",
     "Push and charge work on an object at most this far off the robot's heading"},
    {"cost_of_living", param_type::real, "-0.01", -unbounded, unbounded, "", "reward",
     "Extrinsic reward of every step"},
    {"charge_reward", param_type::real, "1", -unbounded, unbounded, "", "reward",
     "Extrinsic reward added to the cost of living on a step that charges"},
    {"kidnap_period", param_type::integer, "250", 1, unbounded, "", "steps",
     "Steps from a reset to the step that is truncated by a kidnap"},
    {"start", param_type::string, "\"left_room\"", -unbounded, unbounded, "left_room|fixed", "",
     "Start of every episode: a uniformly random place and heading in the left room, or the fixed start_x, "
     "start_y, start_heading"},
    {"start_x", param_type::real, "1", 0, max_length, "", "m", "x of the fixed start, in the left room"},
    {"start_y", param_type::real, "1", 0, max_length, "", "m", "y of the fixed start"},
    {"start_heading", param_type::real, "0", -pi, pi, "", "rad",
     "Heading of the fixed start, counterclockwise from east"},
    {"tv", param_type::boolean, "false", -unbounded, unbounded, "", "",
     "A screen in the right room that shows fresh uniform noise each step the robot faces it"},
    {"tv_wall", param_type::string, "\"north\"", -unbounded, unbounded, wall_choices, "",
     "Wall of the right room that holds the screen"},
    {"tv_offset", param_type::real, "2.5", 0, max_length, "", "m",
     "Place of the screen along its wall, from the right room's south-west corner"},
    {"tv_features", param_type::integer, "4", 1, 64, "", "", "How many numbers in [0, 1] the screen shows"},
    {"tv_view_angle", param_type::real, "0.5", 0, pi, "", "rad",
     "The robot faces the screen when it is at most this far off the heading and the right room is in view"},
}};

[[noreturn]] void reject(const std::string& message) {
  throw std::invalid_argument("continuous-playworld: " + message);
}

std::string metres(double v) {
  std::string text = std::to_string(v);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text + " m";
}

const char* wall_name(wall w) {
  constexpr std::array<const char*, 4> names{"north", "east", "south", "west"};
  return names[static_cast<std::size_t>(w)];
}

bool along_x(wall w) { return w == wall::north || w == wall::south; }

wall_mount read_mount(const param_reader& read, const char* wall_param, const char* offset_param) {
  return {static_cast<wall>(read.choice(wall_param)), read.real(offset_param)};
}

void check_on_wall(const world_config& c, wall_mount m, const char* offset_param, const char* object,
                   const char* room) {
  const double length = along_x(m.side) ? c.room_width : c.room_height;
  if (m.offset > length)
    reject(std::string(offset_param) + " " + metres(m.offset) + " places the " + object + " beyond the " +
           wall_name(m.side) + " wall of the " + room + ", which is " + metres(length) + " long");
}

/// A mount on the shared wall (the left room's east wall, the right room's west wall) inside the
/// door's width would hang in the doorway.
void check_off_door(const world_config& c, wall_mount m, wall shared, const char* wall_param, const char* object) {
  if (m.side == shared && std::abs(m.offset - c.door_y) <= c.door_width / 2)
    reject(std::string(wall_param) + " " + wall_name(shared) + " puts the " + object + " in the door (door_y " +
           metres(c.door_y) + ", door_width " + metres(c.door_width) + "); move it along the wall or to another wall");
}

/// The object's place: `room_west` is the x of its room's west wall.
vec2 place_of(const world_config& c, wall_mount m, double room_west) {
  switch (m.side) {
  case wall::north:
    return {room_west + m.offset, c.room_height};
  case wall::south:
    return {room_west + m.offset, 0.0};
  case wall::west:
    return {room_west, m.offset};
  case wall::east:
    break;
  }
  return {room_west + c.room_width, m.offset};
}

vec2 inward_normal(wall w) {
  switch (w) {
  case wall::north:
    return {0.0, -1.0};
  case wall::south:
    return {0.0, 1.0};
  case wall::west:
    return {1.0, 0.0};
  case wall::east:
    break;
  }
  return {-1.0, 0.0};
}

// The heading is renormalised after every turn, so that the series' errors never accumulate and no
// component can leave [-1, 1] (v.x / |v| <= 1 holds in IEEE arithmetic too).
vec2 unit(vec2 v) {
  const double norm = std::sqrt(v.x * v.x + v.y * v.y);
  return {v.x / norm, v.y / norm};
}

// cos and sin of |a| <= 0.5 from their Taylor series to degree 8 and 9: errors below 1e-7 and
// 5e-9, on an angle that is itself uniform noise.
double small_cos(double a) {
  const double a2 = a * a;
  return 1.0 + a2 * (-1.0 / 2 + a2 * (1.0 / 24 + a2 * (-1.0 / 720 + a2 * (1.0 / 40320))));
}
double small_sin(double a) {
  const double a2 = a * a;
  return a * (1.0 + a2 * (-1.0 / 6 + a2 * (1.0 / 120 + a2 * (-1.0 / 5040 + a2 * (1.0 / 362880)))));
}

environment_spec make_spec(const world_config& c) {
  environment_spec spec;
  spec.state_count = 0;
  spec.action_count = continuous_playworld::action_count;
  spec.action_names = {
      "forward",          "rotate_left", "rotate_right", "approach_light_panel", "approach_door_panel", "approach_door",
      "approach_charger", "push",        "charge"};
  const double diagonal = std::hypot(2 * c.room_width, c.room_height);
  spec.features = {{"x", 0.0, 2 * c.room_width}, {"y", 0.0, c.room_height}, {"heading_cos", -1.0, 1.0},
                   {"heading_sin", -1.0, 1.0},   {"light", 0.0, 1.0},       {"door", 0.0, 1.0}};
  for (const char* object : {"light_panel", "door_panel", "door", "charger"}) {
    spec.features.push_back({std::string(object) + "_visible", 0.0, 1.0});
    spec.features.push_back({std::string(object) + "_distance", 0.0, diagonal});
    spec.features.push_back({std::string(object) + "_bearing", -pi, pi});
  }
  if (c.tv) {
    spec.features.push_back({"faces_tv", 0.0, 1.0});
    for (std::int32_t k = 0; k < c.tv_features; ++k)
      spec.features.push_back({"tv_" + std::to_string(k), 0.0, 1.0});
  }
  spec.events = {"light_on", "light_off", "door_open", "door_close", "bell"};
  return spec;
}

inline double fast_atan2(double y, double x) noexcept {
  // atan(z) = z P(z^2) on [0, 1], least squares on Chebyshev nodes, evaluated by Estrin's scheme
  // (shorter dependency chains than Horner's); the octants by symmetry, with selects rather than
  // branches, which a random walk would mispredict.
  constexpr std::array<double, 10> p{
      0.999999984127399,    -0.33333194735781835, 0.19996625981588545,  -0.1424841805597529,  0.10882235116848134,
      -0.08222721955038795, 0.05514464695847718,  -0.02858181172668888, 0.009606519311605041, -0.001516439659321786};
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const double high = std::max(ax, ay);
  const double low = std::min(ax, ay);
  const double z = high > 0 ? low / high : 0.0;
  const double w = z * z;
  const double w2 = w * w;
  const double w4 = w2 * w2;
  const double w8 = w4 * w4;
  const double q01 = p[0] + p[1] * w;
  const double q23 = p[2] + p[3] * w;
  const double q45 = p[4] + p[5] * w;
  const double q67 = p[6] + p[7] * w;
  const double q89 = p[8] + p[9] * w;
  const double poly = (q01 + q23 * w2) + (q45 + q67 * w2) * w4 + q89 * w8;
  double a = z * poly;
  a = ay > ax ? pi / 2 - a : a;
  a = x < 0 ? pi - a : a;
  return std::copysign(a, y);
}

} // namespace

double bearing_angle(double y, double x) noexcept { return fast_atan2(y, x); }

world_config config_from_json(const nlohmann::json& params) {
  const param_reader read("continuous-playworld", schema, params);
  world_config c{};
  c.room_width = read.real("room_width");
  c.room_height = read.real("room_height");
  c.door_y = read.real("door_y");
  c.door_width = read.real("door_width");
  c.robot_radius = read.real("robot_radius");
  c.light_panel = read_mount(read, "light_panel_wall", "light_panel_offset");
  c.door_panel = read_mount(read, "door_panel_wall", "door_panel_offset");
  c.charger = read_mount(read, "charger_wall", "charger_offset");
  c.right_room_light = static_cast<right_room_lighting>(read.choice("right_room_light"));
  c.charger_glows = read.boolean("charger_glows");
  c.step_length = read.real("step_length");
  c.rotate_angle = read.real("rotate_angle");
  c.position_noise = read.real("position_noise");
  c.rotation_noise = read.real("rotation_noise");
  c.approach_distance = read.real("approach_distance");
  c.reach = read.real("reach");
  c.facing_angle = read.real("facing_angle");
  c.cost_of_living = read.real("cost_of_living");
  c.charge_reward = read.real("charge_reward");
  c.kidnap_period = read.integer("kidnap_period");
  c.start = static_cast<start_mode>(read.choice("start"));
  c.start_position = {read.real("start_x"), read.real("start_y")};
  c.start_heading = read.real("start_heading");
  c.tv = read.boolean("tv");
  c.tv_screen = read_mount(read, "tv_wall", "tv_offset");
  c.tv_features = read.small_integer("tv_features");
  c.tv_view_angle = read.real("tv_view_angle");

  // The noise angle's cosine and sine come from series accurate on [-0.5, 0.5] only.
  if (!(c.rotation_noise >= 0 && c.rotation_noise <= 0.5))
    read.reject("parameter 'rotation_noise' is " + std::to_string(c.rotation_noise) + ", outside [0, 0.5]");
  const double r = c.robot_radius;
  if (2 * r >= c.room_width || 2 * r >= c.room_height)
    read.reject("robot_radius " + metres(r) + " leaves no room to move: twice it must be less than room_width " +
                metres(c.room_width) + " and room_height " + metres(c.room_height));
  if (c.door_width <= 2 * r)
    read.reject("door_width " + metres(c.door_width) +
                " is too narrow for the robot: it must be more than twice "
                "robot_radius (" +
                metres(r) + ")");
  if (c.door_y - c.door_width / 2 < 0 || c.door_y + c.door_width / 2 > c.room_height)
    read.reject("door_y " + metres(c.door_y) + " with door_width " + metres(c.door_width) +
                " puts the door beyond the shared wall, which runs from 0 to room_height " + metres(c.room_height));
  check_on_wall(c, c.light_panel, "light_panel_offset", "light panel", "left room");
  check_on_wall(c, c.door_panel, "door_panel_offset", "door panel", "left room");
  check_on_wall(c, c.charger, "charger_offset", "charger", "right room");
  check_on_wall(c, c.tv_screen, "tv_offset", "screen", "right room");
  check_off_door(c, c.light_panel, wall::east, "light_panel_wall", "light panel");
  check_off_door(c, c.door_panel, wall::east, "door_panel_wall", "door panel");
  check_off_door(c, c.charger, wall::west, "charger_wall", "charger");
  check_off_door(c, c.tv_screen, wall::west, "tv_wall", "screen");
  const vec2 a = place_of(c, c.light_panel, 0.0);
  const vec2 b = place_of(c, c.door_panel, 0.0);
  if (std::hypot(a.x - b.x, a.y - b.y) <= c.reach)
    read.reject("the light panel and the door panel are within reach (" + metres(c.reach) +
                ") of each other, so a push could not tell them apart; place them further apart or lower reach");
  const vec2 s = c.start_position;
  if (s.x < r || s.x > c.room_width - r || s.y < r || s.y > c.room_height - r)
    read.reject("the fixed start (start_x " + metres(s.x) + ", start_y " + metres(s.y) +
                ") is not inside the left room at robot_radius from its walls: x in [" + metres(r) + ", " +
                metres(c.room_width - r) + "], y in [" + metres(r) + ", " + metres(c.room_height - r) + "]");
  return c;
}

continuous_playworld::continuous_playworld(const world_config& config)
    : config_(config), spec_(make_spec(config)), features_(spec_.features.size(), 0.0) {
  const double w = config.room_width;
  const double h = config.room_height;
  const double r = config.robot_radius;
  left_ = {r, w - r, r, h - r};
  right_ = {w + r, 2 * w - r, r, h - r};
  doorway_ = {w - r, w + r, config.door_y - config.door_width / 2 + r, config.door_y + config.door_width / 2 - r};

  object_at_[light_panel] = place_of(config, config.light_panel, 0.0);
  object_at_[door_panel] = place_of(config, config.door_panel, 0.0);
  object_at_[door] = {w, config.door_y};
  object_at_[charger] = place_of(config, config.charger, w);
  tv_at_ = place_of(config, config.tv_screen, w);

  // Approaching ends approach_distance in front of the object, inside its room, facing it.
  const auto in_front = [&](vec2 object_place, wall side, const box& room) {
    const vec2 n = inward_normal(side);
    const vec2 at{std::clamp(object_place.x + config.approach_distance * n.x, room.x_low, room.x_high),
                  std::clamp(object_place.y + config.approach_distance * n.y, room.y_low, room.y_high)};
    const vec2 to{object_place.x - at.x, object_place.y - at.y};
    const double length = std::hypot(to.x, to.y);
    return pose{at, length > 0 ? vec2{to.x / length, to.y / length} : vec2{-n.x, -n.y}};
  };
  approach_to_[light_panel] = in_front(object_at_[light_panel], config.light_panel.side, left_);
  approach_to_[door_panel] = in_front(object_at_[door_panel], config.door_panel.side, left_);
  approach_to_[charger] = in_front(object_at_[charger], config.charger.side, right_);
  approach_to_[door] = in_front(object_at_[door], wall::east, left_);
  approach_to_[object_count] = in_front(object_at_[door], wall::west, right_);

  cos_rotate_ = std::cos(config.rotate_angle);
  sin_rotate_ = std::sin(config.rotate_angle);
  cos_facing_ = std::cos(config.facing_angle);
  cos_tv_view_ = std::cos(config.tv_view_angle);
}

continuous_playworld::region continuous_playworld::region_of(vec2 p) const noexcept {
  return p.x <= left_.x_high ? region::left_room : p.x >= right_.x_low ? region::right_room : region::doorway;
}

std::uint8_t continuous_playworld::visible_objects(region r) const noexcept {
  // The paper's rules, as in imrl/playworld-v1: the left room is in view from everywhere (beyond it
  // the door is open), the right room from the doorway and inside it, and from the left room
  // through the open door.
  const bool sees_right_room = r != region::left_room || door_open_;
  const bool left_lit = light_;
  const bool right_lit = config_.right_room_light == right_room_lighting::always ||
                         (config_.right_room_light == right_room_lighting::lamp && light_);
  const bool door_seen = r == region::left_room    ? left_lit
                         : r == region::right_room ? right_lit
                                                   : left_lit || right_lit;
  std::uint8_t bits = 1U << light_panel;
  if (left_lit) bits |= 1U << door_panel;
  if (door_seen) bits |= 1U << door;
  if (sees_right_room && (config_.charger_glows || right_lit)) bits |= 1U << charger;
  return bits;
}

bool continuous_playworld::faces(vec2 target, double cos_limit, double max_distance) const noexcept {
  const vec2 d{target.x - now_.at.x, target.y - now_.at.y};
  const double distance_squared = d.x * d.x + d.y * d.y;
  if (distance_squared > max_distance * max_distance) return false;
  return d.x * now_.heading.x + d.y * now_.heading.y >= cos_limit * std::sqrt(distance_squared);
}

void continuous_playworld::move_forward() noexcept {
  // The move is a segment followed through the parts of the free space it crosses (left room,
  // doorway, right room); where it meets a wall, the door frame or the closed door, the robot slides
  // along it: that component of the move stops, the other goes on. Each pass ends the move, changes
  // the part or stops a component, so six passes always suffice.
  vec2 v{config_.step_length * now_.heading.x + noise(config_.position_noise),
         config_.step_length * now_.heading.y + noise(config_.position_noise)};
  constexpr double never = std::numeric_limits<double>::infinity();
  vec2 p = now_.at;
  region r = region_of(p);
  double remaining = 1.0;
  for (int pass = 0; pass < 6; ++pass) {
    const box& b = r == region::left_room ? left_ : r == region::right_room ? right_ : doorway_;
    const double tx = v.x > 0 ? (b.x_high - p.x) / v.x : v.x < 0 ? (b.x_low - p.x) / v.x : never;
    const double ty = v.y > 0 ? (b.y_high - p.y) / v.y : v.y < 0 ? (b.y_low - p.y) / v.y : never;
    if (tx >= remaining && ty >= remaining) {
      p = {std::clamp(p.x + remaining * v.x, b.x_low, b.x_high), std::clamp(p.y + remaining * v.y, b.y_low, b.y_high)};
      break;
    }
    if (ty <= tx) { // a north or south face: always a wall
      p = {std::clamp(p.x + ty * v.x, b.x_low, b.x_high), v.y > 0 ? b.y_high : b.y_low};
      remaining -= ty;
      v.y = 0.0;
      continue;
    }
    p = {v.x > 0 ? b.x_high : b.x_low, std::clamp(p.y + tx * v.y, b.y_low, b.y_high)};
    remaining -= tx;
    if (r == region::doorway)
      r = v.x > 0 ? region::right_room : region::left_room;
    else if (door_open_ && p.y >= doorway_.y_low && p.y <= doorway_.y_high && (r == region::left_room) == (v.x > 0))
      r = region::doorway;
    else
      v.x = 0.0;
  }
  now_.at = p;
}

void continuous_playworld::rotate(double sign) noexcept {
  const double e = noise(config_.rotation_noise);
  const double ce = small_cos(e);
  const double se = small_sin(e);
  // cos and sin of sign * rotate_angle + e.
  const double c = cos_rotate_ * ce - sign * sin_rotate_ * se;
  const double s = sign * sin_rotate_ * ce + cos_rotate_ * se;
  const vec2 h = now_.heading;
  now_.heading = unit({c * h.x - s * h.y, s * h.x + c * h.y});
}

void continuous_playworld::approach(object target) noexcept {
  const region from = region_of(now_.at);
  if ((visible_objects(from) & (1U << target)) == 0) return;
  if (target == door && from == region::doorway) return;
  const bool right_side = target == door ? from == region::right_room : target == charger;
  const pose& to = approach_to_[target == door && right_side ? std::size_t{object_count} : std::size_t{target}];
  const box& room = right_side ? right_ : left_;
  const double e = noise(config_.rotation_noise);
  const double ce = small_cos(e);
  const double se = small_sin(e);
  now_.at = {std::clamp(to.at.x + noise(config_.position_noise), room.x_low, room.x_high),
             std::clamp(to.at.y + noise(config_.position_noise), room.y_low, room.y_high)};
  const vec2 h = to.heading;
  now_.heading = unit({ce * h.x - se * h.y, se * h.x + ce * h.y});
}

void continuous_playworld::set_heading_from_angle(double angle) noexcept {
  now_.heading = {std::cos(angle), std::sin(angle)};
}

void continuous_playworld::update_features() noexcept {
  const vec2 p = now_.at;
  const vec2 h = now_.heading;
  double* f = features_.data();
  f[feature_x] = p.x;
  f[feature_y] = p.y;
  f[feature_heading_cos] = h.x;
  f[feature_heading_sin] = h.y;
  f[feature_light] = light_ ? 1.0 : 0.0;
  f[feature_door] = door_open_ ? 1.0 : 0.0;
  const region r = region_of(p);
  const std::uint8_t seen = visible_objects(r);
  // Every object's distance and bearing, kept where it is visible: four independent computations
  // without a branch overlap, where a branch on visibility would be mispredicted.
  for (std::uint8_t o = 0; o < object_count; ++o) {
    const vec2 d{object_at_[o].x - p.x, object_at_[o].y - p.y};
    const double distance = std::sqrt(d.x * d.x + d.y * d.y);
    const double bearing = fast_atan2(h.x * d.y - h.y * d.x, h.x * d.x + h.y * d.y);
    const bool visible = ((seen >> o) & 1U) != 0;
    double* g = f + feature_visible(static_cast<object>(o));
    g[0] = visible ? 1.0 : 0.0;
    g[1] = visible ? distance : 0.0;
    g[2] = visible ? bearing : 0.0;
  }
  if (!config_.tv) return;
  const bool faces_tv =
      (r != region::left_room || door_open_) && faces(tv_at_, cos_tv_view_, std::numeric_limits<double>::infinity());
  f[feature_faces_tv] = faces_tv ? 1.0 : 0.0;
  double* screen = f + feature_tv_first;
  for (std::int32_t k = 0; k < config_.tv_features; ++k)
    screen[k] = faces_tv ? rng_.uniform() : 0.0;
}

observation continuous_playworld::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.reseed(*seed);
  if (config_.start == start_mode::left_room) {
    now_.at = {left_.x_low + rng_.uniform() * (left_.x_high - left_.x_low),
               left_.y_low + rng_.uniform() * (left_.y_high - left_.y_low)};
    set_heading_from_angle(pi * (2.0 * rng_.uniform() - 1.0));
  } else {
    now_.at = config_.start_position;
    set_heading_from_angle(config_.start_heading);
  }
  light_ = false;
  door_open_ = false;
  episode_steps_ = 0;
  phase_ = phase::running;
  update_features();
  return observation{0, features_, {}};
}

step_result continuous_playworld::step(action_id action) {
  if (phase_ != phase::running) throw_not_running();
  if (action < 0 || action >= action_count) throw_invalid_action(action);
  step_result result;
  switch (action) {
  case forward:
    move_forward();
    break;
  case rotate_left:
    rotate(1.0);
    break;
  case rotate_right:
    rotate(-1.0);
    break;
  case approach_light_panel:
  case approach_door_panel:
  case approach_door:
  case approach_charger:
    approach(static_cast<object>(action - approach_light_panel));
    break;
  case push:
    // By touch, as in imrl/playworld-v1: a panel in reach and in front works in the dark too.
    if (faces(object_at_[light_panel], cos_facing_, config_.reach)) {
      light_ = !light_;
      result.events.insert(light_ ? light_on : light_off);
    } else if (faces(object_at_[door_panel], cos_facing_, config_.reach)) {
      door_open_ = !door_open_;
      result.events.insert(door_open_ ? door_open : door_close);
    }
    break;
  default: // charge
    if (faces(object_at_[charger], cos_facing_, config_.reach)) result.events.insert(bell);
    break;
  }
  ++episode_steps_;
  result.reward_ext = config_.cost_of_living + (result.events.contains(bell) ? config_.charge_reward : 0.0);
  update_features();
  result.obs = observation{0, features_, {}};
  if (episode_steps_ >= config_.kidnap_period) {
    result.truncated = true;
    phase_ = phase::kidnapped;
  }
  return result;
}

void continuous_playworld::throw_not_running() const {
  if (phase_ == phase::before_reset)
    throw std::logic_error("continuous-playworld: step() was called before reset(); call reset() to start an episode");
  throw std::logic_error("continuous-playworld: step() was called after the robot was kidnapped (the step returned "
                         "truncated=true, every " +
                         std::to_string(config_.kidnap_period) + " steps); call reset() before stepping again");
}

void continuous_playworld::throw_invalid_action(action_id action) {
  throw std::invalid_argument("continuous-playworld: action " + std::to_string(action) +
                              " is not valid; actions are 0 to " + std::to_string(action_count - 1) +
                              " (forward, rotate_left, rotate_right, approach_light_panel, approach_door_panel, "
                              "approach_door, approach_charger, push, charge)");
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "imrl/continuous-playworld-v1";
    p.version = "1.0.0";
    p.summary = "The playworld of Stout, Konidaris & Barto (2005) in continuous space: metres, radians, motion noise";
    p.params = schema;
    p.yields = observation_parts::dense_features;
    p.make_environment = [](const nlohmann::json& params) -> std::unique_ptr<environment> {
      return std::make_unique<continuous_playworld>(config_from_json(params));
    };
    return p;
  }();
  return d;
}

} // namespace imrl::continuous_playworld
