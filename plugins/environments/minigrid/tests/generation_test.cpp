// Every MiniGrid family's generator against Farama's: a seed decides the layout, each layout has
// the structure that the family's _gen_grid builds, and each can be solved within its step limit by
// a plan that world::step carries out.
//
// Seeds 0..999 of every family, structure and solvability alike; IMRL_MINIGRID_LAYOUTS=n checks
// seeds 0..n-1 instead.

#include "families.hpp"
#include "solver.hpp"
#include "world.hpp"

#include <imrl/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace imrl::minigrid {
namespace {

// ---- What Farama's registrations and generators say ----

enum class shape {
  empty_room,
  four_rooms,
  door_key,
  multi_room,
  key_corridor,
  unlock,
  obstructed_maze,
  crossing,
  lava_gap
};

enum variant : unsigned {
  plain = 0,
  random_start = 1,     ///< Empty-Random: the agent anywhere
  lava_rivers = 2,      ///< LavaCrossing (SimpleCrossing's rivers are walls)
  target_box = 4,       ///< UnlockPickup and BlockedUnlockPickup: the task is to pick up a box
  ball_before_door = 8, ///< BlockedUnlockPickup
  keys_in_boxes = 16,   ///< ObstructedMaze's 'h'
  blocked_doors = 32,   ///< ObstructedMaze's 'b'
  hidden_and_blocked = keys_in_boxes | blocked_doors,
};

struct expected {
  std::string_view name;
  shape kind;
  int width;
  int height;
  std::int64_t max_steps;
  bool see_through_walls;
  /// Empty, DoorKey, Crossing, LavaGap: the grid's side; MultiRoom: the largest room side;
  /// KeyCorridor, Unlock and ObstructedMaze: the rooms' side, walls included.
  int size;
  /// MultiRoom: rooms; KeyCorridor: rows of rooms; Crossing: rivers; ObstructedMaze: locked doors.
  int count;
  unsigned variants;
};

/// Layouts of every family checked when IMRL_MINIGRID_LAYOUTS is not set.
constexpr int default_layouts = 1000;

// The step limits as Farama's constructors compute them (docs/minigrid.md lists the public ones).
constexpr expected farama[] = {
    // name, shape, width, height, max_steps, see_through_walls, size, count, variants, solved in CI
    {"Empty-5x5", shape::empty_room, 5, 5, 4 * 5 * 5, true, 5, 0, plain},
    {"Empty-6x6", shape::empty_room, 6, 6, 4 * 6 * 6, true, 6, 0, plain},
    {"Empty-8x8", shape::empty_room, 8, 8, 4 * 8 * 8, true, 8, 0, plain},
    {"Empty-16x16", shape::empty_room, 16, 16, 4 * 16 * 16, true, 16, 0, plain},
    {"Empty-Random-5x5", shape::empty_room, 5, 5, 4 * 5 * 5, true, 5, 0, random_start},
    {"Empty-Random-6x6", shape::empty_room, 6, 6, 4 * 6 * 6, true, 6, 0, random_start},
    {"FourRooms", shape::four_rooms, 19, 19, 100, false, 19, 0, plain},
    {"DoorKey-5x5", shape::door_key, 5, 5, 10 * 5 * 5, false, 5, 0, plain},
    {"DoorKey-6x6", shape::door_key, 6, 6, 10 * 6 * 6, false, 6, 0, plain},
    {"DoorKey-8x8", shape::door_key, 8, 8, 10 * 8 * 8, false, 8, 0, plain},
    {"DoorKey-16x16", shape::door_key, 16, 16, 10 * 16 * 16, false, 16, 0, plain},
    // max_steps is 20 times the most rooms. N4-S5-v0 registers six rooms, as Farama notes.
    {"MultiRoom-N2-S4", shape::multi_room, 25, 25, 20 * 2, false, 4, 2, plain},
    {"MultiRoom-N4-S5", shape::multi_room, 25, 25, 20 * 6, false, 5, 6, plain},
    {"MultiRoom-N6", shape::multi_room, 25, 25, 20 * 6, false, 10, 6, plain},
    // The grid is (S-1)*3+1 wide and (S-1)*R+1 high; max_steps is 30*S^2.
    {"KeyCorridorS3R1", shape::key_corridor, 7, 3, 30 * 3 * 3, false, 3, 1, plain},
    {"KeyCorridorS3R2", shape::key_corridor, 7, 5, 30 * 3 * 3, false, 3, 2, plain},
    {"KeyCorridorS3R3", shape::key_corridor, 7, 7, 30 * 3 * 3, false, 3, 3, plain},
    {"KeyCorridorS4R3", shape::key_corridor, 10, 10, 30 * 4 * 4, false, 4, 3, plain},
    {"KeyCorridorS5R3", shape::key_corridor, 13, 13, 30 * 5 * 5, false, 5, 3, plain},
    {"KeyCorridorS6R3", shape::key_corridor, 16, 16, 30 * 6 * 6, false, 6, 3, plain},
    // Two rooms of side 6; max_steps 8*6^2, BlockedUnlockPickup's 16*6^2.
    {"Unlock", shape::unlock, 11, 6, 8 * 6 * 6, false, 6, 1, plain},
    {"UnlockPickup", shape::unlock, 11, 6, 8 * 6 * 6, false, 6, 1, target_box},
    {"BlockedUnlockPickup", shape::unlock, 11, 6, 16 * 6 * 6, false, 6, 1, target_box | ball_before_door},
    // max_steps is 4 * rooms visited * 6^2: 2 rooms for 1D, 4 for 2D, 25 for Full.
    {"ObstructedMaze-1Dl", shape::obstructed_maze, 11, 6, 4 * 2 * 36, false, 6, 1, plain},
    {"ObstructedMaze-1Dlh", shape::obstructed_maze, 11, 6, 4 * 2 * 36, false, 6, 1, keys_in_boxes},
    {"ObstructedMaze-1Dlhb", shape::obstructed_maze, 11, 6, 4 * 2 * 36, false, 6, 1, hidden_and_blocked},
    {"ObstructedMaze-2Dl", shape::obstructed_maze, 16, 16, 4 * 4 * 36, false, 6, 2, plain},
    {"ObstructedMaze-2Dlh", shape::obstructed_maze, 16, 16, 4 * 4 * 36, false, 6, 2, keys_in_boxes},
    // Their searches take the longest: 4 to 5 ms a layout in a Release build, ten times the others'.
    {"ObstructedMaze-2Dlhb", shape::obstructed_maze, 16, 16, 4 * 4 * 36, false, 6, 2, hidden_and_blocked},
    {"ObstructedMaze-Full", shape::obstructed_maze, 16, 16, 4 * 25 * 36, false, 6, 8, hidden_and_blocked},
    // max_steps is 4*S^2.
    {"LavaCrossingS9N1", shape::crossing, 9, 9, 4 * 9 * 9, false, 9, 1, lava_rivers},
    {"LavaCrossingS9N2", shape::crossing, 9, 9, 4 * 9 * 9, false, 9, 2, lava_rivers},
    {"LavaCrossingS9N3", shape::crossing, 9, 9, 4 * 9 * 9, false, 9, 3, lava_rivers},
    {"LavaCrossingS11N5", shape::crossing, 11, 11, 4 * 11 * 11, false, 11, 5, lava_rivers},
    {"SimpleCrossingS9N1", shape::crossing, 9, 9, 4 * 9 * 9, false, 9, 1, plain},
    {"SimpleCrossingS9N2", shape::crossing, 9, 9, 4 * 9 * 9, false, 9, 2, plain},
    {"SimpleCrossingS9N3", shape::crossing, 9, 9, 4 * 9 * 9, false, 9, 3, plain},
    {"SimpleCrossingS11N5", shape::crossing, 11, 11, 4 * 11 * 11, false, 11, 5, plain},
    {"LavaGapS5", shape::lava_gap, 5, 5, 4 * 5 * 5, false, 5, 0, plain},
    {"LavaGapS6", shape::lava_gap, 6, 6, 4 * 6 * 6, false, 6, 0, plain},
    {"LavaGapS7", shape::lava_gap, 7, 7, 4 * 7 * 7, false, 7, 0, plain},
};

const expected* find_expected(std::string_view name) {
  for (const expected& e : farama)
    if (e.name == name) return &e;
  return nullptr;
}

/// Only the fixed Empty rooms ignore the seed.
bool seed_matters(const expected& e) { return e.kind != shape::empty_room || (e.variants & random_start) != 0; }

task_kind task_of(const expected& e) {
  switch (e.kind) {
  case shape::key_corridor:
  case shape::obstructed_maze:
    return task_kind::pickup;
  case shape::unlock:
    return (e.variants & target_box) != 0 ? task_kind::pickup : task_kind::open;
  default:
    return task_kind::goal;
  }
}

// ---- Layouts and how many to check ----

world layout(const family& f, std::uint64_t seed) {
  rng random(seed);
  return generate(f, random);
}

/// IMRL_MINIGRID_LAYOUTS, when set: how many seeds (from 0) every family is checked on.
std::optional<int> layouts_from_environment() {
  const char* text = std::getenv("IMRL_MINIGRID_LAYOUTS");
  if (text == nullptr || *text == '\0') return std::nullopt;
  char* end = nullptr;
  const long n = std::strtol(text, &end, 10);
  if (*end != '\0' || n < 1 || n > 1'000'000)
    throw std::invalid_argument(std::string("IMRL_MINIGRID_LAYOUTS must be a count of layouts, not '") + text + "'");
  return static_cast<int>(n);
}

// ---- Reading a world ----

struct point {
  int x = 0;
  int y = 0;
  friend bool operator==(point, point) = default;
};

std::string describe(point p) {
  std::string text = "(";
  text.append(std::to_string(p.x)).append(",").append(std::to_string(p.y)).append(")");
  return text;
}

std::string describe(const cell& c) {
  constexpr std::array<const char*, object_count> objects{"unseen", "empty", "wall", "floor", "door", "key",
                                                          "ball",   "box",   "goal", "lava",  "agent"};
  constexpr std::array<const char*, colour_count> colours{"red", "green", "blue", "purple", "yellow", "grey"};
  std::string text = c.object < object_count ? objects[c.object] : "object " + std::to_string(c.object);
  if (c.object == door || c.object == key || c.object == ball || c.object == box)
    text = std::string(c.colour < colour_count ? colours[c.colour] : "?") + " " + text;
  if (c.object == door) text += c.state == door_open ? " (open)" : c.state == door_closed ? " (closed)" : " (locked)";
  return text;
}

point at_index(const world& w, std::int32_t index) { return {w.x_of(index), w.y_of(index)}; }
point agent_of(const world& w) { return {w.agent_x(), w.agent_y()}; }

/// The cells of the grid that hold `object`, row by row.
std::vector<point> cells_of(const world& w, std::uint8_t object) {
  std::vector<point> found;
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x)
      if (w.at(x, y).object == object) found.push_back({x, y});
  return found;
}

/// The items lying on the grid (not carried, not in a box), with their slots.
struct lying {
  std::uint8_t slot;
  item what;
  point where;
};
std::vector<lying> items_on_grid(const world& w) {
  std::vector<lying> found;
  for (std::size_t slot = 1; slot < w.items().size(); ++slot) {
    const item& it = w.items()[slot];
    if (it.position >= 0) found.push_back({static_cast<std::uint8_t>(slot), it, at_index(w, it.position)});
  }
  return found;
}

std::vector<lying> items_of(const world& w, std::uint8_t object) {
  std::vector<lying> found;
  for (const lying& l : items_on_grid(w))
    if (l.what.object == object) found.push_back(l);
  return found;
}

int manhattan(point a, point b) { return std::abs(a.x - b.x) + std::abs(a.y - b.y); }

/// Where an agent may stand: cells that forward enters without ending the episode, and the goal.
bool can_stand_on(const cell& c) {
  return c.object == empty || c.object == goal || c.object == floor || (c.object == door && c.state == door_open);
}

/// The cell in front of the agent, as RoomGrid.place_agent checks it.
const cell& ahead_of_agent(const world& w) { return w.at(w.front()); }

// ---- Structure: what every family shares ----

void expect_common_structure(const world& w, const expected& e) {
  EXPECT_EQ(w.width(), e.width);
  EXPECT_EQ(w.height(), e.height);
  EXPECT_EQ(w.max_steps(), e.max_steps);
  EXPECT_EQ(w.see_through_walls(), e.see_through_walls);
  EXPECT_EQ(w.step_count(), 0);
  EXPECT_EQ(w.task(), task_of(e));
  EXPECT_EQ(w.carrying(), 0) << "the agent starts with nothing";
  EXPECT_TRUE(w.inside(w.agent_x(), w.agent_y())) << describe(agent_of(w));
  EXPECT_TRUE(w.direction() >= 0 && w.direction() < 4) << w.direction();
  EXPECT_TRUE(can_stand_on(w.at(w.agent())))
      << "the agent starts on a " << describe(w.at(w.agent())) << " at " << describe(agent_of(w));
  // MultiRoom's grid has no outer wall: its rooms have their own.
  if (e.kind != shape::multi_room) {
    std::vector<point> broken;
    for (int y = 0; y < w.height(); ++y)
      for (int x = 0; x < w.width(); ++x)
        if ((x == 0 || y == 0 || x == w.width() - 1 || y == w.height() - 1) &&
            !(w.at(x, y).object == wall && w.at(x, y).colour == grey))
          broken.push_back({x, y});
    EXPECT_TRUE(broken.empty()) << "the outer wall has a " << describe(w.at(broken[0].x, broken[0].y)) << " at "
                                << describe(broken[0]) << " (and " << broken.size() - 1 << " more cells)";
  }
  // The item table and the cells agree: a generator that set a cell over an item would leave the
  // item's slot pointing at a cell that no longer holds it.
  std::vector<int> boxes_holding(w.items().size(), 0);
  for (std::size_t slot = 1; slot < w.items().size(); ++slot) {
    const item& it = w.items()[slot];
    EXPECT_TRUE(it.object == key || it.object == ball || it.object == box) << "item " << slot;
    if (it.contents != 0) {
      EXPECT_EQ(it.object, box) << "item " << slot << " has contents";
      ++boxes_holding[it.contents];
    }
    if (it.position >= 0) {
      const cell& c = w.at(it.position);
      EXPECT_TRUE(c.item == static_cast<std::uint8_t>(slot) && c.object == it.object && c.colour == it.colour)
          << "item " << slot << " should lie at " << describe(at_index(w, it.position)) << ", which holds a "
          << describe(c);
    } else {
      EXPECT_EQ(it.position, in_box) << "item " << slot << " is carried or gone at the start";
    }
  }
  for (std::size_t slot = 1; slot < w.items().size(); ++slot)
    if (w.items()[slot].position == in_box) {
      EXPECT_EQ(boxes_holding[slot], 1) << "item " << slot << " is in a box, but " << boxes_holding[slot]
                                        << " boxes hold it";
    }
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x) {
      const cell& c = w.at(x, y);
      const bool holds_item = c.object == key || c.object == ball || c.object == box;
      EXPECT_EQ(holds_item, c.item != 0) << describe(c) << " at " << describe(point{x, y}) << " has item "
                                         << int{c.item};
      if (c.item != 0 && static_cast<std::size_t>(c.item) < w.items().size()) {
        EXPECT_EQ(w.items()[c.item].position, w.index(x, y)) << "the item at " << describe(point{x, y});
      }
    }
}

/// Cells of the interior other than those listed, which must be empty.
void expect_rest_empty(const world& w, const std::vector<point>& allowed) {
  std::vector<point> taken;
  for (int y = 1; y + 1 < w.height(); ++y)
    for (int x = 1; x + 1 < w.width(); ++x)
      if (w.at(x, y).object != empty && std::find(allowed.begin(), allowed.end(), point{x, y}) == allowed.end())
        taken.push_back({x, y});
  EXPECT_TRUE(taken.empty()) << "a " << describe(w.at(taken[0].x, taken[0].y)) << " at " << describe(taken[0])
                             << " where the cell should be empty (and " << taken.size() - 1 << " more cells)";
}

void expect_one_goal_at(const world& w, point where) {
  const std::vector<point> goals = cells_of(w, goal);
  ASSERT_EQ(goals.size(), 1U);
  EXPECT_EQ(goals[0], where) << "the goal is at " << describe(goals[0]);
  EXPECT_EQ(w.at(where.x, where.y).colour, green);
}

// ---- Structure: each family's own ----

void expect_empty_room(const world& w, const expected& e) {
  const point corner{e.size - 2, e.size - 2};
  expect_one_goal_at(w, corner);
  expect_rest_empty(w, {corner});
  EXPECT_TRUE(w.items().size() == 1) << "no keys, balls or boxes";
  if ((e.variants & random_start) != 0) {
    EXPECT_EQ(w.at(w.agent()).object, empty) << "the agent is placed on a free cell";
  } else {
    EXPECT_EQ(agent_of(w), (point{1, 1}));
    EXPECT_EQ(w.direction(), 0);
  }
}

void expect_four_rooms(const world& w) {
  // The wall column x = 9 and the wall row y = 9, each half with one gap; (9, 9) is wall.
  const auto gaps = [&w](point from, point step) {
    int n = 0;
    for (int k = 0; k < 8; ++k)
      n += w.at(from.x + k * step.x, from.y + k * step.y).object != wall ? 1 : 0;
    return n;
  };
  EXPECT_EQ(gaps({9, 1}, {0, 1}), 1) << "the north half of x = 9";
  EXPECT_EQ(gaps({9, 10}, {0, 1}), 1) << "the south half of x = 9";
  EXPECT_EQ(gaps({1, 9}, {1, 0}), 1) << "the west half of y = 9";
  EXPECT_EQ(gaps({10, 9}, {1, 0}), 1) << "the east half of y = 9";
  EXPECT_EQ(w.at(9, 9).object, wall);
  const std::vector<point> goals = cells_of(w, goal);
  ASSERT_EQ(goals.size(), 1U);
  EXPECT_NE(goals[0], agent_of(w)) << "the goal is placed off the agent";
  std::vector<point> allowed{goals[0]};
  for (int k = 1; k < 18; ++k) {
    allowed.push_back({9, k});
    allowed.push_back({k, 9});
  }
  expect_rest_empty(w, allowed);
  EXPECT_EQ(w.items().size(), 1U);
}

void expect_door_key(const world& w, const expected& e) {
  const int n = e.size;
  const point corner{n - 2, n - 2};
  expect_one_goal_at(w, corner);
  std::vector<int> wall_columns;
  for (int x = 1; x + 1 < n; ++x)
    for (int y = 1; y + 1 < n; ++y)
      if (w.at(x, y).object == wall || w.at(x, y).object == door) {
        wall_columns.push_back(x);
        break;
      }
  ASSERT_EQ(wall_columns.size(), 1U) << "one wall column splits the room";
  const int split = wall_columns[0];
  EXPECT_TRUE(split >= 2 && split <= n - 3) << "the wall is at x = " << split;
  const std::vector<point> doors = cells_of(w, door);
  ASSERT_EQ(doors.size(), 1U);
  EXPECT_EQ(doors[0].x, split);
  EXPECT_TRUE(doors[0].y >= 1 && doors[0].y <= n - 3) << "the door is at " << describe(doors[0]);
  EXPECT_EQ(w.at(doors[0].x, doors[0].y).colour, yellow);
  EXPECT_EQ(w.at(doors[0].x, doors[0].y).state, door_locked);
  for (int y = 1; y + 1 < n; ++y)
    if (y != doors[0].y) {
      EXPECT_EQ(w.at(split, y).object, wall) << describe(point{split, y});
    }
  const std::vector<lying> items = items_on_grid(w);
  ASSERT_EQ(items.size(), 1U);
  EXPECT_EQ(items[0].what.object, key);
  EXPECT_EQ(items[0].what.colour, yellow);
  EXPECT_LT(items[0].where.x, split) << "the key is at " << describe(items[0].where);
  EXPECT_LT(w.agent_x(), split) << "the agent is at " << describe(agent_of(w));
  std::vector<point> allowed{corner, items[0].where};
  for (int y = 1; y + 1 < n; ++y)
    allowed.push_back({split, y});
  expect_rest_empty(w, allowed);
}

/// MultiRoom: from the agent's room, each room's exit door leads into the next, N rooms in all.
void expect_multi_room(const world& w, const expected& e) {
  const std::vector<point> doors = cells_of(w, door);
  EXPECT_EQ(doors.size(), static_cast<std::size_t>(e.count - 1)) << "one door into each room after the first";
  for (const point d : doors)
    EXPECT_EQ(w.at(d.x, d.y).state, door_closed) << describe(d);
  EXPECT_EQ(cells_of(w, goal).size(), 1U);
  EXPECT_EQ(w.items().size(), 1U);

  std::vector<bool> visited(static_cast<std::size_t>(w.width() * w.height()), false);
  const auto seen = [&](point p) { return visited[static_cast<std::size_t>(p.y * w.width() + p.x)]; };
  point start = agent_of(w);
  std::optional<point> entry;
  std::optional<std::uint8_t> entry_colour;
  for (int room = 0; room < e.count; ++room) {
    SCOPED_TRACE("room " + std::to_string(room + 1));
    // The room's interior: what is reachable from `start` without crossing a wall or a door.
    std::vector<point> inside{start};
    visited[static_cast<std::size_t>(start.y * w.width() + start.x)] = true;
    for (std::size_t i = 0; i < inside.size(); ++i)
      for (const auto [dx, dy] : direction_vectors) {
        const point q{inside[i].x + dx, inside[i].y + dy};
        ASSERT_TRUE(w.inside(q.x, q.y)) << "the room is open to the edge at " << describe(q);
        if (seen(q) || w.at(q.x, q.y).object == wall || w.at(q.x, q.y).object == door) continue;
        visited[static_cast<std::size_t>(q.y * w.width() + q.x)] = true;
        inside.push_back(q);
      }
    point low = start;
    point high = start;
    for (const point p : inside) {
      low = {std::min(low.x, p.x), std::min(low.y, p.y)};
      high = {std::max(high.x, p.x), std::max(high.y, p.y)};
    }
    const int width = high.x - low.x + 3; // walls included
    const int height = high.y - low.y + 3;
    ASSERT_EQ(inside.size(), static_cast<std::size_t>((width - 2) * (height - 2))) << "the room is not a rectangle";
    EXPECT_TRUE(width >= 4 && width <= e.size && height >= 4 && height <= e.size)
        << "a room of " << width << "x" << height << " at " << describe(point{low.x - 1, low.y - 1});
    // Its walls, and the doors in them other than the one it was entered by.
    std::vector<point> exits;
    for (int y = low.y - 1; y <= high.y + 1; ++y)
      for (int x = low.x - 1; x <= high.x + 1; ++x) {
        if (x >= low.x && x <= high.x && y >= low.y && y <= high.y) continue;
        const cell& c = w.at(x, y);
        const bool corner = (x == low.x - 1 || x == high.x + 1) && (y == low.y - 1 || y == high.y + 1);
        if (c.object == door) {
          EXPECT_FALSE(corner) << "a door in a corner at " << describe(point{x, y});
          if (!entry || *entry != point{x, y}) exits.push_back({x, y});
        } else {
          EXPECT_EQ(c.object, wall) << "a " << describe(c) << " in the room's wall at " << describe(point{x, y});
        }
      }
    if (room + 1 == e.count) {
      EXPECT_TRUE(exits.empty()) << "the last room has " << exits.size() << " more doors";
      const point g = cells_of(w, goal).at(0);
      EXPECT_TRUE(g.x >= low.x && g.x <= high.x && g.y >= low.y && g.y <= high.y) << "the goal is not in the last room";
      return;
    }
    ASSERT_EQ(exits.size(), 1U) << "a room before the last has one door onward";
    const point d = exits[0];
    const std::uint8_t colour = w.at(d.x, d.y).colour;
    if (entry_colour) {
      EXPECT_NE(colour, *entry_colour) << "the door at " << describe(d) << " has its predecessor's colour";
    }
    entry = d;
    entry_colour = colour;
    start = d.x == low.x - 1    ? point{d.x - 1, d.y}
            : d.x == high.x + 1 ? point{d.x + 1, d.y}
            : d.y == low.y - 1  ? point{d.x, d.y - 1}
                                : point{d.x, d.y + 1};
    ASSERT_TRUE(w.inside(start.x, start.y) && !seen(start) && w.at(start.x, start.y).object != wall)
        << "the door at " << describe(d) << " leads nowhere new";
  }
}

/// RoomGrid's rooms: side `size` walls included, neighbours sharing walls.
struct room_grid {
  int size;
  [[nodiscard]] bool on_wall_line(int v) const { return v % (size - 1) == 0; }
  [[nodiscard]] int room_of(int v) const { return v / (size - 1); }
  [[nodiscard]] bool in_room(point p, int i, int j) const {
    return !on_wall_line(p.x) && !on_wall_line(p.y) && room_of(p.x) == i && room_of(p.y) == j;
  }
  /// Within room (i, j)'s square, walls included: RoomGrid places there, so a cell of a removed
  /// wall may be drawn.
  [[nodiscard]] bool in_square(point p, int i, int j) const {
    return p.x >= i * (size - 1) && p.x <= (i + 1) * (size - 1) && p.y >= j * (size - 1) && p.y <= (j + 1) * (size - 1);
  }
};

/// RoomGrid places each object off the agent's provisional cell (the middle room's middle) and its
/// neighbours; blocking balls, which are set directly, lie far from it too.
void expect_objects_off_the_middle(const world& w, int room_size) {
  const int cols = (w.width() - 1) / (room_size - 1);
  const int rows = (w.height() - 1) / (room_size - 1);
  const point middle{(cols / 2) * (room_size - 1) + room_size / 2, (rows / 2) * (room_size - 1) + room_size / 2};
  for (const lying& l : items_on_grid(w))
    EXPECT_GE(manhattan(l.where, middle), 2) << "an item at " << describe(l.where) << " next to " << describe(middle);
}

/// The locked doors, and every other door (which must be closed).
std::vector<point> locked_doors(const world& w) {
  std::vector<point> locked;
  for (const point d : cells_of(w, door)) {
    if (w.at(d.x, d.y).state == door_locked) {
      locked.push_back(d);
    } else {
      EXPECT_EQ(w.at(d.x, d.y).state, door_closed) << "the door at " << describe(d);
    }
  }
  return locked;
}

void expect_key_corridor(const world& w, const expected& e) {
  const int s = e.size;
  const room_grid g{s};
  const int rows = e.count;
  // Walls on every room boundary, but for doors and the hallway of the middle column.
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x) {
      const cell& c = w.at(x, y);
      const bool boundary = g.on_wall_line(x) || g.on_wall_line(y);
      const bool hallway = g.on_wall_line(y) && y > 0 && y < w.height() - 1 && !g.on_wall_line(x) && g.room_of(x) == 1;
      if (hallway) {
        EXPECT_EQ(c.object, empty) << "the hallway is open at " << describe(point{x, y});
      } else if (boundary && c.object != door) {
        EXPECT_EQ(c.object, wall) << describe(c) << " at " << describe(point{x, y});
      } else if (!boundary) {
        EXPECT_TRUE(c.object != wall && c.object != door) << describe(c) << " at " << describe(point{x, y});
      }
      if (c.object == door) {
        EXPECT_FALSE(g.on_wall_line(x) && g.on_wall_line(y)) << "a door at a corner " << describe(point{x, y});
      }
    }
  const std::vector<point> locked = locked_doors(w);
  ASSERT_EQ(locked.size(), 1U);
  const point d = locked[0];
  EXPECT_EQ(d.x, 2 * (s - 1)) << "the locked door is on a right-column room's west wall, not at " << describe(d);
  const int row = g.room_of(d.y);
  const std::vector<lying> items = items_on_grid(w);
  ASSERT_EQ(items.size(), 2U) << "a key and the target";
  const std::vector<lying> keys = items_of(w, key);
  ASSERT_EQ(keys.size(), 1U);
  EXPECT_EQ(keys[0].what.colour, w.at(d.x, d.y).colour) << "the key fits the locked door";
  EXPECT_EQ(g.room_of(keys[0].where.x), 0) << "the key is in the left column, not at " << describe(keys[0].where);
  ASSERT_EQ(w.task(), task_kind::pickup);
  const item& target = w.items().at(static_cast<std::size_t>(w.task_target()));
  EXPECT_EQ(target.object, ball);
  ASSERT_GE(target.position, 0);
  EXPECT_TRUE(g.in_room(at_index(w, target.position), 2, row))
      << "the target at " << describe(at_index(w, target.position)) << " is behind the locked door";
  EXPECT_TRUE(g.in_square(agent_of(w), 1, rows / 2)) << "the agent is at " << describe(agent_of(w));
  // connect_all may put a door in front of the agent after it was placed.
  const std::uint8_t ahead = ahead_of_agent(w).object;
  EXPECT_TRUE(ahead == empty || ahead == wall || ahead == door) << describe(ahead_of_agent(w));
  expect_objects_off_the_middle(w, s);
}

void expect_unlock(const world& w, const expected& e) {
  const room_grid g{e.size};
  const std::vector<point> doors = cells_of(w, door);
  ASSERT_EQ(doors.size(), 1U);
  const point d = doors[0];
  EXPECT_EQ(d.x, 5);
  EXPECT_TRUE(d.y >= 1 && d.y <= 4) << describe(d);
  EXPECT_EQ(w.at(d.x, d.y).state, door_locked);
  for (int y = 1; y < 5; ++y)
    if (y != d.y) {
      EXPECT_EQ(w.at(5, y).object, wall);
    }
  const std::vector<lying> keys = items_of(w, key);
  ASSERT_EQ(keys.size(), 1U);
  EXPECT_EQ(keys[0].what.colour, w.at(d.x, d.y).colour);
  EXPECT_TRUE(g.in_room(keys[0].where, 0, 0)) << "the key is at " << describe(keys[0].where);
  std::vector<point> allowed{d, keys[0].where};
  for (int y = 1; y < 5; ++y)
    allowed.push_back({5, y});
  if ((e.variants & target_box) == 0) {
    EXPECT_EQ(w.task_target(), w.index(d.x, d.y)) << "the task is to open the door";
  } else {
    const item& target = w.items().at(static_cast<std::size_t>(w.task_target()));
    EXPECT_EQ(target.object, box);
    EXPECT_EQ(target.contents, 0) << "the target box is empty";
    ASSERT_GE(target.position, 0);
    EXPECT_TRUE(g.in_room(at_index(w, target.position), 1, 0)) << describe(at_index(w, target.position));
    allowed.push_back(at_index(w, target.position));
  }
  if ((e.variants & ball_before_door) != 0) {
    const cell& before = w.at(d.x - 1, d.y);
    EXPECT_EQ(before.object, ball) << "west of the door: " << describe(before);
    allowed.push_back({d.x - 1, d.y});
  }
  expect_rest_empty(w, allowed);
  EXPECT_TRUE(g.in_room(agent_of(w), 0, 0)) << describe(agent_of(w));
  EXPECT_TRUE(ahead_of_agent(w).object == empty || ahead_of_agent(w).object == wall) << describe(ahead_of_agent(w));
  expect_objects_off_the_middle(w, e.size);
}

void expect_obstructed_maze(const world& w, const expected& e) {
  const room_grid g{e.size};
  const bool one_door = e.count == 1; // 1D*: two rooms side by side
  const std::vector<point> locked = locked_doors(w);
  ASSERT_EQ(locked.size(), static_cast<std::size_t>(e.count));
  if (one_door) {
    EXPECT_EQ(cells_of(w, door).size(), 1U);
    EXPECT_EQ(locked[0].x, 5);
  } else {
    // The middle room's doors to the side rooms of each quarter are closed, not locked.
    EXPECT_EQ(cells_of(w, door).size(), static_cast<std::size_t>(e.count + e.count / 2));
  }
  // A side room is one of the middle room's four neighbours (room coordinates of odd sum).
  const auto in_side_room = [&g](point p) { return (g.room_of(p.x) + g.room_of(p.y)) % 2 == 1; };

  ASSERT_EQ(w.task(), task_kind::pickup);
  const item& target = w.items().at(static_cast<std::size_t>(w.task_target()));
  EXPECT_EQ(target.object, ball);
  EXPECT_EQ(target.colour, blue);
  ASSERT_GE(target.position, 0);
  const point t = at_index(w, target.position);
  if (one_door) {
    EXPECT_TRUE(g.in_room(t, 1, 0)) << "the target is at " << describe(t);
  } else if (e.count == 2) {
    EXPECT_TRUE(g.in_room(t, 2, 0)) << "the target is at " << describe(t);
  } else {
    EXPECT_TRUE(g.in_room(t, 0, 0) || g.in_room(t, 2, 0) || g.in_room(t, 0, 2) || g.in_room(t, 2, 2))
        << "the target at " << describe(t) << " is in a corner room";
  }

  // Green balls block the locked doors, right in front of them on the side of their keys.
  std::vector<point> blocking;
  for (const lying& l : items_of(w, ball)) {
    if (l.slot == w.task_target()) continue;
    EXPECT_EQ(l.what.colour, green) << "a ball at " << describe(l.where);
    blocking.push_back(l.where);
  }
  if ((e.variants & blocked_doors) == 0) {
    EXPECT_TRUE(blocking.empty()) << blocking.size() << " blocking balls";
  } else {
    EXPECT_EQ(blocking.size(), locked.size());
    for (const point d : locked) {
      const bool vertical_wall = g.on_wall_line(d.x);
      const point before = vertical_wall ? point{d.x - 1, d.y} : point{d.x, d.y - 1};
      const point after = vertical_wall ? point{d.x + 1, d.y} : point{d.x, d.y + 1};
      const point keys_side = one_door ? before : in_side_room(before) ? before : after;
      EXPECT_NE(std::find(blocking.begin(), blocking.end(), keys_side), blocking.end())
          << "no ball in front of the locked door at " << describe(d) << " (at " << describe(keys_side) << ")";
    }
  }

  // A key of each locked door's colour: in a grey box where the keys are hidden, else lying.
  std::vector<std::uint8_t> door_colours;
  for (const point d : locked)
    door_colours.push_back(w.at(d.x, d.y).colour);
  std::vector<std::uint8_t> key_colours;
  const std::vector<lying> keys = items_of(w, key);
  const std::vector<lying> boxes = items_of(w, box);
  std::vector<lying> holders = keys;
  if ((e.variants & keys_in_boxes) != 0) {
    EXPECT_TRUE(keys.empty()) << keys.size() << " keys lie in the open";
    for (const lying& b : boxes) {
      EXPECT_EQ(b.what.colour, grey) << "the box at " << describe(b.where);
      ASSERT_NE(b.what.contents, 0) << "the box at " << describe(b.where) << " is empty";
      const item& inside = w.items()[b.what.contents];
      EXPECT_EQ(inside.object, key) << "the box at " << describe(b.where);
      key_colours.push_back(inside.colour);
    }
    holders = boxes;
  } else {
    EXPECT_TRUE(boxes.empty()) << boxes.size() << " boxes";
    for (const lying& k : keys)
      key_colours.push_back(k.what.colour);
  }
  std::sort(door_colours.begin(), door_colours.end());
  std::sort(key_colours.begin(), key_colours.end());
  EXPECT_EQ(key_colours, door_colours) << "one key for each locked door";
  for (const lying& h : holders) {
    if (one_door) {
      EXPECT_TRUE(g.in_room(h.where, 0, 0)) << "a key at " << describe(h.where);
    } else {
      EXPECT_TRUE(in_side_room(h.where) && !g.on_wall_line(h.where.x) && !g.on_wall_line(h.where.y))
          << "a key at " << describe(h.where);
    }
  }

  const point agent = agent_of(w);
  if (one_door) {
    EXPECT_TRUE(g.in_room(agent, 0, 0)) << describe(agent);
  } else if (e.count == 2) {
    EXPECT_TRUE(g.in_room(agent, 2, 1)) << describe(agent);
  } else {
    EXPECT_TRUE(g.in_room(agent, 1, 1)) << describe(agent);
  }
  EXPECT_TRUE(ahead_of_agent(w).object == empty || ahead_of_agent(w).object == wall) << describe(ahead_of_agent(w));
  expect_objects_off_the_middle(w, e.size);
}

void expect_crossing(const world& w, const expected& e) {
  const int s = e.size;
  const std::uint8_t obstacle = (e.variants & lava_rivers) != 0 ? lava : wall;
  EXPECT_EQ(agent_of(w), (point{1, 1}));
  EXPECT_EQ(w.direction(), 0);
  const point corner{s - 2, s - 2};
  expect_one_goal_at(w, corner);
  // A river fills a candidate column x = 2, 4, .., s-3 (or such a row) but for one opening.
  std::vector<point> allowed{corner};
  const auto is_river = [&](bool column, int at) {
    std::vector<point> obstacles;
    int openings = 0;
    for (int k = 1; k + 1 < s; ++k) {
      const point p = column ? point{at, k} : point{k, at};
      if (w.at(p.x, p.y).object == obstacle)
        obstacles.push_back(p);
      else
        ++openings;
    }
    if (openings > 1) return false; // not a river: at most it crosses some
    EXPECT_EQ(openings, 1) << (column ? "the column river x = " : "the row river y = ") << at << " is closed";
    allowed.insert(allowed.end(), obstacles.begin(), obstacles.end());
    return true;
  };
  int rivers = 0;
  for (int at = 2; at < s - 2; at += 2)
    rivers += (is_river(true, at) ? 1 : 0) + (is_river(false, at) ? 1 : 0);
  EXPECT_EQ(rivers, e.count);
  // The rest is empty: no obstacle lies off the rivers, and each opening is free floor.
  expect_rest_empty(w, allowed);
}

void expect_lava_gap(const world& w, const expected& e) {
  const int s = e.size;
  EXPECT_EQ(agent_of(w), (point{1, 1}));
  EXPECT_EQ(w.direction(), 0);
  const point corner{s - 2, s - 2};
  expect_one_goal_at(w, corner);
  const std::vector<point> lava_cells = cells_of(w, lava);
  ASSERT_EQ(lava_cells.size(), static_cast<std::size_t>(s - 3)) << "a column of lava with one gap";
  const int x = lava_cells[0].x;
  EXPECT_TRUE(x >= 2 && x <= s - 3) << "the lava is at x = " << x;
  for (const point p : lava_cells)
    EXPECT_EQ(p.x, x) << "lava off the column at " << describe(p);
  std::vector<point> allowed{corner};
  for (int y = 1; y + 1 < s; ++y)
    allowed.push_back({x, y});
  expect_rest_empty(w, allowed); // so the gap is empty
}

void expect_family_structure(const world& w, const expected& e) {
  expect_common_structure(w, e);
  switch (e.kind) {
  case shape::empty_room:
    expect_empty_room(w, e);
    break;
  case shape::four_rooms:
    expect_four_rooms(w);
    break;
  case shape::door_key:
    expect_door_key(w, e);
    break;
  case shape::multi_room:
    expect_multi_room(w, e);
    break;
  case shape::key_corridor:
    expect_key_corridor(w, e);
    break;
  case shape::unlock:
    expect_unlock(w, e);
    break;
  case shape::obstructed_maze:
    expect_obstructed_maze(w, e);
    break;
  case shape::crossing:
    expect_crossing(w, e);
    break;
  case shape::lava_gap:
    expect_lava_gap(w, e);
    break;
  }
}

// ---- Plans ----

/// Expanded states per search pass before the solver gives up. Most layouts need under a hundred;
/// the hardest of seeds 0..999, ObstructedMaze-Full's seed 807, needs 32,353.
constexpr std::size_t state_budget = 100'000;

/// Why `plan` is not a real plan from `start` (empty when it is): with world::step it must succeed
/// on its last step, with a positive reward, and end no episode before.
std::string plan_fault(const world& start, const std::vector<int>& plan) {
  world w = start;
  for (std::size_t t = 0; t < plan.size(); ++t) {
    const step_outcome out = w.step(plan[t]);
    const bool last = t + 1 == plan.size();
    if (last && out.terminated && out.reward > 0) return {};
    if (last || out.terminated || out.truncated)
      return "the plan of " + std::to_string(plan.size()) + " steps ends at step " + std::to_string(t + 1) +
             " with reward " + std::to_string(out.reward) + (out.terminated ? ", terminated" : "") +
             (out.truncated ? ", truncated" : "");
  }
  return "the plan is empty";
}

/// A world's full state but its step count: every cell (items included), the agent's pose and what
/// it carries.
std::string state_of(const world& w) {
  std::string key;
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x) {
      const cell& c = w.at(x, y);
      key += {static_cast<char>(c.object), static_cast<char>(c.colour), static_cast<char>(c.state),
              static_cast<char>(c.item)};
    }
  key += {static_cast<char>(w.agent_x()), static_cast<char>(w.agent_y()), static_cast<char>(w.direction()),
          static_cast<char>(w.carrying())};
  return key;
}

/// The length of a shortest plan, by breadth-first search over every action but done, stepped
/// with world::step: exact, and affordable on small worlds. 0 when no plan fits the step limit.
std::size_t shortest_plan_length(const world& start) {
  std::vector<world> frontier{start};
  std::unordered_set<std::string> seen{state_of(start)};
  for (std::size_t length = 1; !frontier.empty() && static_cast<std::int64_t>(length) <= start.max_steps(); ++length) {
    std::vector<world> next;
    for (const world& w : frontier)
      for (int a = 0; a < action_count; ++a) {
        if (a == done) continue;
        world after = w;
        const step_outcome out = after.step(a);
        if (out.terminated && out.reward > 0) return length;
        if (out.terminated) continue;
        if (seen.insert(state_of(after)).second) next.push_back(std::move(after));
      }
    frontier = std::move(next);
  }
  return 0;
}

// ---- The tests ----

TEST(GenerationFamilies, EveryFamilyFaramaRegistersIsListedOnce) {
  std::vector<std::string_view> listed;
  for (const family& f : families())
    listed.push_back(f.name);
  std::vector<std::string_view> wanted;
  for (const expected& e : farama)
    wanted.push_back(e.name);
  std::sort(listed.begin(), listed.end());
  std::sort(wanted.begin(), wanted.end());
  EXPECT_EQ(listed, wanted);
}

TEST(GenerationSolver, FindsNoPlanToAWalledInGoal) {
  world w(7, 7);
  for (int k = 0; k < 7; ++k) {
    for (const point p : {point{k, 0}, point{k, 6}, point{0, k}, point{6, k}, point{3, k}})
      w.set(p.x, p.y, cell{wall, grey, 0, 0});
  }
  w.set(5, 5, cell{goal, green, 0, 0});
  const testing::plan_search found = testing::find_plan(w, state_budget);
  EXPECT_TRUE(found.actions.empty());
  EXPECT_TRUE(found.exhausted) << "a goal out of reach is proved out of reach";
}

// The solvability test trusts the solver's "no plan": its complete pass must be exact. So on small
// layouts, with the step limit set to the true shortest plan, it finds a plan, and with one step
// less it reports none.
TEST(GenerationSolver, AgreesWithBreadthFirstSearchOnTheShortestPlan) {
  for (const std::string_view name : {"DoorKey-5x5", "Unlock", "KeyCorridorS3R1", "MultiRoom-N2-S4",
                                      "ObstructedMaze-1Dl", "BlockedUnlockPickup", "ObstructedMaze-1Dlhb"}) {
    const family* f = find_family(name);
    ASSERT_NE(f, nullptr) << name;
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      world start = layout(*f, seed);
      const std::size_t shortest = shortest_plan_length(start);
      ASSERT_GT(shortest, 0U);
      start.set_max_steps(static_cast<std::int64_t>(shortest));
      const testing::plan_search found = testing::find_plan(start, state_budget);
      EXPECT_EQ(found.actions.size(), shortest);
      EXPECT_EQ(plan_fault(start, found.actions), "");
      start.set_max_steps(static_cast<std::int64_t>(shortest) - 1);
      const testing::plan_search none = testing::find_plan(start, state_budget);
      EXPECT_TRUE(none.actions.empty()) << "a plan of " << none.actions.size() << " steps, shorter than the shortest";
      EXPECT_TRUE(none.exhausted);
    }
  }
}

class Family : public ::testing::TestWithParam<std::string> {
protected:
  void SetUp() override {
    family_ = find_family(GetParam());
    expected_ = find_expected(GetParam());
    ASSERT_NE(family_, nullptr);
    ASSERT_NE(expected_, nullptr) << "no reference for " << GetParam();
  }
  const family* family_ = nullptr;
  const expected* expected_ = nullptr;
};

TEST_P(Family, ASeedAlwaysGivesTheSameLayout) {
  for (std::uint64_t seed = 0; seed < 20; ++seed)
    EXPECT_TRUE(layout(*family_, seed) == layout(*family_, seed)) << "seed " << seed;
}

TEST_P(Family, SeedsVaryTheLayoutUnlessTheFamilyIsFixed) {
  constexpr int seeds = 100;
  std::vector<world> layouts;
  for (int seed = 0; seed < seeds; ++seed)
    layouts.push_back(layout(*family_, static_cast<std::uint64_t>(seed)));
  int same = 0;
  for (std::size_t a = 0; a < layouts.size(); ++a)
    for (std::size_t b = a + 1; b < layouts.size(); ++b)
      same += layouts[a] == layouts[b] ? 1 : 0;
  constexpr int pairs = seeds * (seeds - 1) / 2;
  if (seed_matters(*expected_)) {
    // The smallest families have a handful of layouts (LavaGapS5 three): two seeds may well agree,
    // but not most of the time.
    EXPECT_LT(same, pairs / 2) << same << " of " << pairs << " pairs of seeds give the same layout";
  } else {
    EXPECT_EQ(same, pairs) << "the layout is fixed: every seed should give the same one";
  }
}

TEST_P(Family, EveryLayoutHasTheStructureFaramasGeneratorGivesIt) {
  const int layouts = layouts_from_environment().value_or(default_layouts);
  for (int seed = 0; seed < layouts; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_family_structure(layout(*family_, static_cast<std::uint64_t>(seed)), *expected_);
    if (HasFailure()) break; // the first layout that is wrong says enough
  }
}

TEST_P(Family, EveryLayoutCanBeSolvedWithinItsStepLimit) {
  const int layouts = layouts_from_environment().value_or(default_layouts);
  std::vector<std::string> unsolved;
  std::size_t shortest = SIZE_MAX;
  std::size_t longest = 0;
  std::size_t expanded = 0;
  std::size_t most_expanded = 0;
  // A search that fails takes the longest (a complete pass to its budget): ten failures say enough.
  for (int seed = 0; seed < layouts && unsolved.size() < 10; ++seed) {
    const world start = layout(*family_, static_cast<std::uint64_t>(seed));
    const testing::plan_search found = testing::find_plan(start, state_budget);
    expanded += found.expanded;
    most_expanded = std::max(most_expanded, found.expanded);
    const std::string which = "seed " + std::to_string(seed) + ": ";
    if (found.actions.empty()) {
      unsolved.push_back(which + (found.exhausted
                                      ? "no plan within the step limit exists"
                                      : "the search gave up after " + std::to_string(found.expanded) + " states"));
      continue;
    }
    if (const std::string fault = plan_fault(start, found.actions); !fault.empty()) unsolved.push_back(which + fault);
    shortest = std::min(shortest, found.actions.size());
    longest = std::max(longest, found.actions.size());
  }
  std::string listing;
  for (const std::string& u : unsolved)
    listing += "\n  " + u;
  EXPECT_TRUE(unsolved.empty()) << "unsolved layouts:" << listing;
  std::printf("  %d layouts: plans of %zu..%zu steps (limit %lld); %zu search states, at most %zu for one\n", layouts,
              longest > 0 ? shortest : 0, longest, static_cast<long long>(expected_->max_steps), expanded,
              most_expanded);
}

std::vector<std::string> family_names() {
  std::vector<std::string> names;
  for (const family& f : families())
    names.emplace_back(f.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Generation, Family, ::testing::ValuesIn(family_names()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

} // namespace
} // namespace imrl::minigrid
