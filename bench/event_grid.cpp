#include "event_grid.hpp"

#include <memory>
#include <stdexcept>
#include <string>

namespace imrl::bench {

namespace {

constexpr double step_cost = -0.01;

constexpr param_spec schema[] = {
    {.name = "side",
     .type = param_type::integer,
     .default_json = "24",
     .min = 2,
     .max = 256,
     .unit = "cells",
     .description = "Cells per side of the square grid"},
    {.name = "events",
     .type = param_type::integer,
     .default_json = "8",
     .min = 1,
     .max = max_events,
     .description = "Salient cells, each with its own event; at most side * side"},
    {.name = "kidnap_period",
     .type = param_type::integer,
     .default_json = "250",
     .min = 1,
     .unit = "steps",
     .description = "Steps from a reset to the step that is truncated"},
};

} // namespace

event_grid_environment::event_grid_environment(std::int32_t side, std::int32_t events, std::int64_t kidnap_period)
    : side_(side), kidnap_period_(kidnap_period) {
  const std::int64_t cells = std::int64_t{side} * side;
  if (events > cells)
    throw std::invalid_argument("bench/event-grid-v1: " + std::to_string(events) + " events do not fit " +
                                std::to_string(cells) + " cells; use at most side * side events");
  spec_.state_count = cells;
  spec_.action_count = 4;
  spec_.action_names = {"up", "down", "left", "right"};
  spec_.features = {{"x", 0.0, side - 1.0}, {"y", 0.0, side - 1.0}};
  event_of_cell_.assign(static_cast<std::size_t>(cells), -1);
  for (std::int32_t k = 0; k < events; ++k) {
    // The middle of the k-th of `events` equal stretches of the cells, so the cells are distinct.
    const std::int64_t cell = (2 * std::int64_t{k} + 1) * cells / (2 * std::int64_t{events});
    event_of_cell_[static_cast<std::size_t>(cell)] = static_cast<std::int8_t>(k);
    spec_.events.push_back("cell_" + std::to_string(k));
  }
}

observation event_grid_environment::current_observation() noexcept {
  features_ = {static_cast<double>(x_), static_cast<double>(y_)};
  return observation{state_id{y_} * side_ + x_, features_};
}

observation event_grid_environment::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.reseed(*seed);
  const auto start = static_cast<std::int64_t>(rng_.below(static_cast<std::uint64_t>(spec_.state_count)));
  x_ = static_cast<std::int32_t>(start % side_);
  y_ = static_cast<std::int32_t>(start / side_);
  episode_steps_ = 0;
  running_ = true;
  return current_observation();
}

step_result event_grid_environment::step(action_id action) {
  if (!running_)
    throw std::logic_error("bench/event-grid-v1: step() before reset() or after a truncated step; call reset()");
  if (action < 0 || action >= spec_.action_count)
    throw std::invalid_argument("bench/event-grid-v1: action " + std::to_string(action) + " is not in [0, 4)");
  const std::int32_t before_x = x_, before_y = y_;
  switch (action) {
  case 0: y_ = y_ > 0 ? y_ - 1 : y_; break;
  case 1: y_ = y_ < side_ - 1 ? y_ + 1 : y_; break;
  case 2: x_ = x_ > 0 ? x_ - 1 : x_; break;
  default: x_ = x_ < side_ - 1 ? x_ + 1 : x_; break;
  }
  ++episode_steps_;
  step_result result;
  result.obs = current_observation();
  result.reward_ext = step_cost;
  const std::int8_t event = event_of_cell_[static_cast<std::size_t>(result.obs.state)];
  if (event >= 0 && (x_ != before_x || y_ != before_y)) result.events.insert(event);
  result.truncated = episode_steps_ >= kidnap_period_;
  running_ = !result.truncated;
  return result;
}

const plugin_descriptor& event_grid_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "bench/event-grid-v1";
    p.version = "1.0.0";
    p.summary = "A grid with a chosen number of salient cells, for the benchmarks";
    p.params = schema;
    p.make_environment = [](const nlohmann::json& params) -> std::unique_ptr<environment> {
      return std::make_unique<event_grid_environment>(params.at("side").get<std::int32_t>(),
                                                      params.at("events").get<std::int32_t>(),
                                                      params.at("kidnap_period").get<std::int64_t>());
    };
    return p;
  }();
  return d;
}

} // namespace imrl::bench
