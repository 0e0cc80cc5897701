#pragma once
#include <imrl/feature_input.hpp>
#include <imrl/nn/mlp.hpp>
#include <imrl/nn/optimizer.hpp>
#include <imrl/plugin.hpp>

#include <optional>
#include <string>
#include <vector>

namespace imrl::iac {

enum class progress_kind : std::uint8_t {
  absolute, ///< |mean(older half) - mean(newer half)| (R-IAC)
  signed_,  ///< mean(older half) - mean(newer half): only a falling error earns (IAC)
};

struct iac_config {
  std::string input = "world";
  int hidden = 64;
  double learning_rate = 1e-3;
  int max_region_size = 200; ///< a region with more exemplars splits
  int min_region_size = 20;  ///< neither part of a split may hold fewer
  int window = 200;          ///< the latest errors of a region that its progress is measured over
  int split_attempts = 50;
  progress_kind progress = progress_kind::absolute;
  double scale = 1.0;
};

[[nodiscard]] iac_config config_from_json(const nlohmann::json& params);

/// Learning progress over regions of sensorimotor space (Oudeyer, Kaplan & Hafner 2007; R-IAC,
/// Baranes & Oudeyer 2009): a forward model predicts the next features from the features and the
/// action; the space of (features, action) is split into regions as exemplars accumulate, and a step
/// earns the progress of its region's prediction error over the latest errors there.
class iac_motivation final : public motivation {
public:
  iac_motivation(const iac_config& config, const motivation_context& ctx);

  double reward(const transition& t) override;
  void reset() override;

  /// Learning progress of `errors`' latest `window` values (what a region earns).
  [[nodiscard]] static double progress(std::span<const double> errors, int window, progress_kind kind);
  [[nodiscard]] std::size_t region_count() const noexcept { return leaves_; }

  /// Adds an exemplar with its error to the region it falls in, splits that region when it is full,
  /// and returns the learning progress of the region the exemplar ended up in.
  double add(std::span<const float> point, double error);

private:
  struct region {
    std::vector<float> points;  // exemplars, row after row of dims_ values, oldest first
    std::vector<double> errors; // their prediction errors, in the same order
    int below = -1, above = -1; // children once split
    int dimension = 0;
    float threshold = 0.0F;     // points with x[dimension] < threshold go below
  };
  void initialise();
  int leaf_of(std::span<const float> point) const;
  int split(int index); // the leaf the newest exemplar is in afterwards
  [[nodiscard]] double split_score(const region& r, int dimension, float threshold);

  iac_config config_;
  feature_input input_;
  nn::index actions_;
  std::uint64_t seed_;
  rng random_;
  std::size_t dims_; // features, then the action
  nn::mlp<float> model_;
  std::optional<nn::adam<float>> optimiser_;
  std::vector<region> regions_;
  std::size_t leaves_ = 1;
  nn::vector<float> centre_, inverse_half_range_;
  nn::matrix<float> model_input_, next_, gradient_;
  std::vector<float> point_;
  std::vector<double> below_errors_, above_errors_; // scratch of split_score
};

const plugin_descriptor& descriptor();

} // namespace imrl::iac
