#pragma once
#include <imrl/plugin.hpp>

#include <array>
#include <cstdint>

namespace imrl::event_novelty {

/// The novelty of salient events, counted without any state: r_int = beta * sum over the step's
/// events e of 1 / sqrt(N(e)), N(e) the occurrences of e so far, this one included. It reads no
/// observation, so it pairs with any world, layer and learner (a linear learner over tiles, which
/// has neither state ids nor a predictor for imrl/salient-novelty-v1).
class event_novelty_motivation final : public motivation {
public:
  explicit event_novelty_motivation(double beta) noexcept : beta_(beta) {}

  double reward(const transition& t) override;
  void reset() override { counts_.fill(0); }

  /// N(e) so far.
  [[nodiscard]] std::int64_t count(event_id e) const noexcept { return counts_[static_cast<std::size_t>(e)]; }

private:
  double beta_;
  std::array<std::int64_t, max_events> counts_{};
};

const plugin_descriptor& descriptor();

} // namespace imrl::event_novelty
