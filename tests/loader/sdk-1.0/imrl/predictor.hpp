#pragma once
/// The predictor capability: a learner's model of its salient events, which a motivation signal
/// may query. Offered by learners whose descriptor provides capability "imrl.predictor".

#include <imrl/types.hpp>

namespace imrl {

/// Capability string a learner's descriptor lists in `provides` when it offers a predictor.
inline constexpr const char* predictor_capability = "imrl.predictor";

class predictor {
public:
  /// [between steps, from the thread running the learner] P^{o_e}(next | state): the probability,
  /// under the learner's current model of event `e`'s option, that starting in `state` leads to
  /// the event state `next` (discounted, multi-time). 0 when the learner has no model of `e` yet.
  /// Pure: asking never changes the learner.
  [[nodiscard]] virtual double event_probability(event_id e, state_id state, state_id next) const = 0;

protected:
  ~predictor() = default; // owned by its learner, never deleted through this interface
};

} // namespace imrl
