#include "q_lambda.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace imrl::q_lambda {

namespace {

constexpr param_spec schema[] = {
    {.name = "alpha",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .description = "Step size of the update"},
    {.name = "gamma",
     .type = param_type::real,
     .default_json = "0.99",
     .min = 0.0,
     .max = 1.0,
     .unit = "per step",
     .description = "Discount factor applied to the value of the next state, once per environment step"},
    {.name = "lambda",
     .type = param_type::real,
     .default_json = "0.9",
     .min = 0.0,
     .max = 1.0,
     .unit = "per step",
     .description = "Trace decay: every trace shrinks by gamma * lambda per step; 0 is one-step Q-learning"},
    {.name = "epsilon",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .unit = "probability per step",
     .description = "Probability of a uniformly random action while training; otherwise the greedy "
                    "action, ties broken uniformly at random. A random action that is not greedy cuts "
                    "every trace"},
    {.name = "initial_value",
     .type = param_type::real,
     .default_json = "0.0",
     .unit = "return",
     .description = "Value of every Q(s, a) before learning; above the achievable return it makes "
                    "the agent explore optimistically"},
    {.name = "traces",
     .type = param_type::string,
     .default_json = "\"replacing\"",
     .choices = "replacing|accumulating",
     .description = "On a visit, set the pair's trace to 1 (replacing) or add 1 to it (accumulating)"},
    {.name = "trace_threshold",
     .type = param_type::real,
     .default_json = "0.001",
     .min = 0.0,
     .max = 1.0,
     .description = "A trace that decays to this or below is dropped from the list of traced pairs"},
};

// Checked before any member is built, so a bad spec never reaches the table's allocation.
const environment_spec& checked(const environment_spec& env) {
  if (env.state_count <= 0)
    throw std::invalid_argument("q-lambda needs a discrete state space, but the environment declares " +
                                std::to_string(env.state_count) + " states.");
  if (env.action_count <= 0)
    throw std::invalid_argument("q-lambda needs at least one action, but the environment declares " +
                                std::to_string(env.action_count) + " actions.");
  // Trace slots are 32-bit; a table this large would not fit in memory anyway.
  if (static_cast<double>(env.state_count) * env.action_count > std::numeric_limits<std::int32_t>::max())
    throw std::invalid_argument("q-lambda keeps a table of state_count * action_count values, and " +
                                std::to_string(env.state_count) + " states x " + std::to_string(env.action_count) +
                                " actions is more than it can index.");
  return env;
}

std::size_t pairs_of(const environment_spec& env) {
  return static_cast<std::size_t>(env.state_count) * static_cast<std::size_t>(env.action_count);
}

} // namespace

q_lambda_config config_from_json(const nlohmann::json& params) {
  return q_lambda_config{
      .alpha = params.at("alpha").get<double>(),
      .gamma = params.at("gamma").get<double>(),
      .lambda = params.at("lambda").get<double>(),
      .epsilon = params.at("epsilon").get<double>(),
      .initial_value = params.at("initial_value").get<double>(),
      .traces =
          params.at("traces").get<std::string>() == "accumulating" ? trace_kind::accumulating : trace_kind::replacing,
      .trace_threshold = params.at("trace_threshold").get<double>(),
  };
}

std::size_t trace_capacity(const q_lambda_config& config, std::size_t pairs) noexcept {
  const double decay = config.gamma * config.lambda;
  if (decay <= 0.0) return std::min<std::size_t>(pairs, 2); // every trace is dropped after its step
  if (config.trace_threshold <= 0.0 || decay >= 1.0) return pairs;
  // A trace of at most `largest` after its last visit survives k decays while largest decay^k >
  // threshold; each step starts at most one new trace, so at most k + 1 are alive at once.
  const double largest = config.traces == trace_kind::accumulating ? 1.0 / (1.0 - decay) : 1.0;
  const double survived = std::ceil(std::log(config.trace_threshold / largest) / std::log(decay));
  const double bound = std::max(0.0, survived) + 2.0;
  return bound >= static_cast<double>(pairs) ? pairs : static_cast<std::size_t>(bound);
}

q_lambda_learner::q_lambda_learner(const q_lambda_config& config, const learner_context& ctx)
    : config_(config), action_count_(checked(ctx.env).action_count), values_(pairs_of(ctx.env), config.initial_value),
      traces_(pairs_of(ctx.env), trace_capacity(config, pairs_of(ctx.env))),
      visited_(static_cast<std::size_t>(ctx.env.state_count), 0), rng_(ctx.seed) {}

double q_lambda_learner::trace(state_id s, action_id a) const noexcept { return traces_.trace(pair_of(s, a)); }

void q_lambda_learner::mark_visited(state_id s) noexcept {
  auto& flag = visited_[static_cast<std::size_t>(s)];
  states_visited_ += flag == 0 ? 1 : 0;
  flag = 1;
}

void q_lambda_learner::begin_episode(const observation& first) {
  traces_.clear();
  mark_visited(first.state);
}

action_id q_lambda_learner::act(const observation& obs) {
  const auto values = row(obs.state);
  if (rng_.bernoulli(config_.epsilon)) {
    const auto a = static_cast<action_id>(rng_.below(values.size()));
    // Watkins: past actions are credited only while the agent follows its greedy policy. A random
    // draw that happens to be greedy (or tied for it) is not exploratory.
    if (values[static_cast<std::size_t>(a)] < *std::max_element(values.begin(), values.end())) traces_.clear();
    return a;
  }
  return static_cast<action_id>(argmax_with_random_ties(values, rng_));
}

void q_lambda_learner::observe(const transition& t) {
  mark_visited(t.obs.state);
  mark_visited(t.next_obs.state);
  const auto next = row(t.next_obs.state);
  // Only a terminal s' has no value beyond it; a truncated episode was cut, so s' is bootstrapped.
  const double next_value = t.terminated ? 0.0 : *std::max_element(next.begin(), next.end());
  const std::size_t pair = pair_of(t.obs.state, t.action);
  const double delta = t.reward_ext + t.reward_int + config_.gamma * next_value - values_[pair];

  traces_.mark(pair, config_.traces == trace_kind::accumulating);
  traces_.update(values_, config_.alpha * delta, config_.gamma * config_.lambda, config_.trace_threshold);
}

std::unique_ptr<policy> q_lambda_learner::make_policy(const policy_request& request) const {
  if (request.what != policy_request::kind::behavior) return nullptr;
  return std::make_unique<greedy_policy>(values_, action_count_, request.epsilon, request.seed);
}

nlohmann::json q_lambda_learner::report() const {
  return {{"states_visited", states_visited_}, {"active_traces", traces_.live()}};
}

action_id greedy_policy::act(const observation& obs) {
  const std::span<const double> values{values_.data() + static_cast<std::size_t>(obs.state) *
                                                            static_cast<std::size_t>(action_count_),
                                       static_cast<std::size_t>(action_count_)};
  if (rng_.bernoulli(epsilon_)) return static_cast<action_id>(rng_.below(values.size()));
  return static_cast<action_id>(argmax_with_random_ties(values, rng_));
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::learner;
    p.id = "imrl/q-lambda-v1";
    p.version = "1.0.0";
    p.summary = "Tabular Watkins Q(lambda) with replacing or accumulating traces, cut on exploratory actions";
    p.params = schema;
    p.make_learner = [](const nlohmann::json& params, const learner_context& ctx) -> std::unique_ptr<learner> {
      return std::make_unique<q_lambda_learner>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::q_lambda
