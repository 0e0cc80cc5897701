#pragma once
/// A grid with a chosen number of salient events, for the benchmark of how the agent's cost grows
/// with its options: the state count stays fixed while the event count (hence the options the
/// learner forms) grows. Linked into the benchmark, not installed as a plugin.

#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace imrl::bench {

/// A side x side grid; cell (x, y) is state y * side + x. Actions: up, down, left, right (a move
/// into the border stays put). `events` cells, spread evenly over the grid in id order, each raise
/// their own salient event "cell_<k>" on the step that enters them. Every step costs 0.01; the
/// episode is truncated every `kidnap_period` steps and restarts in a uniformly random cell.
class event_grid_environment final : public environment {
public:
  event_grid_environment(std::int32_t side, std::int32_t events, std::int64_t kidnap_period);

  [[nodiscard]] const environment_spec& spec() const noexcept override { return spec_; }
  observation reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  step_result step(action_id action) override;

private:
  [[nodiscard]] observation current_observation() noexcept;

  std::int32_t side_;
  std::int64_t kidnap_period_;
  environment_spec spec_;
  std::vector<std::int8_t> event_of_cell_; ///< per state: its event id, or -1
  std::int32_t x_ = 0;
  std::int32_t y_ = 0;
  std::int64_t episode_steps_ = 0;
  bool running_ = false;
  std::array<double, 2> features_{};
  rng rng_;
};

/// id bench/event-grid-v1; params side (2..256), events (1..64, at most side * side), kidnap_period.
const plugin_descriptor& event_grid_descriptor();

} // namespace imrl::bench
