#include "options.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace imrl::options {

namespace {

constexpr std::uint64_t bit(event_id e) noexcept { return std::uint64_t{1} << e; }

// Room for this many termination states in a new option's model before it is first laid out anew.
constexpr std::size_t initial_termination_capacity = 4;

constexpr param_spec parameters[] = {
    {.name = "alpha",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .description = "Step size of every update: behaviour values, option models and option policies"},
    {.name = "gamma",
     .type = param_type::real,
     .default_json = "0.9",
     .min = 0.0,
     .max = 1.0,
     .description = "Discount per environment step, in the values and in the options' multi-time models"},
    {.name = "epsilon",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .max = 1.0,
     .description = "Probability, each training step, of a uniformly random primitive action; it also "
                    "ends the running option"},
    {.name = "terminal_value",
     .type = param_type::real,
     .default_json = "1",
     .description = "Value an option's policy assigns to reaching one of its termination states"},
    {.name = "initial_behavior_value",
     .type = param_type::real,
     .default_json = "1",
     .description = "Initial behaviour value Q_B(s, a) of every primitive action (optimistic: exploration)"},
    {.name = "initial_option_behavior_value",
     .type = param_type::real,
     .default_json = "1",
     .description = "Initial behaviour value Q_B(s, o) of every option, before planning updates it"},
    {.name = "initial_option_value",
     .type = param_type::real,
     .default_json = "0",
     .description = "Initial value Q_o(s, .) of every choice in a new option's policy"},
    {.name = "option_extrinsic_reward",
     .type = param_type::boolean,
     .default_json = "true",
     .description = "Whether option policies learn from extrinsic reward besides the terminal value "
                    "(the paper: true)"},
    {.name = "initiation_from_termination",
     .type = param_type::boolean,
     .default_json = "true",
     .description = "Whether s_t joins an option's initiation set when s_t+1 is one of its termination "
                    "states, not only when s_t+1 is in the set (false: the paper's rule exactly)"},
    {.name = "behavior_chooses_options",
     .type = param_type::boolean,
     .default_json = "true",
     .description = "Whether the behaviour may choose options besides primitive actions (the paper: true); "
                    "false leaves Q_B over the primitives, the options still learned as models and skills"},
    {.name = "options_call_options",
     .type = param_type::boolean,
     .default_json = "true",
     .description = "Whether an option's policy may call other options besides primitive actions (the "
                    "paper: true)"},
    {.name = "reward_model_intrinsic",
     .type = param_type::boolean,
     .default_json = "false",
     .description = "Whether the reward model R^o that the behaviour plans with carries intrinsic reward "
                    "besides extrinsic (the paper: false, extrinsic only); option policies never see it"},
};

constexpr const char* provided[] = {predictor_capability, skill_policy_capability};

} // namespace

options_config config_from_json(const nlohmann::json& params) {
  options_config c;
  c.alpha = params.at("alpha").get<double>();
  c.gamma = params.at("gamma").get<double>();
  c.epsilon = params.at("epsilon").get<double>();
  c.terminal_value = params.at("terminal_value").get<double>();
  c.initial_behavior_value = params.at("initial_behavior_value").get<double>();
  c.initial_option_behavior_value = params.at("initial_option_behavior_value").get<double>();
  c.initial_option_value = params.at("initial_option_value").get<double>();
  c.option_extrinsic_reward = params.at("option_extrinsic_reward").get<bool>();
  c.initiation_from_termination = params.at("initiation_from_termination").get<bool>();
  c.behavior_chooses_options = params.at("behavior_chooses_options").get<bool>();
  c.options_call_options = params.at("options_call_options").get<bool>();
  c.reward_model_intrinsic = params.at("reward_model_intrinsic").get<bool>();
  return c;
}

// ---------------------------------------------------------------------------------------------
// execution_stack

void execution_stack::push(event_id e) noexcept {
  items_[static_cast<std::size_t>(size_++)] = e;
  members_ |= bit(e);
}

void execution_stack::truncate(int level) noexcept {
  while (size_ > level)
    members_ &= ~bit(items_[static_cast<std::size_t>(--size_)]);
}

// ---------------------------------------------------------------------------------------------
// Evaluation policies: each keeps its own stack and random stream and reads the learner only
// through const members, so running one changes nothing the learner has learned or will draw.

class behavior_policy final : public policy {
public:
  behavior_policy(const options_learner& learner, double epsilon, std::uint64_t seed) noexcept
      : learner_(learner), epsilon_(epsilon), rng_(seed) {}
  void begin_episode(const observation&) override { stack_.clear(); }
  action_id act(const observation& obs) override {
    learner_.check_state(obs.state, "behavior policy act");
    return learner_.behave(stack_, obs.state, rng_, epsilon_, nullptr).action;
  }

private:
  const options_learner& learner_;
  double epsilon_;
  rng rng_;
  execution_stack stack_;
};

class skill_policy final : public policy {
public:
  skill_policy(const options_learner& learner, event_id e, double epsilon, std::uint64_t seed) noexcept
      : learner_(learner), event_(e), epsilon_(epsilon), rng_(seed) {}
  void begin_episode(const observation&) override { stack_.clear(); }
  action_id act(const observation& obs) override {
    learner_.check_state(obs.state, "skill policy act");
    return learner_.run_skill(stack_, event_, obs.state, rng_, epsilon_);
  }

private:
  const options_learner& learner_;
  event_id event_;
  double epsilon_;
  rng rng_;
  execution_stack stack_;
};

// ---------------------------------------------------------------------------------------------
// options_learner

options_learner::options_learner(const options_config& config, const environment_spec& env, std::uint64_t seed)
    : config_(config), env_(env), state_count_(env.state_count), action_count_(env.action_count),
      event_count_(static_cast<event_id>(env.events.size())), rng_(seed) {
  if (state_count_ <= 0)
    throw std::invalid_argument("imrl/options-v1 is tabular and needs an environment with at least one "
                                "state (state_count is " +
                                std::to_string(state_count_) + ").");
  if (state_count_ >= state_id{std::numeric_limits<std::uint32_t>::max()})
    throw std::invalid_argument("imrl/options-v1 is tabular and supports fewer than 2^32 - 1 states (state_count "
                                "is " +
                                std::to_string(state_count_) + ").");
  if (action_count_ <= 0)
    throw std::invalid_argument("imrl/options-v1 needs an environment with at least one action "
                                "(action_count is " +
                                std::to_string(action_count_) + ").");
  if (env.events.size() > static_cast<std::size_t>(max_events))
    throw std::invalid_argument("imrl/options-v1 supports at most " + std::to_string(max_events) +
                                " salient events; the environment declares " + std::to_string(env.events.size()) + ".");
  columns_ = static_cast<std::size_t>(action_count_) + static_cast<std::size_t>(event_count_);
  option_width_ = columns_ + (config_.reward_model_intrinsic ? 3 : 2);
  stride_ = slot(event_count_);
  behavior_options_ = config_.behavior_chooses_options ? ~std::uint64_t{0} : 0;
  callable_options_ = config_.options_call_options ? ~std::uint64_t{0} : 0;
  // Chunks of about 64 KiB and at least one row: small enough that a run stores little more than
  // the states it sees, large enough that a chunk is rarely allocated.
  const std::size_t row_bytes = stride_ * sizeof(double);
  rows_per_chunk_log2_ = row_bytes >= 65536 ? 0U : static_cast<unsigned>(std::bit_width(65536 / row_bytes) - 1);

  pristine_.assign(stride_, config_.initial_option_value);
  std::fill_n(pristine_.begin(), action_count_, config_.initial_behavior_value);
  std::fill(pristine_.begin() + action_count_, pristine_.begin() + static_cast<std::ptrdiff_t>(columns_),
            config_.initial_option_behavior_value);
  // No option is available anywhere yet, so each state's best behaviour value is a primitive's.
  pristine_[columns_] = config_.initial_behavior_value;
  for (event_id e = 0; e < event_count_; ++e)
    std::fill(pristine_.begin() + static_cast<std::ptrdiff_t>(slot(e) + columns_ + 1),
              pristine_.begin() + static_cast<std::ptrdiff_t>(slot(e) + option_width_), 0.0);
  row_of_.assign(static_cast<std::size_t>(state_count_), 0);
  options_.resize(static_cast<std::size_t>(event_count_));
  calls_.assign(static_cast<std::size_t>(event_count_) * static_cast<std::size_t>(event_count_), 0);
}

void options_learner::check_state(state_id s, const char* call) const {
  if (s < 0 || s >= state_count_)
    throw std::invalid_argument(std::string("imrl/options-v1 ") + call + ": state " + std::to_string(s) +
                                " is outside [0, " + std::to_string(state_count_) + ").");
}

void options_learner::check_range(state_id s) const {
  if (s < 0 || s >= state_count_)
    throw std::out_of_range("imrl/options-v1: state " + std::to_string(s) + " is outside [0, " +
                            std::to_string(state_count_) + ").");
}

std::uint32_t options_learner::store(state_id s) {
  std::uint32_t& stored_plus_one = row_of_[static_cast<std::size_t>(s)];
  if (stored_plus_one != 0) return stored_plus_one - 1;
  const std::uint32_t r = rows_++;
  if ((r >> rows_per_chunk_log2_) == chunks_.size())
    chunks_.push_back(std::make_unique_for_overwrite<double[]>(stride_ << rows_per_chunk_log2_));
  std::copy(pristine_.begin(), pristine_.end(), row_at(r));
  flags_.emplace_back();
  existing_.for_each([&](event_id e) {
    option_model& o = option(e);
    o.probability.resize(std::size_t{rows_} * o.capacity, 0.0);
  });
  stored_plus_one = r + 1;
  return r;
}

void options_learner::begin_episode(const observation& first) {
  check_state(first.state, "begin_episode");
  running_.clear();
  ++episodes_;
}

action_id options_learner::act(const observation& obs) {
  check_state(obs.state, "act");
  const decision d = behave(running_, obs.state, rng_, config_.epsilon, calls_.data());
  if (d.by_behavior) ++decisions_;
  if (d.started >= 0) ++option(d.started).invocations;
  event_set(running_.members()).for_each([&](event_id e) { ++option(e).steps_executed; });
  return d.action;
}

void options_learner::observe(const transition& t) {
  const state_id s = t.obs.state;
  const state_id next = t.next_obs.state;
  const action_id a = t.action;
  check_state(s, "observe (obs)");
  check_state(next, "observe (next_obs)");
  if (a < 0 || a >= action_count_)
    throw std::invalid_argument("imrl/options-v1 observe: action " + std::to_string(a) + " is outside [0, " +
                                std::to_string(action_count_) + ").");
  const std::uint64_t catalogue = event_count_ == max_events ? ~std::uint64_t{0} : bit(event_count_) - 1;
  if ((t.events.bits() & ~catalogue) != 0)
    throw std::invalid_argument("imrl/options-v1 observe: the step reports an event outside the "
                                "environment's catalogue of " +
                                std::to_string(event_count_) + " events.");

  // Both rows are stored before any is read, so the references below stay valid for the step.
  const std::uint32_t s_row = store(s);
  const std::uint32_t next_row = store(next);
  double* here = row_at(s_row);
  const double* there = row_at(next_row);
  state_flags& here_flags = flags_[s_row];
  const state_flags& there_flags = flags_[next_row];

  // Whether a_t was greedy for an option is a property of the policy that could have chosen it,
  // so it is judged before this step changes any value, initiation set or option.
  const event_set before = existing_;
  const std::uint64_t available_before = here_flags.available;
  std::uint64_t greedy = 0;
  before.for_each([&](event_id e) {
    std::uint64_t asked = bit(e);
    if (is_greedy(e, here, callable(available_before), a, asked)) greedy |= bit(e);
  });

  // Step 1: options for events seen for the first time; new termination states for known ones.
  t.events.for_each([&](event_id e) {
    if (!existing_.contains(e))
      create_option(e, s_row, next_row, next, t.step);
    else if ((there_flags.ends & bit(e)) == 0)
      add_termination(e, next_row, next);
  });

  // Beyond a terminated step nothing has value; a truncated one bootstraps as usual.
  const double continuation = t.terminated ? 0.0 : 1.0;

  // Step 2: initiation sets grow backwards; models learn from steps their policy would take.
  before.for_each([&](event_id e) {
    option_model& o = option(e);
    const bool next_starts = (there_flags.available & bit(e)) != 0;
    const bool next_ends = (there_flags.ends & bit(e)) != 0;
    if ((here_flags.available & bit(e)) == 0 && (next_starts || (config_.initiation_from_termination && next_ends))) {
      here_flags.available |= bit(e);
      ++o.initiation_size;
    }
    if ((greedy & bit(e)) != 0) update_model(e, s_row, next_row, t.reward_ext, t.reward_int, continuation);
  });

  // Step 3: behaviour values. Every max on a right-hand side reads the values as they stood before
  // this step (the cached row maxima), so the order of the updates below does not matter. A term
  // whose probability is 0 is skipped, and so is the read of its termination state's row: the
  // values are finite, so it could change nothing but the sign of a zero sum, which no comparison
  // of values sees. Step 4 does the same.
  row_changes changes(available_before, existing_.bits());
  double& q_sa = here[a];
  double before_update = q_sa;
  q_sa += config_.alpha * (t.reward_ext + t.reward_int + config_.gamma * continuation * there[columns_] - q_sa);
  changes.note(behavior_max, before_update, q_sa, here[columns_], false);
  // The intrinsic reward model, when there is one, is the column after the extrinsic one.
  const std::size_t planned_rewards = config_.reward_model_intrinsic ? 2 : 1;
  event_set(existing_.bits() & behavior_choices(here_flags.available)).for_each([&](event_id e) {
    const option_model& o = option(e);
    const std::size_t k_count = o.terminations.size();
    const double* p = model_row(o, s_row);
    double target = here[slot(e) + columns_ + 1];
    if (planned_rewards == 2) target += here[slot(e) + columns_ + 2];
    for (std::size_t k = 0; k < k_count; ++k)
      if (p[k] != 0.0) target += p[k] * o.termination_values[k][columns_];
    double& q_so = here[column_of_option(e)];
    before_update = q_so;
    q_so += config_.alpha * (target - q_so);
    changes.note(behavior_max, before_update, q_so, here[columns_], changes.joined(e));
  });

  // Step 4: option policies, by intra-option Q-learning, for every option.
  update_option_policies(s_row, next_row, a, t.reward_ext, continuation, changes);

  refresh_values(s_row, changes);
  ++steps_;
}

void options_learner::create_option(event_id e, std::uint32_t s_row, std::uint32_t next_row, state_id next,
                                    std::int64_t step) {
  // Its values in every row are still the initial ones: nothing writes an option's slot before
  // the option exists.
  option_model& o = option(e);
  o.created_at_step = step;
  flags_[s_row].available |= bit(e);
  o.initiation_size = 1;
  o.terminations.assign(1, next);
  o.termination_rows.assign(1, next_row);
  o.termination_values.assign(1, row_at(next_row));
  o.termination_of_row.assign(std::size_t{next_row} + 1, 0);
  o.termination_of_row[next_row] = 1;
  flags_[next_row].ends |= bit(e);
  o.capacity = initial_termination_capacity;
  o.probability.assign(std::size_t{rows_} * o.capacity, 0.0);
  existing_.insert(e);
}

void options_learner::add_termination(event_id e, std::uint32_t x_row, state_id x) {
  option_model& o = option(e);
  const std::size_t count = o.terminations.size();
  if (count == o.capacity) {
    const std::size_t grown_capacity = 2 * o.capacity;
    std::vector<double> grown(std::size_t{rows_} * grown_capacity, 0.0);
    for (std::size_t r = 0; r < rows_; ++r)
      std::copy_n(o.probability.begin() + static_cast<std::ptrdiff_t>(r * o.capacity), count,
                  grown.begin() + static_cast<std::ptrdiff_t>(r * grown_capacity));
    o.probability.swap(grown);
    o.capacity = grown_capacity;
  }
  flags_[x_row].ends |= bit(e);
  o.terminations.push_back(x);
  o.termination_rows.push_back(x_row);
  o.termination_values.push_back(row_at(x_row));
  if (o.termination_of_row.size() <= x_row) o.termination_of_row.resize(std::size_t{x_row} + 1, 0);
  o.termination_of_row[x_row] = static_cast<std::uint32_t>(count + 1);
}

void options_learner::update_model(event_id e, std::uint32_t s_row, std::uint32_t next_row, double reward_ext,
                                   double reward_int, double continuation) noexcept {
  const double alpha = config_.alpha;
  const double gamma = config_.gamma;
  option_model& o = option(e);
  const std::size_t k_count = o.terminations.size();
  double* p = model_row(o, s_row);
  double* rewards = row_at(s_row) + slot(e) + columns_ + 1;
  // R^o is rewards[0]; with reward_model_intrinsic, its intrinsic counterpart, learned alike, is
  // rewards[1].
  const bool intrinsic = config_.reward_model_intrinsic;
  if ((flags_[next_row].ends & bit(e)) != 0) {
    // beta(s_t+1) = 1: the option ends here, so the model is gamma on this state and nothing else.
    const std::size_t hit = termination_index(o, next_row);
    for (std::size_t k = 0; k < k_count; ++k)
      p[k] += alpha * ((k == hit ? gamma : 0.0) - p[k]);
    rewards[0] += alpha * (reward_ext - rewards[0]);
    if (intrinsic) rewards[1] += alpha * (reward_int - rewards[1]);
  } else {
    // Element-wise, so reading and writing the same row (s_t+1 = s_t) is correct.
    const double* p_next = model_row(o, next_row);
    const double* rewards_next = row_at(next_row) + slot(e) + columns_ + 1;
    for (std::size_t k = 0; k < k_count; ++k)
      p[k] += alpha * (gamma * continuation * p_next[k] - p[k]);
    rewards[0] += alpha * (reward_ext + gamma * continuation * rewards_next[0] - rewards[0]);
    if (intrinsic) rewards[1] += alpha * (reward_int + gamma * continuation * rewards_next[1] - rewards[1]);
  }
  ++o.model_updates;
}

void options_learner::update_option_policies(std::uint32_t s_row, std::uint32_t next_row, action_id a,
                                             double reward_ext, double continuation, row_changes& changes) noexcept {
  const double alpha = config_.alpha;
  const double gamma = config_.gamma;
  const double tv = config_.terminal_value;
  const bool extrinsic = config_.option_extrinsic_reward;
  double* here = row_at(s_row);
  const double* there = row_at(next_row);
  const std::uint64_t ends_next = flags_[next_row].ends;

  // Primitive a_t: terminal value on reaching a termination state, else o's own best value there.
  existing_.for_each([&](event_id e) {
    const double beyond = (ends_next & bit(e)) != 0 ? tv : continuation * there[slot(e) + columns_];
    double& q_a = here[slot(e) + static_cast<std::size_t>(a)];
    const double before = q_a;
    q_a += alpha * ((extrinsic ? reward_ext : 0.0) + gamma * beyond - q_a);
    changes.note(static_cast<std::size_t>(e), before, q_a, here[slot(e) + columns_], false);
  });

  // Calls of the options available in s_t, through the callee's model (already discounted), by
  // every other option. No update here reads a value another one writes, so callee by callee is
  // the same as caller by caller. Each caller's target sums over the callee's termination states
  // in their order, as one running sum per caller: every termination state's row is read once
  // for all callers, and not at all where the callee's model gives it probability 0.
  std::array<double, max_events> target; // NOLINT: each caller's entry is set before it is read
  event_set(existing_.bits() & callable(flags_[s_row].available)).for_each([&](event_id callee) {
    const option_model& c = option(callee);
    const std::size_t k_count = c.terminations.size();
    const double* p = model_row(c, s_row);
    const event_set callers(existing_.bits() & ~bit(callee));
    const double start = extrinsic ? here[slot(callee) + columns_ + 1] : 0.0;
    callers.for_each([&](event_id e) { target[static_cast<std::size_t>(e)] = start; });
    for (std::size_t k = 0; k < k_count; ++k) {
      const double pk = p[k];
      if (pk == 0.0) continue;
      const double* values_k = c.termination_values[k];
      const std::uint64_t ends_k = flags_[c.termination_rows[k]].ends;
      callers.for_each([&](event_id e) {
        target[static_cast<std::size_t>(e)] += pk * ((ends_k & bit(e)) != 0 ? tv : values_k[slot(e) + columns_]);
      });
    }
    const std::size_t call = column_of_option(callee);
    const bool joined = changes.joined(callee);
    callers.for_each([&](event_id e) {
      double& q_call = here[slot(e) + call];
      const double before = q_call;
      q_call += alpha * (target[static_cast<std::size_t>(e)] - q_call);
      changes.note(static_cast<std::size_t>(e), before, q_call, here[slot(e) + columns_], joined);
    });
  });
}

void options_learner::refresh_values(std::uint32_t s_row, const row_changes& changes) noexcept {
  double* here = row_at(s_row);
  const std::uint64_t available = flags_[s_row].available;
  // Two running maxima over the primitives, so that consecutive comparisons do not wait for each
  // other; a maximum does not depend on the order it is taken in.
  const auto row_max = [&](const double* values, std::uint64_t options) {
    double best = values[0], other = values[0];
    action_id a = 1;
    for (; a + 1 < action_count_; a += 2) {
      best = std::max(best, values[a]);
      other = std::max(other, values[a + 1]);
    }
    if (a < action_count_) best = std::max(best, values[a]);
    event_set(options).for_each([&](event_id e) { other = std::max(other, values[column_of_option(e)]); });
    return std::max(best, other);
  };
  const auto refresh = [&](std::size_t i, double* values, std::uint64_t options) {
    double& cached = values[columns_];
    cached = changes.is_stale(i) ? row_max(values, options) : std::max(cached, changes.raised(i));
  };
  refresh(behavior_max, here, behavior_choices(available));
  existing_.for_each(
      [&](event_id e) { refresh(static_cast<std::size_t>(e), here + slot(e), callable(available) & ~bit(e)); });
}

bool options_learner::continues(event_id e, state_id s) const noexcept {
  const state_flags f = flags(s);
  return (f.ends & bit(e)) == 0 && (f.available & bit(e)) != 0;
}

bool options_learner::is_greedy(event_id e, const double* row, std::uint64_t available, action_id a,
                                std::uint64_t& asked) const noexcept {
  const double* q = row + slot(e);
  const double best = q[columns_];
  if (q[a] == best) return true;
  for (std::uint64_t b = available & ~asked; b != 0; b &= b - 1) {
    const auto callee = static_cast<event_id>(std::countr_zero(b));
    if (q[column_of_option(callee)] != best || (asked & bit(callee)) != 0) continue;
    asked |= bit(callee);
    if (is_greedy(callee, row, available, a, asked)) return true;
  }
  return false;
}

std::size_t options_learner::pick_greedy(const double* values, std::uint64_t options, rng& random) const noexcept {
  std::size_t chosen = 0;
  double best = -std::numeric_limits<double>::infinity();
  std::uint64_t ties = 0;
  const auto consider = [&](std::size_t c) {
    if (values[c] > best) {
      best = values[c];
      chosen = c;
      ties = 1;
    } else if (values[c] == best && random.below(++ties) == 0) {
      chosen = c;
    }
  };
  for (std::size_t c = 0; c < static_cast<std::size_t>(action_count_); ++c)
    consider(c);
  event_set(options).for_each([&](event_id e) { consider(column_of_option(e)); });
  return chosen;
}

void options_learner::end_finished(execution_stack& stack, state_id s, int first_level) const noexcept {
  for (int level = first_level; level < stack.size(); ++level) {
    if (!continues(stack.at(level), s)) {
      stack.truncate(level);
      return;
    }
  }
}

action_id options_learner::descend(execution_stack& stack, state_id s, rng& random,
                                   std::int64_t* calls) const noexcept {
  const double* row = values(s);
  const std::uint64_t available = callable(available_at(s));
  for (;;) {
    const std::size_t c = pick_greedy(row + slot(stack.top()), available & ~stack.members(), random);
    if (c < static_cast<std::size_t>(action_count_)) return static_cast<action_id>(c);
    const auto callee = static_cast<event_id>(c - static_cast<std::size_t>(action_count_));
    if (calls != nullptr)
      ++calls[static_cast<std::size_t>(stack.top()) * static_cast<std::size_t>(event_count_) +
              static_cast<std::size_t>(callee)];
    stack.push(callee);
  }
}

options_learner::decision options_learner::behave(execution_stack& stack, state_id s, rng& random, double epsilon,
                                                  std::int64_t* calls) const noexcept {
  end_finished(stack, s, 0);
  decision d;
  d.by_behavior = stack.empty();
  if (random.bernoulli(epsilon)) {
    stack.clear();
    d.action = static_cast<action_id>(random.below(static_cast<std::uint64_t>(action_count_)));
    return d;
  }
  if (stack.empty()) {
    const std::size_t c = pick_greedy(values(s), behavior_choices(available_at(s)), random);
    if (c < static_cast<std::size_t>(action_count_)) {
      d.action = static_cast<action_id>(c);
      return d;
    }
    d.started = static_cast<event_id>(c - static_cast<std::size_t>(action_count_));
    stack.push(d.started);
  }
  d.action = descend(stack, s, random, calls);
  return d;
}

action_id options_learner::run_skill(execution_stack& stack, event_id root, state_id s, rng& random,
                                     double epsilon) const noexcept {
  if (stack.empty()) stack.push(root);
  end_finished(stack, s, 1);
  if (random.bernoulli(epsilon)) {
    stack.truncate(1);
    return static_cast<action_id>(random.below(static_cast<std::uint64_t>(action_count_)));
  }
  return descend(stack, s, random, nullptr);
}

std::unique_ptr<policy> options_learner::make_policy(const policy_request& request) const {
  if (request.what == policy_request::kind::behavior)
    return std::make_unique<behavior_policy>(*this, request.epsilon, request.seed);
  if (!has_option(request.event)) return nullptr;
  return std::make_unique<skill_policy>(*this, request.event, request.epsilon, request.seed);
}

nlohmann::json options_learner::report() const {
  // Tables of flat rows, which the host writes as tidy CSV: one row per option, and one per pair
  // of a caller (the behaviour or another option) and an option it may have invoked. The host
  // asks for a report after every evaluation: the rows are built member by member, as nested
  // initializer lists would build and then copy every pair.
  using object = nlohmann::json::object_t;
  const auto event_count = static_cast<std::size_t>(event_count_);
  nlohmann::json::array_t options;
  nlohmann::json::array_t calls;
  options.reserve(existing_.size());
  calls.reserve(existing_.size() * existing_.size());
  const auto call_row = [&calls](const std::string& caller, const std::string& callee, std::int64_t count) {
    object row;
    row.emplace("caller", caller);
    row.emplace("callee", callee);
    row.emplace("calls", count);
    calls.emplace_back(std::move(row));
  };
  const std::string behavior = "behavior";
  existing_.for_each([&](event_id e) {
    const option_model& o = option(e);
    std::int64_t called = 0;
    existing_.for_each([&](event_id caller) {
      called += calls_[static_cast<std::size_t>(caller) * event_count + static_cast<std::size_t>(e)];
    });
    const std::string& name = env_.events[static_cast<std::size_t>(e)];
    object row;
    row.emplace("event", name);
    row.emplace("event_id", e);
    row.emplace("created_at_step", o.created_at_step);
    row.emplace("initiation_set_size", o.initiation_size);
    row.emplace("termination_states", o.terminations.size());
    row.emplace("invocations", o.invocations);
    row.emplace("calls", called);
    row.emplace("steps_executed", o.steps_executed);
    row.emplace("model_updates", o.model_updates);
    options.emplace_back(std::move(row));
    call_row(behavior, name, o.invocations);
    existing_.for_each([&](event_id caller) {
      if (caller == e) return;
      call_row(env_.events[static_cast<std::size_t>(caller)], name,
               calls_[static_cast<std::size_t>(caller) * event_count + static_cast<std::size_t>(e)]);
    });
  });
  object report;
  report.emplace("steps", steps_);
  report.emplace("episodes", episodes_);
  report.emplace("decisions", decisions_);
  report.emplace("option_count", existing_.size());
  report.emplace("options", std::move(options));
  report.emplace("option_calls", std::move(calls));
  return report;
}

// ---------------------------------------------------------------------------------------------
// Inspection and the predictor

namespace {

void check_column(std::int64_t c, std::int64_t count, const char* what) {
  if (c < 0 || c >= count)
    throw std::out_of_range("imrl/options-v1: " + std::string(what) + " " + std::to_string(c) + " is outside [0, " +
                            std::to_string(count) + ").");
}

} // namespace

bool options_learner::has_option(event_id e) const noexcept {
  return e >= 0 && e < event_count_ && existing_.contains(e);
}

const options_learner::option_model& options_learner::existing_option(event_id e) const {
  if (!has_option(e)) throw std::out_of_range("imrl/options-v1: event " + std::to_string(e) + " has no option yet.");
  return option(e);
}

double options_learner::behavior_value(state_id s, action_id a) const {
  check_range(s);
  check_column(a, action_count_, "action");
  return values(s)[a];
}

double options_learner::behavior_option_value(state_id s, event_id e) const {
  check_range(s);
  check_column(e, event_count_, "event");
  return values(s)[column_of_option(e)];
}

double options_learner::option_value(event_id e, state_id s, action_id a) const {
  (void)existing_option(e);
  check_range(s);
  check_column(a, action_count_, "action");
  return values(s)[slot(e) + static_cast<std::size_t>(a)];
}

double options_learner::option_call_value(event_id e, state_id s, event_id callee) const {
  (void)existing_option(e);
  check_range(s);
  check_column(callee, event_count_, "event");
  return values(s)[slot(e) + column_of_option(callee)];
}

double options_learner::model_probability(event_id e, state_id s, state_id x) const {
  return predictor_.event_probability(e, s, x);
}

double options_learner::model_reward(event_id e, state_id s) const {
  (void)existing_option(e);
  check_range(s);
  return values(s)[slot(e) + columns_ + 1];
}

double options_learner::model_intrinsic_reward(event_id e, state_id s) const {
  (void)existing_option(e);
  check_range(s);
  return config_.reward_model_intrinsic ? values(s)[slot(e) + columns_ + 2] : 0.0;
}

bool options_learner::in_initiation_set(event_id e, state_id s) const {
  if (!has_option(e)) return false;
  check_range(s);
  return (available_at(s) & bit(e)) != 0;
}

std::span<const state_id> options_learner::termination_states(event_id e) const {
  if (!has_option(e)) return {};
  return option(e).terminations;
}

double options_learner::option_predictor::event_probability(event_id e, state_id state, state_id next) const {
  if (!owner_.has_option(e) || state < 0 || state >= owner_.state_count_ || next < 0 || next >= owner_.state_count_)
    return 0.0;
  if ((owner_.flags(next).ends & bit(e)) == 0) return 0.0;
  const std::uint32_t stored_plus_one = owner_.stored(state);
  if (stored_plus_one == 0) return 0.0; // a state training never saw: its model is still empty
  const option_model& o = owner_.option(e);
  // next ends o_e, so training has stored its row.
  return model_row(o, stored_plus_one - 1)[termination_index(o, owner_.stored(next) - 1)];
}

// ---------------------------------------------------------------------------------------------

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::learner;
    p.id = "imrl/options-v1";
    p.version = "1.0.0";
    p.summary = "Intrinsically motivated options (Singh, Barto & Chentanez 2004): a skill per salient "
                "event, intra-option models, SMDP planning";
    p.params = parameters;
    p.provides = provided;
    p.make_learner = [](const nlohmann::json& params, const learner_context& ctx) -> std::unique_ptr<learner> {
      return std::make_unique<options_learner>(config_from_json(params), ctx.env, ctx.seed);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::options
