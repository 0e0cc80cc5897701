#pragma once
/// The environment interface: what a world plugin implements.

#include <imrl/types.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace imrl {

/// One named numeric component of the feature view, with its bounds (inclusive).
struct feature_spec {
  std::string name;
  double low = 0.0;
  double high = 1.0;
};

/// Everything about an environment that is fixed once it is created. Declared once, read by the
/// host to size tables, validate actions and name salient events in the results. The same struct
/// tells a learner and the signals what they are given: with a representation, the host fills it
/// with the layer's output (state_count, features, sparse_features) and the world's actions and
/// events.
struct environment_spec {
  /// observation.state lies in [0, state_count); 0: no tabular view (the descriptor's `yields`
  /// then omits state_ids, and observation.state is always 0).
  state_id state_count = 0;
  action_id action_count = 0;             ///< actions are [0, action_count)
  std::vector<std::string> action_names;  ///< one per action, for reports
  std::vector<feature_spec> features;     ///< observation.features has exactly these entries
  std::vector<std::string> events;        ///< the salient-event catalogue; at most max_events
  /// ABI 1.1: observation.active holds indices in [0, sparse_features); 0: no sparse features.
  feature_index sparse_features = 0;
};

/// The result of one step. `observation.features` stays valid until the next call on the same
/// environment object.
struct step_result {
  observation obs;
  double reward_ext = 0.0;
  event_set events;
  bool terminated = false; ///< reached a terminal state: call reset() before stepping again
  bool truncated = false;  ///< cut short (time limit, kidnap): call reset() before stepping again
};

/// What an environment object yields: its descriptor's `yields`, less state ids when its spec
/// declares no states. A world whose tabular view depends on its parameters (imrl/minigrid-v1 has
/// state ids only for fixed layouts) says in its descriptor that it can yield them, and each
/// object's spec says whether this one does.
[[nodiscard]] constexpr std::uint32_t instance_yields(std::uint32_t descriptor_yields,
                                                      const environment_spec& spec) noexcept {
  return spec.state_count > 0 ? descriptor_yields : descriptor_yields & ~observation_parts::state_ids;
}

/// A world. Single-threaded: one object is used by one thread at a time; distinct objects are
/// independent and may be used concurrently.
class environment {
public:
  virtual ~environment() = default;

  /// [any time] The fixed description; the reference stays valid for the object's lifetime.
  [[nodiscard]] virtual const environment_spec& spec() const noexcept = 0;

  /// [any time] Starts an episode. With a seed the environment's random stream restarts from it;
  /// without one it goes on, as in Gymnasium: seed once, then reset freely.
  virtual observation reset(std::optional<std::uint64_t> seed = std::nullopt) = 0;

  /// [after reset, until terminated or truncated] Applies a primitive action. Throws
  /// std::invalid_argument for an action outside [0, action_count) and std::logic_error when
  /// called before reset() or after the episode ended.
  virtual step_result step(action_id action) = 0;
};

} // namespace imrl
