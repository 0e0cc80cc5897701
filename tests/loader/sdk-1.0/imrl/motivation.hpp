#pragma once
/// The motivation-signal interface: turns a transition into an intrinsic reward.

#include <imrl/environment.hpp>
#include <imrl/predictor.hpp>
#include <imrl/types.hpp>

#include <cstdint>

namespace imrl {

/// What a signal is created for. References stay valid for the signal's lifetime.
struct motivation_context {
  const environment_spec& env;
  /// The learner's predictor, or nullptr when it has none. A signal whose descriptor requires
  /// predictor_capability is never created with nullptr: the host refuses the manifest first.
  const predictor* learner_predictor = nullptr;
  std::uint64_t seed = 0; ///< the signal's own random stream
};

class motivation {
public:
  virtual ~motivation() = default;

  /// [training, once per step, before the learner observes the step] The intrinsic reward of `t`
  /// (t.reward_int is 0 here). The learner's predictor still holds the model from before this
  /// step, so "surprise before learning" comes out right. Must be finite.
  virtual double reward(const transition& t) = 0;

  /// [between runs] Forget everything learned: afterwards the signal behaves as when created.
  virtual void reset() = 0;
};

} // namespace imrl
