#pragma once
/// The benchmarks of the continuous playworld and its grid layer (bench/README.md, group `continuous`).

#include "benchmarks.hpp"

namespace imrl::bench {

/// imrl/continuous-playworld-v1 alone with random actions (linked in, through its plugin library,
/// with the screen), imrl/grid-v1's encodings, and the paper's agent over the grid through plugins.
void continuous_rates(const context& ctx, const reporter& report);

} // namespace imrl::bench
