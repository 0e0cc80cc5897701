#pragma once
/// imrl/grid-v1: a uniform discretisation of chosen dense features into one state id, the simplest
/// layer between a continuous world and a tabular learner. See README.md for the formula.

#include <imrl/plugin.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace imrl::grid {

/// One discretised feature: which world feature, the interval cut into `bins` equal bins, and the
/// bin's weight in the state id.
struct axis {
  std::size_t feature;
  double low;
  double bins_per_unit; ///< bins / (high - low)
  std::int64_t bins;
  state_id stride;
};

/// Reads `features` and `bins` against the world's spec. Throws std::invalid_argument naming the
/// parameter and the entry for an unknown or repeated feature name, bins below 1, an interval with
/// low >= high, or more states than max_states.
[[nodiscard]] std::vector<axis> axes_from_json(const nlohmann::json& params, const environment_spec& world);

/// The most states a grid declares (2^40), so that state ids and tables sized by them stay sane.
inline constexpr state_id max_states = state_id{1} << 40;

class grid final : public representation {
public:
  explicit grid(std::vector<axis> axes);

  [[nodiscard]] const encoding_spec& spec() const noexcept override { return spec_; }
  observation encode(const observation& world_obs) override { return encode_frozen(world_obs); }
  [[nodiscard]] observation encode_frozen(const observation& world_obs) const override;
  /// Nothing is learned: a grid is the same from its creation on.
  void reset() override {}

  /// The state id of a feature vector (README.md): sum over axes of bin * stride.
  [[nodiscard]] state_id state_of(std::span<const double> features) const noexcept;

private:
  std::vector<axis> axes_;
  encoding_spec spec_;
};

/// id imrl/grid-v1: the parameter schema and the factory.
const plugin_descriptor& descriptor();

} // namespace imrl::grid
