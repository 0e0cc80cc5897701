#pragma once
// The suite's own small world, in which it trains the learners it checks. It uses nothing but the
// SDK, so a test plugin can be built from it too (and checked like any other environment).

#include <imrl/environment.hpp>
#include <imrl/random.hpp>

#include <array>
#include <stdexcept>
#include <string>

namespace imrl::conformance {

/// Twelve cells in a ring. "forward" and "back" move one cell (each slips, leaving the robot where
/// it was, with probability 0.1); "push" rings the bell in cell 0 (reward 1), sounds the chime in
/// cell 6, and ends the episode (terminated) in cell 9. Every step costs 0.01; an episode is
/// truncated after 30 steps; each starts in a uniformly random cell. The one feature is the cell
/// scaled to [0, 1].
class check_world final : public environment {
public:
  static constexpr state_id cells = 12;
  static constexpr state_id bell_cell = 0;
  static constexpr state_id chime_cell = 6;
  static constexpr state_id exit_cell = 9;
  static constexpr int episode_limit = 30;
  static constexpr double slip = 0.1;
  static constexpr double step_reward = -0.01;
  static constexpr double bell_reward = 1.0;
  enum action : action_id { forward, back, push };
  enum event : event_id { bell, chime };

  check_world() {
    spec_.state_count = cells;
    spec_.action_count = 3;
    spec_.action_names = {"forward", "back", "push"};
    spec_.features = {{"position", 0.0, 1.0}};
    spec_.events = {"bell", "chime"};
  }

  [[nodiscard]] const environment_spec& spec() const noexcept override { return spec_; }

  observation reset(std::optional<std::uint64_t> seed) override {
    if (seed) rng_.reseed(*seed);
    cell_ = static_cast<state_id>(rng_.below(cells));
    steps_ = 0;
    running_ = true;
    return current();
  }

  step_result step(action_id a) override {
    if (!running_)
      throw std::logic_error("check world: step() called before reset() or after the episode ended; call reset()");
    if (a < 0 || a >= spec_.action_count)
      throw std::invalid_argument("check world: action " + std::to_string(a) +
                                  " is not one of 0 (forward), "
                                  "1 (back) and 2 (push)");
    step_result r;
    r.reward_ext = step_reward;
    if (a == push) {
      if (cell_ == bell_cell) {
        r.events.insert(bell);
        r.reward_ext += bell_reward;
      }
      if (cell_ == chime_cell) r.events.insert(chime);
      r.terminated = cell_ == exit_cell;
    } else if (!rng_.bernoulli(slip)) {
      cell_ = (cell_ + (a == forward ? 1 : cells - 1)) % cells;
    }
    r.truncated = !r.terminated && ++steps_ >= episode_limit;
    running_ = !r.terminated && !r.truncated;
    r.obs = current();
    return r;
  }

private:
  observation current() noexcept {
    features_[0] = static_cast<double>(cell_) / static_cast<double>(cells - 1);
    return observation{cell_, features_};
  }

  environment_spec spec_;
  rng rng_;
  state_id cell_ = 0;
  int steps_ = 0;
  bool running_ = false;
  std::array<double, 1> features_{};
};

} // namespace imrl::conformance
