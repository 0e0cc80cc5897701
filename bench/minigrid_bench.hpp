#pragma once
/// The benchmarks of imrl/minigrid-v1 (bench/README.md, group `minigrid`).

#include "benchmarks.hpp"

namespace imrl::bench {

/// imrl/minigrid-v1 with random actions, the observation built every step and resets included, on
/// DoorKey-8x8, MultiRoom-N6 and KeyCorridorS3R3 (linked in and through its plugin library); the
/// cost of one reset (a new layout and its first observation) of every family; and the same random
/// steps in Farama's MiniGrid (bench/peers/minigrid_farama.py), paired in each repetition, where it
/// can be imported.
void minigrid_rates(const context& ctx, const reporter& report);

} // namespace imrl::bench
