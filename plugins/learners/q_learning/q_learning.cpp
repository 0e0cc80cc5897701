#include "q_learning.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace imrl::q_learning {

namespace {

constexpr param_spec schema[] = {
    {.name = "alpha",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .description = "Step size of the Q-learning update"},
    {.name = "gamma",
     .type = param_type::real,
     .default_json = "0.99",
     .min = 0.0,
     .max = 1.0,
     .unit = "per step",
     .description = "Discount factor applied to the value of the next state, once per environment step"},
    {.name = "epsilon",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .unit = "probability per step",
     .description = "Probability of a uniformly random action while training; otherwise the greedy "
                    "action, ties broken uniformly at random"},
    {.name = "initial_value",
     .type = param_type::real,
     .default_json = "0.0",
     .unit = "return",
     .description = "Value of every Q(s, a) before learning; above the achievable return it makes "
                    "the agent explore optimistically"},
};

// Checked before any member is built, so a bad spec never reaches the table's allocation.
const environment_spec& checked(const environment_spec& env) {
  if (env.state_count <= 0)
    throw std::invalid_argument("q-learning needs a discrete state space, but the environment declares " +
                                std::to_string(env.state_count) + " states.");
  if (env.action_count <= 0)
    throw std::invalid_argument("q-learning needs at least one action, but the environment declares " +
                                std::to_string(env.action_count) + " actions.");
  return env;
}

} // namespace

q_learning_config config_from_json(const nlohmann::json& params) {
  return q_learning_config{
      .alpha = params.at("alpha").get<double>(),
      .gamma = params.at("gamma").get<double>(),
      .epsilon = params.at("epsilon").get<double>(),
      .initial_value = params.at("initial_value").get<double>(),
  };
}

q_table::q_table(state_id state_count, action_id action_count, double initial_value)
    : values_(static_cast<std::size_t>(state_count) * static_cast<std::size_t>(action_count), initial_value),
      action_count_(action_count) {}

action_id epsilon_greedy_action(std::span<const double> values, double epsilon, rng& random) noexcept {
  if (random.bernoulli(epsilon)) return static_cast<action_id>(random.below(values.size()));
  return static_cast<action_id>(argmax_with_random_ties(values, random));
}

q_learner::q_learner(const q_learning_config& config, const learner_context& ctx)
    : config_(config), table_(checked(ctx.env).state_count, ctx.env.action_count, config.initial_value),
      visited_(static_cast<std::size_t>(ctx.env.state_count), 0), rng_(ctx.seed) {}

void q_learner::mark_visited(state_id s) noexcept {
  auto& flag = visited_[static_cast<std::size_t>(s)];
  states_visited_ += flag == 0 ? 1 : 0;
  flag = 1;
}

void q_learner::begin_episode(const observation& first) { mark_visited(first.state); }

action_id q_learner::act(const observation& obs) {
  return epsilon_greedy_action(table_.row(obs.state), config_.epsilon, rng_);
}

void q_learner::observe(const transition& t) {
  mark_visited(t.obs.state);
  mark_visited(t.next_obs.state);
  const auto next = table_.row(t.next_obs.state);
  // Only a terminal s' has no value beyond it; a truncated episode was cut, so s' is bootstrapped.
  const double next_value = t.terminated ? 0.0 : *std::max_element(next.begin(), next.end());
  double& q = table_.row(t.obs.state)[static_cast<std::size_t>(t.action)];
  q += config_.alpha * (t.reward_ext + t.reward_int + config_.gamma * next_value - q);
}

std::unique_ptr<policy> q_learner::make_policy(const policy_request& request) const {
  if (request.what != policy_request::kind::behavior) return nullptr;
  return std::make_unique<greedy_policy>(table_, request.epsilon, request.seed);
}

nlohmann::json q_learner::report() const { return {{"states_visited", states_visited_}}; }

action_id greedy_policy::act(const observation& obs) {
  return epsilon_greedy_action(table_.row(obs.state), epsilon_, rng_);
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::learner;
    p.id = "imrl/q-learning-v1";
    p.version = "1.0.0";
    p.summary = "Tabular epsilon-greedy Q-learning on the environment's discrete states";
    p.params = schema;
    p.make_learner = [](const nlohmann::json& params,
                        const learner_context& ctx) -> std::unique_ptr<learner> {
      return std::make_unique<q_learner>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::q_learning
