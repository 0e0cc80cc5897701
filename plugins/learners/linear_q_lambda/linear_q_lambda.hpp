#pragma once
#include <imrl/plugin.hpp>
#include <imrl/random.hpp>
#include <imrl/sparse_traces.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace imrl::linear_q_lambda {

enum class input_kind : std::uint8_t {
  dense,  ///< observation.features, phi(s) = the feature values
  sparse, ///< observation.active, phi(s) = 1 on the active indices, 0 elsewhere
};

enum class trace_kind : std::uint8_t {
  replacing,    ///< e(i, a) = phi_i(s) for every feature with phi_i(s) != 0
  accumulating, ///< e(i, a) += phi_i(s)
};

/// The parameters of one learner, read from the descriptor's schema (see README.md for ranges).
struct linear_q_lambda_config {
  double alpha;   ///< step size, divided by |phi(s)|^2 (the active count for binary features)
  double gamma;   ///< discount per step, [0, 1]
  double lambda;  ///< trace decay per step, [0, 1]
  double epsilon; ///< probability of a uniformly random action while training, [0, 1]
  double initial_weight;
  trace_kind traces;
  double trace_threshold; ///< sparse input: a trace that decays to this or below is dropped
  std::uint8_t input;     ///< 0 auto, 1 dense, 2 sparse: the schema's choice index
};

/// Reads parameters (validated again against the schema).
[[nodiscard]] linear_q_lambda_config config_from_json(const nlohmann::json& params);

/// Watkins's Q(lambda) with linear action values Q(s, a) = w_a . phi(s) (Sutton & Barto 2018,
/// section 12.10), epsilon-greedy while training. Per transition (s, a, r, s'):
///   delta = r_ext + r_int + gamma * (terminated ? 0 : max_a' Q(s', a')) - Q(s, a)
///   e(., a) = phi(s) where phi(s) != 0 (replacing), or e(., a) += phi(s) (accumulating)
///   w += alpha / |phi(s)|^2 * delta * e, then e *= gamma * lambda
/// and every trace is cut when the next action is exploratory. Sparse input keeps only the traced
/// weights in a list, so a step costs the traces' count, never the number of features.
class linear_q_lambda_learner final : public learner {
public:
  /// Throws std::invalid_argument when the spec has no actions or not the input asked for.
  linear_q_lambda_learner(const linear_q_lambda_config& config, const learner_context& ctx);

  void begin_episode(const observation& first) override;
  action_id act(const observation& obs) override;
  void observe(const transition& t) override;
  [[nodiscard]] std::unique_ptr<policy> make_policy(const policy_request& request) const override;
  /// {"input": "dense" | "sparse", "features": n, "active_traces": traced weights now}
  [[nodiscard]] nlohmann::json report() const override;

  [[nodiscard]] input_kind input() const noexcept { return input_; }
  /// w_a[i] as learned so far.
  [[nodiscard]] double weight(std::size_t feature, action_id a) const noexcept { return weights_(a, feature); }
  /// e(i, a) now; 0 without a trace.
  [[nodiscard]] double trace(std::size_t feature, action_id a) const noexcept;
  /// Q(obs, a) as learned so far.
  [[nodiscard]] double value(const observation& obs, action_id a);
  /// Weights holding a trace now (sparse input), or every weight with a nonzero trace (dense).
  [[nodiscard]] std::size_t active_traces() const noexcept;

  using weight_matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;

private:
  void cut_traces() noexcept;
  /// Fills values_ with Q(obs, .) and returns it.
  std::span<const double> values_of(const observation& obs);

  linear_q_lambda_config config_;
  input_kind input_;
  action_id action_count_;
  std::size_t feature_count_;
  // Column i holds feature i's weight for every action, so the values of a sparse observation are
  // a sum of adjacent columns.
  weight_matrix weights_;
  weight_matrix dense_traces_;        // dense input: the same shape as weights_
  sparse_traces traces_;              // sparse input: over the weights
  Eigen::VectorXd values_;            // scratch: Q(s, .)
  rng rng_;
};

/// Q(obs, .) into `out` (size action_count), for either input.
void action_values(const linear_q_lambda_learner::weight_matrix& weights, input_kind input, const observation& obs,
                   Eigen::VectorXd& out);

/// The evaluation policy: greedy in the learner's weights, with `epsilon` uniformly random actions.
/// Reads the weights through a const reference; never changes them.
class greedy_policy final : public policy {
public:
  greedy_policy(const linear_q_lambda_learner::weight_matrix& weights, input_kind input, double epsilon,
                std::uint64_t seed)
      : weights_(weights), input_(input), epsilon_(epsilon), values_(weights.rows()), rng_(seed) {}

  void begin_episode(const observation&) override {}
  action_id act(const observation& obs) override;

private:
  const linear_q_lambda_learner::weight_matrix& weights_;
  input_kind input_;
  double epsilon_;
  Eigen::VectorXd values_;
  rng rng_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::linear_q_lambda
