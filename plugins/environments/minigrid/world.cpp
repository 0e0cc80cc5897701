#include "world.hpp"

#include <stdexcept>

namespace imrl::minigrid {

namespace {

constexpr const char* event_name_list[event_count] = {
    "pickup_key", "pickup_ball", "pickup_box", "drop_key",  "drop_ball",  "drop_box",     "door_open",
    "door_close", "door_unlock", "box_open",   "goal",      "lava",       "task_success",
};

constexpr cell wall_cell{wall, grey, 0, 0};
constexpr cell empty_cell{empty, 0, 0, 0};

[[nodiscard]] constexpr std::uint64_t bit(event e) noexcept { return std::uint64_t{1} << e; }

/// Farama's can_overlap: the cells forward may move into.
[[nodiscard]] constexpr bool can_enter(const cell& c) noexcept {
  return c.object == empty || c.object == floor || c.object == goal || c.object == lava ||
         (c.object == door && c.state == door_open);
}

[[nodiscard]] constexpr bool is_item(std::uint8_t object) noexcept {
  return object == key || object == ball || object == box;
}

/// Farama's see_behind: walls and doors that are not open block sight.
[[nodiscard]] constexpr bool opaque(const cell& c) noexcept {
  return c.object == wall || (c.object == door && c.state != door_open);
}

constexpr std::uint32_t row_bits = (1U << view_size) - 1;

/// Grows `marks` within one view row as Farama's process_vis does in its two sweeps, and returns
/// the marks it gives the row ahead. In the left-to-right sweep a marked transparent cell i marks
/// i+1 in its row and i, i+1 in the row ahead; marks made earlier in a sweep count later in it, so
/// a mark runs along transparent cells. The right-to-left sweep then does the same towards i-1.
[[nodiscard]] constexpr std::uint32_t spread_row(std::uint32_t& marks, std::uint32_t transparent) noexcept {
  constexpr std::uint32_t all_but_last = row_bits >> 1;   // cells 0..5 spread right
  constexpr std::uint32_t all_but_first = row_bits & ~1U; // cells 1..6 spread left
  for (std::uint32_t grown = marks;; marks = grown) {
    grown = marks | (((marks & transparent & all_but_last) << 1) & row_bits);
    if (grown == marks) break;
  }
  const std::uint32_t right_spreaders = marks & transparent & all_but_last;
  for (std::uint32_t grown = marks;; marks = grown) {
    grown = marks | ((marks & transparent & all_but_first) >> 1);
    if (grown == marks) break;
  }
  const std::uint32_t left_spreaders = marks & transparent & all_but_first;
  return right_spreaders | (right_spreaders << 1) | left_spreaders | (left_spreaders >> 1);
}

} // namespace

std::span<const char* const> event_names() noexcept { return event_name_list; }

world::world(int width, int height)
    : width_(width), height_(height), stride_(width + 2 * pad),
      cells_(static_cast<std::size_t>((height + 2 * pad) * (width + 2 * pad)), wall_cell) {
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) set(x, y, empty_cell);
  for (std::size_t d = 0; d < 4; ++d) {
    const auto [fx, fy] = direction_vectors[d];
    const int rx = -fy;
    const int ry = fx;
    delta_[d] = fx + fy * stride_;
    for (int i = 0; i < view_size; ++i)
      for (int j = 0; j < view_size; ++j)
        view_offsets_[d][static_cast<std::size_t>(i * view_size + j)] =
            (view_size - 1 - j) * delta_[d] + (i - view_size / 2) * (rx + ry * stride_);
  }
  agent_ = index(1, 1);
}

std::uint8_t world::new_item(std::uint8_t object, std::uint8_t colour) {
  if (items_.size() > 255) throw std::length_error("a MiniGrid world holds at most 255 keys, balls and boxes");
  items_.push_back(item{.object = object, .colour = colour, .contents = 0, .position = in_box});
  return static_cast<std::uint8_t>(items_.size() - 1);
}

std::uint8_t world::put_item(int x, int y, std::uint8_t object, std::uint8_t colour) {
  const std::uint8_t slot = new_item(object, colour);
  items_[slot].position = index(x, y);
  set(x, y, cell{object, colour, 0, slot});
  return slot;
}

void world::put_in_box(std::uint8_t box_slot, std::uint8_t contents) {
  items_[box_slot].contents = contents;
  items_[contents].position = in_box;
}

void world::carry(std::uint8_t slot) {
  carrying_ = slot;
  items_[slot].position = carried;
}

void world::place_agent(int x, int y, int direction) noexcept {
  agent_ = index(x, y);
  direction_ = direction;
}

void world::set_task(task_kind kind, std::int32_t target) noexcept {
  task_ = kind;
  task_target_ = target;
}

step_outcome world::step(int action) noexcept {
  ++step_count_;
  step_outcome out;
  out.view_changed = false;
  const std::int32_t front_index = front();
  cell& ahead = cells_[static_cast<std::size_t>(front_index)];
  const auto success_reward = [this] {
    return 1.0 - 0.9 * (static_cast<double>(step_count_) / static_cast<double>(max_steps_));
  };
  switch (action) {
  case turn_left: direction_ = (direction_ + 3) & 3; out.view_changed = true; break;
  case turn_right: direction_ = (direction_ + 1) & 3; out.view_changed = true; break;
  case forward:
    if (can_enter(ahead)) { agent_ = front_index; out.view_changed = true; }
    if (ahead.object == goal) {
      out.terminated = true;
      out.reward = success_reward();
      out.events |= bit(reached_goal) | bit(task_success);
    } else if (ahead.object == lava) {
      out.terminated = true;
      out.events |= bit(entered_lava);
    }
    break;
  case pickup:
    if (is_item(ahead.object) && carrying_ == 0) {
      out.events |= bit(static_cast<event>(picked_up_key + (ahead.object - key)));
      carrying_ = ahead.item;
      items_[carrying_].position = carried;
      ahead = empty_cell;
      out.view_changed = true;
    }
    break;
  case drop:
    if (ahead.object == empty && carrying_ != 0) {
      item& held = items_[carrying_];
      out.events |= bit(static_cast<event>(dropped_key + (held.object - key)));
      ahead = cell{held.object, held.colour, 0, carrying_};
      held.position = front_index;
      carrying_ = 0;
      out.view_changed = true;
    }
    break;
  case toggle:
    if (ahead.object == door) {
      if (ahead.state == door_locked) {
        if (carrying_ != 0 && items_[carrying_].object == key && items_[carrying_].colour == ahead.colour) {
          ahead.state = door_open;
          out.view_changed = true;
          out.events |= bit(unlocked_door) | bit(opened_door);
        }
      } else if (ahead.state == door_open) {
        ahead.state = door_closed;
        out.view_changed = true;
        out.events |= bit(closed_door);
      } else {
        ahead.state = door_open;
        out.view_changed = true;
        out.events |= bit(opened_door);
      }
    } else if (ahead.object == box) {
      item& opened = items_[ahead.item];
      opened.position = gone;
      out.view_changed = true;
      out.events |= bit(opened_box);
      if (opened.contents != 0) {
        item& inside = items_[opened.contents];
        inside.position = front_index;
        ahead = cell{inside.object, inside.colour, 0, opened.contents};
      } else {
        ahead = empty_cell;
      }
    }
    break;
  default: break;
  }
  if (task_ == task_kind::pickup && action == pickup && carrying_ != 0 &&
      carrying_ == static_cast<std::uint8_t>(task_target_)) {
    out.reward = success_reward();
    out.terminated = true;
    out.events |= bit(task_success);
  } else if (task_ == task_kind::open && action == toggle) {
    const cell& target = cells_[static_cast<std::size_t>(task_target_)];
    if (target.object == door && target.state == door_open) {
      out.reward = success_reward();
      out.terminated = true;
      out.events |= bit(task_success);
    }
  }
  out.truncated = step_count_ >= max_steps_;
  return out;
}

template <class Value> void world::observe(std::span<Value, image_size> out) const noexcept {
  const auto& offsets = view_offsets_[static_cast<std::size_t>(direction_)];
  const cell* origin = cells_.data() + agent_;
  std::array<cell, view_size * view_size> view;
  for (std::size_t k = 0; k < view.size(); ++k) view[k] = origin[offsets[k]];

  // Rows of visible cells, bit i of rows[j] for view cell (i, j).
  std::array<std::uint32_t, view_size> rows{};
  if (see_through_walls_) {
    rows.fill(row_bits);
  } else {
    rows[view_size - 1] = 1U << (view_size / 2);
    for (int j = view_size - 1; j >= 0; --j) {
      std::uint32_t transparent = 0;
      for (int i = 0; i < view_size; ++i)
        transparent |= static_cast<std::uint32_t>(!opaque(view[static_cast<std::size_t>(i * view_size + j)])) << i;
      const std::uint32_t ahead = spread_row(rows[static_cast<std::size_t>(j)], transparent);
      if (j > 0) rows[static_cast<std::size_t>(j - 1)] |= ahead;
    }
  }

  // The agent's own cell shows what it carries.
  constexpr std::size_t own = (view_size / 2) * view_size + view_size - 1;
  if (carrying_ != 0) {
    const item& held = items_[carrying_];
    view[own] = cell{held.object, held.colour, 0, carrying_};
  } else {
    view[own] = empty_cell;
  }
  for (int i = 0; i < view_size; ++i)
    for (int j = 0; j < view_size; ++j) {
      const auto k = static_cast<std::size_t>(i * view_size + j);
      const bool visible = (rows[static_cast<std::size_t>(j)] >> i) & 1U;
      out[3 * k] = static_cast<Value>(visible ? view[k].object : 0);
      out[3 * k + 1] = static_cast<Value>(visible ? view[k].colour : 0);
      out[3 * k + 2] = static_cast<Value>(visible ? view[k].state : 0);
    }
}

template void world::observe(std::span<std::uint8_t, image_size>) const noexcept;
template void world::observe(std::span<double, image_size>) const noexcept;

} // namespace imrl::minigrid
