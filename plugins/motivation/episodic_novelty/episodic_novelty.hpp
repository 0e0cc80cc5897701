#pragma once
#include <imrl/feature_input.hpp>
#include <imrl/nn/mlp.hpp>
#include <imrl/nn/normalizer.hpp>
#include <imrl/nn/optimizer.hpp>
#include <imrl/plugin.hpp>

#include <optional>
#include <string>
#include <vector>

namespace imrl::episodic_novelty {

struct episodic_novelty_config {
  std::string input = "world";
  int neighbours = 10;               ///< k
  double cluster_distance = 0.008;   ///< xi
  double kernel_epsilon = 1e-4;      ///< eps
  double pseudo_count = 1e-3;        ///< c
  double max_similarity = 8.0;       ///< s_max
  int max_memory = 10000;            ///< entries of the episodic memory; the oldest go first
  bool lifelong = false;             ///< modulate by an RND lifelong novelty
  double max_modulation = 5.0;       ///< L
  double lifelong_learning_rate = 1e-3;
};

[[nodiscard]] episodic_novelty_config config_from_json(const nlohmann::json& params);

/// NGU's episodic novelty (Badia et al. 2020): the inverse of a kernel pseudo-count of s_t+1's
/// features among this episode's, optionally times a lifelong novelty from random network
/// distillation.
class episodic_novelty_motivation final : public motivation {
public:
  episodic_novelty_motivation(const episodic_novelty_config& config, const motivation_context& ctx);

  double reward(const transition& t) override;
  void reset() override;

  /// The episodic reward of `features` against the memory as it is, then the features join it.
  double episodic(std::span<const double> features);
  [[nodiscard]] std::size_t memory_size() const noexcept { return stored_; }
  [[nodiscard]] double mean_squared_distance() const noexcept { return distances_.mean()[0]; }

private:
  void initialise();
  double lifelong_modulation(std::span<const double> features);

  episodic_novelty_config config_;
  feature_input input_;
  std::uint64_t seed_;
  std::vector<double> memory_; // max_memory rows of the feature count, a ring
  std::size_t stored_ = 0, next_slot_ = 0;
  std::vector<double> squared_; // scratch: squared distances to every stored entry
  nn::running_moments distances_{1}; // of the k nearest squared distances, for d_m^2
  bool episode_ended_ = false;
  // The lifelong novelty: RND's predictor error, standardised by its running moments.
  rng random_;
  std::optional<nn::mlp<float>> target_, predictor_;
  std::optional<nn::adam<float>> optimiser_;
  std::optional<nn::running_normalizer<float>> whitening_;
  nn::running_moments errors_{1};
  nn::matrix<float> raw_, whitened_, gradient_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::episodic_novelty
