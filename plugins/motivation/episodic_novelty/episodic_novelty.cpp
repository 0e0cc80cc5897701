#include "episodic_novelty.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <cmath>

namespace imrl::episodic_novelty {

namespace {

constexpr param_spec schema[] = {
    feature_input_param,
    {.name = "neighbours", .type = param_type::integer, .default_json = "10", .min = 1, .max = 1000,
     .description = "k, the nearest entries of the episodic memory that the kernel sums over (reference 10)"},
    {.name = "cluster_distance", .type = param_type::real, .default_json = "0.008", .min = 0.0,
     .description = "xi: normalised squared distances below it count as the same place (reference 0.008)"},
    {.name = "kernel_epsilon", .type = param_type::real, .default_json = "0.0001", .min = 1e-12,
     .description = "eps of the inverse kernel eps / (d + eps) (reference 1e-4)"},
    {.name = "pseudo_count", .type = param_type::real, .default_json = "0.001", .min = 1e-12,
     .description = "c, added to the root of the summed kernel (reference 1e-3)"},
    {.name = "max_similarity", .type = param_type::real, .default_json = "8.0", .min = 0.0,
     .description = "s_max: a similarity above it earns 0 (reference 8)"},
    {.name = "max_memory", .type = param_type::integer, .default_json = "10000", .min = 1, .max = 10000000,
     .unit = "entries", .description = "Capacity of the episodic memory; the oldest entries go first (reference 30000)"},
    {.name = "lifelong", .type = param_type::boolean, .default_json = "false",
     .description = "Multiply by the lifelong novelty clip(1 + (e - mean e) / std e, 1, L) of an RND predictor "
                    "error e, as NGU does"},
    {.name = "max_modulation", .type = param_type::real, .default_json = "5.0", .min = 1.0,
     .description = "L, the largest lifelong factor (reference 5)"},
    {.name = "lifelong_learning_rate", .type = param_type::real, .default_json = "0.001", .min = 0.0, .max = 1.0,
     .description = "Adam's step size for the lifelong RND predictor"},
};

constexpr int lifelong_hidden = 64;
constexpr int lifelong_outputs = 32;

} // namespace

episodic_novelty_config config_from_json(const nlohmann::json& params) {
  const param_reader p("episodic-novelty", schema, params);
  episodic_novelty_config c;
  c.input = p.choice("input") == 1 ? "layer" : "world";
  c.neighbours = p.small_integer("neighbours");
  c.cluster_distance = p.real("cluster_distance");
  c.kernel_epsilon = p.real("kernel_epsilon");
  c.pseudo_count = p.real("pseudo_count");
  c.max_similarity = p.real("max_similarity");
  c.max_memory = p.small_integer("max_memory");
  c.lifelong = p.boolean("lifelong");
  c.max_modulation = p.real("max_modulation");
  c.lifelong_learning_rate = p.real("lifelong_learning_rate");
  return c;
}

episodic_novelty_motivation::episodic_novelty_motivation(const episodic_novelty_config& config,
                                                         const motivation_context& ctx)
    : config_(config), input_(config.input, ctx, "episodic-novelty"), seed_(ctx.seed),
      memory_(static_cast<std::size_t>(config.max_memory) * input_.size()),
      squared_(static_cast<std::size_t>(config.max_memory)) {
  if (config_.lifelong) {
    const auto d = static_cast<nn::index>(input_.size());
    target_.emplace(d, std::initializer_list<nn::layer_shape>{{lifelong_hidden, nn::activation::relu},
                                                             {lifelong_outputs, nn::activation::identity}});
    predictor_.emplace(d, std::initializer_list<nn::layer_shape>{{lifelong_hidden, nn::activation::relu},
                                                                {lifelong_hidden, nn::activation::relu},
                                                                {lifelong_outputs, nn::activation::identity}});
    raw_.resize(d, 1);
    whitened_.resize(d, 1);
    gradient_.resize(lifelong_outputs, 1);
  }
  initialise();
}

void episodic_novelty_motivation::initialise() {
  stored_ = next_slot_ = 0;
  distances_ = nn::running_moments(1);
  episode_ended_ = false;
  if (!config_.lifelong) return;
  random_.reseed(seed_);
  target_->init(random_, nn::initialisation::orthogonal, std::sqrt(2.0));
  predictor_->init(random_, nn::initialisation::orthogonal, std::sqrt(2.0));
  optimiser_.emplace(*predictor_, nn::adam<float>::settings{.learning_rate = config_.lifelong_learning_rate});
  whitening_.emplace(static_cast<nn::index>(input_.size()));
  errors_ = nn::running_moments(1);
}

void episodic_novelty_motivation::reset() { initialise(); }

double episodic_novelty_motivation::episodic(std::span<const double> features) {
  const std::size_t d = input_.size();
  double reward = 0.0;
  if (stored_ == 0) {
    // The reference leaves an empty memory undefined; we count it as one neighbour at distance 0,
    // the kernel's value for a first visit, so the reward is 1 / (1 + c).
    reward = 1.0 / (1.0 + config_.pseudo_count);
  } else {
    for (std::size_t m = 0; m < stored_; ++m) {
      const double* entry = &memory_[m * d];
      double sum = 0.0;
      for (std::size_t i = 0; i < d; ++i) sum += (features[i] - entry[i]) * (features[i] - entry[i]);
      squared_[m] = sum;
    }
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(config_.neighbours), stored_);
    std::nth_element(squared_.begin(), squared_.begin() + static_cast<std::ptrdiff_t>(k - 1),
                     squared_.begin() + static_cast<std::ptrdiff_t>(stored_));
    // The k smallest are now the first k, in no particular order: sum them in sorted order so the
    // result does not depend on how nth_element arranged them.
    std::sort(squared_.begin(), squared_.begin() + static_cast<std::ptrdiff_t>(k));
    for (std::size_t i = 0; i < k; ++i) distances_.update(squared_[i]);
    const double mean = distances_.mean()[0];
    double kernel = 0.0;
    for (std::size_t i = 0; i < k; ++i) {
      const double normalised = mean > 0.0 ? squared_[i] / mean : 0.0;
      const double beyond = std::max(normalised - config_.cluster_distance, 0.0);
      kernel += config_.kernel_epsilon / (beyond + config_.kernel_epsilon);
    }
    const double similarity = std::sqrt(kernel) + config_.pseudo_count;
    reward = similarity > config_.max_similarity ? 0.0 : 1.0 / similarity;
  }
  std::copy(features.begin(), features.end(), memory_.begin() + static_cast<std::ptrdiff_t>(next_slot_ * d));
  next_slot_ = (next_slot_ + 1) % static_cast<std::size_t>(config_.max_memory);
  stored_ = std::min(stored_ + 1, static_cast<std::size_t>(config_.max_memory));
  return reward;
}

double episodic_novelty_motivation::lifelong_modulation(std::span<const double> features) {
  for (std::size_t i = 0; i < features.size(); ++i) raw_(static_cast<nn::index>(i), 0) = static_cast<float>(features[i]);
  whitening_->normalize(raw_, whitened_);
  const auto target = target_->forward(whitened_);
  const auto prediction = predictor_->forward(whitened_);
  const double error = static_cast<double>((prediction - target).squaredNorm()) / lifelong_outputs;
  gradient_ = (prediction - target) * (2.0F / lifelong_outputs);
  predictor_->backward(gradient_);
  optimiser_->step();
  whitening_->update(raw_);
  errors_.update(error);
  const double spread = std::sqrt(errors_.variance(0));
  const double standardised = spread > 0.0 ? (error - errors_.mean()[0]) / spread : 0.0;
  return std::clamp(1.0 + standardised, 1.0, config_.max_modulation);
}

double episodic_novelty_motivation::reward(const transition& t) {
  // The memory is the episode's: a step that ended the last episode clears it for this one.
  if (episode_ended_) stored_ = next_slot_ = 0;
  episode_ended_ = t.terminated || t.truncated;
  const std::span<const double> features = input_.next(t);
  const double r = episodic(features);
  return config_.lifelong ? r * lifelong_modulation(features) : r;
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/episodic-novelty-v1";
    p.version = "1.0.0";
    p.summary = "NGU's episodic novelty (Badia et al. 2020): an inverse kernel pseudo-count of s_t+1 among this "
                "episode's observations, optionally times a lifelong RND novelty";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      return std::make_unique<episodic_novelty_motivation>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::episodic_novelty
