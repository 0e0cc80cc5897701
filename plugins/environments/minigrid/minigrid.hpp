#pragma once
/// imrl/minigrid-v1: Farama MiniGrid's worlds as an imrl environment (see README.md and
/// docs/minigrid.md).

#include "families.hpp"
#include "state_index.hpp"
#include "world.hpp"

#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace imrl::minigrid {

/// The observation's features: the view's 147 numbers, then the direction.
inline constexpr std::size_t feature_count = image_size + 1;

struct minigrid_config {
  const family* world_family = nullptr;
  /// Fixed start states, one per layout an episode may begin from (cycled through in order); empty:
  /// every episode draws a new layout from the environment's random stream.
  std::vector<world> starts;
  std::int64_t max_steps = 0; ///< 0: the family's (or the layout's) own
  std::int64_t max_states = 0;
};

/// Reads a complete, schema-valid params object. Throws std::invalid_argument for a bad layout,
/// naming where in the parameter it is wrong.
[[nodiscard]] minigrid_config config_from_json(const nlohmann::json& params);

class minigrid_environment final : public environment {
public:
  explicit minigrid_environment(minigrid_config config);

  [[nodiscard]] const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  step_result step(action_id action) override;

  /// The world as it stands (for tests and tools).
  [[nodiscard]] const world& current() const noexcept { return world_; }

private:
  enum class phase : std::uint8_t { before_reset, running, ended };

  [[nodiscard]] observation current_observation(bool view_changed = true) noexcept;

  minigrid_config config_;
  environment_spec spec_;
  std::optional<state_index> states_;
  world world_;
  /// The events this world reports: all but task_success where success is entering the goal, which
  /// `goal` already says (an options learner would otherwise learn the same skill twice).
  std::uint64_t event_mask_ = 0;
  std::size_t layout_ = 0;      ///< which of config_.starts this episode began from
  std::size_t next_layout_ = 0;
  phase phase_ = phase::before_reset;
  std::array<double, feature_count> features_{};
  rng rng_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::minigrid
