#include "rnd.hpp"

#include <imrl/param_reader.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace imrl::rnd {

namespace {

constexpr param_spec schema[] = {
    feature_input_param,
    {.name = "hidden",
     .type = param_type::integer,
     .default_json = "64",
     .min = 1,
     .max = 512,
     .unit = "units",
     .description = "Width of every hidden layer of both networks (reference: 512 after the convolutions)"},
    {.name = "outputs",
     .type = param_type::integer,
     .default_json = "32",
     .min = 1,
     .max = 512,
     .unit = "units",
     .description = "Width of the embedding the target and the predictor produce (reference: 512)"},
    {.name = "target_hidden_layers",
     .type = param_type::integer,
     .default_json = "1",
     .min = 0,
     .max = 4,
     .description = "Hidden ReLU layers of the fixed random target"},
    {.name = "predictor_hidden_layers",
     .type = param_type::integer,
     .default_json = "2",
     .min = 0,
     .max = 4,
     .description = "Hidden ReLU layers of the trained predictor (the reference's is deeper than its target)"},
    {.name = "learning_rate",
     .type = param_type::real,
     .default_json = "0.001",
     .min = 0.0,
     .max = 1.0,
     .description = "Adam's step size for the predictor (reference 1e-4; rllte's vector version 1e-3)"},
    {.name = "warmup_steps",
     .type = param_type::integer,
     .default_json = "1000",
     .min = 0,
     .unit = "steps",
     .description = "Steps at the start that only fill the observation statistics and earn 0 (reference: 128 x 50 "
                    "steps of a random agent)"},
    {.name = "train_fraction",
     .type = param_type::real,
     .default_json = "1.0",
     .min = 0.0,
     .max = 1.0,
     .description = "Share of steps whose observation trains the predictor, drawn at random (reference 1.0; "
                    "CleanRL 0.25)"},
    {.name = "batch_size",
     .type = param_type::integer,
     .default_json = "1",
     .min = 1,
     .max = 1024,
     .unit = "observations",
     .description = "Training observations per Adam step (1: one step per training observation)"},
    {.name = "normalize_reward",
     .type = param_type::boolean,
     .default_json = "true",
     .description = "Divide the reward by the running standard deviation of the discounted intrinsic return, as "
                    "the reference does"},
    {.name = "return_gamma",
     .type = param_type::real,
     .default_json = "0.99",
     .min = 0.0,
     .max = 1.0,
     .description = "Discount of the intrinsic return whose spread normalises the reward (reference 0.99)"},
    {.name = "observation_clip",
     .type = param_type::real,
     .default_json = "5.0",
     .min = 0.0,
     .description = "Whitened features are clipped to [-clip, clip] (reference 5)"},
};

std::vector<nn::layer_shape> shapes(int hidden_layers, int hidden, int outputs) {
  std::vector<nn::layer_shape> layers(static_cast<std::size_t>(hidden_layers), {hidden, nn::activation::relu});
  layers.push_back({outputs, nn::activation::identity});
  return layers;
}

} // namespace

rnd_config config_from_json(const nlohmann::json& params) {
  const param_reader p("rnd", schema, params);
  rnd_config c;
  c.input = p.choice("input") == 1 ? "layer" : "world";
  c.hidden = p.small_integer("hidden");
  c.outputs = p.small_integer("outputs");
  c.target_hidden_layers = p.small_integer("target_hidden_layers");
  c.predictor_hidden_layers = p.small_integer("predictor_hidden_layers");
  c.learning_rate = p.real("learning_rate");
  c.warmup_steps = p.integer("warmup_steps");
  c.train_fraction = p.real("train_fraction");
  c.batch_size = p.small_integer("batch_size");
  c.normalize_reward = p.boolean("normalize_reward");
  c.return_gamma = p.real("return_gamma");
  c.observation_clip = p.real("observation_clip");
  return c;
}

rnd_motivation::rnd_motivation(const rnd_config& config, const motivation_context& ctx)
    : config_(config), input_(config.input, ctx, "rnd"), seed_(ctx.seed), random_(ctx.seed),
      target_(static_cast<nn::index>(input_.size()), shapes(config.target_hidden_layers, config.hidden, config.outputs), 1),
      predictor_(static_cast<nn::index>(input_.size()),
                 shapes(config.predictor_hidden_layers, config.hidden, config.outputs), config.batch_size),
      observations_(static_cast<nn::index>(input_.size()), config.observation_clip),
      raw_(static_cast<nn::index>(input_.size()), 1), whitened_(static_cast<nn::index>(input_.size()), 1),
      batch_(static_cast<nn::index>(input_.size()), config.batch_size), targets_(config.outputs, config.batch_size),
      gradient_(config.outputs, config.batch_size) {
  initialise();
}

void rnd_motivation::initialise() {
  random_.reseed(seed_);
  // The reference's initialisation: orthogonal with gain sqrt(2), biases zero; target first.
  target_.init(random_, nn::initialisation::orthogonal, std::sqrt(2.0));
  predictor_.init(random_, nn::initialisation::orthogonal, std::sqrt(2.0));
  optimiser_.emplace(predictor_, nn::adam<float>::settings{.learning_rate = config_.learning_rate});
  observations_ = nn::running_normalizer<float>(static_cast<nn::index>(input_.size()), config_.observation_clip);
  returns_ = nn::running_moments(1);
  discounted_return_ = 0.0;
  steps_ = 0;
  pending_ = 0;
}

void rnd_motivation::reset() { initialise(); }

double rnd_motivation::error(std::span<const double> features) {
  for (std::size_t i = 0; i < features.size(); ++i) raw_(static_cast<nn::index>(i), 0) = static_cast<float>(features[i]);
  observations_.normalize(raw_, whitened_);
  const auto target = target_.forward(whitened_);
  const auto prediction = predictor_.forward(whitened_);
  return static_cast<double>((prediction - target).squaredNorm()) / config_.outputs;
}

void rnd_motivation::train() {
  const auto n = pending_;
  const auto prediction = predictor_.forward(batch_.leftCols(n));
  // L = mean over units and observations of (p - t)^2.
  gradient_.leftCols(n) = (prediction - targets_.leftCols(n)) * (2.0F / static_cast<float>(config_.outputs * n));
  predictor_.backward(gradient_.leftCols(n));
  optimiser_->step();
  pending_ = 0;
}

double rnd_motivation::reward(const transition& t) {
  const std::span<const double> features = input_.next(t);
  ++steps_;
  if (steps_ <= config_.warmup_steps) {
    for (std::size_t i = 0; i < features.size(); ++i) raw_(static_cast<nn::index>(i), 0) = static_cast<float>(features[i]);
    observations_.update(raw_);
    return 0.0;
  }
  // Measured with the statistics and the predictor from before this step, then both learn from it.
  const double err = error(features);
  observations_.update(raw_);
  const bool trains = config_.train_fraction >= 1.0 || random_.bernoulli(config_.train_fraction);
  if (trains) {
    if (config_.batch_size == 1) {
      // The predictor still holds this observation's forward pass: train on it without another.
      gradient_.col(0) = (predictor_.layers().back().output(1) - target_.layers().back().output(1)) *
                         (2.0F / static_cast<float>(config_.outputs));
      predictor_.backward(gradient_.leftCols(1));
      optimiser_->step();
    } else {
      batch_.col(pending_) = whitened_.col(0);
      targets_.col(pending_) = target_.layers().back().output(1).col(0);
      if (++pending_ == config_.batch_size) train();
    }
  }
  if (!config_.normalize_reward) return err;
  discounted_return_ = config_.return_gamma * discounted_return_ + err;
  returns_.update(discounted_return_);
  const double variance = returns_.variance(0);
  return returns_.count() > 1 && variance > 0.0 ? err / std::sqrt(variance) : err;
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/rnd-v1";
    p.version = "1.0.0";
    p.summary = "Random network distillation (Burda et al. 2018): a trained predictor's error against a fixed "
                "random network on the whitened features of s_t+1";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      return std::make_unique<rnd_motivation>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::rnd
