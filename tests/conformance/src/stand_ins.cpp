#include "stand_ins.hpp"

#include "check_world.hpp"

#include <memory>

namespace imrl::conformance::detail {

namespace {

class random_policy final : public policy {
public:
  random_policy(action_id actions, std::uint64_t seed) noexcept : actions_(actions), rng_(seed) {}
  void begin_episode(const observation&) override {}
  action_id act(const observation&) override { return static_cast<action_id>(rng_.below(actions_)); }

private:
  std::uint64_t actions_;
  rng rng_;
};

class random_learner final : public learner {
public:
  explicit random_learner(const learner_context& ctx) noexcept
      : actions_(static_cast<std::uint64_t>(ctx.env.action_count)), rng_(ctx.seed) {}
  void begin_episode(const observation&) override {}
  action_id act(const observation&) override { return static_cast<action_id>(rng_.below(actions_)); }
  void observe(const transition&) override {}
  [[nodiscard]] std::unique_ptr<policy> make_policy(const policy_request& request) const override {
    if (request.what != policy_request::kind::behavior) return nullptr;
    return std::make_unique<random_policy>(static_cast<action_id>(actions_), request.seed);
  }
  [[nodiscard]] const predictor* get_predictor() const noexcept override { return &predictor_; }

private:
  std::uint64_t actions_;
  rng rng_;
  stand_in_predictor predictor_;
};

constexpr const char* random_learner_provides[] = {predictor_capability};

environment_spec grid_spec(bool with_events) {
  environment_spec spec;
  spec.state_count = 25;
  spec.action_count = 4;
  spec.action_names = {"up", "down", "left", "right"};
  spec.features = {{"x", 0.0, 1.0}, {"y", 0.0, 1.0}};
  if (with_events) spec.events = {"light_on", "door_open", "bell"};
  return spec;
}

} // namespace

const plugin_descriptor& check_world_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "conformance/check-world-v1";
    p.version = "1.0.0";
    p.summary = "The conformance suite's ring of twelve cells with a bell, a chime and an exit";
    p.make_environment = [](const nlohmann::json&) -> std::unique_ptr<environment> {
      return std::make_unique<check_world>();
    };
    return p;
  }();
  return d;
}

const plugin_descriptor& check_learner_descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::learner;
    p.id = "conformance/random-learner-v1";
    p.version = "1.0.0";
    p.summary = "The conformance suite's learner: uniformly random actions, and a stand-in predictor";
    p.provides = random_learner_provides;
    // It reads nothing of its observations, so it suits any representation the suite checks.
    p.reads = observation_parts::none;
    p.make_learner = [](const nlohmann::json&, const learner_context& ctx) -> std::unique_ptr<learner> {
      return std::make_unique<random_learner>(ctx);
    };
    return p;
  }();
  return d;
}

double stand_in_predictor::event_probability(event_id e, state_id state, state_id next) const {
  ++questions_;
  const std::uint64_t key = mix_seed(static_cast<std::uint64_t>(e) ^ mix_seed(static_cast<std::uint64_t>(state)) ^
                                     mix_seed(mix_seed(static_cast<std::uint64_t>(next))));
  return static_cast<double>(key >> 11) * 0x1.0p-53;
}

const environment_spec& signal_world_spec() {
  static const environment_spec spec = grid_spec(true);
  return spec;
}

const environment_spec& eventless_world_spec() {
  static const environment_spec spec = grid_spec(false);
  return spec;
}

transition_stream::transition_stream(const environment_spec& spec, std::uint64_t seed, double event_probability)
    : spec_(spec), rng_(seed), event_probability_(event_probability) {
  current_.step = -1;
}

observation transition_stream::observe(state_id s, std::size_t buffer) noexcept {
  constexpr state_id side = 5;
  features_[buffer] = {static_cast<double>(s % side) / (side - 1), static_cast<double>(s / side) / (side - 1)};
  return observation{s, features_[buffer]};
}

const transition& transition_stream::next() noexcept {
  const auto states = static_cast<std::uint64_t>(spec_.state_count);
  if (episode_over_) {
    current_.obs = observe(static_cast<state_id>(rng_.below(states)), newest_);
  } else {
    current_.obs = current_.next_obs; // its features are in buffer newest_, left untouched below
  }
  newest_ = 1 - newest_;
  current_.next_obs = observe(static_cast<state_id>(rng_.below(states)), newest_);
  current_.action = static_cast<action_id>(rng_.below(static_cast<std::uint64_t>(spec_.action_count)));
  current_.events = event_set{};
  for (std::size_t e = 0; e < spec_.events.size(); ++e)
    if (rng_.bernoulli(event_probability_)) current_.events.insert(static_cast<event_id>(e));
  const bool bell = spec_.events.size() == 3 && current_.events.contains(2);
  current_.reward_ext = check_world::step_reward + (bell ? check_world::bell_reward : 0.0);
  current_.reward_int = 0.0;
  current_.terminated = rng_.bernoulli(0.01);
  current_.truncated = !current_.terminated && rng_.bernoulli(0.02);
  episode_over_ = current_.terminated || current_.truncated;
  ++current_.step;
  return current_;
}

} // namespace imrl::conformance::detail
