#pragma once
/// A frozen policy: how a learner acts during evaluation, without learning.

#include <imrl/types.hpp>

#include <cstdint>

namespace imrl {

/// Capability string a learner lists in `provides` when it can run the skill (option) of an event.
inline constexpr const char* skill_policy_capability = "imrl.skill-policy";

/// What to evaluate: the learner's own choice of behaviour, or the skill learned for one event.
struct policy_request {
  enum class kind : std::uint8_t { behavior, skill };
  kind what = kind::behavior;
  event_id event = 0;       ///< with kind::skill: whose skill
  double epsilon = 0.0;     ///< probability of a uniformly random primitive action per step
  std::uint64_t seed = 0;   ///< for the policy's own random choices
};

/// A policy reads what its learner has learned and never writes it: it is created by a const
/// member of the learner, keeps its own execution state (for example the running option), and must
/// not outlive its learner nor be used while the learner learns.
class policy {
public:
  virtual ~policy() = default;
  /// Starts an episode in `first`; forgets any running option.
  virtual void begin_episode(const observation& first) = 0;
  /// The primitive action to take in `obs`.
  virtual action_id act(const observation& obs) = 0;
};

} // namespace imrl
