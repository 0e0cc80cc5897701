#include "solver.hpp"

#include <array>
#include <cstdint>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace imrl::minigrid::testing {

namespace {

[[nodiscard]] bool succeeded(const step_outcome& out) noexcept { return ((out.events >> task_success) & 1U) != 0; }

/// The agent's pose as one number: its cell index times 4 plus its heading.
[[nodiscard]] std::int32_t pose_of(const world& w) noexcept { return w.agent() * 4 + w.direction(); }
[[nodiscard]] std::int32_t cell_of(std::int32_t pose) noexcept { return pose / 4; }

void put_agent(world& w, std::int32_t pose) noexcept {
  w.place_agent(w.x_of(cell_of(pose)), w.y_of(cell_of(pose)), pose % 4);
}

[[nodiscard]] std::size_t padded_cells(const world& w) {
  return static_cast<std::size_t>(w.stride() * (w.height() + 2 * world::pad));
}

/// Breadth-first search over the agent's poses in a world that walking does not change: turns and
/// forward moves, each stepped with world::step from the pose it starts at. A forward move that
/// ends the episode (lava) is a dead end; one that succeeds (a goal) is recorded, not entered.
class walker {
public:
  void explore(const world& w) {
    scratch_ = w;
    for (const std::int32_t p : order_)
      distance_[static_cast<std::size_t>(p)] = -1;
    order_.clear();
    goal_poses_.clear();
    const std::size_t poses = 4 * padded_cells(w);
    if (distance_.size() < poses) {
      distance_.assign(poses, -1);
      parent_.resize(poses);
      move_.resize(poses);
    }
    const std::int32_t start = pose_of(w);
    distance_[static_cast<std::size_t>(start)] = 0;
    order_.push_back(start);
    for (std::size_t i = 0; i < order_.size(); ++i) {
      const std::int32_t p = order_[i];
      for (const int a : {turn_left, turn_right, forward}) {
        put_agent(scratch_, p);
        const step_outcome out = scratch_.step(a);
        if (out.terminated) {
          if (succeeded(out)) goal_poses_.push_back(p);
          continue;
        }
        const auto q = static_cast<std::size_t>(pose_of(scratch_));
        if (distance_[q] >= 0) continue;
        distance_[q] = distance_[static_cast<std::size_t>(p)] + 1;
        parent_[q] = p;
        move_[q] = static_cast<std::uint8_t>(a);
        order_.push_back(static_cast<std::int32_t>(q));
      }
    }
  }

  /// The poses reached, nearest first.
  [[nodiscard]] const std::vector<std::int32_t>& reached() const noexcept { return order_; }
  /// The poses from which a forward move succeeds, nearest first.
  [[nodiscard]] const std::vector<std::int32_t>& goal_poses() const noexcept { return goal_poses_; }
  [[nodiscard]] int distance(std::int32_t pose) const noexcept { return distance_[static_cast<std::size_t>(pose)]; }

  /// A shortest walk to `pose` (reached) from where the search started.
  [[nodiscard]] std::vector<int> walk_to(std::int32_t pose) const {
    std::vector<int> actions(static_cast<std::size_t>(distance(pose)));
    for (auto k = actions.size(); k > 0; --k) {
      actions[k - 1] = move_[static_cast<std::size_t>(pose)];
      pose = parent_[static_cast<std::size_t>(pose)];
    }
    return actions;
  }

private:
  world scratch_;
  std::vector<int> distance_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint8_t> move_;
  std::vector<std::int32_t> order_;
  std::vector<std::int32_t> goal_poses_;
};

/// The full state of a world as a string: where each item is (which says what is carried and which
/// boxes are open), each door's state and the agent's pose. Nothing else in a world changes: walls,
/// floor, goals and lava stay, doors only change state, and an item's cell is empty once it leaves.
class state_keys {
public:
  explicit state_keys(const world& start) {
    for (int y = 0; y < start.height(); ++y)
      for (int x = 0; x < start.width(); ++x)
        if (start.at(x, y).object == door) doors_.push_back(start.index(x, y));
  }

  [[nodiscard]] std::string of(const world& w) const {
    std::string key;
    key.reserve(2 * w.items().size() + doors_.size() + 3);
    const auto put16 = [&key](std::int32_t v) {
      key.push_back(static_cast<char>(v & 0xff));
      key.push_back(static_cast<char>((v >> 8) & 0xff));
    };
    for (std::size_t slot = 1; slot < w.items().size(); ++slot)
      put16(w.items()[slot].position - gone);
    for (const std::int32_t d : doors_)
      key.push_back(static_cast<char>(w.at(d).state));
    put16(w.agent());
    key.push_back(static_cast<char>(w.direction()));
    return key;
  }

private:
  std::vector<std::int32_t> doors_;
};

/// A lower bound on the steps to success from each cell: the distance, through anything but walls
/// and lava (which never change), to the nearest goal or to the task's target. Entering a goal
/// takes at least that many forward moves; picking up or opening the target takes at least one
/// fewer, then the action. -1 where no success is possible.
[[nodiscard]] std::vector<int> steps_at_least(const world& w, std::int32_t target_cell) {
  std::vector<int> distance(padded_cells(w), -1);
  std::vector<std::int32_t> frontier;
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x)
      if (w.at(x, y).object == goal || w.index(x, y) == target_cell) frontier.push_back(w.index(x, y));
  for (const std::int32_t c : frontier)
    distance[static_cast<std::size_t>(c)] = 0;
  const std::array<std::int32_t, 4> neighbours{1, -1, w.stride(), -w.stride()};
  for (std::size_t i = 0; i < frontier.size(); ++i) {
    const std::int32_t c = frontier[i];
    for (const std::int32_t d : neighbours) {
      const std::int32_t n = c + d; // the border of walls keeps n inside
      const cell& there = w.at(n);
      if (there.object == wall || there.object == lava || distance[static_cast<std::size_t>(n)] >= 0) continue;
      distance[static_cast<std::size_t>(n)] = distance[static_cast<std::size_t>(c)] + 1;
      frontier.push_back(n);
    }
  }
  return distance;
}

/// One search state: the world after a macro (a walk, then `action` at `pose`) from `parent`.
struct node {
  std::int32_t parent = -1; ///< -1 for the start
  std::int32_t pose = 0;
  std::uint8_t action = 0;
  bool success = false;
  int steps = 0;                   ///< primitive steps from the start
  const int* best_steps = nullptr; ///< the fewest steps known to this state (nullptr on success)
};

/// How many free cells a first pass drops a carried item into (the nearest ones).
constexpr int first_pass_drop_cells = 3;
/// A first pass weighs the steps still to go this much more than the steps taken: it finds a plan
/// after far fewer states (a tenth, in ObstructedMaze), one a few steps longer than the shortest.
constexpr int first_pass_weight = 3;

class planner {
public:
  /// Throws std::invalid_argument when a pickup task's target does not lie on the grid.
  explicit planner(const world& start)
      : start_(start), keys_(start),
        target_cell_(start.task() == task_kind::pickup
                         ? start.items()[static_cast<std::size_t>(start.task_target())].position
                     : start.task() == task_kind::open ? start.task_target()
                                                       : -1),
        lower_bound_(steps_at_least(start, target_cell_)) {
    if (start.task() == task_kind::pickup && target_cell_ < 0)
      throw std::invalid_argument("solver: the target to pick up must lie on the grid at the start");
  }

  /// One A* pass; returns the success node, or -1. `exhausted` tells whether the pass ran out of
  /// states rather than out of budget.
  std::int32_t search(bool every_macro, std::size_t budget, std::size_t& expanded, bool& exhausted) {
    nodes_.clear();
    best_.clear();
    weight_ = every_macro ? 1 : first_pass_weight;
    open_ = {};
    exhausted = false;
    if (lower_bound_[static_cast<std::size_t>(start_.agent())] < 0) {
      exhausted = true;
      return -1;
    }
    nodes_.push_back(node{.best_steps = &best_.emplace(keys_.of(start_), 0).first->second});
    open_.push({lower_bound_[static_cast<std::size_t>(start_.agent())], 0, 0});
    for (std::size_t count = 0; !open_.empty();) {
      const entry top = open_.top();
      open_.pop();
      const node n = nodes_[static_cast<std::size_t>(top.node)];
      if (n.success) return top.node;
      if (n.steps > *n.best_steps) continue; // reached again in fewer steps since it was queued
      if (++count > budget) return -1;
      ++expanded;
      expand(top.node, every_macro);
    }
    exhausted = true;
    return -1;
  }

  /// The primitive actions of the macros that lead to `success`, each walk a shortest one.
  [[nodiscard]] std::vector<int> actions_to(std::int32_t success) {
    std::vector<std::int32_t> chain;
    for (std::int32_t i = success; nodes_[static_cast<std::size_t>(i)].parent >= 0;
         i = nodes_[static_cast<std::size_t>(i)].parent)
      chain.push_back(i);
    world w = start_;
    std::vector<int> actions;
    for (auto k = chain.size(); k > 0; --k) {
      const node& m = nodes_[static_cast<std::size_t>(chain[k - 1])];
      walker_.explore(w);
      if (walker_.distance(m.pose) < 0) throw std::logic_error("solver: a macro's pose is out of reach on replay");
      for (const int a : walker_.walk_to(m.pose)) {
        w.step(a);
        actions.push_back(a);
      }
      w.step(m.action);
      actions.push_back(m.action);
    }
    return actions;
  }

private:
  struct entry {
    int estimate; ///< steps so far plus the lower bound still to go, times the pass's weight
    int steps;
    std::int32_t node;
    /// The priority queue's order: the smallest estimate first, then the most steps already done.
    friend bool operator<(const entry& a, const entry& b) {
      return a.estimate != b.estimate ? a.estimate > b.estimate : a.steps < b.steps;
    }
  };

  /// The world at node `index`: the start with each macro's action taken at its pose. Walking
  /// changes nothing but the pose, so the walks need not be stepped again.
  world rebuild(std::int32_t index) const {
    std::vector<std::int32_t> chain;
    for (std::int32_t i = index; nodes_[static_cast<std::size_t>(i)].parent >= 0;
         i = nodes_[static_cast<std::size_t>(i)].parent)
      chain.push_back(i);
    world w = start_;
    for (auto k = chain.size(); k > 0; --k) {
      const node& m = nodes_[static_cast<std::size_t>(chain[k - 1])];
      put_agent(w, m.pose);
      w.step(m.action);
    }
    return w;
  }

  void expand(std::int32_t index, bool every_macro) {
    const world w = rebuild(index);
    const int steps = nodes_[static_cast<std::size_t>(index)].steps;
    walker_.explore(w);
    for (const std::int32_t p : walker_.goal_poses())
      add_success(index, p, forward, steps + walker_.distance(p) + 1);

    // A first pass acts on each cell from the nearest pose only.
    const std::size_t cells = padded_cells(w);
    if (acted_.size() < 3 * cells || ++stamp_ == 0) {
      acted_.assign(3 * cells, 0);
      stamp_ = 1;
    }
    const auto first_time = [&](std::int32_t cell, int slot) {
      std::uint32_t& mark = acted_[static_cast<std::size_t>(slot) * cells + static_cast<std::size_t>(cell)];
      if (mark == stamp_) return false;
      mark = stamp_;
      return true;
    };
    int drop_cells = 0;
    const std::uint8_t held = w.carrying();
    for (const std::int32_t p : walker_.reached()) {
      const auto [dx, dy] = direction_vectors[static_cast<std::size_t>(p % 4)];
      const std::int32_t front = cell_of(p) + dx + dy * w.stride();
      const cell& ahead = w.at(front);
      const int walk = walker_.distance(p);
      if (ahead.object == key || ahead.object == ball || ahead.object == box) {
        if (held == 0 && (every_macro || first_time(front, 0))) add_macro(w, index, p, pickup, steps + walk + 1);
      }
      if (ahead.object == empty && held != 0 &&
          (every_macro || (drop_cells < first_pass_drop_cells && first_time(front, 1)))) {
        ++drop_cells;
        add_macro(w, index, p, drop, steps + walk + 1);
      }
      const bool opens_door =
          ahead.object == door &&
          (ahead.state == door_closed || (ahead.state == door_locked && held != 0 && w.items()[held].object == key &&
                                          w.items()[held].colour == ahead.colour));
      // Only the complete pass closes doors: no family needs it.
      const bool closes_door = ahead.object == door && ahead.state == door_open && every_macro;
      if (opens_door || closes_door || ahead.object == box) {
        if (every_macro || first_time(front, 2)) add_macro(w, index, p, toggle, steps + walk + 1);
      }
    }
  }

  void add_success(std::int32_t parent, std::int32_t pose, int action, int steps) {
    if (steps > start_.max_steps()) return;
    nodes_.push_back(node{parent, pose, static_cast<std::uint8_t>(action), true, steps, nullptr});
    open_.push({steps, steps, static_cast<std::int32_t>(nodes_.size() - 1)});
  }

  void add_macro(const world& w, std::int32_t parent, std::int32_t pose, int action, int steps) {
    world next = w;
    put_agent(next, pose);
    const step_outcome out = next.step(action);
    if (succeeded(out)) return add_success(parent, pose, action, steps);
    if (out.terminated) return;
    // A pickup task's target only leaves its cell by being picked up, which succeeds, or as a box
    // that is opened, after which the task cannot succeed.
    if (start_.task() == task_kind::pickup &&
        next.items()[static_cast<std::size_t>(start_.task_target())].position != target_cell_)
      return;
    const int still = lower_bound_[static_cast<std::size_t>(next.agent())];
    if (still < 0 || steps + still > start_.max_steps()) return;
    const auto [it, inserted] = best_.try_emplace(keys_.of(next), steps);
    if (!inserted) {
      if (it->second <= steps) return;
      it->second = steps;
    }
    nodes_.push_back(node{parent, pose, static_cast<std::uint8_t>(action), false, steps, &it->second});
    open_.push({steps + weight_ * still, steps, static_cast<std::int32_t>(nodes_.size() - 1)});
  }

  const world& start_;
  state_keys keys_;
  std::int32_t target_cell_;
  std::vector<int> lower_bound_;
  std::vector<node> nodes_;
  std::unordered_map<std::string, int> best_;
  std::priority_queue<entry> open_;
  walker walker_;
  std::vector<std::uint32_t> acted_;
  std::uint32_t stamp_ = 0;
  int weight_ = 1;
};

} // namespace

plan_search find_plan(const world& start, std::size_t state_budget) {
  plan_search result;
  planner p(start);
  for (const bool every_macro : {false, true}) {
    bool exhausted = false;
    const std::int32_t success = p.search(every_macro, state_budget, result.expanded, exhausted);
    if (success >= 0) {
      result.actions = p.actions_to(success);
      return result;
    }
    result.exhausted = exhausted && every_macro;
  }
  return result;
}

} // namespace imrl::minigrid::testing
