#pragma once
/// The copy of an observation that a caller of a world or a layer keeps, checked against the
/// producer's spec: the runner's, and the Python package's worlds.

#include <imrl/runtime/loader.hpp>
#include <imrl/types.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::runtime {

/// Copies an observation into storage the runner owns: an environment's or a layer's views are
/// only valid until its next call, and the transition needs both s_t and s_t+1. Refuses what lies
/// outside the producer's spec: a state id past state_count (or other than 0 without states), a
/// feature count other than the spec's, an infinite or NaN feature, active indices that are not
/// increasing or reach sparse_features.
class observation_buffer {
public:
  observation_buffer(state_id state_count, std::size_t feature_count, feature_index sparse_features)
      : state_count_(state_count), state_bound_(std::max<state_id>(state_count, 1)), features_(feature_count),
        sparse_features_(sparse_features) {
    active_.reserve(std::min<std::size_t>(sparse_features, initial_active_room));
  }
  /// `call` ("reset", "step", "encode", ...) of `producer` returned `o`.
  observation hold(const observation& o, std::string_view producer, const char* call, std::int64_t step) {
    if (static_cast<std::uint64_t>(o.state) >= static_cast<std::uint64_t>(state_bound_)) {
      throw plugin_error(std::string(producer), call,
                         state_count_ == 0
                             ? fmt::format("returned state {}, but its spec declares no states (state 0)", o.state)
                             : fmt::format("returned state {}, outside [0, {})", o.state, state_bound_),
                         step);
    }
    if (o.features.size() != features_.size()) {
      throw plugin_error(
          std::string(producer), call,
          fmt::format("returned {} features, but its spec declares {}", o.features.size(), features_.size()), step);
    }
    // One test for the whole row, without a branch per feature; the tests are independent of each
    // other (a running sum of x * 0 would chain a floating-point addition through every feature).
    bool finite = true;
    for (std::size_t i = 0; i < features_.size(); ++i) {
      features_[i] = o.features[i];
      finite &= std::isfinite(o.features[i]);
    }
    if (!finite) {
      const auto bad = std::find_if(features_.begin(), features_.end(), [](double x) { return !std::isfinite(x); });
      throw plugin_error(
          std::string(producer), call,
          fmt::format("returned a non-finite observation (feature {} is {})", bad - features_.begin(), *bad), step);
    }
    hold_active(o.active, producer, call, step);
    return observation{o.state, features_, active_};
  }

private:
  // Room for this many active indices is taken up front (a tile coder's tilings); more grows the
  // buffer once, on the first observation that needs it.
  static constexpr std::size_t initial_active_room = 64;

  void hold_active(std::span<const feature_index> active, std::string_view producer, const char* call,
                   std::int64_t step) {
    active_.assign(active.begin(), active.end());
    // As for the features: one test for the whole list. Each index must exceed the one before it
    // (so the list is increasing, without repeats) and lie below sparse_features.
    bool ordered = true;
    std::int64_t previous = -1;
    for (const feature_index i : active_) {
      ordered &= static_cast<std::int64_t>(i) > previous;
      previous = i;
    }
    ordered &= previous < static_cast<std::int64_t>(sparse_features_);
    if (!ordered) {
      const auto bad = std::adjacent_find(active_.begin(), active_.end(), std::greater_equal<>());
      throw plugin_error(
          std::string(producer), call,
          bad != active_.end()
              ? fmt::format("returned active indices out of order ({} then {}); they must be increasing", *bad, bad[1])
              : fmt::format("returned active index {}, outside [0, {})", active_.back(), sparse_features_),
          step);
    }
  }

  state_id state_count_;
  state_id state_bound_; // state_count, or 1 without states: state 0 only
  std::vector<double> features_;
  feature_index sparse_features_;
  std::vector<feature_index> active_;
};

} // namespace imrl::runtime
