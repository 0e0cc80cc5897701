#pragma once

#include <imrl/outcome_counts.hpp>
#include <imrl/plugin.hpp>

#include <cstddef>
#include <cstdint>

namespace imrl::surprise {

enum class surprise_measure : std::uint8_t {
  surprisal, ///< -ln P(outcome): how improbable the outcome was
  bayesian,  ///< KL(posterior || prior): how much the outcome changed the model
};

/// Which steps are rewarded, and what their outcome is.
enum class surprise_scope : std::uint8_t {
  transitions, ///< every step; the outcome is s_t+1, one of state_count
  events,      ///< steps with salient events; per event, the outcome is "it occurred"
};

/// Where the probabilities come from.
enum class probability_source : std::uint8_t {
  own,     ///< the signal's own Dirichlet count model of the outcome given (s_t, a_t)
  learner, ///< the learner's predictor, P^{o_e}(s_t+1 | s_t): surprisal of events only
};

/// The parameters of one signal, read from the descriptor's schema (see README.md for ranges).
struct surprise_config {
  surprise_measure measure;
  surprise_scope scope;
  probability_source model;
  double prior_mass;        ///< a0 before any count, spread evenly over the outcomes, > 0
  double probability_floor; ///< P below this counts as this in the surprisal, (0, 1]
};

/// Reads a complete, schema-valid params object.
[[nodiscard]] surprise_config config_from_json(const nlohmann::json& params);

/// -ln max(aj / a0, floor): the surprisal of outcome j under the Dirichlet predictive P(j) = aj / a0.
[[nodiscard]] double dirichlet_surprisal(double aj, double a0, double floor) noexcept;

/// KL(Dir(a + e_j) || Dir(a)) = ln(a0 / aj) + psi(aj + 1) - psi(a0 + 1), where a are the
/// concentrations before outcome j is counted, aj > 0 its own and a0 >= aj their sum: the Bayesian
/// surprise of j. Never negative (rounding is clamped at 0).
[[nodiscard]] double dirichlet_bayesian_surprise(double aj, double a0) noexcept;

/// Surprise (Itti & Baldi 2005; Achiam & Sastry 2017): the surprisal or the Bayesian surprise of
/// what a step brought, under a Dirichlet count model of outcomes given (s_t, a_t) learned from the
/// steps before it, or the surprisal under the learner's predictor. See README.md.
class surprise_motivation final : public motivation {
public:
  /// `learner_model` is the learner's predictor (may be null unless config.model is learner) and
  /// must outlive the signal. Throws std::invalid_argument for a combination that cannot work:
  /// see README.md, "Errors".
  surprise_motivation(const surprise_config& config, const environment_spec& env, const predictor* learner_model);

  double reward(const transition& t) override;
  void reset() override;

private:
  [[nodiscard]] double measure(double aj, double a0) const noexcept;
  [[nodiscard]] double learner_reward(const transition& t) const noexcept;
  [[nodiscard]] double event_reward(const transition& t);
  [[nodiscard]] double transition_reward(const transition& t);

  surprise_config config_;
  std::size_t action_count_;
  double prior_per_outcome_; // prior_mass / number of outcomes: state_count, or 2 per event
  const predictor* learner_model_;
  outcome_counts counts_; // own model: per (s, a), the next states or the events that followed
};

const plugin_descriptor& descriptor();

} // namespace imrl::surprise
