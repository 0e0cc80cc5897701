#pragma once
#include <imrl/feature_input.hpp>
#include <imrl/nn/mlp.hpp>
#include <imrl/nn/normalizer.hpp>
#include <imrl/nn/optimizer.hpp>
#include <imrl/plugin.hpp>

#include <optional>
#include <string>

namespace imrl::rnd {

/// The parameters of one signal, read from the descriptor's schema (README.md gives each with the
/// reference's value beside ours).
struct rnd_config {
  std::string input = "world";
  int hidden = 64;                  ///< units of every hidden layer
  int outputs = 32;                 ///< width of the embedding both networks produce
  int target_hidden_layers = 1;     ///< the fixed random target: features -> hidden -> outputs
  int predictor_hidden_layers = 2;  ///< the trained predictor, deeper than the target
  double learning_rate = 1e-3;      ///< Adam's
  std::int64_t warmup_steps = 1000; ///< steps that only fill the observation statistics (reward 0)
  double train_fraction = 1.0;      ///< share of steps whose observation trains the predictor
  int batch_size = 1;               ///< observations per Adam step
  bool normalize_reward = true;     ///< divide by the running std of the discounted intrinsic return
  double return_gamma = 0.99;       ///< discount of that return
  double observation_clip = 5.0;    ///< whitened features are clipped to [-clip, clip]
};

[[nodiscard]] rnd_config config_from_json(const nlohmann::json& params);

/// Random network distillation (Burda, Edwards, Storkey & Klimov 2018): the reward of a step is the
/// predictor's mean squared error against a fixed random network on the whitened features of s_t+1,
/// measured before the predictor learns from them.
class rnd_motivation final : public motivation {
public:
  /// Throws std::invalid_argument when the chosen input has no dense features.
  rnd_motivation(const rnd_config& config, const motivation_context& ctx);

  double reward(const transition& t) override;
  void reset() override;

  /// The mean squared error of the predictor on `features` (whitened as now), without learning.
  [[nodiscard]] double error(std::span<const double> features);
  [[nodiscard]] const nn::mlp<float>& target() const noexcept { return target_; }
  [[nodiscard]] const nn::mlp<float>& predictor() const noexcept { return predictor_; }

private:
  void initialise();
  void train();

  rnd_config config_;
  feature_input input_;
  std::uint64_t seed_;
  rng random_;
  nn::mlp<float> target_, predictor_;
  std::optional<nn::adam<float>> optimiser_;
  nn::running_normalizer<float> observations_;
  nn::running_moments returns_{1};
  double discounted_return_ = 0.0;
  std::int64_t steps_ = 0;
  nn::matrix<float> raw_;       // this step's features, one column
  nn::matrix<float> whitened_;  // the same, whitened
  nn::matrix<float> batch_;     // whitened observations waiting to train the predictor
  nn::matrix<float> targets_;   // the target's output for each of them
  nn::matrix<float> gradient_;  // dL/d(predictor output) for the batch
  nn::index pending_ = 0;       // columns of batch_ in use
};

const plugin_descriptor& descriptor();

} // namespace imrl::rnd
