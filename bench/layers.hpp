#pragma once
/// The benchmarks of the learned layers and the linear learner (bench/README.md, group `layers`).

#include "benchmarks.hpp"

namespace imrl::bench {

/// imrl/tile-coding-v1's encodings alone, imrl/linear-q-lambda-v1 over its 8 tilings on the
/// continuous playworld (linked in), the whole layered agent with imrl/rnd-v1 through `imrl run`,
/// and imrl/growing-map-v1's cost per step at 100, 1,000 and 10,000 nodes.
void layer_rates(const context& ctx, const reporter& report);

} // namespace imrl::bench
