// A learner built against the 1.0 SDK (tests/loader/sdk-1.0). It moves right three times, then left,
// over and over and, on the legacy world, refuses (throws) any transition whose fields are not what the legacy world's
// rules and the legacy signal's reward make them.
#include "legacy_line.hpp"

#include <imrl/plugin.hpp>

#include <stdexcept>

namespace {

class rightward_policy final : public imrl::policy {
public:
  void begin_episode(const imrl::observation&) override {}
  imrl::action_id act(const imrl::observation&) override { return 1; }
};

class legacy_learner final : public imrl::learner {
public:
  legacy_learner(double reward_int, bool checks) : reward_int_(reward_int), checks_(checks) {}

  void begin_episode(const imrl::observation& first) override {
    if (!checks_) return;
    if (const std::string problem = legacy::observation_problem(first, 0, "first"); !problem.empty())
      throw std::logic_error("legacy learner: begin_episode: " + problem);
    cell_ = 0;
  }

  imrl::action_id act(const imrl::observation& obs) override {
    if (!checks_) return acts_++ % 4 == 3 ? 0 : 1;
    if (const std::string problem = legacy::observation_problem(obs, cell_, "obs"); !problem.empty())
      throw std::logic_error("legacy learner: act: " + problem);
    action_ = acts_++ % 4 == 3 ? 0 : 1;
    return action_;
  }

  void observe(const imrl::transition& t) override {
    if (!checks_) return;
    if (const std::string problem = checker_.problem(t, cell_, action_, reward_int_); !problem.empty())
      throw std::logic_error("legacy learner: observe: " + problem);
    cell_ = t.next_obs.state;
  }

  std::unique_ptr<imrl::policy> make_policy(const imrl::policy_request&) const override {
    return std::make_unique<rightward_policy>();
  }

  nlohmann::json report() const override { return {{"checked", checker_.checked()}}; }

private:
  double reward_int_;
  bool checks_; // on the legacy world, whose rules it knows
  legacy::transition_checker checker_;
  imrl::state_id cell_ = 0;
  imrl::action_id action_ = 0;
  std::int64_t acts_ = 0;
};

constexpr imrl::param_spec params[] = {
    {"reward_int", imrl::param_type::real, "0.25", 0, 1, "", "", "the intrinsic reward every transition holds"}};

const imrl::plugin_descriptor& descriptor() {
  static const imrl::plugin_descriptor d = [] {
    imrl::plugin_descriptor p;
    p.kind = imrl::plugin_kind::learner;
    p.id = "legacy/learner-v1";
    p.version = "1.0.0";
    p.summary = "Checks every field of its transitions, built against ABI 1.0";
    p.params = params;
    p.make_learner = [](const nlohmann::json& j, const imrl::learner_context& ctx) -> std::unique_ptr<imrl::learner> {
      return std::make_unique<legacy_learner>(j.at("reward_int").get<double>(), legacy::is_legacy_world(ctx.env));
    };
    return p;
  }();
  return d;
}

} // namespace

IMRL_PLUGIN(descriptor())
