#pragma once
/// The MiniGrid environments by Farama's names (without "MiniGrid-" and "-v0"), each with its grid
/// size, step limit, sight rule and layout generator. Generators follow each family's _gen_grid
/// rule for rule, drawing from imrl's random streams instead of numpy's.

#include "world.hpp"

#include <imrl/random.hpp>

#include <cstdint>
#include <span>
#include <string_view>

namespace imrl::minigrid {

enum class generator_kind : std::uint8_t {
  empty,
  four_rooms,
  door_key,
  multi_room,
  key_corridor,
  unlock,
  unlock_pickup,
  blocked_unlock_pickup,
  obstructed_maze_1d, ///< ObstructedMaze-1Dl, -1Dlh, -1Dlhb
  obstructed_maze_full, ///< -2Dl, -2Dlh, -2Dlhb and -Full (v1's order of placement, see docs)
  crossing,
  lava_gap,
};

/// Whether an ObstructedMaze's keys are hidden in boxes and its doors blocked by balls.
enum maze_flags : std::uint8_t { key_in_box = 1, blocked = 2 };

struct family {
  std::string_view name;
  generator_kind kind;
  /// The family's numbers, as its registration gives them: size (Empty, DoorKey, Crossing, LavaGap,
  /// KeyCorridor's room size); for MultiRoom min rooms, max rooms, max room size; for KeyCorridor
  /// rows; for Empty 1 = random start; for Crossing the crossings and 1 = lava; for ObstructedMaze
  /// its maze_flags, quarters, agent room x and rooms visited.
  std::array<int, 4> p{};
  std::int64_t max_steps = 0;
  bool see_through_walls = false;
};

/// Every family, in the order docs/minigrid.md lists them.
[[nodiscard]] std::span<const family> families() noexcept;
/// The family named `name`, or nullptr.
[[nodiscard]] const family* find_family(std::string_view name) noexcept;
/// Whether success in `f` is a task of its own (picking up the target, opening the door) rather
/// than entering a goal cell.
[[nodiscard]] bool has_own_task(const family& f) noexcept;
/// A new layout of `f` from `random`, step count 0.
[[nodiscard]] world generate(const family& f, rng& random);

} // namespace imrl::minigrid
