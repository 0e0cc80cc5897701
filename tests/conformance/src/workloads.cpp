#include "workloads.hpp"

#include <imrl/random.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace imrl::conformance::detail {

namespace {

/// The intrinsic reward the learner checks hand a learner on a step with an event: any finite
/// value does, as long as the same step always gets the same one.
constexpr double event_bonus = 0.1;

action_id checked_action(action_id a, const environment_spec& spec, const char* who) {
  if (a < 0 || a >= spec.action_count)
    throw action_out_of_range(fmt::format("{} returned action {}, outside [0, {})", who, a, spec.action_count));
  return a;
}

class environment_workload final : public workload {
public:
  environment_workload(check_context& ctx, const nlohmann::json& params, std::uint64_t seed)
      : env_(ctx.plugin().make_environment(params)), actions_(derive_seed(seed, "actions")) {
    note_call("reset(seed)");
    digest_.add(env_->reset(seed));
  }
  void advance(std::int64_t steps) override {
    const auto count = static_cast<std::uint64_t>(env_->spec().action_count);
    for (std::int64_t i = 0; i < steps; ++i) {
      note_call("step()");
      note_step(i);
      const step_result r = env_->step(static_cast<action_id>(actions_.below(count)));
      digest_.add(r);
      if (r.terminated || r.truncated) {
        note_call("reset()");
        digest_.add(env_->reset());
      }
    }
  }

private:
  std::shared_ptr<environment> env_;
  rng actions_;
};

class motivation_workload final : public workload {
public:
  motivation_workload(check_context& ctx, const nlohmann::json& params, std::uint64_t seed)
      : stream_(signal_world_spec(), derive_seed(seed, "transitions"), 0.2) {
    const predictor* given = ctx.needs(predictor_capability) ? &predictor_ : nullptr;
    note_call("the factory");
    signal_ = ctx.plugin().make_motivation(params, motivation_context{signal_world_spec(), given, seed});
  }
  void advance(std::int64_t steps) override {
    note_call("reward()");
    for (std::int64_t i = 0; i < steps; ++i) {
      note_step(i);
      digest_.add(signal_->reward(stream_.next()));
    }
  }

private:
  stand_in_predictor predictor_;
  transition_stream stream_;
  std::shared_ptr<motivation> signal_;
};

std::shared_ptr<learner> make_learner_in(check_context& ctx, const nlohmann::json& params, const environment& world,
                                         std::uint64_t seed) {
  note_call("the factory");
  return ctx.plugin().make_learner(params, learner_context{world.spec(), seed});
}

class learner_workload final : public workload {
public:
  learner_workload(check_context& ctx, const nlohmann::json& params, std::uint64_t seed)
      : world_(ctx.make_learner_world()),
        driver_(make_learner_in(ctx, params, *world_, seed), world_, derive_seed(seed, "world"), false) {}
  void advance(std::int64_t steps) override {
    for (std::int64_t i = 0; i < steps; ++i)
      digest_.add(static_cast<std::uint64_t>(driver_.step()));
  }

private:
  std::shared_ptr<environment> world_;
  learner_driver driver_;
};

class representation_workload final : public workload {
public:
  representation_workload(check_context& ctx, const nlohmann::json& params, std::uint64_t seed)
      : inputs_(derive_seed(seed, "world"), 2000) {
    note_call("the factory");
    layer_ = ctx.plugin().make_representation(params, representation_context{inputs_.spec(), seed});
  }
  void advance(std::int64_t steps) override {
    note_call("encode()");
    for (std::int64_t i = 0; i < steps; ++i) {
      note_step(i);
      digest_.add(layer_->encode(inputs_.at(next_++ % inputs_.size())));
    }
  }

private:
  world_observations inputs_;
  std::shared_ptr<representation> layer_;
  // Where the next advance() goes on: a run advanced in several calls sees the same inputs as one
  // advanced in a single call.
  std::size_t next_ = 0;
};

} // namespace

world_observations::world_observations(std::uint64_t seed, std::int64_t count)
    : width_(world_.spec().features.size()) {
  rng actions(derive_seed(seed, "actions"));
  const auto keep = [&](const observation& o) {
    states_.push_back(o.state);
    features_.insert(features_.end(), o.features.begin(), o.features.end());
  };
  keep(world_.reset(seed));
  while (static_cast<std::int64_t>(states_.size()) < count) {
    const step_result r =
        world_.step(static_cast<action_id>(actions.below(static_cast<std::uint64_t>(world_.spec().action_count))));
    keep(r.terminated || r.truncated ? world_.reset(std::nullopt) : r.obs);
  }
}

observation observation_copies::hold(const observation& o) {
  newest_ = 1 - newest_;
  std::vector<double>& buffer = buffers_[newest_];
  if (o.features.size() != buffer.size())
    throw std::logic_error(
        fmt::format("an observation has {} features but the spec declares {}", o.features.size(), buffer.size()));
  std::copy(o.features.begin(), o.features.end(), buffer.begin());
  return observation{o.state, buffer};
}

learner_driver::learner_driver(std::shared_ptr<learner> agent, std::shared_ptr<environment> world,
                               std::uint64_t world_seed, bool strict)
    : agent_(std::move(agent)), world_(std::move(world)), copies_(world_->spec().features.size()), strict_(strict) {
  note_call("environment reset(seed)");
  obs_ = copies_.hold(world_->reset(world_seed));
  note_call("begin_episode()");
  agent_->begin_episode(obs_);
}

action_id learner_driver::step() {
  const environment_spec& spec = world_->spec();
  note_call("act()");
  note_step(steps_);
  const action_id chosen = agent_->act(obs_);
  const action_id a = strict_ ? checked_action(chosen, spec, "act()")
                              : (chosen % spec.action_count + spec.action_count) % spec.action_count;
  note_call("environment step()");
  const step_result r = world_->step(a);
  const observation next = copies_.hold(r.obs);
  const double bonus = r.events.empty() ? 0.0 : event_bonus;
  events_ += r.events.size();
  note_call("observe()");
  agent_->observe(transition{obs_, a, next, r.reward_ext, bonus, r.events, r.terminated, r.truncated, steps_});
  obs_ = next;
  ++steps_;
  if (r.terminated || r.truncated) {
    note_call("environment reset()");
    obs_ = copies_.hold(world_->reset());
    note_call("begin_episode()");
    agent_->begin_episode(obs_);
  }
  return chosen;
}

std::vector<action_id> run_policy(policy& pi, environment& world, std::uint64_t seed, int horizon) {
  observation_copies copies(world.spec().features.size());
  note_call("environment reset(seed)");
  observation obs = copies.hold(world.reset(seed));
  note_call("policy begin_episode()");
  pi.begin_episode(obs);
  std::vector<action_id> actions;
  for (int k = 0; k < horizon; ++k) {
    note_call("policy act()");
    note_step(k);
    const action_id a = checked_action(pi.act(obs), world.spec(), "a policy's act()");
    actions.push_back(a);
    note_call("environment step()");
    const step_result r = world.step(a);
    if (r.terminated || r.truncated) break;
    obs = copies.hold(r.obs);
  }
  return actions;
}

std::unique_ptr<workload> make_workload(check_context& ctx, const nlohmann::json& params, std::uint64_t seed) {
  switch (ctx.plugin().kind()) {
  case plugin_kind::environment:
    return std::make_unique<environment_workload>(ctx, params, seed);
  case plugin_kind::motivation:
    return std::make_unique<motivation_workload>(ctx, params, seed);
  case plugin_kind::learner:
    return std::make_unique<learner_workload>(ctx, params, seed);
  case plugin_kind::representation:
    return std::make_unique<representation_workload>(ctx, params, seed);
  }
  throw std::logic_error("the conformance suite has no workload for this kind of plugin");
}

bool create_with_factory(check_context& ctx, const nlohmann::json& params) {
  const plugin_descriptor& d = ctx.plugin().descriptor();
  note_call("the factory");
  switch (d.kind) {
  case plugin_kind::environment:
    return d.make_environment(params) != nullptr;
  case plugin_kind::motivation: {
    const stand_in_predictor stand_in;
    const predictor* given = ctx.needs(predictor_capability) ? &stand_in : nullptr;
    return d.make_motivation(params, motivation_context{signal_world_spec(), given, 1}) != nullptr;
  }
  case plugin_kind::learner: {
    const std::shared_ptr<environment> world = ctx.make_learner_world();
    return d.make_learner(params, learner_context{world->spec(), 1}) != nullptr;
  }
  case plugin_kind::representation: {
    const check_world world;
    return d.make_representation(params, representation_context{world.spec(), 1}) != nullptr;
  }
  }
  throw std::logic_error("the conformance suite cannot create this kind of plugin");
}

std::int64_t typical_steps(plugin_kind kind) noexcept {
  return kind == plugin_kind::environment                                         ? 20000
         : kind == plugin_kind::motivation || kind == plugin_kind::representation ? 10000
                                                                                  : 5000;
}

} // namespace imrl::conformance::detail
