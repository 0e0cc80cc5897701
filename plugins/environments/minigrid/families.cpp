#include "families.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace imrl::minigrid {

namespace {

constexpr family family_list[] = {
    {"Empty-5x5", generator_kind::empty, {5, 0}, 4 * 25, true},
    {"Empty-6x6", generator_kind::empty, {6, 0}, 4 * 36, true},
    {"Empty-8x8", generator_kind::empty, {8, 0}, 4 * 64, true},
    {"Empty-16x16", generator_kind::empty, {16, 0}, 4 * 256, true},
    {"Empty-Random-5x5", generator_kind::empty, {5, 1}, 4 * 25, true},
    {"Empty-Random-6x6", generator_kind::empty, {6, 1}, 4 * 36, true},
    {"FourRooms", generator_kind::four_rooms, {19}, 100, false},
    {"DoorKey-5x5", generator_kind::door_key, {5}, 10 * 25, false},
    {"DoorKey-6x6", generator_kind::door_key, {6}, 10 * 36, false},
    {"DoorKey-8x8", generator_kind::door_key, {8}, 10 * 64, false},
    {"DoorKey-16x16", generator_kind::door_key, {16}, 10 * 256, false},
    {"MultiRoom-N2-S4", generator_kind::multi_room, {2, 2, 4}, 20 * 2, false},
    // Farama's MultiRoom-N4-S5-v0 registers six rooms (its -v1 has four); the name keeps v0's world.
    {"MultiRoom-N4-S5", generator_kind::multi_room, {6, 6, 5}, 20 * 6, false},
    {"MultiRoom-N6", generator_kind::multi_room, {6, 6, 10}, 20 * 6, false},
    {"KeyCorridorS3R1", generator_kind::key_corridor, {3, 1}, 30 * 9, false},
    {"KeyCorridorS3R2", generator_kind::key_corridor, {3, 2}, 30 * 9, false},
    {"KeyCorridorS3R3", generator_kind::key_corridor, {3, 3}, 30 * 9, false},
    {"KeyCorridorS4R3", generator_kind::key_corridor, {4, 3}, 30 * 16, false},
    {"KeyCorridorS5R3", generator_kind::key_corridor, {5, 3}, 30 * 25, false},
    {"KeyCorridorS6R3", generator_kind::key_corridor, {6, 3}, 30 * 36, false},
    {"Unlock", generator_kind::unlock, {}, 8 * 36, false},
    {"UnlockPickup", generator_kind::unlock_pickup, {}, 8 * 36, false},
    {"BlockedUnlockPickup", generator_kind::blocked_unlock_pickup, {}, 16 * 36, false},
    {"ObstructedMaze-1Dl", generator_kind::obstructed_maze_1d, {0}, 4 * 2 * 36, false},
    {"ObstructedMaze-1Dlh", generator_kind::obstructed_maze_1d, {key_in_box}, 4 * 2 * 36, false},
    {"ObstructedMaze-1Dlhb", generator_kind::obstructed_maze_1d, {key_in_box | blocked}, 4 * 2 * 36, false},
    {"ObstructedMaze-2Dl", generator_kind::obstructed_maze_full, {0, 1, 2, 4}, 4 * 4 * 36, false},
    {"ObstructedMaze-2Dlh", generator_kind::obstructed_maze_full, {key_in_box, 1, 2, 4}, 4 * 4 * 36, false},
    {"ObstructedMaze-2Dlhb", generator_kind::obstructed_maze_full, {key_in_box | blocked, 1, 2, 4}, 4 * 4 * 36, false},
    {"ObstructedMaze-Full", generator_kind::obstructed_maze_full, {key_in_box | blocked, 4, 1, 25}, 4 * 25 * 36, false},
    {"LavaCrossingS9N1", generator_kind::crossing, {9, 1, 1}, 4 * 81, false},
    {"LavaCrossingS9N2", generator_kind::crossing, {9, 2, 1}, 4 * 81, false},
    {"LavaCrossingS9N3", generator_kind::crossing, {9, 3, 1}, 4 * 81, false},
    {"LavaCrossingS11N5", generator_kind::crossing, {11, 5, 1}, 4 * 121, false},
    {"SimpleCrossingS9N1", generator_kind::crossing, {9, 1, 0}, 4 * 81, false},
    {"SimpleCrossingS9N2", generator_kind::crossing, {9, 2, 0}, 4 * 81, false},
    {"SimpleCrossingS9N3", generator_kind::crossing, {9, 3, 0}, 4 * 81, false},
    {"SimpleCrossingS11N5", generator_kind::crossing, {11, 5, 0}, 4 * 121, false},
    {"LavaGapS5", generator_kind::lava_gap, {5}, 4 * 25, false},
    {"LavaGapS6", generator_kind::lava_gap, {6}, 4 * 36, false},
    {"LavaGapS7", generator_kind::lava_gap, {7}, 4 * 49, false},
};

/// A placement that found no free cell within its tries: the layout is drawn again.
struct placement_failed {};

struct point {
  int x = 0;
  int y = 0;
};

/// Farama's MiniGridEnv placement helpers over a world under construction.
class builder {
public:
  builder(world& w, rng& random) : w_(w), random_(random) {}

  world& grid() { return w_; }
  [[nodiscard]] int rand_int(int low, int high) { return low + static_cast<int>(random_.below(static_cast<std::uint64_t>(high - low))); }
  [[nodiscard]] bool rand_bool() { return rand_int(0, 2) == 0; }
  [[nodiscard]] std::uint8_t rand_colour() { return colour_draw_order[static_cast<std::size_t>(rand_int(0, colour_count))]; }
  template <class T> void shuffle(std::vector<T>& values) {
    for (std::size_t i = values.size(); i > 1; --i) std::swap(values[i - 1], values[random_.below(i)]);
  }

  void put(int x, int y, std::uint8_t object, std::uint8_t colour, std::uint8_t state = 0) {
    w_.set(x, y, cell{object, colour, state, 0});
  }
  void clear(int x, int y) { w_.set(x, y, cell{}); }
  void horz_wall(int x, int y, int length) {
    for (int i = 0; i < length; ++i) put(x + i, y, wall, grey);
  }
  void vert_wall(int x, int y, int length, std::uint8_t object = wall) {
    for (int j = 0; j < length; ++j) put(x, y + j, object, object == lava ? red : grey);
  }
  void wall_rect(int x, int y, int width, int height) {
    horz_wall(x, y, width);
    horz_wall(x, y + height - 1, width);
    vert_wall(x, y, height);
    vert_wall(x + width - 1, y, height);
  }

  /// place_obj's search: a uniform cell of the rectangle that is empty, not the agent's and not
  /// refused by `reject`, within `max_tries` draws (unbounded when 0).
  template <class Reject> point free_cell(point top, point size, Reject&& reject, int max_tries = 0) {
    top = {std::max(top.x, 0), std::max(top.y, 0)};
    for (int tries = 0;; ++tries) {
      if (max_tries > 0 && tries > max_tries) throw placement_failed{};
      const point p{rand_int(top.x, std::min(top.x + size.x, w_.width())),
                    rand_int(top.y, std::min(top.y + size.y, w_.height()))};
      if (w_.at(p.x, p.y).object != empty) continue;
      if (p.x == agent.x && p.y == agent.y) continue;
      if (reject(p)) continue;
      return p;
    }
  }
  point free_cell(point top, point size, int max_tries = 0) {
    return free_cell(top, size, [](point) { return false; }, max_tries);
  }
  point whole_grid() const { return {w_.width(), w_.height()}; }

  /// place_agent: a free cell, then a random direction.
  void place_agent(point top, point size, int max_tries = 0) {
    agent = {-1, -1};
    agent = free_cell(top, size, max_tries);
    direction = rand_int(0, 4);
  }

  point agent{-1, -1};
  int direction = 0;

private:
  world& w_;
  rng& random_;
};

// ---- RoomGrid (minigrid/core/roomgrid.py) ----

enum : std::uint8_t { no_door = 0, has_door = 1, wall_removed = 2 };

struct room {
  point top;
  int size = 0;
  std::array<std::uint8_t, 4> doors{};       // right, down, left, up
  std::array<std::optional<point>, 4> door_pos;
  std::array<int, 4> neighbours{-1, -1, -1, -1};
  bool locked = false;
};

struct placed_door {
  point at;
  std::uint8_t colour;
};

class room_grid {
public:
  room_grid(builder& b, int room_size, int rows, int cols) : b_(b), size_(room_size), rows_(rows), cols_(cols) {
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < cols; ++i) {
        room r;
        r.top = {i * (room_size - 1), j * (room_size - 1)};
        r.size = room_size;
        b.wall_rect(r.top.x, r.top.y, room_size, room_size);
        rooms_.push_back(r);
      }
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < cols; ++i) {
        room& r = get(i, j);
        const int x_l = r.top.x + 1;
        const int y_l = r.top.y + 1;
        const int x_m = r.top.x + r.size - 1;
        const int y_m = r.top.y + r.size - 1;
        if (i < cols - 1) {
          r.neighbours[0] = id(i + 1, j);
          r.door_pos[0] = point{x_m, b.rand_int(y_l, y_m)};
        }
        if (j < rows - 1) {
          r.neighbours[1] = id(i, j + 1);
          r.door_pos[1] = point{b.rand_int(x_l, x_m), y_m};
        }
        if (i > 0) {
          r.neighbours[2] = id(i - 1, j);
          r.door_pos[2] = get(i - 1, j).door_pos[0];
        }
        if (j > 0) {
          r.neighbours[3] = id(i, j - 1);
          r.door_pos[3] = get(i, j - 1).door_pos[1];
        }
      }
    b.agent = {(cols / 2) * (room_size - 1) + room_size / 2, (rows / 2) * (room_size - 1) + room_size / 2};
    b.direction = 0;
  }

  room& get(int i, int j) { return rooms_[static_cast<std::size_t>(id(i, j))]; }

  /// place_in_room: at random in the room, never next to the agent; returns the cell.
  point place_in_room(int i, int j, std::uint8_t object, std::uint8_t colour, std::uint8_t contents_object = 0,
                      std::uint8_t contents_colour = 0, std::uint8_t* slot = nullptr) {
    const room& r = get(i, j);
    const point agent = b_.agent;
    const point p = b_.free_cell(r.top, {r.size, r.size}, [agent](point q) {
      return std::abs(agent.x - q.x) + std::abs(agent.y - q.y) < 2;
    }, 1000);
    const std::uint8_t placed = b_.grid().put_item(p.x, p.y, object, colour);
    if (contents_object != 0) b_.grid().put_in_box(placed, b_.grid().new_item(contents_object, contents_colour));
    if (slot != nullptr) *slot = placed;
    return p;
  }

  /// add_object with the kind given and the colour random unless given.
  std::uint8_t add_object(int i, int j, std::uint8_t kind, std::optional<std::uint8_t> colour = std::nullopt) {
    const std::uint8_t c = colour ? *colour : b_.rand_colour();
    std::uint8_t slot = 0;
    place_in_room(i, j, kind, c, 0, 0, &slot);
    return slot;
  }

  placed_door add_door(int i, int j, std::optional<int> door_index, std::optional<std::uint8_t> colour,
                       std::optional<bool> locked) {
    room& r = get(i, j);
    int k = 0;
    if (door_index) {
      k = *door_index;
    } else {
      do k = b_.rand_int(0, 4);
      while (r.neighbours[static_cast<std::size_t>(k)] < 0 || r.doors[static_cast<std::size_t>(k)] != no_door);
    }
    const std::uint8_t c = colour ? *colour : b_.rand_colour();
    const bool is_locked = locked ? *locked : b_.rand_bool();
    const auto ku = static_cast<std::size_t>(k);
    if (r.doors[ku] != no_door) throw std::logic_error("RoomGrid: a door already exists there");
    r.locked = is_locked;
    const point at = *r.door_pos[ku];
    b_.put(at.x, at.y, door, c, is_locked ? door_locked : door_closed);
    r.doors[ku] = has_door;
    rooms_[static_cast<std::size_t>(r.neighbours[ku])].doors[(ku + 2) % 4] = has_door;
    return {at, c};
  }

  void remove_wall(int i, int j, int wall_index) {
    room& r = get(i, j);
    const int last = r.size - 1;
    for (int k = 1; k < last; ++k) {
      switch (wall_index) {
      case 0: b_.clear(r.top.x + last, r.top.y + k); break;
      case 1: b_.clear(r.top.x + k, r.top.y + last); break;
      case 2: b_.clear(r.top.x, r.top.y + k); break;
      default: b_.clear(r.top.x + k, r.top.y); break;
      }
    }
    const auto wu = static_cast<std::size_t>(wall_index);
    r.doors[wu] = wall_removed;
    rooms_[static_cast<std::size_t>(r.neighbours[wu])].doors[(wu + 2) % 4] = wall_removed;
  }

  /// place_agent in room (i, j): redrawn until the cell ahead is empty or a wall.
  void place_agent(int i, int j) {
    const room& r = get(i, j);
    for (;;) {
      b_.place_agent(r.top, {r.size, r.size}, 1000);
      const auto [fx, fy] = direction_vectors[static_cast<std::size_t>(b_.direction)];
      const cell& ahead = b_.grid().at(b_.agent.x + fx, b_.agent.y + fy);
      if (ahead.object == empty || ahead.object == wall) return;
    }
  }

  void connect_all() {
    const int start = id(b_.agent.x / (size_ - 1), b_.agent.y / (size_ - 1));
    bool changed = true; // the rooms reachable change only when a door is added
    for (int iterations = 0;; ++iterations) {
      if (iterations > 5000) throw placement_failed{};
      if (changed && reachable_from(start) == rooms_.size()) return;
      changed = false;
      const int i = b_.rand_int(0, cols_);
      const int j = b_.rand_int(0, rows_);
      const int k = b_.rand_int(0, 4);
      const room& r = get(i, j);
      const auto ku = static_cast<std::size_t>(k);
      if (!r.door_pos[ku] || r.doors[ku] != no_door) continue;
      if (r.locked || rooms_[static_cast<std::size_t>(r.neighbours[ku])].locked) continue;
      const std::uint8_t c = colour_draw_order[static_cast<std::size_t>(b_.rand_int(0, colour_count))];
      add_door(i, j, k, c, false);
      changed = true;
    }
  }

private:
  [[nodiscard]] int id(int i, int j) const { return j * cols_ + i; }

  std::size_t reachable_from(int start) const {
    std::vector<bool> seen(rooms_.size(), false);
    std::vector<int> stack{start};
    std::size_t count = 0;
    while (!stack.empty()) {
      const int r = stack.back();
      stack.pop_back();
      if (seen[static_cast<std::size_t>(r)]) continue;
      seen[static_cast<std::size_t>(r)] = true;
      ++count;
      for (std::size_t k = 0; k < 4; ++k)
        if (rooms_[static_cast<std::size_t>(r)].doors[k] != no_door) stack.push_back(rooms_[static_cast<std::size_t>(r)].neighbours[k]);
    }
    return count;
  }

  builder& b_;
  int size_;
  int rows_;
  int cols_;
  std::vector<room> rooms_;
};

// ---- the families ----

void empty_room(builder& b, const family& f) {
  const int size = f.p[0];
  b.wall_rect(0, 0, size, size);
  b.put(size - 2, size - 2, goal, green);
  if (f.p[1] == 1) {
    b.place_agent({0, 0}, b.whole_grid());
  } else {
    b.agent = {1, 1};
    b.direction = 0;
  }
}

void four_rooms(builder& b) {
  const int size = 19;
  b.horz_wall(0, 0, size);
  b.horz_wall(0, size - 1, size);
  b.vert_wall(0, 0, size);
  b.vert_wall(size - 1, 0, size);
  const int room_w = size / 2;
  const int room_h = size / 2;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int x_l = i * room_w;
      const int y_t = j * room_h;
      const int x_r = x_l + room_w;
      const int y_b = y_t + room_h;
      if (i + 1 < 2) {
        b.vert_wall(x_r, y_t, room_h);
        b.clear(x_r, b.rand_int(y_t + 1, y_b));
      }
      if (j + 1 < 2) {
        b.horz_wall(x_l, y_b, room_w);
        b.clear(b.rand_int(x_l + 1, x_r), y_b);
      }
    }
  b.place_agent({0, 0}, b.whole_grid());
  const point g = b.free_cell({0, 0}, b.whole_grid());
  b.put(g.x, g.y, goal, green);
}

void door_key(builder& b, const family& f) {
  const int size = f.p[0];
  b.wall_rect(0, 0, size, size);
  b.put(size - 2, size - 2, goal, green);
  const int split = b.rand_int(2, size - 2);
  b.vert_wall(split, 0, size);
  b.place_agent({0, 0}, {split, size});
  const int door_y = b.rand_int(1, size - 2);
  b.put(split, door_y, door, yellow, door_locked);
  const point k = b.free_cell({0, 0}, {split, size});
  b.grid().put_item(k.x, k.y, key, yellow);
}

struct chained_room {
  point top;
  point size;
  point entry_door;
};

/// MultiRoomEnv._placeRoom: places a room entered through `entry` on wall `entry_wall`, then tries
/// up to 8 exits for the next. Returns false when this room itself does not fit.
bool place_room(builder& b, int rooms_left, std::vector<chained_room>& rooms, int max_size, int entry_wall, point entry) {
  const int size_x = b.rand_int(4, max_size + 1);
  const int size_y = b.rand_int(4, max_size + 1);
  point top;
  if (rooms.empty()) {
    top = entry;
  } else if (entry_wall == 0) {
    top = {entry.x - size_x + 1, b.rand_int(entry.y - size_y + 2, entry.y)};
  } else if (entry_wall == 1) {
    top.x = b.rand_int(entry.x - size_x + 2, entry.x);
    top.y = entry.y - size_y + 1;
  } else if (entry_wall == 2) {
    top = {entry.x, b.rand_int(entry.y - size_y + 2, entry.y)};
  } else {
    top.x = b.rand_int(entry.x - size_x + 2, entry.x);
    top.y = entry.y;
  }
  const int width = b.grid().width();
  const int height = b.grid().height();
  if (top.x < 0 || top.y < 0) return false;
  if (top.x + size_x > width || top.y + size_y >= height) return false;
  for (std::size_t k = 0; k + 1 < rooms.size(); ++k) {
    const chained_room& r = rooms[k];
    const bool apart = top.x + size_x < r.top.x || r.top.x + r.size.x <= top.x || top.y + size_y < r.top.y ||
                       r.top.y + r.size.y <= top.y;
    if (!apart) return false;
  }
  rooms.push_back({top, {size_x, size_y}, entry});
  if (rooms_left == 1) return true;
  for (int attempt = 0; attempt < 8; ++attempt) {
    // The three walls other than the entry's, in order (no allocation in this innermost loop).
    const int pick = b.rand_int(0, 3);
    const int exit_wall = pick < entry_wall ? pick : pick + 1;
    point exit;
    if (exit_wall == 0) exit = {top.x + size_x - 1, top.y + b.rand_int(1, size_y - 1)};
    else if (exit_wall == 1) exit = {top.x + b.rand_int(1, size_x - 1), top.y + size_y - 1};
    else if (exit_wall == 2) exit = {top.x, top.y + b.rand_int(1, size_y - 1)};
    else exit = {top.x + b.rand_int(1, size_x - 1), top.y};
    if (place_room(b, rooms_left - 1, rooms, max_size, (exit_wall + 2) % 4, exit)) break;
  }
  return true;
}

void multi_room(builder& b, const family& f) {
  const int width = b.grid().width();
  const int rooms_wanted = b.rand_int(f.p[0], f.p[1] + 1);
  std::vector<chained_room> rooms;
  std::vector<chained_room> attempt;
  rooms.reserve(static_cast<std::size_t>(rooms_wanted));
  attempt.reserve(static_cast<std::size_t>(rooms_wanted));
  while (static_cast<int>(rooms.size()) < rooms_wanted) {
    attempt.clear();
    const point entry{b.rand_int(0, width - 2), b.rand_int(0, width - 2)};
    place_room(b, rooms_wanted, attempt, f.p[2], 2, entry);
    if (attempt.size() > rooms.size()) rooms.swap(attempt);
  }
  std::optional<std::uint8_t> previous_colour;
  for (std::size_t k = 0; k < rooms.size(); ++k) {
    const chained_room& r = rooms[k];
    for (int i = 0; i < r.size.x; ++i) {
      b.put(r.top.x + i, r.top.y, wall, grey);
      b.put(r.top.x + i, r.top.y + r.size.y - 1, wall, grey);
    }
    for (int j = 0; j < r.size.y; ++j) {
      b.put(r.top.x, r.top.y + j, wall, grey);
      b.put(r.top.x + r.size.x - 1, r.top.y + j, wall, grey);
    }
    if (k > 0) {
      // sorted(set(COLOR_NAMES) - {previous}): the alphabetical list without the previous colour.
      std::array<std::uint8_t, colour_count> choices{};
      int count = 0;
      for (const colour c : colour_draw_order)
        if (!previous_colour || c != *previous_colour) choices[static_cast<std::size_t>(count++)] = c;
      const std::uint8_t c = choices[static_cast<std::size_t>(b.rand_int(0, count))];
      b.put(r.entry_door.x, r.entry_door.y, door, c, door_closed);
      previous_colour = c;
    }
  }
  b.place_agent(rooms.front().top, rooms.front().size);
  const point g = b.free_cell(rooms.back().top, rooms.back().size);
  b.put(g.x, g.y, goal, green);
}

void key_corridor(builder& b, const family& f, world& w) {
  const int rows = f.p[1];
  room_grid g(b, f.p[0], rows, 3);
  for (int j = 1; j < rows; ++j) g.remove_wall(1, j, 3);
  const int room_index = b.rand_int(0, rows);
  const placed_door locked = g.add_door(2, room_index, 2, std::nullopt, true);
  const std::uint8_t target = g.add_object(2, room_index, ball);
  g.add_object(0, b.rand_int(0, rows), key, locked.colour);
  g.place_agent(1, rows / 2);
  g.connect_all();
  w.set_task(task_kind::pickup, target);
}

void unlock_rooms(builder& b, generator_kind kind, world& w) {
  room_grid g(b, 6, 1, 2);
  std::uint8_t target = 0;
  if (kind != generator_kind::unlock) target = g.add_object(1, 0, box);
  const placed_door locked = g.add_door(0, 0, 0, std::nullopt, true);
  if (kind == generator_kind::blocked_unlock_pickup) {
    const std::uint8_t c = b.rand_colour();
    // grid.set over whatever is west of the door: a new ball.
    b.grid().put_item(locked.at.x - 1, locked.at.y, ball, c);
  }
  g.add_object(0, 0, key, locked.colour);
  g.place_agent(0, 0);
  if (kind == generator_kind::unlock)
    w.set_task(task_kind::open, w.index(locked.at.x, locked.at.y));
  else
    w.set_task(task_kind::pickup, target);
}

/// ObstructedMazeEnv's palette: the door colours are a random permutation; the target, blocking
/// balls and key boxes take the first three names of the alphabetical list.
constexpr std::uint8_t target_colour = blue;
constexpr std::uint8_t blocking_colour = green;
constexpr std::uint8_t key_box_colour = grey;

std::array<std::uint8_t, colour_count> door_palette(builder& b) {
  std::vector<std::uint8_t> left(colour_draw_order.begin(), colour_draw_order.end());
  std::array<std::uint8_t, colour_count> out{};
  for (auto& c : out) {
    const auto k = static_cast<std::size_t>(b.rand_int(0, static_cast<int>(left.size())));
    c = left[k];
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(k));
  }
  return out;
}

/// ObstructedMazeEnv.add_door's obstacle: a ball on the room's side of the door.
void block_door(builder& b, const placed_door& d, int door_index) {
  const auto [dx, dy] = direction_vectors[static_cast<std::size_t>(door_index)];
  b.grid().put_item(d.at.x - dx, d.at.y - dy, ball, blocking_colour);
}

void place_key(room_grid& g, int i, int j, std::uint8_t colour, bool hidden) {
  if (hidden)
    g.place_in_room(i, j, box, key_box_colour, key, colour);
  else
    g.place_in_room(i, j, key, colour);
}

void obstructed_maze_1d(builder& b, const family& f, world& w) {
  room_grid g(b, 6, 1, 2);
  const auto palette = door_palette(b);
  const placed_door d = g.add_door(0, 0, 0, palette[0], true);
  if (f.p[0] & blocked) block_door(b, d, 0);
  place_key(g, 0, 0, d.colour, (f.p[0] & key_in_box) != 0);
  const std::uint8_t target = g.add_object(1, 0, ball, target_colour);
  g.place_agent(0, 0);
  w.set_task(task_kind::pickup, target);
}

void obstructed_maze_full(builder& b, const family& f, world& w) {
  room_grid g(b, 6, 3, 3);
  const auto palette = door_palette(b);
  const int quarters = f.p[1];
  constexpr std::array<point, 4> side_rooms{{{2, 1}, {1, 2}, {0, 1}, {1, 0}}};
  constexpr std::array<point, 4> corners{{{2, 0}, {2, 2}, {0, 2}, {0, 0}}};
  for (int i = 0; i < quarters; ++i) {
    const point side = side_rooms[static_cast<std::size_t>(i)];
    g.add_door(1, 1, i, palette[static_cast<std::size_t>(i)], false);
    // v1's order: both locked doors and their blocking balls first, then both keys, so that no key
    // is placed where a ball then overwrites it.
    std::array<std::uint8_t, 2> key_colours{};
    for (int side_k = 0; side_k < 2; ++side_k) {
      const int offset = i + (side_k == 0 ? -1 : 1); // Python's modulo of i + k: never negative
      const int door_index = (offset + 4) % 4;
      const placed_door d = g.add_door(side.x, side.y, door_index,
                                       palette[static_cast<std::size_t>((offset + colour_count) % colour_count)], true);
      if (f.p[0] & blocked) block_door(b, d, door_index);
      key_colours[static_cast<std::size_t>(side_k)] = d.colour;
    }
    for (const std::uint8_t c : key_colours) place_key(g, side.x, side.y, c, (f.p[0] & key_in_box) != 0);
  }
  const point ball_room = corners[static_cast<std::size_t>(b.rand_int(0, quarters))];
  const std::uint8_t target = g.add_object(ball_room.x, ball_room.y, ball, target_colour);
  g.place_agent(f.p[2], 1);
  w.set_task(task_kind::pickup, target);
}

void crossing(builder& b, const family& f) {
  const int size = f.p[0];
  const std::uint8_t obstacle = f.p[2] == 1 ? lava : wall;
  b.wall_rect(0, 0, size, size);
  b.agent = {1, 1};
  b.direction = 0;
  b.put(size - 2, size - 2, goal, green);
  // A river is vertical (a column x) when `vertical`; rivers_v holds Farama's "v" rivers, whose
  // positions it pairs with rows (itertools.product(rivers_v, range(...)) puts them at x).
  struct river {
    bool vertical;
    int at;
  };
  std::vector<river> rivers;
  for (int i = 2; i < size - 2; i += 2) rivers.push_back({true, i});
  for (int j = 2; j < size - 2; j += 2) rivers.push_back({false, j});
  b.shuffle(rivers);
  rivers.resize(static_cast<std::size_t>(f.p[1]));
  std::vector<int> rivers_v;
  std::vector<int> rivers_h;
  for (const river& r : rivers) (r.vertical ? rivers_v : rivers_h).push_back(r.at);
  std::sort(rivers_v.begin(), rivers_v.end());
  std::sort(rivers_h.begin(), rivers_h.end());
  const std::uint8_t obstacle_colour = obstacle == lava ? red : grey;
  for (const int j : rivers_h)
    for (int i = 1; i < size - 1; ++i) b.put(i, j, obstacle, obstacle_colour);
  for (const int i : rivers_v)
    for (int j = 1; j < size - 1; ++j) b.put(i, j, obstacle, obstacle_colour);
  // One move east across each column river, one move south across each row river, in random order.
  std::vector<std::uint8_t> east(rivers_v.size(), 1);
  east.resize(rivers_v.size() + rivers_h.size(), 0);
  b.shuffle(east);
  std::vector<int> limits_v{0};
  limits_v.insert(limits_v.end(), rivers_v.begin(), rivers_v.end());
  limits_v.push_back(size - 1);
  std::vector<int> limits_h{0};
  limits_h.insert(limits_h.end(), rivers_h.begin(), rivers_h.end());
  limits_h.push_back(size - 1);
  std::size_t room_i = 0;
  std::size_t room_j = 0;
  for (const std::uint8_t move_east : east) {
    if (move_east) {
      const int i = limits_v[room_i + 1];
      const int j = b.rand_int(limits_h[room_j] + 1, limits_h[room_j + 1]);
      ++room_i;
      b.clear(i, j);
    } else {
      const int i = b.rand_int(limits_v[room_i] + 1, limits_v[room_i + 1]);
      const int j = limits_h[room_j + 1];
      ++room_j;
      b.clear(i, j);
    }
  }
}

void lava_gap(builder& b, const family& f) {
  const int size = f.p[0];
  b.wall_rect(0, 0, size, size);
  b.agent = {1, 1};
  b.direction = 0;
  b.put(size - 2, size - 2, goal, green);
  const point gap{b.rand_int(2, size - 2), b.rand_int(1, size - 1)};
  b.vert_wall(gap.x, 1, size - 2, lava);
  b.clear(gap.x, gap.y);
}

point grid_size(const family& f) {
  switch (f.kind) {
  case generator_kind::empty:
  case generator_kind::door_key:
  case generator_kind::crossing:
  case generator_kind::lava_gap:
  case generator_kind::four_rooms: return {f.p[0], f.p[0]};
  case generator_kind::multi_room: return {25, 25};
  case generator_kind::key_corridor: return {(f.p[0] - 1) * 3 + 1, (f.p[0] - 1) * f.p[1] + 1};
  case generator_kind::unlock:
  case generator_kind::unlock_pickup:
  case generator_kind::blocked_unlock_pickup:
  case generator_kind::obstructed_maze_1d: return {11, 6};
  case generator_kind::obstructed_maze_full: return {16, 16};
  }
  return {0, 0};
}

} // namespace

std::span<const family> families() noexcept { return family_list; }

bool has_own_task(const family& f) noexcept {
  switch (f.kind) {
  case generator_kind::key_corridor:
  case generator_kind::unlock:
  case generator_kind::unlock_pickup:
  case generator_kind::blocked_unlock_pickup:
  case generator_kind::obstructed_maze_1d:
  case generator_kind::obstructed_maze_full: return true;
  default: return false;
  }
}

const family* find_family(std::string_view name) noexcept {
  for (const family& f : family_list)
    if (f.name == name) return &f;
  return nullptr;
}

world generate(const family& f, rng& random) {
  const point size = grid_size(f);
  // Farama raises at the first failed placement; one in a thousand layouts is already rare, so a
  // generator that fails this often cannot place its objects at all.
  constexpr int attempts = 10000;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    world w(size.x, size.y);
    builder b(w, random);
    try {
      switch (f.kind) {
      case generator_kind::empty: empty_room(b, f); break;
      case generator_kind::four_rooms: four_rooms(b); break;
      case generator_kind::door_key: door_key(b, f); break;
      case generator_kind::multi_room: multi_room(b, f); break;
      case generator_kind::key_corridor: key_corridor(b, f, w); break;
      case generator_kind::unlock:
      case generator_kind::unlock_pickup:
      case generator_kind::blocked_unlock_pickup: unlock_rooms(b, f.kind, w); break;
      case generator_kind::obstructed_maze_1d: obstructed_maze_1d(b, f, w); break;
      case generator_kind::obstructed_maze_full: obstructed_maze_full(b, f, w); break;
      case generator_kind::crossing: crossing(b, f); break;
      case generator_kind::lava_gap: lava_gap(b, f); break;
      }
    } catch (const placement_failed&) {
      continue; // Farama raises here; drawing the layout again keeps the episode going
    }
    w.place_agent(b.agent.x, b.agent.y, b.direction);
    w.set_max_steps(f.max_steps);
    w.set_see_through_walls(f.see_through_walls);
    return w;
  }
  throw std::runtime_error("minigrid: the " + std::string(f.name) + " generator found no free cell for its objects in " +
                           std::to_string(attempts) + " layouts");
}

} // namespace imrl::minigrid
