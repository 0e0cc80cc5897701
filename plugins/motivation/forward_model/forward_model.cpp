#include "forward_model.hpp"

#include <imrl/param_reader.hpp>

#include <cmath>
#include <vector>

namespace imrl::forward_model {

namespace {

constexpr param_spec schema[] = {
    feature_input_param,
    {.name = "feature_space", .type = param_type::string, .default_json = "\"raw\"", .choices = "raw|icm",
     .description = "Where the error is measured: the features scaled by their bounds (\"raw\"), or an embedding "
                    "learned with an inverse model (\"icm\", Pathak et al. 2017)"},
    {.name = "hidden", .type = param_type::integer, .default_json = "64", .min = 1, .max = 4096, .unit = "units",
     .description = "Hidden layer of the forward and the inverse model (reference 256; derl 64)"},
    {.name = "embedding", .type = param_type::integer, .default_json = "16", .min = 1, .max = 4096, .unit = "units",
     .description = "ICM: width of the learned features phi (reference 288 after convolutions; derl 16)"},
    {.name = "encoder_hidden", .type = param_type::integer, .default_json = "64", .min = 1, .max = 4096,
     .unit = "units", .description = "ICM: width of the encoder's hidden layers (derl 64)"},
    {.name = "encoder_hidden_layers", .type = param_type::integer, .default_json = "2", .min = 0, .max = 8,
     .description = "ICM: hidden ELU layers of the encoder (derl [64, 64] then 16)"},
    {.name = "learning_rate", .type = param_type::real, .default_json = "0.001", .min = 0.0, .max = 1.0,
     .description = "Adam's step size for every model (reference 1e-4; derl 1e-5)"},
    {.name = "scale", .type = param_type::real, .default_json = "1.0", .min = 0.0,
     .description = "eta in eta * 0.5 * ||f(phi(s), a) - phi(s')||^2 (reference 0.01; the manifest's weight scales too)"},
    {.name = "forward_weight", .type = param_type::real, .default_json = "0.2", .min = 0.0, .max = 1.0,
     .description = "ICM: beta of the loss (1 - beta) L_inverse + beta L_forward (reference 0.2)"},
    {.name = "detach_features", .type = param_type::boolean, .default_json = "true",
     .description = "ICM: the forward loss does not train the encoder, so features cannot collapse to make "
                    "prediction easy (the large-scale curiosity study's choice)"},
};

std::vector<nn::layer_shape> encoder_shapes(const forward_model_config& c) {
  std::vector<nn::layer_shape> layers(static_cast<std::size_t>(c.encoder_hidden_layers),
                                      {c.encoder_hidden, nn::activation::elu});
  layers.push_back({c.embedding, nn::activation::identity});
  return layers;
}

} // namespace

forward_model_config config_from_json(const nlohmann::json& params) {
  const param_reader p("forward-model", schema, params);
  forward_model_config c;
  c.input = p.choice("input") == 1 ? "layer" : "world";
  c.space = p.choice("feature_space") == 1 ? feature_space::icm : feature_space::raw;
  c.hidden = p.small_integer("hidden");
  c.embedding = p.small_integer("embedding");
  c.encoder_hidden = p.small_integer("encoder_hidden");
  c.encoder_hidden_layers = p.small_integer("encoder_hidden_layers");
  c.learning_rate = p.real("learning_rate");
  c.scale = p.real("scale");
  c.forward_weight = p.real("forward_weight");
  c.detach_features = p.boolean("detach_features");
  return c;
}

forward_model_motivation::forward_model_motivation(const forward_model_config& config, const motivation_context& ctx)
    : config_(config), input_(config.input, ctx, "forward-model"), actions_(ctx.env.action_count), seed_(ctx.seed),
      forward_(config.space == feature_space::icm ? config.embedding + actions_
                                                  : static_cast<nn::index>(input_.size()) + actions_,
               {{config.hidden, nn::activation::relu},
                {config.space == feature_space::icm ? config.embedding : static_cast<nn::index>(input_.size()),
                 nn::activation::identity}}),
      centre_(static_cast<nn::index>(input_.size())), inverse_half_range_(static_cast<nn::index>(input_.size())),
      pair_(static_cast<nn::index>(input_.size()), 2), forward_input_(forward_.inputs(), 1),
      forward_gradient_(forward_.outputs(), 1) {
  if (actions_ <= 0) throw std::invalid_argument("forward-model: the environment declares no actions");
  for (std::size_t i = 0; i < input_.size(); ++i) {
    const feature_spec& f = input_.specs()[i];
    const bool bounded = std::isfinite(f.low) && std::isfinite(f.high) && f.high > f.low;
    centre_[static_cast<nn::index>(i)] = bounded ? static_cast<float>(0.5 * (f.low + f.high)) : 0.0F;
    inverse_half_range_[static_cast<nn::index>(i)] = bounded ? static_cast<float>(2.0 / (f.high - f.low)) : 1.0F;
  }
  if (config.space == feature_space::icm) {
    encoder_.emplace(static_cast<nn::index>(input_.size()), encoder_shapes(config), 2);
    inverse_.emplace(2 * config.embedding,
                     std::initializer_list<nn::layer_shape>{{config.hidden, nn::activation::relu},
                                                           {actions_, nn::activation::identity}});
    inverse_input_.resize(2 * config.embedding, 1);
    inverse_gradient_.resize(actions_, 1);
    encoder_gradient_.resize(config.embedding, 2);
  }
  initialise();
}

void forward_model_motivation::initialise() {
  rng random(seed_);
  const nn::adam<float>::settings adam{.learning_rate = config_.learning_rate};
  if (encoder_) {
    encoder_->init(random, nn::initialisation::glorot_uniform);
    inverse_->init(random, nn::initialisation::glorot_uniform);
    encoder_optimiser_.emplace(*encoder_, adam);
    inverse_optimiser_.emplace(*inverse_, adam);
  }
  forward_.init(random, nn::initialisation::glorot_uniform);
  forward_optimiser_.emplace(forward_, adam);
}

void forward_model_motivation::reset() { initialise(); }

void forward_model_motivation::scale_into(std::span<const double> features, nn::index column) {
  for (std::size_t i = 0; i < features.size(); ++i) {
    const auto k = static_cast<nn::index>(i);
    pair_(k, column) = (static_cast<float>(features[i]) - centre_[k]) * inverse_half_range_[k];
  }
}

double forward_model_motivation::raw_step(action_id action) {
  const nn::index d = pair_.rows();
  forward_input_.topRows(d) = pair_.col(0);
  forward_input_.bottomRows(actions_).setZero();
  forward_input_(d + action, 0) = 1.0F;
  forward_gradient_ = forward_.forward(forward_input_) - pair_.col(1);
  const double error = 0.5 * static_cast<double>(forward_gradient_.squaredNorm());
  // L = 0.5 ||f(x, a) - x'||^2, so dL/df is the difference itself.
  forward_.backward(forward_gradient_);
  forward_optimiser_->step();
  return config_.scale * error;
}

double forward_model_motivation::icm_step(action_id action) {
  const nn::index e = config_.embedding;
  const auto phi = encoder_->forward(pair_); // phi(s), phi(s'): the encoder's buffer until its next forward
  forward_input_.topRows(e) = phi.col(0);
  forward_input_.bottomRows(actions_).setZero();
  forward_input_(e + action, 0) = 1.0F;
  forward_gradient_ = forward_.forward(forward_input_) - phi.col(1);
  const double error = 0.5 * static_cast<double>(forward_gradient_.squaredNorm());

  inverse_input_.topRows(e) = phi.col(0);
  inverse_input_.bottomRows(e) = phi.col(1);
  const auto logits = inverse_->forward(inverse_input_);
  // Cross-entropy of the taken action: dL/dlogits = softmax(logits) - onehot(a).
  inverse_gradient_ = (logits.array() - logits.maxCoeff()).exp().matrix();
  inverse_gradient_ /= inverse_gradient_.sum();
  inverse_gradient_(action, 0) -= 1.0F;

  const auto beta = static_cast<float>(config_.forward_weight);
  forward_gradient_ *= beta;
  inverse_gradient_ *= 1.0F - beta;
  const auto forward_input_gradient = forward_.backward(forward_gradient_);
  const auto inverse_input_gradient = inverse_->backward(inverse_gradient_);
  encoder_gradient_.col(0) = inverse_input_gradient.topRows(e);
  encoder_gradient_.col(1) = inverse_input_gradient.bottomRows(e);
  if (!config_.detach_features) {
    encoder_gradient_.col(0) += forward_input_gradient.topRows(e);
    encoder_gradient_.col(1) -= forward_gradient_; // phi(s') is the forward loss's target
  }
  encoder_->backward(encoder_gradient_);
  encoder_optimiser_->step();
  inverse_optimiser_->step();
  forward_optimiser_->step();
  return config_.scale * error;
}

double forward_model_motivation::reward(const transition& t) {
  scale_into(input_.current(t), 0);
  scale_into(input_.next(t), 1);
  return config_.space == feature_space::icm ? icm_step(t.action) : raw_step(t.action);
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::motivation;
    p.id = "imrl/forward-model-v1";
    p.version = "1.0.0";
    p.summary = "Curiosity as the error of a learned forward model of the next features given features and "
                "action, in the raw features or in ICM's inverse-model features (Pathak et al. 2017)";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.make_motivation = [](const nlohmann::json& params, const motivation_context& ctx) -> std::unique_ptr<motivation> {
      return std::make_unique<forward_model_motivation>(config_from_json(params), ctx);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::forward_model
