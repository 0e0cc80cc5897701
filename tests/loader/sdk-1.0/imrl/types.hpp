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

/// What an environment shows the agent. `state` is the tabular view; `features` the same state as
/// numbers (see environment_spec::features), a view into storage owned by whoever produced it.
struct observation {
  state_id state = 0;
  std::span<const double> features;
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
};

} // namespace imrl
