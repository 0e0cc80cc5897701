#pragma once
/// Eligibility traces kept only where they are alive, for learners whose values are a long array
/// (a table of state-action pairs, the weights of sparse binary features): marking, the update of
/// every traced value, the decay, and dropping a trace once it falls to a threshold, in time
/// proportional to the live traces rather than to the array.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace imrl {

class sparse_traces {
public:
  /// Traces over values [0, size); `capacity` live traces are reserved, so that marking never
  /// allocates while no more are alive.
  sparse_traces(std::size_t size, std::size_t capacity) : slot_(size, -1) { live_.reserve(capacity); }

  /// e(index) <- e(index) + 1 when `accumulating`, else 1 (a replacing trace).
  void mark(std::size_t index, bool accumulating) {
    if (std::int32_t& slot = slot_[index]; slot < 0) {
      slot = static_cast<std::int32_t>(live_.size());
      live_.push_back(traced{index, 1.0});
    } else {
      double& e = live_[static_cast<std::size_t>(slot)].trace;
      e = accumulating ? e + 1.0 : 1.0;
    }
  }

  /// For every live trace: values[index] += step e; e <- decay e; dropped when e <= threshold.
  void update(std::span<double> values, double step, double decay, double threshold) {
    for (std::size_t k = 0; k < live_.size();) {
      traced& t = live_[k];
      values[t.index] += step * t.trace;
      t.trace *= decay;
      if (t.trace > threshold) {
        ++k;
        continue;
      }
      // Drop it: the last trace takes its place and is visited next.
      slot_[t.index] = -1;
      if (k + 1 != live_.size()) {
        t = live_.back();
        slot_[t.index] = static_cast<std::int32_t>(k);
      }
      live_.pop_back();
    }
  }

  /// Every trace to zero (the end of an episode, Watkins' cut after an exploratory action).
  void clear() noexcept {
    for (const traced& t : live_)
      slot_[t.index] = -1;
    live_.clear();
  }

  /// e(index) now; 0 for a value without a trace.
  [[nodiscard]] double trace(std::size_t index) const noexcept {
    const std::int32_t slot = slot_[index];
    return slot < 0 ? 0.0 : live_[static_cast<std::size_t>(slot)].trace;
  }
  /// How many values hold a trace now.
  [[nodiscard]] std::size_t live() const noexcept { return live_.size(); }

private:
  struct traced {
    std::size_t index;
    double trace;
  };

  std::vector<traced> live_;       // the values with a trace, in no particular order
  std::vector<std::int32_t> slot_; // per value: its place in live_, or -1
};

} // namespace imrl
