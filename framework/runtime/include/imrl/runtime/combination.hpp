#pragma once
/// How one motivation signal's raw reward becomes its share of the combined intrinsic reward:
/// contribution(t) = weight * decay(t) * normalise(raw), summed over the signals of a run.

#include <cstdint>
#include <limits>

namespace imrl::runtime {

enum class normalization : std::uint8_t {
  none,        ///< raw as it is
  running_std, ///< raw / (standard deviation of every raw value so far, this one included)
  min_max,     ///< (raw - min) / (max - min) over every raw value so far, this one included
};

struct decay_schedule {
  enum class kind : std::uint8_t {
    constant,     ///< 1
    exponential,  ///< 2^(-t / time_scale): time_scale is the half-life
    inverse_sqrt, ///< 1 / sqrt(1 + t / time_scale)
  };
  kind schedule = kind::constant;
  double time_scale = 10000.0; ///< environment steps, > 0
};

/// The running state of one signal's normalisation and decay within one run. Allocation-free.
class signal_combiner {
public:
  signal_combiner(double weight, normalization norm, decay_schedule decay) noexcept
      : weight_(weight), norm_(norm), decay_(decay) {}

  /// The signal's contribution at training step `step` (from 0) for raw reward `raw`.
  double contribution(double raw, std::int64_t step) noexcept;

  /// decay(t) alone.
  [[nodiscard]] double decay_factor(std::int64_t step) const noexcept;

private:
  double normalized(double raw) noexcept;

  double weight_;
  normalization norm_;
  decay_schedule decay_;
  // Welford's running mean and sum of squared deviations, and the running range.
  std::int64_t count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
};

} // namespace imrl::runtime
