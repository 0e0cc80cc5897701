#pragma once
/// The learner interface: an agent that acts and learns from transitions.

#include <imrl/environment.hpp>
#include <imrl/policy.hpp>
#include <imrl/predictor.hpp>
#include <imrl/types.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>

namespace imrl {

/// What a learner is created for. References stay valid for the learner's lifetime.
struct learner_context {
  const environment_spec& env;
  std::uint64_t seed = 0; ///< the learner's own random stream
};

/// Training protocol, driven by the host, one thread at a time:
///   begin_episode(s0); then per step: a = act(s); env.step(a); signals; observe(transition);
///   and begin_episode again after a terminated or truncated step.
class learner {
public:
  virtual ~learner() = default;

  /// [training] A new episode starts in `first`: drop whatever option or trace was running.
  virtual void begin_episode(const observation& first) = 0;

  /// [training] The primitive action to take in `obs` (the state of the last transition's
  /// next_obs, or the episode's first observation). May advance the learner's random stream.
  virtual action_id act(const observation& obs) = 0;

  /// [training, after act] Learns from the step just taken, whose reward_int is final.
  virtual void observe(const transition& t) = 0;

  /// [between steps] The evaluation mode: a policy that reads, never writes, what was learned.
  /// Returns nullptr when this learner cannot provide what is asked (a skill it has not formed, or
  /// skills at all when it does not provide skill_policy_capability).
  [[nodiscard]] virtual std::unique_ptr<policy> make_policy(const policy_request& request) const = 0;

  /// [any time] The predictor capability, or nullptr. Owned by the learner.
  [[nodiscard]] virtual const predictor* get_predictor() const noexcept { return nullptr; }

  /// [between steps] A description of what was learned, for reports (for example the options
  /// and their initiation sets). Not on the hot path.
  [[nodiscard]] virtual nlohmann::json report() const { return nlohmann::json::object(); }
};

} // namespace imrl
