#pragma once
// What the suite puts around the plugin it checks: the other components of an experiment (the
// check world, a random learner with a predictor), a predictor for motivation signals, and the
// random transitions a signal is fed.

#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <array>
#include <cstdint>

namespace imrl::conformance::detail {

/// Descriptors of the check world and of a learner that acts uniformly at random and provides a
/// predictor (stand_in_predictor): the environment and learner of the manifests in which the suite
/// validates the parameters of the plugin it checks.
[[nodiscard]] const plugin_descriptor& check_world_descriptor();
[[nodiscard]] const plugin_descriptor& check_learner_descriptor();

/// A predictor whose answers are a fixed pseudo-random function of (event, state, next), in [0, 1],
/// and which counts how often it is asked. One object is asked from one thread.
class stand_in_predictor final : public predictor {
public:
  [[nodiscard]] double event_probability(event_id e, state_id state, state_id next) const override;
  [[nodiscard]] std::uint64_t questions() const noexcept { return questions_; }

private:
  mutable std::uint64_t questions_ = 0;
};

/// The environment a motivation signal is created for: 25 states (a 5 x 5 grid), four actions, the
/// two coordinates as features in [0, 1], and the events light_on, door_open and bell; or the same
/// world with no salient events at all.
[[nodiscard]] const environment_spec& signal_world_spec();
[[nodiscard]] const environment_spec& eventless_world_spec();

/// Random transitions of an episode-structured run in one of the two worlds above: each step's
/// s_t is the previous step's s_t+1 (a new start after a terminated or truncated step), each
/// catalogued event occurs with probability `event_probability`, the extrinsic reward is the
/// world's cost of living plus 1 on a bell, and the feature views stay valid until the next call.
class transition_stream {
public:
  transition_stream(const environment_spec& spec, std::uint64_t seed, double event_probability);
  const transition& next() noexcept;

private:
  observation observe(state_id s, std::size_t buffer) noexcept;

  const environment_spec& spec_;
  rng rng_;
  double event_probability_;
  transition current_;
  bool episode_over_ = true;
  std::size_t newest_ = 0; // the buffer holding the last s_t+1's features
  std::array<std::array<double, 2>, 2> features_{};
};

} // namespace imrl::conformance::detail
