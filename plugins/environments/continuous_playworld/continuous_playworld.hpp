#pragma once
/// The playworld of Stout, Konidaris & Barto (2005) in continuous space: the robot's position in
/// metres and its heading in radians, two rooms joined by a door, the light panel, the door panel
/// and the charger, with the paper's visibility and event rules. It has no tabular view: its
/// observation is its features. See README.md for the drawing, the rules and every default.

#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace imrl::continuous_playworld {

/// A point or a direction in the plane: x east, y north, in metres.
struct vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// A wall of a room; the values are the parameters' choices, in this order.
enum class wall : std::uint8_t { north, east, south, west };

/// Where an object hangs: on one wall of its room, `offset` metres along it from the room's
/// south-west corner (eastwards on a north or south wall, northwards on a west or east wall).
struct wall_mount {
  wall side;
  double offset;
};

/// What the lamp switched by the light panel lights in the right room.
enum class right_room_lighting : std::uint8_t { lamp, always, never };

enum class start_mode : std::uint8_t { left_room, fixed };

/// The parameters of one world, read from the descriptor's schema (README.md gives ranges).
struct world_config {
  double room_width;      ///< m, each room, west to east
  double room_height;     ///< m, north to south
  double door_y;          ///< m, centre of the door in the shared wall
  double door_width;      ///< m
  double robot_radius;    ///< m, the robot's clearance from every wall
  wall_mount light_panel; ///< in the left room
  wall_mount door_panel;  ///< in the left room
  wall_mount charger;     ///< in the right room
  right_room_lighting right_room_light;
  bool charger_glows;         ///< the charger is visible in the dark
  double step_length;         ///< m, of a forward move
  double rotate_angle;        ///< rad, of a rotation
  double position_noise;      ///< m, half-width of the uniform noise on each coordinate where a move ends
  double rotation_noise;      ///< rad, half-width of the uniform noise on the heading a rotation or approach gives
  double approach_distance;   ///< m, from an object to where approaching it ends
  double reach;               ///< m, push and charge work on an object at most this far
  double facing_angle;        ///< rad, and at most this far off the heading
  double cost_of_living;      ///< extrinsic reward of every step
  double charge_reward;       ///< added on a step that charges
  std::int64_t kidnap_period; ///< steps from a reset to the step that is truncated
  start_mode start;
  vec2 start_position;      ///< m, with start_mode::fixed
  double start_heading;     ///< rad, with start_mode::fixed
  bool tv;                  ///< a screen of noise in the right room
  wall_mount tv_screen;     ///< in the right room
  std::int32_t tv_features; ///< how many numbers the screen shows
  double tv_view_angle;     ///< rad, the robot faces the screen at most this far off its heading
};

/// Reads and checks a params object. Throws std::invalid_argument naming the parameter when one is
/// missing, of the wrong type, out of its range, or inconsistent with the others.
[[nodiscard]] world_config config_from_json(const nlohmann::json& params);

/// atan2(y, x) in [-pi, pi] from a polynomial (absolute error below 1e-9 rad): the same bits on
/// every platform, and a few multiplications instead of a library call.
[[nodiscard]] double bearing_angle(double y, double x) noexcept;

/// The world. step() applies the rules to the robot's pose and updates the features in place: no
/// allocation, no table, no trigonometric library call except at reset.
class continuous_playworld final : public environment {
public:
  static constexpr action_id forward = 0;
  static constexpr action_id rotate_left = 1;
  static constexpr action_id rotate_right = 2;
  static constexpr action_id approach_light_panel = 3;
  static constexpr action_id approach_door_panel = 4;
  static constexpr action_id approach_door = 5;
  static constexpr action_id approach_charger = 6;
  static constexpr action_id push = 7;
  static constexpr action_id charge = 8;
  static constexpr action_id action_count = 9;

  static constexpr event_id light_on = 0;
  static constexpr event_id light_off = 1;
  static constexpr event_id door_open = 2;
  static constexpr event_id door_close = 3;
  static constexpr event_id bell = 4;

  /// The objects, in the order of their features and approach actions.
  enum object : std::uint8_t { light_panel, door_panel, door, charger, object_count };

  /// Indices into observation::features.
  static constexpr std::size_t feature_x = 0;
  static constexpr std::size_t feature_y = 1;
  static constexpr std::size_t feature_heading_cos = 2;
  static constexpr std::size_t feature_heading_sin = 3;
  static constexpr std::size_t feature_light = 4;
  static constexpr std::size_t feature_door = 5; ///< 1 when open
  /// Object o's features: visible, distance (m), bearing (rad, counterclockwise from the heading).
  static constexpr std::size_t feature_visible(object o) { return 6 + 3 * std::size_t{o}; }
  static constexpr std::size_t feature_distance(object o) { return 7 + 3 * std::size_t{o}; }
  static constexpr std::size_t feature_bearing(object o) { return 8 + 3 * std::size_t{o}; }
  static constexpr std::size_t base_feature_count = 6 + 3 * object_count;
  /// With tv: 1 while the robot faces the screen, then the screen's numbers.
  static constexpr std::size_t feature_faces_tv = base_feature_count;
  static constexpr std::size_t feature_tv_first = base_feature_count + 1;

  /// Expects a config that config_from_json accepted.
  explicit continuous_playworld(const world_config& config);

  [[nodiscard]] const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  step_result step(action_id action) override;

private:
  enum class region : std::uint8_t { left_room, doorway, right_room };
  enum class phase : std::uint8_t { before_reset, running, kidnapped };

  /// An axis-aligned part of the free space: the rooms and, when the door is open, the doorway,
  /// each shrunk by the robot's radius.
  struct box {
    double x_low, x_high, y_low, y_high;
  };
  struct pose {
    vec2 at;
    vec2 heading; ///< a unit vector
  };

  [[nodiscard]] region region_of(vec2 p) const noexcept;
  [[nodiscard]] std::uint8_t visible_objects(region r) const noexcept;
  [[nodiscard]] bool faces(vec2 target, double cos_limit, double max_distance) const noexcept;
  void move_forward() noexcept;
  void rotate(double sign) noexcept;
  void approach(object target) noexcept;
  void set_heading_from_angle(double angle) noexcept;
  /// Writes every feature from the pose, the light and the door.
  void update_features() noexcept;
  [[nodiscard]] double noise(double half_width) noexcept { return half_width * (2.0 * rng_.uniform() - 1.0); }
  [[noreturn]] void throw_not_running() const;
  [[noreturn]] static void throw_invalid_action(action_id action);

  world_config config_;
  environment_spec spec_;
  box left_;
  box right_;
  box doorway_;
  std::array<vec2, object_count> object_at_{}; ///< the door's centre for the door
  vec2 tv_at_{};
  /// Where approaching an object ends before noise, and the heading there; the door has one per
  /// side (index door for the left room, object_count for the right room).
  std::array<pose, object_count + 1> approach_to_{};
  double cos_rotate_ = 1.0;
  double sin_rotate_ = 0.0;
  double cos_facing_ = 1.0;
  double cos_tv_view_ = 1.0;

  pose now_{};
  bool light_ = false;
  bool door_open_ = false;
  std::int64_t episode_steps_ = 0;
  phase phase_ = phase::before_reset;
  std::vector<double> features_;
  rng rng_;
};

/// id imrl/continuous-playworld-v1: the parameter schema and the factory.
const plugin_descriptor& descriptor();

} // namespace imrl::continuous_playworld
