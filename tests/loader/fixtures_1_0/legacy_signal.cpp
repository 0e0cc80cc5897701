// A motivation signal built against the 1.0 SDK (tests/loader/sdk-1.0). It rewards every step with
// legacy::signal_reward and, on the legacy world, refuses (throws) a transition whose fields break the legacy world's
// rules; it infers the state acted in from the previous transition, as a signal sees no act().
#include "legacy_line.hpp"

#include <imrl/plugin.hpp>

#include <stdexcept>

namespace {

class legacy_signal final : public imrl::motivation {
public:
  explicit legacy_signal(bool checks) : checks_(checks) {}

  double reward(const imrl::transition& t) override {
    if (!checks_) return legacy::signal_reward;
    if (const std::string problem = checker_.problem(t, cell_, t.action, 0.0); !problem.empty())
      throw std::logic_error("legacy signal: reward: " + problem);
    cell_ = t.terminated || t.truncated ? 0 : t.next_obs.state;
    return legacy::signal_reward;
  }

  void reset() override {
    checker_ = {};
    cell_ = 0;
  }

private:
  bool checks_; // on the legacy world, whose rules it knows
  legacy::transition_checker checker_;
  imrl::state_id cell_ = 0;
};

const imrl::plugin_descriptor& descriptor() {
  static const imrl::plugin_descriptor d = [] {
    imrl::plugin_descriptor p;
    p.kind = imrl::plugin_kind::motivation;
    p.id = "legacy/signal-v1";
    p.version = "1.0.0";
    p.summary = "Checks every field of its transitions, built against ABI 1.0";
    p.make_motivation = [](const nlohmann::json&,
                           const imrl::motivation_context& ctx) -> std::unique_ptr<imrl::motivation> {
      return std::make_unique<legacy_signal>(legacy::is_legacy_world(ctx.env));
    };
    return p;
  }();
  return d;
}

} // namespace

IMRL_PLUGIN(descriptor())
