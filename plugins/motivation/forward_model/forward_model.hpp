#pragma once
#include <imrl/feature_input.hpp>
#include <imrl/nn/mlp.hpp>
#include <imrl/nn/optimizer.hpp>
#include <imrl/plugin.hpp>

#include <optional>
#include <string>

namespace imrl::forward_model {

enum class feature_space : std::uint8_t {
  raw, ///< the features themselves, scaled into [-1, 1] by their bounds
  icm, ///< an embedding learned by an inverse model (Pathak et al. 2017)
};

struct forward_model_config {
  std::string input = "world";
  feature_space space = feature_space::raw;
  int hidden = 64;               ///< the forward and inverse models' hidden layer
  int embedding = 16;            ///< ICM: width of phi
  int encoder_hidden = 64;       ///< ICM: the encoder's hidden layers' width
  int encoder_hidden_layers = 2; ///< ICM: the encoder features -> [hidden]* -> embedding
  double learning_rate = 1e-3;
  double scale = 1.0;            ///< eta: reward = eta * 0.5 * ||prediction - target||^2
  double forward_weight = 0.2;   ///< ICM: beta of (1 - beta) L_inverse + beta L_forward
  bool detach_features = true;   ///< ICM: the forward loss does not train the encoder
};

[[nodiscard]] forward_model_config config_from_json(const nlohmann::json& params);

/// Curiosity as the prediction error of a learned forward model of the next features given the
/// features and the action, measured before the model learns from the step: in the raw features,
/// or in a feature space learned with an inverse model (ICM).
class forward_model_motivation final : public motivation {
public:
  forward_model_motivation(const forward_model_config& config, const motivation_context& ctx);

  double reward(const transition& t) override;
  void reset() override;

  /// ICM's encoder phi; nullptr in the raw feature space.
  [[nodiscard]] const nn::mlp<float>* encoder() const noexcept { return encoder_ ? &*encoder_ : nullptr; }

private:
  void initialise();
  void scale_into(std::span<const double> features, nn::index column);
  double raw_step(action_id action);
  double icm_step(action_id action);

  forward_model_config config_;
  feature_input input_;
  nn::index actions_;
  std::uint64_t seed_;
  nn::mlp<float> forward_; // [phi(s) or x_t, one-hot a] -> hidden -> phi(s') or x_t+1
  std::optional<nn::mlp<float>> encoder_, inverse_;
  std::optional<nn::adam<float>> forward_optimiser_, encoder_optimiser_, inverse_optimiser_;
  nn::vector<float> centre_, inverse_half_range_;
  nn::matrix<float> pair_;          // x_t and x_t+1, scaled: two columns
  nn::matrix<float> forward_input_; // one column
  nn::matrix<float> inverse_input_; // one column: [phi(s); phi(s')]
  nn::matrix<float> forward_gradient_, inverse_gradient_, encoder_gradient_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::forward_model
