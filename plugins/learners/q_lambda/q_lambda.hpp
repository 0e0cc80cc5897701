#pragma once
#include <imrl/plugin.hpp>
#include <imrl/random.hpp>
#include <imrl/sparse_traces.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace imrl::q_lambda {

enum class trace_kind : std::uint8_t {
  replacing,    ///< e(s,a) = 1 on a visit
  accumulating, ///< e(s,a) += 1 on a visit
};

/// The parameters of one learner, read from the descriptor's schema (see README.md for ranges).
struct q_lambda_config {
  double alpha;         ///< step size, [0, 1]
  double gamma;         ///< discount per step, [0, 1]
  double lambda;        ///< trace decay per step, [0, 1]
  double epsilon;       ///< probability of a uniformly random action while training, [0, 1]
  double initial_value; ///< every Q(s, a) before learning
  trace_kind traces;
  double trace_threshold; ///< a trace that decays to this or below is dropped, [0, 1]
};

/// Reads a complete, schema-valid params object.
[[nodiscard]] q_lambda_config config_from_json(const nlohmann::json& params);

/// The most pairs that can hold a trace above `threshold` at once, at most `pairs`: a trace
/// starts at 1 (at most 1 / (1 - gamma lambda) when accumulating) and shrinks by gamma lambda per
/// step, and each step starts at most one trace.
[[nodiscard]] std::size_t trace_capacity(const q_lambda_config& config, std::size_t pairs) noexcept;

/// Watkins's Q(lambda) (Watkins 1989; Sutton & Barto 1998, section 7.6), tabular on
/// observation.state, epsilon-greedy while training. Per transition (s, a, r, s'):
///   delta = r_ext + r_int + gamma * (terminated ? 0 : max_a' Q(s',a')) - Q(s,a)
///   e(s,a) = 1 (replacing) or e(s,a) + 1 (accumulating)
///   Q(x,b) += alpha * delta * e(x,b), then e(x,b) *= gamma * lambda, for every traced (x,b)
/// and every trace is cut when the next action is exploratory (not greedy in s'). Only the pairs
/// with a trace above the threshold are kept, in a list, so a step costs the list's length, never
/// the number of states. No skills, no predictor.
class q_lambda_learner final : public learner {
public:
  /// Throws std::invalid_argument when env.state_count or env.action_count is not positive.
  q_lambda_learner(const q_lambda_config& config, const learner_context& ctx);

  void begin_episode(const observation& first) override;
  action_id act(const observation& obs) override;
  void observe(const transition& t) override;
  [[nodiscard]] std::unique_ptr<policy> make_policy(const policy_request& request) const override;
  /// {"states_visited": distinct states seen in an observation so far, "active_traces": pairs
  /// holding a trace now}
  [[nodiscard]] nlohmann::json report() const override;

  /// Q(s, a) as learned so far.
  [[nodiscard]] double value(state_id s, action_id a) const noexcept { return values_[pair_of(s, a)]; }
  /// e(s, a) now; 0 for a pair without a trace.
  [[nodiscard]] double trace(state_id s, action_id a) const noexcept;
  /// The number of pairs holding a trace now.
  [[nodiscard]] std::size_t active_traces() const noexcept { return traces_.live(); }

private:
  [[nodiscard]] std::size_t pair_of(state_id s, action_id a) const noexcept {
    return static_cast<std::size_t>(s) * static_cast<std::size_t>(action_count_) + static_cast<std::size_t>(a);
  }
  [[nodiscard]] std::span<const double> row(state_id s) const noexcept {
    return {values_.data() + pair_of(s, 0), static_cast<std::size_t>(action_count_)};
  }
  void mark_visited(state_id s) noexcept;

  q_lambda_config config_;
  action_id action_count_;
  std::vector<double> values_;        // Q, row-major: the actions of a state are adjacent
  sparse_traces traces_;              // over the pairs of values_
  std::vector<std::uint8_t> visited_; // one flag per state
  std::int64_t states_visited_ = 0;
  rng rng_;
};

/// The evaluation policy of a q_lambda_learner: greedy in its table, with `epsilon` uniformly
/// random actions. Reads the table through a const reference; never changes it.
class greedy_policy final : public policy {
public:
  greedy_policy(const std::vector<double>& values, action_id action_count, double epsilon, std::uint64_t seed) noexcept
      : values_(values), action_count_(action_count), epsilon_(epsilon), rng_(seed) {}

  void begin_episode(const observation&) override {}
  action_id act(const observation& obs) override;

private:
  const std::vector<double>& values_;
  action_id action_count_;
  double epsilon_;
  rng rng_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::q_lambda
