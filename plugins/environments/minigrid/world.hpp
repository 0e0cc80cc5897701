#pragma once
/// One MiniGrid world: the grid, the agent and the episode's task, with Farama MiniGrid 3.x's
/// dynamics and its 7x7 egocentric observation. No plugin machinery here: generators write worlds,
/// layouts read and write them, the environment plugin steps them.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace imrl::minigrid {

/// Object indices as Farama's OBJECT_TO_IDX: the first number of a cell's encoding.
enum object : std::uint8_t {
  unseen = 0,
  empty = 1,
  wall = 2,
  floor = 3,
  door = 4,
  key = 5,
  ball = 6,
  box = 7,
  goal = 8,
  lava = 9,
  agent_object = 10,
};
inline constexpr int object_count = 11;

/// Colour indices as Farama's COLOR_TO_IDX.
enum colour : std::uint8_t { red = 0, green = 1, blue = 2, purple = 3, yellow = 4, grey = 5 };
inline constexpr int colour_count = 6;
/// The order in which Farama draws a random colour (its COLOR_NAMES list: alphabetical).
inline constexpr std::array<colour, colour_count> colour_draw_order{blue, green, grey, purple, red, yellow};

/// Door states as Farama encodes them.
enum door_state : std::uint8_t { door_open = 0, door_closed = 1, door_locked = 2 };

/// Actions as Farama's Actions enum.
enum action : std::uint8_t { turn_left = 0, turn_right = 1, forward = 2, pickup = 3, drop = 4, toggle = 5, done = 6 };
inline constexpr int action_count = 7;

/// Directions as Farama's agent_dir: 0 east (+x), 1 south (+y), 2 west, 3 north.
inline constexpr std::array<std::array<int, 2>, 4> direction_vectors{{{1, 0}, {0, 1}, {-1, 0}, {0, -1}}};

/// The salient events a step can carry, in catalogue order (see events()).
enum event : std::uint8_t {
  picked_up_key,
  picked_up_ball,
  picked_up_box,
  dropped_key,
  dropped_ball,
  dropped_box,
  opened_door,
  closed_door,
  unlocked_door,
  opened_box,
  reached_goal,
  entered_lava,
  task_success,
};
inline constexpr int event_count = 13;
/// The event names, as manifests and results name them.
[[nodiscard]] std::span<const char* const> event_names() noexcept;

/// One cell. Keys, balls and boxes are items: `item` is their slot in world::items (from 1), so
/// an item keeps its identity (a box its contents, the target its role) as it is carried and
/// dropped. Every other cell has item 0.
struct cell {
  std::uint8_t object = empty;
  std::uint8_t colour = 0;
  std::uint8_t state = 0;
  std::uint8_t item = 0;
  friend bool operator==(const cell&, const cell&) = default;
};

/// Where an item is: a cell index of the world, or one of these.
inline constexpr std::int32_t carried = -1;
inline constexpr std::int32_t in_box = -2;
inline constexpr std::int32_t gone = -3; ///< a box that was opened: it is replaced by its contents

struct item {
  std::uint8_t object = key; ///< key, ball or box
  std::uint8_t colour = 0;
  std::uint8_t contents = 0; ///< a box's contents: an item slot, or 0 when empty
  std::int32_t position = 0; ///< a cell index, carried, in_box or gone
  friend bool operator==(const item&, const item&) = default;
};

enum class task_kind : std::uint8_t {
  goal,   ///< success is entering a goal cell (every family's own rule)
  pickup, ///< also: a pickup action that leaves the target item carried
  open,   ///< also: a toggle action after which the target door is open
};

/// What one step did, beside the observation.
struct step_outcome {
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  std::uint64_t events = 0; ///< bit e set: event e happened
  bool view_changed = true; ///< false: the agent's view (observe()) is what it was before the step
};

/// The observation's 147 numbers (Farama's obs["image"], C order of [x][y][channel]).
inline constexpr int view_size = 7;
inline constexpr int image_size = view_size * view_size * 3;
using image = std::array<std::uint8_t, image_size>;

/// A grid of `width` x `height` cells stored with a border of walls `pad` cells wide on every side,
/// so the view never needs a bounds check: Farama shows cells outside the grid as walls.
class world {
public:
  static constexpr int pad = view_size - 1;

  world() = default;
  /// An all-empty grid; the agent at (1, 1) facing east, nothing carried, no items.
  world(int width, int height);

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] int stride() const noexcept { return stride_; }
  [[nodiscard]] std::int32_t index(int x, int y) const noexcept { return (y + pad) * stride_ + x + pad; }
  [[nodiscard]] int x_of(std::int32_t index) const noexcept { return index % stride_ - pad; }
  [[nodiscard]] int y_of(std::int32_t index) const noexcept { return index / stride_ - pad; }
  [[nodiscard]] bool inside(int x, int y) const noexcept { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  [[nodiscard]] const cell& at(int x, int y) const noexcept { return cells_[static_cast<std::size_t>(index(x, y))]; }
  [[nodiscard]] const cell& at(std::int32_t index) const noexcept { return cells_[static_cast<std::size_t>(index)]; }
  void set(int x, int y, cell c) noexcept { cells_[static_cast<std::size_t>(index(x, y))] = c; }
  /// Puts a new item (key, ball or box) at (x, y) and returns its slot.
  std::uint8_t put_item(int x, int y, std::uint8_t object, std::uint8_t colour);
  /// Makes `contents` (an item slot not placed anywhere) the contents of box `box`.
  void put_in_box(std::uint8_t box, std::uint8_t contents);
  /// A new item held nowhere yet (for a box's contents or what the agent carries).
  std::uint8_t new_item(std::uint8_t object, std::uint8_t colour);
  [[nodiscard]] const std::vector<item>& items() const noexcept { return items_; }

  // The agent.
  [[nodiscard]] std::int32_t agent() const noexcept { return agent_; }
  [[nodiscard]] int agent_x() const noexcept { return x_of(agent_); }
  [[nodiscard]] int agent_y() const noexcept { return y_of(agent_); }
  [[nodiscard]] int direction() const noexcept { return direction_; }
  [[nodiscard]] std::int32_t front() const noexcept { return agent_ + delta_[static_cast<std::size_t>(direction_)]; }
  void place_agent(int x, int y, int direction) noexcept;
  [[nodiscard]] std::uint8_t carrying() const noexcept { return carrying_; }
  /// Gives the agent item `slot` (held nowhere else) to carry.
  void carry(std::uint8_t slot);

  // The episode.
  [[nodiscard]] std::int64_t step_count() const noexcept { return step_count_; }
  [[nodiscard]] std::int64_t max_steps() const noexcept { return max_steps_; }
  void set_max_steps(std::int64_t max_steps) noexcept { max_steps_ = max_steps; }
  [[nodiscard]] task_kind task() const noexcept { return task_; }
  /// The task's target: an item slot (pickup) or a door's cell index (open).
  [[nodiscard]] std::int32_t task_target() const noexcept { return task_target_; }
  void set_task(task_kind kind, std::int32_t target) noexcept;
  [[nodiscard]] bool see_through_walls() const noexcept { return see_through_walls_; }
  void set_see_through_walls(bool see) noexcept { see_through_walls_ = see; }

  /// Applies one action as Farama's MiniGridEnv.step and the family's task rule do.
  step_outcome step(int action) noexcept;
  /// The agent's view now, encoded as Farama's gen_obs()["image"], as bytes or straight into the
  /// features' doubles (instantiated for std::uint8_t and double).
  template <class Value> void observe(std::span<Value, image_size> out) const noexcept;
  void observe(image& out) const noexcept { observe(std::span<std::uint8_t, image_size>(out)); }

  friend bool operator==(const world&, const world&) = default;

private:
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  std::vector<cell> cells_;
  std::vector<item> items_{item{}}; // slot 0 is no item
  std::array<std::int32_t, 4> delta_{};
  /// Per direction, the cell-index offset from the agent of each view cell (i, j) at 7i + j.
  std::array<std::array<std::int32_t, view_size * view_size>, 4> view_offsets_{};
  std::int32_t agent_ = 0;
  int direction_ = 0;
  std::uint8_t carrying_ = 0;
  std::int64_t step_count_ = 0;
  std::int64_t max_steps_ = 100;
  task_kind task_ = task_kind::goal;
  std::int32_t task_target_ = 0;
  bool see_through_walls_ = false;
};

} // namespace imrl::minigrid
