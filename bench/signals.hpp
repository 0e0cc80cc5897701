#pragma once
/// The feature-space motivation signals' benchmarks (docs/performance.md): each signal's cost per
/// step on 16 features with hidden layers of 64, and random network distillation against the same
/// network written with PyTorch (bench/peers/rnd_torch.py), timed in the same run.

#include "benchmarks.hpp"

namespace imrl::bench {

void feature_signal_costs(const context& ctx, const reporter& report);

} // namespace imrl::bench
