#pragma once
/// Vocabulary shared by every interface: ids, observations, salient-event sets, transitions.

#include <bit>
#include <cstdint>
#include <span>

namespace imrl {

/// Index of a discrete state, in [0, environment_spec::state_count).
using state_id = std::int64_t;
/// Index of a primitive action, in [0, environment_spec::action_count).
using action_id = std::int32_t;
/// Index of a salient event in its environment's catalogue, in [0, max_events).
using event_id = std::int32_t;

/// An environment declares at most this many salient events, so a step's events fit one word.
inline constexpr event_id max_events = 64;

/// The salient events that occurred in one step: a bitset over the environment's catalogue.
/// Trivially copyable and allocation-free, so it travels on the hot path by value.
class event_set {
public:
  constexpr event_set() noexcept = default;
  constexpr explicit event_set(std::uint64_t bits) noexcept : bits_(bits) {}

  [[nodiscard]] constexpr bool contains(event_id e) const noexcept { return (bits_ >> e) & 1U; }
  constexpr void insert(event_id e) noexcept { bits_ |= std::uint64_t{1} << e; }
  constexpr void erase(event_id e) noexcept { bits_ &= ~(std::uint64_t{1} << e); }
  [[nodiscard]] constexpr bool empty() const noexcept { return bits_ == 0; }
  [[nodiscard]] constexpr int size() const noexcept { return std::popcount(bits_); }
  [[nodiscard]] constexpr std::uint64_t bits() const noexcept { return bits_; }

  /// Calls f(event_id) for each event in the set, in increasing id order.
  template <class F> constexpr void for_each(F&& f) const {
    for (std::uint64_t b = bits_; b != 0; b &= b - 1) f(static_cast<event_id>(std::countr_zero(b)));
  }

  friend constexpr bool operator==(event_set, event_set) noexcept = default;

private:
  std::uint64_t bits_ = 0;
};

/// Index of a sparse binary feature (a tile of a tile coder), in [0, environment_spec::sparse_features).
using feature_index = std::uint32_t;

/// The parts an observation can carry (ABI 1.1). A descriptor says which of them an environment or
/// a representation yields, and which of them a learner, a signal or a representation can read.
namespace observation_parts {
inline constexpr std::uint32_t none = 0;
inline constexpr std::uint32_t state_ids = 1U << 0;       ///< observation::state (tabular)
inline constexpr std::uint32_t dense_features = 1U << 1;  ///< observation::features
inline constexpr std::uint32_t sparse_features = 1U << 2; ///< observation::active
} // namespace observation_parts

/// What an environment (or a representation, for the learner) shows the agent: `state` is the
/// tabular view (0 when the spec declares no states), `features` the state as numbers (see
/// environment_spec::features), `active` the indices of the active sparse binary features, in
/// increasing order without repeats, never densified (ABI 1.1). Each span views storage owned by
/// whoever produced the observation.
struct observation {
  state_id state = 0;
  std::span<const double> features;
  std::span<const feature_index> active;
};

/// One step as the learner and the motivation signals see it. Extrinsic and intrinsic reward are
/// separate all the way: signals are asked before the learner, with `reward_int` still 0.
struct transition {
  observation obs;           ///< s_t
  action_id action = 0;      ///< a_t, a primitive action
  observation next_obs;      ///< s_t+1
  double reward_ext = 0.0;   ///< the environment's reward for this step
  double reward_int = 0.0;   ///< the combined intrinsic reward (0 while signals are asked)
  event_set events;          ///< salient events that occurred in this step
  bool terminated = false;   ///< s_t+1 is terminal: no value beyond it
  bool truncated = false;    ///< the episode was cut (time limit, kidnap): s_t+1 still has value
  std::int64_t step = 0;     ///< index of this step in the run, from 0, in environment steps
  /// ABI 1.1: the environment's own observations. With a representation, obs and next_obs are the
  /// layer's output and these the world's raw observations; without one, the same as obs/next_obs.
  observation world_obs;
  observation world_next_obs;
};

} // namespace imrl
