// example/event-state-novelty-v1: the novelty of a salient event from where the agent stood,
// counted rather than predicted. For each event e of a step from s_t:
//   beta / sqrt(N(e, s_t)),  N(e, s_t) = how often e has occurred on a step from s_t, this one included.
// Like the paper's salient novelty tau (1 - P(s_t+1 | s_t)) it fades as the agent learns to cause
// the event from s_t, but it needs no model from the learner, so any learner can use it.
#include <imrl/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

class event_state_novelty final : public imrl::motivation {
public:
  event_state_novelty(double beta, const imrl::environment_spec& env)
      : beta_(beta), states_(static_cast<std::size_t>(env.state_count)), counts_(env.events.size() * states_, 0) {
    if (env.state_count <= 0)
      throw std::invalid_argument("example/event-state-novelty-v1 counts discrete states, but the environment "
                                  "declares " +
                                  std::to_string(env.state_count));
  }

  double reward(const imrl::transition& t) override {
    double r = 0.0;
    t.events.for_each([&](imrl::event_id e) {
      auto& n = counts_[static_cast<std::size_t>(e) * states_ + static_cast<std::size_t>(t.obs.state)];
      r += beta_ / std::sqrt(static_cast<double>(++n));
    });
    return r;
  }

  void reset() override { std::fill(counts_.begin(), counts_.end(), std::uint32_t{0}); }

private:
  double beta_;
  std::size_t states_;
  std::vector<std::uint32_t> counts_; // [event * states + state]
};

constexpr imrl::param_spec parameters[] = {
    {.name = "beta",
     .type = imrl::param_type::real,
     .default_json = "1.0",
     .min = 0.0,
     .unit = "intrinsic reward",
     .description = "Reward of the first occurrence of an event from a state; the n-th earns beta / sqrt(n)"},
};

const imrl::plugin_descriptor& descriptor() {
  static const imrl::plugin_descriptor d = [] {
    imrl::plugin_descriptor p;
    p.kind = imrl::plugin_kind::motivation;
    p.id = "example/event-state-novelty-v1";
    p.version = "1.0.0";
    p.summary = "Count novelty of each salient event from the state it was caused in: beta / sqrt(N(e, s))";
    p.params = parameters;
    p.make_motivation = [](const nlohmann::json& params,
                           const imrl::motivation_context& ctx) -> std::unique_ptr<imrl::motivation> {
      return std::make_unique<event_state_novelty>(params.at("beta").get<double>(), ctx.env);
    };
    return p;
  }();
  return d;
}

} // namespace

IMRL_PLUGIN(descriptor())
