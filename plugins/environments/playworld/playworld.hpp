#pragma once
/// The playworld of Stout, Konidaris & Barto (2005): two rooms joined by a door, a light panel
/// and a door panel in the left room, a charger in the right room. See README.md for the drawing,
/// the visibility rules and the state encoding.

#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

namespace imrl::playworld {

/// A compass direction: the robot's heading, or the wall of a room an object is mounted on.
/// The values are the heading feature; clockwise order.
enum class direction : std::uint8_t { north, east, south, west };

/// Where an object hangs: on one wall of its room, `offset` cells from the room's top-left corner
/// along that wall (the column on a north or south wall, the row on a west or east wall).
struct wall_place {
  direction wall;
  std::int32_t offset;
};

/// What the lamp switched by the light panel lights in the right room.
enum class right_room_lighting : std::uint8_t {
  lamp,   ///< the lamp lights both rooms
  always, ///< the right room is always lit, whatever the lamp
  never,  ///< the right room is always dark
};

enum class start_mode : std::uint8_t {
  left_room, ///< uniform over the left room's cells and headings, from the environment's stream
  fixed,     ///< always start_x, start_y, start_heading
};

/// The parameters of one playworld, read from the descriptor's schema (README.md gives ranges).
/// Coordinates of places inside a room are local to that room: (0, 0) is its top-left cell.
struct playworld_config {
  std::int32_t room_width;  ///< cells per row of each room
  std::int32_t room_height; ///< cells per column of each room
  std::int32_t door_row;    ///< row of the door in the shared wall
  wall_place light_panel;   ///< in the left room
  wall_place door_panel;    ///< in the left room
  wall_place charger;       ///< in the right room
  right_room_lighting right_room_light;
  bool charger_glows;       ///< the charger is visible in the dark, like the light panel
  double cost_of_living;    ///< extrinsic reward of every step
  double charge_reward;     ///< extrinsic reward added on a step that charges
  std::int64_t kidnap_period; ///< steps after a reset until the step that is truncated
  start_mode start;
  std::int32_t start_x;     ///< left-room column, with start_mode::fixed
  std::int32_t start_y;     ///< left-room row, with start_mode::fixed
  direction start_heading;  ///< with start_mode::fixed
};

/// Reads and checks a params object. Throws std::invalid_argument naming the parameter when one is
/// missing, of the wrong type, out of its range, or inconsistent with the others (an object placed
/// outside its room or on the door, two panels in one place, a start outside the left room).
[[nodiscard]] playworld_config config_from_json(const nlohmann::json& params);

/// A robot's pose: where it stands and where it looks.
struct pose {
  std::int32_t x; ///< column across both rooms
  std::int32_t y;
  direction facing;
  friend bool operator==(const pose&, const pose&) = default;
};

/// Everything that makes up a state.
struct situation {
  pose at;
  bool light;
  bool door_open;
};

/// The geometry and the rules of one configuration (playworld.cpp).
class world_rules;

/// The world itself. step() applies the rules to the current situation and encodes the result:
/// a few dozen instructions, no table and no allocation, so creating a world costs the same
/// whatever its size (a table of every transition would cost a page fault per few dozen states
/// to fill, for states a short run never visits).
class playworld_environment final : public environment {
public:
  static constexpr action_id forward = 0;
  static constexpr action_id rotate_clockwise = 1;
  static constexpr action_id rotate_counterclockwise = 2;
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

  /// Indices into observation::features.
  static constexpr std::size_t feature_x = 0;       ///< column over both rooms; doorway: room_width
  static constexpr std::size_t feature_y = 1;       ///< row, 0 at the top
  static constexpr std::size_t feature_heading = 2; ///< a direction value: 0 north .. 3 west
  static constexpr std::size_t feature_light = 3;
  static constexpr std::size_t feature_door = 4;    ///< 1 when open
  static constexpr std::size_t feature_light_panel_visible = 5;
  static constexpr std::size_t feature_door_panel_visible = 6;
  static constexpr std::size_t feature_door_visible = 7;
  static constexpr std::size_t feature_charger_visible = 8;
  static constexpr std::size_t feature_alarm_sound = 9; ///< 1 on the step the door was opened
  static constexpr std::size_t feature_bell_sound = 10; ///< 1 on the step the robot charged
  static constexpr std::size_t feature_count = 11;

  /// Expects a config that config_from_json accepted.
  explicit playworld_environment(const playworld_config& config);
  ~playworld_environment() override;
  playworld_environment(const playworld_environment&) = delete;
  playworld_environment& operator=(const playworld_environment&) = delete;

  [[nodiscard]] const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  step_result step(action_id action) override;

private:
  enum class phase : std::uint8_t { before_reset, running, kidnapped };

  /// Moves the robot into `next`: sets now_, state_ and the features; the sounds are those of the
  /// step that led there.
  observation enter(const situation& next, bool alarm, bool bell_rang) noexcept;
  [[noreturn]] void throw_not_running() const;
  [[noreturn]] static void throw_invalid_action(action_id action);

  playworld_config config_;
  std::unique_ptr<const world_rules> rules_;
  environment_spec spec_;
  situation now_{};
  state_id state_ = 0;
  std::int64_t episode_steps_ = 0;
  phase phase_ = phase::before_reset;
  std::array<double, feature_count> features_{};
  rng rng_;
};

/// id imrl/playworld-v1: the parameter schema and the factory.
const plugin_descriptor& descriptor();

} // namespace imrl::playworld
