// The environment checks, after Gymnasium's check_env: spaces, observations, events, rewards,
// seeding and determinism, refusing bad calls, and the end of an episode.
#include "checks.hpp"
#include "describe.hpp"
#include "workloads.hpp"

#include <imrl/random.hpp>

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <set>

namespace imrl::conformance::detail {

namespace {

constexpr std::uint64_t rollout_seed = 7;
constexpr std::int64_t rollout_steps = 5000;
constexpr std::int64_t determinism_steps = 1000;
constexpr std::int64_t episode_end_budget = 100000;

std::shared_ptr<environment> make(check_context& ctx) {
  note_call("the factory");
  return ctx.plugin().make_environment(ctx.params());
}

/// When in a rollout an observation was made: at step `step` (from 0), or by the reset after it
/// (step -1: the first reset).
struct moment {
  std::int64_t step = -1;
  bool reset = true;
};

std::string when(moment m) {
  if (!m.reset) return fmt::format("step {}", m.step);
  return m.step < 0 ? std::string("reset(seed)") : fmt::format("the reset() after step {}", m.step);
}

using looker = std::function<std::optional<std::string>(const step_result&, moment)>;

/// Steps `env` with random actions from `seed`, resetting after each end, and shows `look` every
/// reset's observation (as a step_result with no reward) and every step's result; stops at the
/// first problem `look` returns.
std::optional<std::string> rollout(environment& env, std::uint64_t seed, std::int64_t steps, const looker& look) {
  rng actions(derive_seed(seed, "actions"));
  note_call("reset(seed)");
  step_result start;
  start.obs = env.reset(seed);
  if (auto problem = look(start, moment{})) return problem;
  const auto count = static_cast<std::uint64_t>(env.spec().action_count);
  for (std::int64_t t = 0; t < steps; ++t) {
    note_call("step()");
    note_step(t);
    const step_result r = env.step(static_cast<action_id>(actions.below(count)));
    if (auto problem = look(r, moment{t, false})) return problem;
    if (r.terminated || r.truncated) {
      note_call("reset()");
      start.obs = env.reset();
      if (auto problem = look(start, moment{t, true})) return problem;
    }
  }
  return std::nullopt;
}

std::string show(const observation& o) {
  std::vector<std::string> values;
  for (double f : o.features)
    values.push_back(fmt::format("{}", f));
  return fmt::format("state {} [{}]", o.state, fmt::join(values, ", "));
}

bool same(const observation& a, const observation& b) {
  return a.state == b.state && a.features.size() == b.features.size() &&
         std::equal(a.features.begin(), a.features.end(), b.features.begin(), [](double x, double y) {
           return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
         });
}

/// Each step's digest of a `steps`-step rollout from `seed`.
std::vector<std::uint64_t> step_digests(environment& env, std::uint64_t seed, std::int64_t steps) {
  std::vector<std::uint64_t> digests;
  static_cast<void>(rollout(env, seed, steps, [&](const step_result& r, moment) -> std::optional<std::string> {
    digest d;
    d.add(r);
    digests.push_back(d.value());
    return std::nullopt;
  }));
  return digests;
}

/// Where the `index`-th digest of step_digests was taken; resets after an end count as steps.
std::string at_step(std::size_t index) {
  return index == 0 ? std::string("the start") : fmt::format("observation {} of the rollout", index);
}

std::uint64_t combined(const std::vector<std::uint64_t>& digests) {
  digest d;
  for (std::uint64_t x : digests)
    d.add(x);
  return d.value();
}

std::optional<std::size_t> first_difference(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (a[i] != b[i]) return i;
  if (a.size() != b.size()) return std::min(a.size(), b.size());
  return std::nullopt;
}

/// Whether `call` threw an exception of type `E` with a message (one that contains `mention`, when
/// given); what it did otherwise.
template <class E>
std::optional<std::string> refuses(const std::string& what, const std::function<void()>& call,
                                   const std::string& mention = "") {
  try {
    call();
  } catch (const E& e) {
    const std::string_view message = e.what();
    if (message.empty()) return fmt::format("{} threw {} with an empty message", what, type_name(e));
    if (message.find(mention) == std::string_view::npos)
      return fmt::format("{} threw {} saying \"{}\", which does not name the value {}", what, type_name(e), message,
                         mention);
    return std::nullopt;
  } catch (const std::exception& e) {
    return fmt::format("{} threw {}", what, describe_exception(e));
  }
  return fmt::format("{} returned normally", what);
}

} // namespace

child_outcome environment_spec_fields(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  note_call("spec()");
  const environment_spec& s = env->spec();
  std::vector<std::string> problems;
  // A world without a tabular view (its descriptor's yields omits state ids) declares no states; one
  // that can yield them may declare none for some parameters (instance_yields), never fewer.
  const std::uint32_t yields = ctx.plugin().descriptor().yields;
  const bool tabular = (yields & observation_parts::state_ids) != 0;
  if (s.state_count < 0) problems.push_back(fmt::format("state_count is {}; it cannot be negative", s.state_count));
  if (!tabular && s.state_count != 0)
    problems.push_back(fmt::format("state_count is {}; a world that yields no state ids declares 0", s.state_count));
  if (((yields & observation_parts::sparse_features) != 0) != (s.sparse_features > 0))
    problems.push_back(fmt::format("sparse_features is {}, but the descriptor's yields {} sparse features",
                                   s.sparse_features,
                                   (yields & observation_parts::sparse_features) != 0 ? "includes" : "omits"));
  if (s.action_count <= 0) problems.push_back(fmt::format("action_count is {}; it must be at least 1", s.action_count));
  if (s.action_names.size() != static_cast<std::size_t>(std::max(s.action_count, 0)))
    problems.push_back(
        fmt::format("it declares {} actions but {} action names", s.action_count, s.action_names.size()));
  for (std::size_t i = 0; i < s.action_names.size(); ++i)
    if (s.action_names[i].empty()) problems.push_back(fmt::format("action {} has an empty name", i));
  std::set<std::string> names;
  for (const feature_spec& f : s.features) {
    if (f.name.empty() || !names.insert(f.name).second)
      problems.push_back(fmt::format("feature name '{}' is empty or used twice", f.name));
    if (!(f.low <= f.high)) problems.push_back(fmt::format("feature '{}' has bounds [{}, {}]", f.name, f.low, f.high));
  }
  if (s.events.size() > static_cast<std::size_t>(max_events))
    problems.push_back(
        fmt::format("it declares {} salient events; at most {} fit an event_set", s.events.size(), max_events));
  names.clear();
  for (const std::string& e : s.events)
    if (e.empty() || !names.insert(e).second)
      problems.push_back(fmt::format("event name '{}' is empty or used twice", e));
  if (!problems.empty())
    return fail("a consistent description: at least one state and one action, a name for each action, feature "
                "bounds with low <= high, distinct non-empty feature and event names, at most 64 events",
                fmt::format("{}", fmt::join(problems, "; ")),
                "the constructor fills environment_spec incompletely, or from parameters it does not check");

  const environment_spec before = s;
  static_cast<void>(rollout(*env, rollout_seed, 200, [](const step_result&, moment) { return std::nullopt; }));
  note_call("spec()");
  const environment_spec& after = env->spec();
  const bool same_fields = before.state_count == after.state_count && before.action_count == after.action_count &&
                           before.action_names == after.action_names && before.events == after.events &&
                           before.features.size() == after.features.size();
  if (&after != &s || !same_fields)
    return fail("spec() is fixed: the same object with the same contents for the environment's whole life",
                &after != &s ? "spec() returned a different object after reset() and 200 steps"
                             : "spec() changed its contents after reset() and 200 steps",
                "spec() builds its result on each call, or reset() or step() rewrite it; the host sizes its tables "
                "once, from the first spec()");
  return pass();
}

child_outcome environment_observations(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  const environment_spec& s = env->spec();
  const auto problem =
      rollout(*env, rollout_seed, rollout_steps, [&](const step_result& r, moment t) -> std::optional<std::string> {
        const observation& o = r.obs;
        if (s.state_count == 0 ? o.state != 0 : o.state < 0 || o.state >= s.state_count)
          return s.state_count == 0 ? fmt::format("{} gives state {}, but the spec declares no states (state 0)",
                                                  when(t), o.state)
                                    : fmt::format("{} gives state {}, outside [0, {})", when(t), o.state, s.state_count);
        if (o.features.size() != s.features.size())
          return fmt::format("{} gives {} features, but the spec declares {}", when(t), o.features.size(),
                             s.features.size());
        for (std::size_t i = 0; i < o.features.size(); ++i) {
          const feature_spec& f = s.features[i];
          if (!(o.features[i] >= f.low && o.features[i] <= f.high))
            return fmt::format("{} gives feature '{}' = {}, outside its declared [{}, {}] (state {})", when(t), f.name,
                               o.features[i], f.low, f.high, o.state);
        }
        return std::nullopt;
      });
  if (!problem) return pass();
  return fail("every observation inside the declared space: state in [0, state_count), one value per declared "
              "feature, each within its bounds",
              *problem,
              "an off-by-one at an edge of the world, a state_count or feature bound that does not cover every "
              "state, or a feature view left pointing at storage that has changed");
}

child_outcome environment_events(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  const std::size_t catalogued = env->spec().events.size();
  const std::uint64_t outside = catalogued >= 64 ? 0 : ~std::uint64_t{0} << catalogued;
  const auto problem =
      rollout(*env, rollout_seed, rollout_steps, [&](const step_result& r, moment t) -> std::optional<std::string> {
        if ((r.events.bits() & outside) == 0) return std::nullopt;
        return fmt::format("{} reports events {}, but the catalogue has {} (ids 0 to {})", when(t),
                           event_names(event_set{r.events.bits() & outside}, {}), catalogued,
                           static_cast<std::int64_t>(catalogued) - 1);
      });
  if (!problem) return pass();
  return fail("every reported event is in the declared catalogue: its id indexes spec().events", *problem,
              "an event id computed past the catalogue's end, or an event added to step() but not to the catalogue");
}

child_outcome environment_rewards(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  const auto problem =
      rollout(*env, rollout_seed, rollout_steps, [&](const step_result& r, moment t) -> std::optional<std::string> {
        if (t.reset || std::isfinite(r.reward_ext)) return std::nullopt;
        return fmt::format("{} gives reward {} (in {})", when(t), r.reward_ext, show(r.obs));
      });
  if (!problem) return pass();
  return fail("every reward is a finite number", *problem,
              "a division by zero or log(0) in the reward, a parameter that is not checked, or an uninitialised value");
}

child_outcome environment_determinism(check_context& ctx) {
  const std::shared_ptr<environment> a = make(ctx);
  const std::shared_ptr<environment> b = make(ctx);
  constexpr const char* expected = "the same seed gives the same first observation and the same 1,000-step rollout, "
                                   "in another object and in the same object reset with it again";
  constexpr const char* cause = "randomness that does not come from the seed given to reset(): an unseeded "
                                "generator (std::random_device, the time), a generator shared between objects, or a "
                                "reset(seed) that does not reseed the environment's own stream";
  note_call("reset(seed)");
  const observation start_a = a->reset(rollout_seed);
  const observation start_b = b->reset(rollout_seed);
  if (!same(start_a, start_b))
    return fail(
        expected,
        fmt::format("two objects reset with seed {} start at {} and {}", rollout_seed, show(start_a), show(start_b)),
        cause);
  const auto one = step_digests(*a, rollout_seed, determinism_steps);
  const auto other = step_digests(*b, rollout_seed, determinism_steps);
  if (const auto at = first_difference(one, other))
    return fail(expected,
                fmt::format("two objects reset with seed {} diverge at {} of the rollout (rollout digests {:016x} and "
                            "{:016x})",
                            rollout_seed, at_step(*at), combined(one), combined(other)),
                cause);
  const auto again = step_digests(*a, rollout_seed, determinism_steps);
  if (const auto at = first_difference(one, again))
    return fail(expected,
                fmt::format("the same object reset with seed {} a second time diverges from its first rollout at {} "
                            "(rollout digests {:016x} and {:016x})",
                            rollout_seed, at_step(*at), combined(one), combined(again)),
                "reset(seed) does not restore everything the rollout depends on: state left over from the last "
                "episode, or a stream that is not reseeded");
  return pass();
}

child_outcome environment_seeding(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  constexpr int resets = 16;
  note_call("reset(seed)");
  const std::uint64_t first = [&] {
    digest d;
    d.add(env->reset(rollout_seed));
    return d.value();
  }();
  bool random_start = false;
  note_call("reset()");
  for (int i = 0; i < resets && !random_start; ++i) {
    digest d;
    d.add(env->reset());
    random_start = d.value() != first;
  }
  if (!random_start)
    return skip(
        fmt::format("the start does not vary: {} resets without a seed all start where reset(seed) did", resets));
  // A new object per seed: on one object, starts could differ only because its stream went on.
  std::set<std::uint64_t> starts;
  for (std::uint64_t seed = 0; seed < resets; ++seed) {
    const std::shared_ptr<environment> fresh = make(ctx);
    note_call("reset(seed)");
    digest d;
    d.add(fresh->reset(derive_seed(rollout_seed, seed)));
    starts.insert(d.value());
  }
  if (starts.size() > 1) return pass();
  return fail("where the start is random, different seeds give different starts",
              fmt::format("reset() without a seed starts in different places, but new objects reset with {} different "
                          "seeds all give the same start",
                          resets),
              "reset(seed) does not seed the stream that draws the start: it seeds another generator, or draws the "
              "start before reseeding");
}

child_outcome environment_invalid_action(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  const action_id count = env->spec().action_count;
  std::vector<std::string> problems;
  for (const action_id bad : {action_id{-1}, count, action_id{count + 1000}}) {
    note_call("reset(seed)");
    env->reset(rollout_seed);
    const std::string call = fmt::format("step({})", bad);
    note_call(call);
    if (auto problem = refuses<std::invalid_argument>(call, [&] { env->step(bad); }, std::to_string(bad)))
      problems.push_back(*problem);
  }
  if (problems.empty()) return pass();
  return fail(fmt::format("step() with an action outside [0, {}) throws std::invalid_argument naming the action", count),
              fmt::format("{}", fmt::join(problems, "; ")),
              "step() uses the action without checking it, e.g. as an index into a table");
}

child_outcome environment_step_before_reset(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  note_call("step(0) before any reset()");
  if (auto problem = refuses<std::logic_error>("step(0) on a new object, before reset()", [&] { env->step(0); }))
    return fail("step() before the first reset() throws std::logic_error saying that reset() comes first", *problem,
                "the environment starts in a usable state instead of waiting for reset(), or steps whatever it "
                "holds; the host always resets first, so a step before reset is a bug in the caller worth naming");
  return pass();
}

child_outcome environment_episode_end(check_context& ctx) {
  const std::shared_ptr<environment> env = make(ctx);
  const environment_spec& s = env->spec();
  rng actions(derive_seed(rollout_seed, "actions"));
  note_call("reset(seed)");
  env->reset(rollout_seed);
  bool seen_terminated = false;
  bool seen_truncated = false;
  for (std::int64_t t = 0; t < episode_end_budget && !(seen_terminated && seen_truncated); ++t) {
    note_call("step()");
    note_step(t);
    const step_result r = env->step(static_cast<action_id>(actions.below(static_cast<std::uint64_t>(s.action_count))));
    if (!r.terminated && !r.truncated) continue;
    const char* how = r.terminated ? "terminated" : "truncated";
    bool& seen = r.terminated ? seen_terminated : seen_truncated;
    if (seen) { // each way of ending is checked once
      note_call("reset()");
      env->reset();
      continue;
    }
    seen = true;
    const std::string call = fmt::format("step(0) after a {} step", how);
    note_call(call);
    if (auto problem = refuses<std::logic_error>(fmt::format("{} (at step {})", call, t), [&] { env->step(0); }))
      return fail("after a terminated or truncated step, step() throws std::logic_error until reset(); then "
                  "reset() starts a new episode that steps normally",
                  *problem,
                  fmt::format("the episode's end is reported but not enforced: step() goes on after a {} step", how));
    note_call("reset() after the episode ended");
    const observation o = env->reset();
    if (s.state_count == 0 ? o.state != 0 : o.state < 0 || o.state >= s.state_count)
      return fail("reset() after the end of an episode starts a new one", fmt::format("it gives state {}", o.state),
                  "reset() does not restore the world's state completely");
    note_call("step() after the reset that followed an end");
    const step_result next =
        env->step(static_cast<action_id>(actions.below(static_cast<std::uint64_t>(s.action_count))));
    if (next.terminated || next.truncated) env->reset();
  }
  if (!seen_terminated && !seen_truncated)
    return skip(
        fmt::format("no episode ended within {} random steps, so there is no end to check", episode_end_budget));
  return pass();
}

} // namespace imrl::conformance::detail
