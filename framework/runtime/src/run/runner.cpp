#include <imrl/runtime/combination.hpp>
#include <imrl/runtime/loader.hpp>
#include <imrl/runtime/observation_buffer.hpp>
#include <imrl/runtime/run_store.hpp>
#include <imrl/runtime/runner.hpp>

#include "isolation.hpp"
#include "learner_reports.hpp"
#include "task_world.hpp"

#include <imrl/random.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <new>
#include <optional>
#include <thread>

namespace imrl::runtime {
namespace {

// Progress is published in batches so that the hot loop touches the shared counter rarely.
constexpr std::int64_t progress_batch = 4096;

void check_finite(double value, std::string_view plugin_id, const char* call, const char* what, std::int64_t step) {
  if (!std::isfinite(value)) {
    throw plugin_error(std::string(plugin_id), call, fmt::format("returned a non-finite {} ({})", what, value), step);
  }
}

struct signal_instance {
  std::shared_ptr<motivation> signal;
  signal_combiner combiner;
  std::string_view id;
  std::int64_t made_at = 0; ///< the training step its schedule counts from: its phase's first
};

/// What the learner and the signals are given: the world's spec, or with a layer its encoding
/// with the world's actions and events.
environment_spec composed_spec(const environment_spec& world, const encoding_spec& layer) {
  environment_spec given;
  given.state_count = layer.state_count;
  given.action_count = world.action_count;
  given.action_names = world.action_names;
  given.features = layer.features;
  given.events = world.events;
  given.sparse_features = layer.sparse_features;
  return given;
}

/// The world of a phase: its environment with its task, if any.
std::shared_ptr<environment> make_world(const phase_settings& phase) {
  return with_task(phase.environment.library->make_environment(phase.environment.params), phase.task,
                   phase.environment.plugin);
}

/// The training components of one run, created in the order that fixes their seeds. Not movable:
/// the learner and the signals hold references to the specs. The learner and the layer are made
/// once, for the first phase's world; each phase that changes the world or the signals replaces
/// them (replace_world, replace_signals), and the specs of every phase's world are the first's.
struct run_components {
  run_components(const experiment& exp, const phase_settings& first, std::uint64_t seed);
  run_components(const run_components&) = delete;
  run_components& operator=(const run_components&) = delete;

  void replace_world(const phase_settings& phase);
  void replace_signals(const phase_settings& phase, std::uint64_t motivation_seed, std::int64_t first_step);

  std::shared_ptr<environment> env;
  std::shared_ptr<representation> layer;    // null without one
  std::optional<environment_spec> composed; // with a layer: what the learner and the signals are given
  const environment_spec* given = nullptr;  // *composed, or the world's own spec
  std::shared_ptr<learner> agent;
  std::vector<signal_instance> signals;

private:
  /// The first phase's world, which the learner, the layer and the signals were given: a later
  /// phase's world is checked against it, and the first phase's environment object is kept
  /// alive because the spec references point into it.
  std::shared_ptr<environment> first_world_;
  std::string_view learner_id_;
};

void run_components::replace_signals(const phase_settings& phase, std::uint64_t motivation_seed,
                                     std::int64_t first_step) {
  const predictor* pred = guarded(learner_id_, "get_predictor", first_step, [&] { return agent->get_predictor(); });
  signals.clear();
  for (std::size_t i = 0; i < phase.motivation.size(); ++i) {
    const component& m = phase.motivation[i];
    signals.push_back({m.library->make_motivation(m.params, motivation_context{*given, pred,
                                                                               derive_seed(motivation_seed, i),
                                                                               &first_world_->spec()}),
                       signal_combiner(m.weight, m.normalize, m.decay), m.plugin, first_step});
  }
}

void run_components::replace_world(const phase_settings& phase) {
  env = make_world(phase);
  const environment_spec& spec = guarded(phase.environment.plugin, "spec", -1,
                                         [&]() -> const environment_spec& { return env->spec(); });
  // The manifest checked this already, with instances of its own; a world whose spec depends on
  // more than its parameters is refused here.
  if (const std::string differs = spec_difference(first_world_->spec(), spec); !differs.empty())
    throw plugin_error(phase.environment.plugin, "spec",
                       fmt::format("in phase '{}' the world is not the first phase's, which the learner was made "
                                   "for: it has {}",
                                   phase.name, differs));
}

run_components::run_components(const experiment& exp, const phase_settings& first, std::uint64_t seed) {
  learner_id_ = exp.learner.plugin;
  env = make_world(first);
  first_world_ = env;
  const environment_spec& world = env->spec();
  given = &world;
  if (exp.representation) {
    const component& r = *exp.representation;
    layer =
        r.library->make_representation(r.params, representation_context{world, derive_seed(seed, "representation")});
    composed =
        composed_spec(world, guarded(r.plugin, "spec", -1, [&]() -> const encoding_spec& { return layer->spec(); }));
    given = &*composed;
  }
  agent = exp.learner.library->make_learner(exp.learner.params, learner_context{*given, derive_seed(seed, "learner")});
  replace_signals(first, derive_seed(seed, "motivation"), 0);
}

/// Refuses a world's spec that the run cannot use, or that contradicts what its descriptor says
/// every observation holds: state ids only when the descriptor yields them, sparse features exactly
/// when sparse_features > 0.
void check_spec(const environment_spec& spec, std::uint32_t yields, std::string_view env_id) {
  auto fail = [&](const std::string& what) { throw plugin_error(std::string(env_id), "spec", what); };
  if (spec.action_count <= 0) fail("declares no actions");
  if (spec.events.size() > static_cast<std::size_t>(max_events)) {
    fail(fmt::format("declares {} salient events; at most {} are supported", spec.events.size(), max_events));
  }
  // A world may yield state ids for some parameters only (see instance_yields); it never declares
  // states its descriptor does not say it can yield.
  if ((yields & observation_parts::state_ids) == 0 && spec.state_count > 0)
    fail(fmt::format("declares {} states, but its descriptor says it yields no state ids (state_count must be 0)",
                     spec.state_count));
  const bool sparse = (yields & observation_parts::sparse_features) != 0;
  if (sparse != (spec.sparse_features > 0))
    fail(sparse ? "declares no sparse features (sparse_features 0), but its descriptor says it yields them"
                : fmt::format("declares {} sparse features, but its descriptor says it yields none (sparse_features "
                              "must be 0)",
                              spec.sparse_features));
}

/// The layer's counterpart of check_spec, for the spec its encodings lie in.
void check_encoding_spec(const encoding_spec& spec, std::uint32_t yields, std::string_view layer_id) {
  environment_spec as_world;
  as_world.state_count = spec.state_count;
  as_world.action_count = 1;
  as_world.sparse_features = spec.sparse_features;
  check_spec(as_world, yields, layer_id);
  // Unlike a world's, a layer's state ids do not depend on its parameters.
  if ((yields & observation_parts::state_ids) != 0 && spec.state_count == 0)
    throw plugin_error(std::string(layer_id), "spec",
                       "declares no states (state_count 0), but its descriptor says it yields state ids");
}

event_set whole_catalogue(event_id event_count) {
  return event_set{event_count >= max_events ? ~std::uint64_t{0} : (std::uint64_t{1} << event_count) - 1};
}

/// Counts the late steps of a phase by the values of the recorded features.
class occupancy_counter {
public:
  /// For phase `phase` (its index), whose first step is `first_step`.
  occupancy_counter(const experiment& exp, const phase_settings& phase, std::uint32_t index, std::int64_t first_step,
                    const environment_spec& spec, std::string_view env_id)
      : phase_(index), from_step_(first_step + static_cast<std::int64_t>(std::floor(
                                                   exp.occupancy.from * static_cast<double>(phase.steps)))) {
    for (const std::string& name : exp.occupancy.features) {
      const auto found = std::find_if(spec.features.begin(), spec.features.end(),
                                      [&](const feature_spec& f) { return f.name == name; });
      if (found == spec.features.end()) {
        std::vector<std::string> names;
        for (const feature_spec& f : spec.features) names.push_back(f.name);
        throw user_error("run.occupancy",
                         fmt::format("occupancy feature '{}' is not a feature of {}; its features are {}", name,
                                     env_id, names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
      }
      const double low = std::ceil(found->low);
      const double high = std::floor(found->high);
      if (!(high - low + 1 <= static_cast<double>(max_occupancy_values)) || high < low)
        throw user_error("run.occupancy",
                         fmt::format("occupancy feature '{}' of {} spans [{}, {}]; a recorded feature takes integer "
                                     "values, at most {} of them",
                                     name, env_id, found->low, found->high, max_occupancy_values));
      const auto values = static_cast<std::size_t>(high - low + 1);
      tracked_.push_back(
          {static_cast<std::size_t>(found - spec.features.begin()), static_cast<std::int64_t>(low), counts_.size(), values});
      counts_.resize(counts_.size() + values);
    }
  }

  /// Step t (from 0) ended in `obs`.
  void count(std::int64_t t, const observation& obs, std::string_view env_id) {
    if (t < from_step_) return;
    for (const tracked& f : tracked_) {
      const double x = obs.features[f.index];
      const auto slot = static_cast<std::int64_t>(std::llround(x)) - f.low;
      if (x != std::nearbyint(x) || slot < 0 || static_cast<std::size_t>(slot) >= f.values)
        throw plugin_error(std::string(env_id), "step",
                           fmt::format("returned feature {} = {}, which is not an integer inside its declared bounds",
                                       f.index, x),
                           t);
      ++counts_[f.offset + static_cast<std::size_t>(slot)];
    }
  }

  [[nodiscard]] std::vector<occupancy_row> rows() const {
    std::vector<occupancy_row> out;
    for (std::size_t i = 0; i < tracked_.size(); ++i) {
      const tracked& f = tracked_[i];
      for (std::size_t k = 0; k < f.values; ++k)
        out.push_back(
            {static_cast<std::uint32_t>(i), f.low + static_cast<std::int64_t>(k), counts_[f.offset + k], phase_});
    }
    return out;
  }

private:
  struct tracked {
    std::size_t index;  // into the observation's features
    std::int64_t low;   // the value counted at offset
    std::size_t offset; // into counts_
    std::size_t values; // how many counts, from low on
  };

  std::uint32_t phase_;
  std::int64_t from_step_;
  std::vector<tracked> tracked_;
  std::vector<std::int64_t> counts_;
};

/// Evaluates the current agent without letting it learn, on its own environment instance (with the
/// run's task, if any) and its own random streams, so that training never sees that it happened.
class evaluator {
public:
  /// Evaluates in `phase`'s world with its evaluation settings; `given` is what the learner reads:
  /// the spec that `layer`'s encodings lie in.
  evaluator(const experiment& exp, const phase_settings& phase, std::uint64_t seed, const environment_spec& given)
      : exp_(exp), phase_(phase), env_(make_world(phase)), stream_(derive_seed(seed, "evaluation")),
        world_buffer_(buffer_for(env_->spec())),
        layer_buffer_(buffer_for(given)), first_(env_->spec().events.size()) {}

  /// Evaluates `agent` reading the world through `layer` (nullptr: none), which stays frozen.
  void evaluate(const learner& agent, const representation* layer, std::int64_t at_step, std::int64_t index,
                std::vector<evaluation_row>& out) {
    layer_ = layer;
    const auto event_count = static_cast<event_id>(env_->spec().events.size());
    const std::uint64_t episode_seed = derive_seed(stream_, static_cast<std::uint64_t>(index));
    const evaluation_settings& s = phase_.evaluation;
    if (s.policy == policy_request::kind::behavior) {
      std::fill(first_.begin(), first_.end(), 0);
      run_episode(agent,
                  policy_request{policy_request::kind::behavior, 0, s.epsilon, derive_seed(episode_seed, "policy")},
                  episode_seed, whole_catalogue(event_count), at_step);
      for (event_id e = 0; e < event_count; ++e)
        out.push_back(row(at_step, e));
    } else {
      for (event_id e = 0; e < event_count; ++e) {
        std::fill(first_.begin(), first_.end(), 0);
        event_set only;
        only.insert(e);
        run_episode(agent,
                    policy_request{policy_request::kind::skill, e, s.epsilon, derive_seed(episode_seed, "policy")},
                    episode_seed, only, at_step);
        out.push_back(row(at_step, e));
      }
    }
  }

private:
  static observation_buffer buffer_for(const environment_spec& spec) {
    return observation_buffer(spec.state_count, spec.features.size(), spec.sparse_features);
  }

  /// What the policy reads of the world's observation `o`.
  observation seen(const observation& o, const char* call, std::int64_t at_step) {
    const observation world = world_buffer_.hold(o, phase_.environment.plugin, call, at_step);
    if (layer_ == nullptr) return world;
    const std::string_view layer_id = exp_.representation->plugin;
    return layer_buffer_.hold(guarded(layer_id, "encode_frozen", at_step, [&] { return layer_->encode_frozen(world); }),
                              layer_id, "encode_frozen", at_step);
  }

  evaluation_row row(std::int64_t at_step, event_id e) const {
    const std::int32_t first = first_[static_cast<std::size_t>(e)];
    const auto horizon = static_cast<std::int32_t>(phase_.evaluation.horizon);
    return evaluation_row{at_step, e, first > 0 ? first : horizon, first > 0};
  }

  void run_episode(const learner& agent, const policy_request& request, std::uint64_t episode_seed, event_set wanted,
                   std::int64_t at_step) {
    const std::string_view env_id = phase_.environment.plugin;
    const std::string_view learner_id = exp_.learner.plugin;
    std::unique_ptr<policy> pi =
        guarded(learner_id, "make_policy", at_step, [&] { return agent.make_policy(request); });
    if (!pi) return; // nothing to evaluate (a skill not formed yet): every wanted event not achieved
    observation obs =
        seen(guarded(env_id, "reset", at_step, [&] { return env_->reset(episode_seed); }), "reset", at_step);
    guarded(learner_id, "policy.begin_episode", at_step, [&] { pi->begin_episode(obs); });
    const action_id action_count = env_->spec().action_count;
    event_set pending = wanted;
    for (std::int32_t k = 1; k <= phase_.evaluation.horizon; ++k) {
      const action_id a = guarded(learner_id, "policy.act", at_step, [&] { return pi->act(obs); });
      if (a < 0 || a >= action_count) {
        throw plugin_error(std::string(learner_id), "policy.act",
                           fmt::format("chose action {} outside [0, {})", a, action_count), at_step);
      }
      const step_result r = guarded(env_id, "step", at_step, [&] { return env_->step(a); });
      event_set fresh{r.events.bits() & pending.bits()};
      fresh.for_each([&](event_id e) {
        first_[static_cast<std::size_t>(e)] = k;
        pending.erase(e);
      });
      if (pending.empty() || r.terminated || r.truncated) return;
      obs = seen(r.obs, "step", at_step);
    }
  }

  const experiment& exp_;
  const phase_settings& phase_;
  std::shared_ptr<environment> env_;
  std::uint64_t stream_;
  observation_buffer world_buffer_;
  observation_buffer layer_buffer_;
  const representation* layer_ = nullptr;
  std::vector<std::int32_t> first_; // per event: evaluation step of first occurrence, 0 if none yet
};

/// Keeps what the learner reports after `step` training steps, unless it reports nothing. A report
/// the host cannot write as tables fails the run, naming what is wrong.
void record_report(const learner& agent, std::string_view learner_id, std::int64_t step,
                   std::vector<learner_report>& out) {
  const nlohmann::json report = guarded(learner_id, "report", step, [&] { return agent.report(); });
  if (report.is_object() && report.empty()) return;
  if (std::optional<std::string> problem = report_problem(report))
    throw plugin_error(std::string(learner_id), "report", "returned a report the host cannot write: " + *problem,
                       step);
  out.push_back(digest_report(step, report));
}

/// Thrown out of train() when a stop is requested; run_one turns it into an interrupted result.
struct run_stopped {};

/// Ends a run that must stop: on request, or past its time limit.
class run_watch {
public:
  run_watch(const run_limits& limits, std::int64_t total_steps)
      : limits_(limits), total_steps_(total_steps), start_(std::chrono::steady_clock::now()) {}

  /// Throws run_stopped, or user_error "run.timeout", when the run must end after `steps` steps.
  void check(std::int64_t steps) const {
    if (limits_.stop != nullptr && limits_.stop->load(std::memory_order_relaxed)) throw run_stopped{};
    if (limits_.seconds <= 0.0) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed > limits_.seconds)
      throw user_error("run.timeout", fmt::format("the run took longer than its time limit of {} s (--run-timeout) and "
                                                  "was stopped after {} of {} steps",
                                                  limits_.seconds, steps, total_steps_));
  }

private:
  run_limits limits_;
  std::int64_t total_steps_;
  std::chrono::steady_clock::time_point start_;
};

/// The observations of a training run: the world's, and what the learner reads of them (the
/// layer's encoding, or the world's own without a layer). Two buffers of each, s_t and s_t+1.
class training_view {
public:
  training_view(const run_components& c, const experiment& exp, std::string_view env_id)
      : layer_(c.layer.get()), env_id_(env_id),
        layer_id_(exp.representation ? std::string_view(exp.representation->plugin) : std::string_view()),
        world_{buffer_for(c.env->spec()), buffer_for(c.env->spec())}, encoded_{buffer_for(*c.given),
                                                                               buffer_for(*c.given)} {}

  struct pair {
    observation world;
    observation seen; ///< what the learner and transition::obs hold
  };

  /// The world whose observations are held next, named in what they are refused for.
  void world_id(std::string_view id) { env_id_ = id; }

  /// Holds the world's observation `o` in buffer `slot` (0 or 1) and, with a layer, encodes it
  /// (the layer learns from it).
  pair hold(int slot, const observation& o, const char* call, std::int64_t step) {
    const observation world = world_[slot].hold(o, env_id_, call, step);
    if (layer_ == nullptr) return {world, world};
    return {world, encoded_[slot].hold(guarded(layer_id_, "encode", step, [&] { return layer_->encode(world); }),
                                       layer_id_, "encode", step)};
  }

private:
  static observation_buffer buffer_for(const environment_spec& spec) {
    return observation_buffer(spec.state_count, spec.features.size(), spec.sparse_features);
  }

  representation* layer_;
  std::string_view env_id_, layer_id_;
  observation_buffer world_[2];
  observation_buffer encoded_[2];
};

/// Whether `next` goes on in `previous`'s world: the same environment with the same task.
bool same_world(const phase_settings& previous, const phase_settings& next) {
  return previous.environment.plugin == next.environment.plugin &&
         previous.environment.params == next.environment.params && previous.task == next.task;
}

void train(const experiment& exp, std::uint64_t seed, run_result& result, std::atomic<std::int64_t>* counter,
           const run_watch& watch) {
  const std::vector<phase_settings> phases = phases_of(exp);
  run_components c(exp, phases.front(), seed);
  const environment_spec& spec = c.env->spec();
  std::string_view env_id = phases.front().environment.plugin;
  const std::string_view learner_id = exp.learner.plugin;
  check_spec(spec, phases.front().environment.library->descriptor().yields, env_id);
  if (exp.representation)
    check_encoding_spec(c.layer->spec(), exp.representation->library->descriptor().yields, exp.representation->plugin);
  result.event_names = spec.events;
  // One raw reward per signal position of any phase; a position that a phase has no signal at
  // holds NaN (a signal's own rewards are finite).
  for (const phase_settings& phase : phases) result.signal_count = std::max(result.signal_count, phase.motivation.size());
  std::vector<double> raw(result.signal_count, std::numeric_limits<double>::quiet_NaN());
  // Room for one salient event per step, up to a million rows, so that the rows of a run of that
  // length are never copied to a larger vector; the pages of the room that no row reaches are never
  // touched and cost no memory.
  const auto expected_rows = static_cast<std::size_t>(std::min<std::int64_t>(exp.steps, std::int64_t{1} << 20));
  result.intrinsic.reserve(expected_rows);
  result.intrinsic_raw.reserve(expected_rows * result.signal_count);
  std::size_t evaluation_rows = 0;
  for (const phase_settings& phase : phases)
    if (phase.evaluation.enabled)
      evaluation_rows += static_cast<std::size_t>(std::min<std::int64_t>(phase.steps / phase.evaluation.every + 1,
                                                                         std::int64_t{1} << 16)) *
                         spec.events.size();
  result.evaluation.reserve(evaluation_rows);

  training_view view(c, exp, env_id);
  int current = 0;
  training_view::pair obs = view.hold(
      current, guarded(env_id, "reset", 0, [&] { return c.env->reset(derive_seed(seed, "environment")); }), "reset", 0);
  guarded(learner_id, "begin_episode", 0, [&] { c.agent->begin_episode(obs.seen); });

  episode_row episode{0, 0, 0, 0.0, 0.0};
  std::int64_t evaluations = 0;
  std::int64_t unreported = 0;
  std::int64_t t = 0;
  for (std::size_t k = 0; k < phases.size(); ++k) {
    const phase_settings& phase = phases[k];
    const std::int64_t first_step = t;
    if (k > 0) {
      // Every stream of a later phase derives from its own seed, so that adding a phase leaves
      // the phases before it as they were.
      const std::uint64_t phase_seed = derive_seed(derive_seed(seed, "phase"), k);
      if (!same_world(phases[k - 1], phase)) {
        if (episode.steps > 0) result.episodes.push_back(episode); // cut short by the phase's end
        episode = episode_row{episode.episode + (episode.steps > 0 ? 1 : 0), t, 0, 0.0, 0.0};
        c.replace_world(phase);
        env_id = phase.environment.plugin;
        check_spec(c.env->spec(), phase.environment.library->descriptor().yields, env_id);
        view.world_id(env_id);
        current = 0;
        obs = view.hold(current,
                        guarded(env_id, "reset", t, [&] { return c.env->reset(derive_seed(phase_seed, "environment")); }),
                        "reset", t);
        guarded(learner_id, "begin_episode", t, [&] { c.agent->begin_episode(obs.seen); });
      }
      if (!phase.keep_motivation) {
        c.replace_signals(phase, derive_seed(phase_seed, "motivation"), t);
        std::fill(raw.begin(), raw.end(), std::numeric_limits<double>::quiet_NaN());
      }
    }
    std::unique_ptr<evaluator> eval;
    if (phase.evaluation.enabled) eval = std::make_unique<evaluator>(exp, phase, seed, *c.given);
    occupancy_counter occupancy(exp, phase, static_cast<std::uint32_t>(k), first_step, spec, env_id);
    const bool counts_occupancy = !exp.occupancy.features.empty();
    const std::int64_t end = first_step + phase.steps;
    phase_reward& earned = result.phase_rewards.emplace_back();
    const std::int64_t late_from = end - phase.steps / 10;
    for (; t < end; ++t) {
      const action_id a = guarded(learner_id, "act", t, [&] { return c.agent->act(obs.seen); });
      if (a < 0 || a >= spec.action_count) {
        throw plugin_error(std::string(learner_id), "act",
                           fmt::format("chose action {} outside [0, {})", a, spec.action_count), t);
      }
      const step_result r = guarded(env_id, "step", t, [&] { return c.env->step(a); });
      check_finite(r.reward_ext, env_id, "step", "reward", t);
      if (r.reward_ext > 0.0 && earned.first_reward_step < 0) earned.first_reward_step = t + 1 - first_step;
      if (t >= late_from) {
        earned.late_reward += r.reward_ext;
        ++earned.late_steps;
      }
      const training_view::pair next = view.hold(1 - current, r.obs, "step", t);
      if (counts_occupancy) occupancy.count(t, next.world, env_id);

      transition tr{obs.seen,     a,           next.seen, r.reward_ext, 0.0,       r.events,
                    r.terminated, r.truncated, t,         obs.world,    next.world};
      double reward_int = 0.0;
      for (std::size_t i = 0; i < c.signals.size(); ++i) {
        signal_instance& s = c.signals[i];
        raw[i] = guarded(s.id, "reward", t, [&] { return s.signal->reward(tr); });
        check_finite(raw[i], s.id, "reward", "intrinsic reward", t);
        reward_int += s.combiner.contribution(raw[i], t - s.made_at);
      }
      tr.reward_int = reward_int;
      guarded(learner_id, "observe", t, [&] { c.agent->observe(tr); });

      r.events.for_each([&](event_id e) {
        result.intrinsic.push_back(intrinsic_row{t + 1, e, reward_int});
        result.intrinsic_raw.insert(result.intrinsic_raw.end(), raw.begin(), raw.end());
      });
      episode.return_ext += r.reward_ext;
      episode.return_int += reward_int;
      ++episode.steps;
      if (r.terminated || r.truncated) {
        result.episodes.push_back(episode);
        episode = episode_row{episode.episode + 1, t + 1, 0, 0.0, 0.0};
        obs = view.hold(current, guarded(env_id, "reset", t, [&] { return c.env->reset(); }), "reset", t);
        guarded(learner_id, "begin_episode", t, [&] { c.agent->begin_episode(obs.seen); });
      } else {
        obs = next;
        current = 1 - current;
      }
      if (eval && (t + 1 - first_step) % phase.evaluation.every == 0) {
        eval->evaluate(*c.agent, c.layer.get(), t + 1, evaluations++, result.evaluation);
        record_report(*c.agent, learner_id, t + 1, result.reports);
      }
      result.steps_done = t + 1;
      if (++unreported == progress_batch) {
        if (counter) counter->fetch_add(unreported, std::memory_order_relaxed);
        unreported = 0;
        watch.check(t + 1);
      }
    }
    const bool reported_at_end = !result.reports.empty() && result.reports.back().step == end;
    if (!reported_at_end) record_report(*c.agent, learner_id, end, result.reports);
    const std::vector<occupancy_row> counted = occupancy.rows();
    result.occupancy.insert(result.occupancy.end(), counted.begin(), counted.end());
  }
  if (episode.steps > 0) result.episodes.push_back(episode);
  if (counter) counter->fetch_add(unreported, std::memory_order_relaxed);
}

} // namespace

std::uint64_t run_seed(std::uint64_t root_seed, std::uint64_t seed_index) noexcept {
  return derive_seed(mix_seed(root_seed), seed_index);
}

run_result run_one(const experiment& exp, std::uint64_t root_seed, std::uint64_t seed_index,
                   std::atomic<std::int64_t>* steps_counter, const run_limits& limits) {
  run_result result;
  result.seed = seed_index;
  const auto start = std::chrono::steady_clock::now();
  try {
    train(exp, run_seed(root_seed, seed_index), result, steps_counter, run_watch(limits, exp.steps));
    result.ok = true;
  } catch (const run_stopped&) {
    result = run_result{};
    result.seed = seed_index;
    result.interrupted = true;
  } catch (const std::bad_alloc&) {
    const std::int64_t steps_done = result.steps_done;
    result = run_result{}; // what it had recorded goes, so that the other runs have the memory
    result.seed = seed_index;
    result.steps_done = steps_done;
    result.error = fmt::format("[imrl.run.out_of_memory] the run ran out of memory after {} of {} steps; its results "
                               "are held in memory until it ends: run fewer steps or fewer runs at a time (--jobs)",
                               steps_done, exp.steps);
  } catch (const std::exception& e) {
    result.ok = false;
    result.error = e.what();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::vector<run_result> run_sweep(const manifest& m, const sweep_options& options) {
  // Late, after the plugins were loaded: atexit handlers run last registered first, so the report
  // comes before the plugins' own static destructors would run.
  report_plugins_ending_the_process();
  const std::size_t per_variant = m.seeds.size();
  std::vector<run_result> results;
  std::vector<pending_run> pending;
  for (std::size_t i = 0; i < m.variants.size() * per_variant; ++i) {
    if (!options.part.holds(i)) continue;
    const std::size_t v = i / per_variant;
    const std::uint64_t seed = m.seeds[i % per_variant];
    if (options.store != nullptr) {
      if (std::optional<run_result> saved = options.store->load(m, v, seed)) {
        results.push_back(std::move(*saved));
        continue;
      }
    }
    // Until it has run, a run is one that a stop leaves undone.
    pending.push_back({results.size(), v, seed});
    run_result& undone = results.emplace_back();
    undone.variant_index = v;
    undone.seed = seed;
    undone.interrupted = true;
  }
  const std::size_t total = results.size();

  std::size_t done = total - pending.size();
  std::mutex report_lock;
  std::atomic<bool> halted{false}; // a run could not be saved: start no other
  std::exception_ptr save_failure;
  const auto finished = [&](std::size_t index, run_result&& r) {
    if (!r.interrupted && options.store != nullptr) {
      try {
        options.store->save(m, r);
      } catch (const user_error&) {
        std::lock_guard lock(report_lock);
        if (!save_failure) save_failure = std::current_exception();
        halted = true;
        return;
      }
    }
    results[index] = std::move(r);
    if (results[index].interrupted) return;
    std::lock_guard lock(report_lock);
    ++done;
    if (options.on_run_done) options.on_run_done(results[index], done, total);
  };
  const std::function<bool()> may_start = [&] {
    return !halted.load() && (options.stop == nullptr || !options.stop->load());
  };

  unsigned jobs = options.jobs != 0 ? options.jobs : std::max(1U, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(pending.size(), 1)));
  if (options.isolate) {
    run_isolated(m, pending, jobs, options, may_start, finished);
  } else {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t k = next.fetch_add(1); k < pending.size() && may_start(); k = next.fetch_add(1)) {
        const pending_run& p = pending[k];
        run_result r = run_one(m.variants[p.variant_index], m.root_seed, p.seed, options.steps_counter,
                               run_limits{options.stop, options.run_timeout});
        r.variant_index = p.variant_index;
        finished(p.index, std::move(r));
      }
    };
    std::vector<std::jthread> pool;
    for (unsigned j = 1; j < jobs; ++j) pool.emplace_back(worker);
    worker();
  }
  if (save_failure) std::rethrow_exception(save_failure);
  return results;
}

} // namespace imrl::runtime
