#include "linear_q_lambda.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace imrl::linear_q_lambda {

namespace {

constexpr const char* plugin_id = "imrl/linear-q-lambda-v1";

constexpr param_spec schema[] = {
    {.name = "alpha",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .description = "Step size of the update, divided by |phi(s)|^2: for binary features, by the number of "
                    "active features"},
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
     .description = "Probability of a uniformly random action while training; otherwise the greedy action, "
                    "ties broken uniformly at random. A random action that is not greedy cuts every trace"},
    {.name = "initial_weight",
     .type = param_type::real,
     .default_json = "0.0",
     .description = "Every weight before learning: with k active binary features Q(s, a) starts at k times it"},
    {.name = "traces",
     .type = param_type::string,
     .default_json = "\"replacing\"",
     .choices = "replacing|accumulating",
     .description = "On a visit, set the taken action's trace of each nonzero feature to the feature's value "
                    "(replacing), or add the value to it (accumulating)"},
    {.name = "trace_threshold",
     .type = param_type::real,
     .default_json = "0.001",
     .min = 0.0,
     .max = 1.0,
     .description = "Sparse input: a trace that decays to this or below is dropped from the list of traced weights"},
    {.name = "input",
     .type = param_type::string,
     .default_json = "\"auto\"",
     .choices = "auto|dense|sparse",
     .description = "What phi(s) is: the active sparse features (sparse), the dense features (dense), or "
                    "sparse when the spec declares sparse features and dense otherwise (auto)"},
};

input_kind input_of(std::uint8_t choice, const environment_spec& env) {
  const bool sparse = choice == 2 || (choice == 0 && env.sparse_features > 0);
  if (sparse && env.sparse_features == 0)
    throw std::invalid_argument(std::string(plugin_id) +
                                ": input \"sparse\" needs sparse features, but what it is given declares none; "
                                "put a representation such as imrl/tile-coding-v1 before it, or use input \"dense\"");
  if (!sparse && env.features.empty())
    throw std::invalid_argument(std::string(plugin_id) +
                                ": dense input needs features, but what it is given declares none and no sparse "
                                "features either; give it a world or a representation with features");
  return sparse ? input_kind::sparse : input_kind::dense;
}

const environment_spec& checked(const environment_spec& env) {
  if (env.action_count <= 0)
    throw std::invalid_argument(std::string(plugin_id) + ": needs at least one action, but the environment declares " +
                                std::to_string(env.action_count));
  return env;
}

std::size_t feature_count_of(input_kind input, const environment_spec& env) {
  const std::size_t n = input == input_kind::sparse ? env.sparse_features : env.features.size();
  // Trace slots are 32-bit.
  if (static_cast<double>(n) * env.action_count > std::numeric_limits<std::int32_t>::max())
    throw std::invalid_argument(std::string(plugin_id) + ": " + std::to_string(n) + " features x " +
                                std::to_string(env.action_count) + " actions are more weights than it can index");
  return n;
}

void check_active(const observation& obs, std::size_t feature_count) {
  for (const feature_index i : obs.active)
    if (i >= feature_count)
      throw std::out_of_range(std::string(plugin_id) + ": active feature " + std::to_string(i) + " is not in [0, " +
                              std::to_string(feature_count) + ")");
}

/// |phi(s)|^2, or 1 when phi(s) = 0 (nothing of s is learned then, only the older traces).
double squared_norm(input_kind input, const observation& obs) {
  double norm =
      input == input_kind::sparse
          ? static_cast<double>(obs.active.size())
          : Eigen::Map<const Eigen::VectorXd>(obs.features.data(), static_cast<Eigen::Index>(obs.features.size()))
                .squaredNorm();
  return norm > 0.0 ? norm : 1.0;
}

action_id epsilon_greedy(std::span<const double> values, double epsilon, rng& random) {
  if (random.bernoulli(epsilon)) return static_cast<action_id>(random.below(values.size()));
  return static_cast<action_id>(argmax_with_random_ties(values, random));
}

} // namespace

linear_q_lambda_config config_from_json(const nlohmann::json& params) {
  const param_reader read(plugin_id, schema, params);
  return linear_q_lambda_config{
      .alpha = read.real("alpha"),
      .gamma = read.real("gamma"),
      .lambda = read.real("lambda"),
      .epsilon = read.real("epsilon"),
      .initial_weight = read.real("initial_weight"),
      .traces = read.choice("traces") == 1 ? trace_kind::accumulating : trace_kind::replacing,
      .trace_threshold = read.real("trace_threshold"),
      .input = read.choice("input"),
  };
}

void action_values(const linear_q_lambda_learner::weight_matrix& weights, input_kind input, const observation& obs,
                   Eigen::VectorXd& out) {
  if (input == input_kind::dense) {
    out.noalias() = weights * Eigen::Map<const Eigen::VectorXd>(obs.features.data(),
                                                                static_cast<Eigen::Index>(obs.features.size()));
    return;
  }
  out.setZero();
  for (const feature_index i : obs.active)
    out += weights.col(static_cast<Eigen::Index>(i));
}

linear_q_lambda_learner::linear_q_lambda_learner(const linear_q_lambda_config& config, const learner_context& ctx)
    : config_(config), input_(input_of(config.input, checked(ctx.env))), action_count_(ctx.env.action_count),
      feature_count_(feature_count_of(input_, ctx.env)),
      weights_(
          weight_matrix::Constant(action_count_, static_cast<Eigen::Index>(feature_count_), config.initial_weight)),
      traces_(input_ == input_kind::sparse ? static_cast<std::size_t>(weights_.size()) : 0, 0), values_(action_count_),
      rng_(ctx.seed) {
  if (input_ == input_kind::dense)
    dense_traces_ = weight_matrix::Zero(action_count_, static_cast<Eigen::Index>(feature_count_));
}

double linear_q_lambda_learner::trace(std::size_t feature, action_id a) const noexcept {
  if (input_ == input_kind::dense) return dense_traces_(a, static_cast<Eigen::Index>(feature));
  return traces_.trace(feature * static_cast<std::size_t>(action_count_) + static_cast<std::size_t>(a));
}

std::size_t linear_q_lambda_learner::active_traces() const noexcept {
  if (input_ == input_kind::sparse) return traces_.live();
  return static_cast<std::size_t>((dense_traces_.array() != 0.0).count());
}

double linear_q_lambda_learner::value(const observation& obs, action_id a) {
  return values_of(obs)[static_cast<std::size_t>(a)];
}

std::span<const double> linear_q_lambda_learner::values_of(const observation& obs) {
  if (input_ == input_kind::sparse) check_active(obs, feature_count_);
  action_values(weights_, input_, obs, values_);
  return {values_.data(), static_cast<std::size_t>(values_.size())};
}

void linear_q_lambda_learner::cut_traces() noexcept {
  if (input_ == input_kind::dense) {
    dense_traces_.setZero();
    return;
  }
  traces_.clear();
}

void linear_q_lambda_learner::begin_episode(const observation&) { cut_traces(); }

action_id linear_q_lambda_learner::act(const observation& obs) {
  const auto values = values_of(obs);
  if (rng_.bernoulli(config_.epsilon)) {
    const auto a = static_cast<action_id>(rng_.below(values.size()));
    // Watkins: past actions are credited only while the agent follows its greedy policy; a random
    // draw that is greedy (or tied for it) is not exploratory.
    if (values[static_cast<std::size_t>(a)] < *std::max_element(values.begin(), values.end())) cut_traces();
    return a;
  }
  return static_cast<action_id>(argmax_with_random_ties(values, rng_));
}

void linear_q_lambda_learner::observe(const transition& t) {
  const auto next = values_of(t.next_obs);
  // Only a terminal s' has no value beyond it; a truncated episode was cut, so s' is bootstrapped.
  const double next_value = t.terminated ? 0.0 : *std::max_element(next.begin(), next.end());
  const double current = values_of(t.obs)[static_cast<std::size_t>(t.action)];
  const double delta = t.reward_ext + t.reward_int + config_.gamma * next_value - current;
  const double step = config_.alpha / squared_norm(input_, t.obs) * delta;
  const double decay = config_.gamma * config_.lambda;

  if (input_ == input_kind::dense) {
    const Eigen::Map<const Eigen::VectorXd> phi(t.obs.features.data(),
                                                static_cast<Eigen::Index>(t.obs.features.size()));
    auto row = dense_traces_.row(t.action);
    if (config_.traces == trace_kind::accumulating) {
      row += phi.transpose();
    } else {
      for (Eigen::Index i = 0; i < phi.size(); ++i)
        if (phi[i] != 0.0) row[i] = phi[i];
    }
    weights_.noalias() += step * dense_traces_;
    dense_traces_ *= decay;
    return;
  }

  for (const feature_index i : t.obs.active) {
    const std::size_t index =
        std::size_t{i} * static_cast<std::size_t>(action_count_) + static_cast<std::size_t>(t.action);
    traces_.mark(index, config_.traces == trace_kind::accumulating);
  }
  traces_.update({weights_.data(), static_cast<std::size_t>(weights_.size())}, step, decay, config_.trace_threshold);
}

std::unique_ptr<policy> linear_q_lambda_learner::make_policy(const policy_request& request) const {
  if (request.what != policy_request::kind::behavior) return nullptr;
  return std::make_unique<greedy_policy>(weights_, input_, request.epsilon, request.seed);
}

nlohmann::json linear_q_lambda_learner::report() const {
  return {{"input", input_ == input_kind::sparse ? "sparse" : "dense"},
          {"features", feature_count_},
          {"active_traces", active_traces()}};
}

action_id greedy_policy::act(const observation& obs) {
  if (input_ == input_kind::sparse) check_active(obs, static_cast<std::size_t>(weights_.cols()));
  action_values(weights_, input_, obs, values_);
  return epsilon_greedy({values_.data(), static_cast<std::size_t>(values_.size())}, epsilon_, rng_);
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::learner;
    p.id = plugin_id;
    p.version = "1.0.0";
    p.summary = "Watkins Q(lambda) with linear action values over dense or sparse binary features";
    p.params = schema;
    p.reads = observation_parts::dense_features | observation_parts::sparse_features;
    p.make_learner = [](const nlohmann::json& params, const learner_context& ctx) -> std::unique_ptr<learner> {
      return std::make_unique<linear_q_lambda_learner>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::linear_q_lambda
