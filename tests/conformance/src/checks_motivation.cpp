// The motivation-signal checks: finite rewards, determinism, reset, steps without events, and the
// predictor a signal says it needs.
#include "checks.hpp"
#include "describe.hpp"
#include "workloads.hpp"

#include <fmt/format.h>

#include <cmath>

namespace imrl::conformance::detail {

namespace {

constexpr std::uint64_t signal_seed = 5;
constexpr std::uint64_t stream_seed = 11;
constexpr std::int64_t transitions = 5000;
constexpr double event_rate = 0.2;

/// A signal of the checked plugin for the world of `spec`, with the stand-in predictor when its
/// descriptor needs one (`with_predictor` forces it either way).
struct signal_under_test {
  stand_in_predictor predictor_stand_in;
  std::shared_ptr<motivation> signal;

  signal_under_test(check_context& ctx, const environment_spec& spec, std::uint64_t seed,
                    std::optional<bool> with_predictor = std::nullopt) {
    const bool given = with_predictor.value_or(ctx.needs(predictor_capability));
    note_call("the factory");
    signal = ctx.plugin().make_motivation(ctx.params(),
                                          motivation_context{spec, given ? &predictor_stand_in : nullptr, seed});
  }
};

std::string describe(const transition& t, const environment_spec& spec) {
  return fmt::format("state {} -> {} by action {}, {}, reward_ext {}", t.obs.state, t.next_obs.state, t.action,
                     event_names(t.events, spec.events), t.reward_ext);
}

/// The rewards of `n` transitions of `stream` (reward() noted as the call under way).
std::vector<double> rewards(motivation& m, transition_stream& stream, std::int64_t n) {
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(n));
  note_call("reward()");
  for (std::int64_t i = 0; i < n; ++i) {
    note_step(i);
    out.push_back(m.reward(stream.next()));
  }
  return out;
}

std::optional<std::size_t> first_difference(const std::vector<double>& a, const std::vector<double>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return i;
  return std::nullopt;
}

/// The first non-finite reward of `n` transitions with events at `rate`, described; nullopt when
/// all are finite.
std::optional<std::string> non_finite(motivation& m, const environment_spec& spec, double rate, std::int64_t n) {
  transition_stream stream(spec, stream_seed, rate);
  note_call("reward()");
  for (std::int64_t i = 0; i < n; ++i) {
    note_step(i);
    const transition& t = stream.next();
    const double r = m.reward(t);
    if (!std::isfinite(r)) return fmt::format("reward() returned {} at transition {} ({})", r, i, describe(t, spec));
  }
  return std::nullopt;
}

} // namespace

child_outcome motivation_finite(check_context& ctx) {
  signal_under_test s(ctx, signal_world_spec(), signal_seed);
  if (auto problem = non_finite(*s.signal, signal_world_spec(), event_rate, transitions))
    return fail("a finite reward for every transition", *problem,
                "a division by a count or probability that can be 0, log(0), or a value read before it was set; the "
                "host stops a run at the first non-finite reward");
  return pass();
}

child_outcome motivation_determinism(check_context& ctx) {
  signal_under_test a(ctx, signal_world_spec(), signal_seed);
  signal_under_test b(ctx, signal_world_spec(), signal_seed);
  transition_stream stream_a(signal_world_spec(), stream_seed, event_rate);
  transition_stream stream_b(signal_world_spec(), stream_seed, event_rate);
  const std::vector<double> ra = rewards(*a.signal, stream_a, transitions);
  const std::vector<double> rb = rewards(*b.signal, stream_b, transitions);
  if (const auto at = first_difference(ra, rb))
    return fail("two signals with the same seed give the same reward for the same transitions, bit for bit",
                fmt::format("at transition {} one gives {} and the other {}", *at, ra[*at], rb[*at]),
                "randomness that does not come from motivation_context::seed (std::random_device, the time, a "
                "generator shared between objects), or a result that depends on addresses");
  return pass();
}

child_outcome motivation_reset(check_context& ctx) {
  {
    signal_under_test a(ctx, signal_world_spec(), signal_seed);
    signal_under_test b(ctx, signal_world_spec(), signal_seed);
    transition_stream stream_a(signal_world_spec(), stream_seed, event_rate);
    transition_stream stream_b(signal_world_spec(), stream_seed, event_rate);
    if (first_difference(rewards(*a.signal, stream_a, transitions / 2), rewards(*b.signal, stream_b, transitions / 2)))
      return skip("the signal does not repeat itself from the same seed (see motivation.determinism), and reset() is "
                  "judged by repeating transitions");
  }
  signal_under_test s(ctx, signal_world_spec(), signal_seed);
  transition_stream first(signal_world_spec(), stream_seed, event_rate);
  const std::vector<double> before = rewards(*s.signal, first, transitions / 2);
  note_call("reset()");
  s.signal->reset();
  transition_stream again(signal_world_spec(), stream_seed, event_rate);
  const std::vector<double> after = rewards(*s.signal, again, transitions / 2);
  if (const auto at = first_difference(before, after))
    return fail(
        "after reset() the signal behaves as when it was created: the same transitions give the same rewards",
        fmt::format("after reset(), transition {} gives {} where the new signal gave {}", *at, after[*at], before[*at]),
        "reset() does not clear everything the signal learns or draws: a count, a model, a running "
        "average, a window of past errors, or its random stream (reseed it from the creation seed)");
  return pass();
}

child_outcome motivation_no_event(check_context& ctx) {
  {
    signal_under_test s(ctx, signal_world_spec(), signal_seed);
    if (auto problem = non_finite(*s.signal, signal_world_spec(), 0.0, transitions))
      return fail("a finite reward when no salient event occurs", *problem,
                  "the reward divides by the number of events in the step, or by a per-event quantity that stays 0 "
                  "until an event occurs");
  }
  // A signal that cannot work without events may refuse such a world, as factories refuse what
  // they cannot do: with std::invalid_argument and a reason. The host then reports the reason.
  const stand_in_predictor stand_in;
  std::unique_ptr<motivation> eventless;
  try {
    note_call("the factory, for a world without events");
    eventless = ctx.plugin().descriptor().make_motivation(
        ctx.params(),
        motivation_context{eventless_world_spec(), ctx.needs(predictor_capability) ? &stand_in : nullptr, signal_seed});
  } catch (const std::invalid_argument& e) {
    if (std::string_view(e.what()).empty())
      return fail("a signal that cannot work in a world without salient events refuses it with a reason",
                  "its factory threw std::invalid_argument with an empty message",
                  "give the sentence the user reads: what the signal needs of the environment");
    return pass();
  }
  if (!eventless)
    return fail("the factory makes a signal, or refuses with std::invalid_argument",
                "created for a world with no events, the factory returned no object",
                "a factory that cannot make its object throws std::invalid_argument with the reason");
  if (auto problem = non_finite(*eventless, eventless_world_spec(), 0.0, transitions))
    return fail("a finite reward in an environment whose catalogue has no salient events",
                fmt::format("created for a world with no events, {}", *problem),
                "the signal sizes a per-event table from the catalogue and then reads it as if it were not empty, or "
                "divides by the number of events");
  return pass();
}

child_outcome motivation_predictor(check_context& ctx) {
  const bool needed = ctx.needs(predictor_capability);
  signal_under_test s(ctx, signal_world_spec(), signal_seed, needed);
  transition_stream stream(signal_world_spec(), stream_seed, event_rate);
  std::int64_t events = 0;
  note_call(needed ? "reward()" : "reward(), created with no predictor");
  for (std::int64_t i = 0; i < transitions; ++i) {
    note_step(i);
    const transition& t = stream.next();
    events += t.events.size();
    static_cast<void>(s.signal->reward(t));
  }
  if (!needed || s.predictor_stand_in.questions() > 0) return pass();
  return fail(fmt::format("a signal whose descriptor needs {} asks the learner's predictor", predictor_capability),
              fmt::format("it asked nothing over {} transitions with {} salient events", transitions, events),
              fmt::format("the descriptor lists {} in needs but the reward never uses the model: drop the need, so "
                          "that the signal can run with learners that have no predictor",
                          predictor_capability));
}

} // namespace imrl::conformance::detail
