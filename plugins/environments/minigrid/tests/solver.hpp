#pragma once
// A planner for the generation tests: finds a sequence of actions that ends in a world's success
// (the goal entered, the target picked up, the door opened) within its step limit, by searching
// the full state with the world's own dynamics (world::step on copies).

#include "world.hpp"

#include <cstddef>
#include <vector>

namespace imrl::minigrid::testing {

struct plan_search {
  /// The plan found, empty when none was. It is only as good as world::step made it: the caller
  /// replays it to check that it succeeds.
  std::vector<int> actions;
  /// No plan was found and the complete search ran out of states: no plan of at most max_steps
  /// steps exists. False when the search gave up at its state budget instead.
  bool exhausted = false;
  /// Search states expanded, summed over both passes.
  std::size_t expanded = 0;
};

/// A plan from `start` that succeeds within its step limit. The search is A* over macro actions:
/// walk (turns and forward moves, by breadth-first search over the agent's cell and heading) to a
/// pose, then take one action there that changes the world or succeeds. A first pass tries only the
/// likeliest macros (each object from its nearest side, drops into the nearest free cells, no door
/// closing) and leans towards the target, so its plan may be a few steps longer than the shortest;
/// if it finds none, a second pass tries every macro and is exact: it finds a shortest plan, or
/// shows that none exists within max_steps. Each pass stops after `state_budget` expanded states.
/// A pickup task's target must lie on the grid at the start (as in every family).
[[nodiscard]] plan_search find_plan(const world& start, std::size_t state_budget);

} // namespace imrl::minigrid::testing
