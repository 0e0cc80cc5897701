#include <imrl/runtime/combination.hpp>

#include <cmath>

namespace imrl::runtime {
namespace {
// Below this spread a signal is taken as constant: dividing by it would only amplify rounding.
constexpr double negligible_spread = 1e-12;
} // namespace

double signal_combiner::decay_factor(std::int64_t step) const noexcept {
  const double t = static_cast<double>(step);
  switch (decay_.schedule) {
  case decay_schedule::kind::constant:
    return 1.0;
  case decay_schedule::kind::exponential:
    return std::exp2(-t / decay_.time_scale);
  case decay_schedule::kind::inverse_sqrt:
    return 1.0 / std::sqrt(1.0 + t / decay_.time_scale);
  }
  return 1.0;
}

double signal_combiner::normalized(double raw) noexcept {
  switch (norm_) {
  case normalization::none:
    return raw;
  case normalization::running_std: {
    ++count_;
    const double delta = raw - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta * (raw - mean_);
    const double sd = count_ > 1 ? std::sqrt(m2_ / static_cast<double>(count_ - 1)) : 0.0;
    return sd > negligible_spread ? raw / sd : raw;
  }
  case normalization::min_max: {
    min_ = std::fmin(min_, raw);
    max_ = std::fmax(max_, raw);
    const double range = max_ - min_;
    return range > negligible_spread ? (raw - min_) / range : 0.0;
  }
  }
  return raw;
}

double signal_combiner::contribution(double raw, std::int64_t step) noexcept {
  return weight_ * decay_factor(step) * normalized(raw);
}

} // namespace imrl::runtime
