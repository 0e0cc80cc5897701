#pragma once
#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace imrl::q_learning {

/// The parameters of one learner, read from the descriptor's schema (see README.md for ranges).
struct q_learning_config {
  double alpha;         ///< step size, [0, 1]
  double gamma;         ///< discount per step, [0, 1]
  double epsilon;       ///< probability of a uniformly random action while training, [0, 1]
  double initial_value; ///< every Q(s, a) before learning
};

/// Reads a complete, schema-valid params object.
[[nodiscard]] q_learning_config config_from_json(const nlohmann::json& params);

/// Action values in one contiguous block, row-major: the actions of a state are adjacent.
class q_table {
public:
  q_table(state_id state_count, action_id action_count, double initial_value);

  [[nodiscard]] std::span<const double> row(state_id s) const noexcept {
    return {values_.data() + offset(s), static_cast<std::size_t>(action_count_)};
  }
  [[nodiscard]] std::span<double> row(state_id s) noexcept {
    return {values_.data() + offset(s), static_cast<std::size_t>(action_count_)};
  }

private:
  [[nodiscard]] std::size_t offset(state_id s) const noexcept {
    return static_cast<std::size_t>(s) * static_cast<std::size_t>(action_count_);
  }
  std::vector<double> values_;
  action_id action_count_;
};

/// With probability `epsilon` a uniformly random action, else argmax_with_random_ties(values, random).
[[nodiscard]] action_id epsilon_greedy_action(std::span<const double> values, double epsilon,
                                              rng& random) noexcept;

/// Tabular Q-learning (Watkins 1989) on observation.state, epsilon-greedy while training:
///   Q(s,a) <- Q(s,a) + alpha (r_ext + r_int + gamma * (terminated ? 0 : max_a' Q(s',a')) - Q(s,a)).
/// A truncated step still bootstraps from s'. No skills, no predictor.
class q_learner final : public learner {
public:
  /// Throws std::invalid_argument when env.state_count or env.action_count is not positive.
  q_learner(const q_learning_config& config, const learner_context& ctx);

  void begin_episode(const observation& first) override;
  action_id act(const observation& obs) override;
  void observe(const transition& t) override;
  [[nodiscard]] std::unique_ptr<policy> make_policy(const policy_request& request) const override;
  /// {"states_visited": number of distinct states seen in an observation so far}
  [[nodiscard]] nlohmann::json report() const override;

  /// Q(s, a) as learned so far.
  [[nodiscard]] double value(state_id s, action_id a) const noexcept {
    return table_.row(s)[static_cast<std::size_t>(a)];
  }

private:
  void mark_visited(state_id s) noexcept;

  q_learning_config config_;
  q_table table_;
  std::vector<std::uint8_t> visited_; // one flag per state
  std::int64_t states_visited_ = 0;
  rng rng_;
};

/// The evaluation policy of a q_learner: greedy in its table, with `epsilon` uniformly random
/// actions. Reads the table through a const reference; never changes it.
class greedy_policy final : public policy {
public:
  greedy_policy(const q_table& table, double epsilon, std::uint64_t seed) noexcept
      : table_(table), epsilon_(epsilon), rng_(seed) {}

  void begin_episode(const observation&) override {}
  action_id act(const observation& obs) override;

private:
  const q_table& table_;
  double epsilon_;
  rng rng_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::q_learning
