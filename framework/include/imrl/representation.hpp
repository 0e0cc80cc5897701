#pragma once
/// The representation interface (ABI 1.1): the layer between the world and the learner. It maps each
/// observation of the environment to what the learner and the signals read (a state id, dense
/// features, active sparse features), learning online during training and frozen in evaluation.

#include <imrl/environment.hpp>
#include <imrl/types.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

namespace imrl {

/// What a representation yields; fixed once it is created. The host adds the world's actions and
/// events to make the environment_spec that the learner and the signals are created with.
struct encoding_spec {
  state_id state_count = 0;           ///< encoded state ids lie in [0, state_count); 0: none
  std::vector<feature_spec> features; ///< encoded dense features, with their bounds
  feature_index sparse_features = 0;  ///< encoded active indices lie in [0, sparse_features); 0: none
};

/// What a representation is created for. References stay valid for the object's lifetime.
struct representation_context {
  const environment_spec& env; ///< the world's spec: what encode() is given
  std::uint64_t seed = 0;      ///< the layer's own random stream
};

/// A layer. Single-threaded, like an environment: one object is used by one thread at a time.
class representation {
public:
  virtual ~representation() = default;

  /// [any time] What encode() yields; the reference stays valid for the object's lifetime. A layer
  /// that grows (a learned map) declares its bound: state ids never exceed it and never move.
  [[nodiscard]] virtual const encoding_spec& spec() const noexcept = 0;

  /// [training, once per world observation] The layer's view of `world_obs`, learning from it
  /// (a map may add a node). The spans of the result stay valid until the next call on this object.
  virtual observation encode(const observation& world_obs) = 0;

  /// [evaluation, between training steps] The view encode() would give now, without learning:
  /// calling it must change nothing that a later encode() returns. Spans as for encode().
  [[nodiscard]] virtual observation encode_frozen(const observation& world_obs) const = 0;

  /// [between runs] Forget everything learned: afterwards the layer behaves as when created.
  virtual void reset() = 0;

  /// [between steps] A description of what was learned, for reports (e.g. a map's node count).
  [[nodiscard]] virtual nlohmann::json report() const { return nlohmann::json::object(); }
};

} // namespace imrl
