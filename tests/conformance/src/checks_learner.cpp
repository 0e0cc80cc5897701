// The learner checks: valid actions, determinism, evaluation that changes nothing learned, the
// predictor it says it provides, and every environment on the search path it supports.
#include "checks.hpp"
#include "describe.hpp"
#include "workloads.hpp"

#include <imrl/registry/registry.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace imrl::conformance::detail {

namespace {

using json = nlohmann::json;

constexpr std::uint64_t learner_seed = 3;
constexpr std::uint64_t training_world_seed = 13;
constexpr std::int64_t training_steps = 3000;
constexpr int evaluation_horizon = 60;

/// Whether a training run throws for an action out of range: the checks of actions do; the others
/// judge other things, and step such an action modulo the range.
enum class actions_checked : bool { no, yes };

/// A learner of the checked plugin with its own world (the check world, or the partner
/// environment for a learner that needs capabilities).
struct trained {
  std::shared_ptr<environment> world;
  learner_driver driver;

  trained(check_context& ctx, std::uint64_t seed, std::uint64_t world_stream,
          actions_checked strict = actions_checked::no)
      : trained(ctx, ctx.make_learner_world(), seed, world_stream, strict) {}

private:
  trained(check_context& ctx, std::shared_ptr<environment> w, std::uint64_t seed, std::uint64_t world_stream,
          actions_checked strict)
      : world(w), driver(make(ctx, *w, seed), w, world_stream, strict == actions_checked::yes) {}
  static std::shared_ptr<learner> make(check_context& ctx, const environment& w, std::uint64_t seed) {
    note_call("the factory");
    return ctx.plugin().make_learner(ctx.params(), learner_context{w.spec(), seed});
  }
};

std::vector<action_id> train(learner_driver& d, std::int64_t steps) {
  std::vector<action_id> actions;
  actions.reserve(static_cast<std::size_t>(steps));
  for (std::int64_t i = 0; i < steps; ++i)
    actions.push_back(d.step());
  return actions;
}

std::optional<std::size_t> first_difference(const std::vector<action_id>& a, const std::vector<action_id>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (a[i] != b[i]) return i;
  return std::nullopt;
}

/// The policies the host evaluates: behaviour, and each event's skill when the learner offers
/// skills. Returns how many skill policies it made; runs each for one episode of a fresh world.
int evaluate(check_context& ctx, const learner& agent, std::uint64_t seed) {
  const std::shared_ptr<environment> world = ctx.make_learner_world();
  note_call("make_policy(behavior)");
  std::unique_ptr<policy> behavior = agent.make_policy(policy_request{policy_request::kind::behavior, 0, 0.05, seed});
  if (!behavior) throw std::logic_error("make_policy(behavior) returned no policy");
  static_cast<void>(run_policy(*behavior, *world, seed, evaluation_horizon));
  int skills = 0;
  if (!ctx.provides(skill_policy_capability)) return skills;
  const auto events = static_cast<event_id>(world->spec().events.size());
  for (event_id e = 0; e < events; ++e) {
    note_call(fmt::format("make_policy(skill of event {})", e));
    std::unique_ptr<policy> skill = agent.make_policy(policy_request{policy_request::kind::skill, e, 0.05, seed + 1});
    if (!skill) continue;
    ++skills;
    static_cast<void>(run_policy(*skill, *world, seed + 1 + static_cast<std::uint64_t>(e), evaluation_horizon));
  }
  return skills;
}

} // namespace

child_outcome learner_actions(check_context& ctx) {
  trained t(ctx, learner_seed, training_world_seed, actions_checked::yes);
  try {
    static_cast<void>(train(t.driver, training_steps));
    const int skills = evaluate(ctx, t.driver.agent(), 99);
    if (ctx.provides(skill_policy_capability) && skills == 0 && t.driver.events_seen() > 0)
      return fail(
          fmt::format("a learner that provides {} makes a skill policy for events it has seen",
                      skill_policy_capability),
          fmt::format("after {} training steps with {} salient events, make_policy(skill) returned no policy for "
                      "any event",
                      training_steps, t.driver.events_seen()),
          fmt::format("drop {} from provides, or form skills from the events the learner observes",
                      skill_policy_capability));
  } catch (const action_out_of_range& e) {
    return fail("every action, in training and from every policy, inside [0, action_count)", e.what(),
                "the learner indexes actions from 1, counts options among actions, or sizes its tables from "
                "something other than learner_context::env");
  }
  return pass();
}

child_outcome learner_determinism(check_context& ctx) {
  trained a(ctx, learner_seed, training_world_seed);
  trained b(ctx, learner_seed, training_world_seed);
  const auto one = train(a.driver, training_steps);
  const auto other = train(b.driver, training_steps);
  if (const auto at = first_difference(one, other))
    return fail("two learners with the same seed, in worlds with the same seed, take the same actions",
                fmt::format("at training step {} one chooses action {} and the other {}", *at, one[*at], other[*at]),
                "randomness that does not come from learner_context::seed (std::random_device, the time, a generator "
                "shared between objects), or ties broken by something other than the learner's own stream");
  return pass();
}

child_outcome learner_evaluation(check_context& ctx) {
  trained evaluated(ctx, learner_seed, training_world_seed);
  trained plain(ctx, learner_seed, training_world_seed);
  const auto before_a = train(evaluated.driver, training_steps / 2);
  const auto before_b = train(plain.driver, training_steps / 2);
  if (first_difference(before_a, before_b))
    return skip("the learner does not repeat a run from the same seed (see learner.determinism), and evaluation is "
                "judged by comparing two runs");
  note_call("report()");
  const json report_before = evaluated.driver.agent().report();
  static_cast<void>(evaluate(ctx, evaluated.driver.agent(), 77));
  note_call("report()");
  const json report_after = evaluated.driver.agent().report();
  const auto after_a = train(evaluated.driver, training_steps / 2);
  const auto after_b = train(plain.driver, training_steps / 2);
  constexpr const char* expected = "evaluation (make_policy and running its policies) changes nothing the learner has "
                                   "learned or will draw: training goes on exactly as without it";
  constexpr const char* cause = "a policy writes the learner's tables or draws from the learner's random stream "
                                "(through a const_cast or a mutable member), instead of keeping its own state and "
                                "stream";
  if (report_before != report_after)
    return fail(expected,
                fmt::format("report() changed across the evaluation: {} before, {} after", report_before.dump(),
                            report_after.dump()),
                cause);
  if (const auto at = first_difference(after_a, after_b))
    return fail(expected,
                fmt::format("after an evaluation, training step {} chooses action {}, where the same learner not "
                            "evaluated chooses {}",
                            training_steps / 2 + static_cast<std::int64_t>(*at), after_a[*at], after_b[*at]),
                cause);
  return pass();
}

child_outcome learner_predictor(check_context& ctx) {
  if (!ctx.provides(predictor_capability))
    return skip(fmt::format("the learner does not provide {}", predictor_capability));
  trained t(ctx, learner_seed, training_world_seed);
  trained plain(ctx, learner_seed, training_world_seed);
  const environment_spec& spec = t.world->spec();
  const auto events = static_cast<event_id>(spec.events.size());
  rng questions(training_world_seed);
  for (std::int64_t i = 0; i < training_steps; ++i) {
    const action_id a = t.driver.step();
    const action_id b = plain.driver.step();
    note_call("get_predictor()");
    const predictor* p = t.driver.agent().get_predictor();
    if (p == nullptr)
      return fail(
          fmt::format("a learner that provides {} returns a predictor from get_predictor()", predictor_capability),
          fmt::format("get_predictor() returned nullptr at training step {}", i),
          fmt::format("drop {} from provides, or return the learner's predictor", predictor_capability));
    if (events > 0 && i % 10 == 0) {
      const auto e = static_cast<event_id>(questions.below(static_cast<std::uint64_t>(events)));
      const auto s = static_cast<state_id>(questions.below(static_cast<std::uint64_t>(spec.state_count)));
      const auto next = static_cast<state_id>(questions.below(static_cast<std::uint64_t>(spec.state_count)));
      note_call("event_probability()");
      const double probability = p->event_probability(e, s, next);
      if (!(probability >= 0.0 && probability <= 1.0))
        return fail(
            "event_probability() is a probability: a number in [0, 1]",
            fmt::format("event_probability({}, {}, {}) returned {} at training step {}", e, s, next, probability, i),
            "a model that is not normalised, or a value read before the model of the event exists (it "
            "must be 0 then)");
    }
    if (a != b)
      return fail(
          "asking the predictor changes nothing: a learner that is asked acts as one that is not",
          fmt::format("at training step {} the learner that was asked chooses action {}, the other {}", i, a, b),
          "event_probability() updates the model or draws from the learner's stream; it must be pure");
  }
  return pass();
}

child_outcome learner_environments(check_context& ctx) {
  if (ctx.opts().environment_path.empty())
    return skip("no environment search path was given (imrl check uses the host's)");
  const plugin_descriptor& d = ctx.plugin().descriptor();
  registry::registry reg(ctx.opts().environment_path);
  note_call("scanning the environment search path");
  std::vector<std::string> supported;
  std::vector<std::string> problems;
  for (const registry::entry& entry : reg.scan()) {
    if (entry.status != registry::entry_status::ok || entry.plugin->kind() != plugin_kind::environment) continue;
    const auto& offered = entry.plugin->descriptor().provides;
    if (!std::all_of(d.needs.begin(), d.needs.end(), [&](const char* c) { return lists(offered, c); })) continue;
    // A world that yields none of what the learner reads (no state ids for a tabular learner) is
    // one the manifest check refuses without a representation: not this learner's to support.
    if (d.reads != observation_parts::none && (entry.plugin->descriptor().yields & d.reads) == 0) continue;
    const std::string id(entry.plugin->id());
    try {
      ctx.set_partner_environment(entry.plugin);
      try {
        static_cast<void>(ctx.make_learner_world());
      } catch (const runtime::user_error& e) {
        // With its default parameters a world may yield less than it can (instance_yields); the
        // manifest check then refuses it for this learner as it does a world that never yields it.
        if (e.id() == "manifest.reads") continue;
        throw;
      }
      supported.push_back(id);
      trained t(ctx, learner_seed, training_world_seed, actions_checked::yes);
      static_cast<void>(train(t.driver, training_steps));
      static_cast<void>(evaluate(ctx, t.driver.agent(), 99));
    } catch (const std::exception& e) {
      problems.push_back(fmt::format("with {}: {}", id, describe_exception(e)));
    }
  }
  if (supported.empty())
    return skip(d.needs.empty() ? "there is no environment on the search path"
                                : "no environment on the search path provides what the learner needs");
  if (problems.empty()) return pass();
  return fail(fmt::format("the learner trains and is evaluated in every environment on the search path that provides "
                          "what it needs ({})",
                          join_and(supported)),
              fmt::format("{}", fmt::join(problems, "; ")),
              "the learner assumes something of its environment that the interface does not promise (a number of "
              "actions or events, features, an episode length); if it cannot work without it, declare it as a "
              "capability in needs that only suitable environments provide");
}

} // namespace imrl::conformance::detail
