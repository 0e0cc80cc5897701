#pragma once
#include <imrl/plugin.hpp>
#include <imrl/random.hpp>

#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace imrl::options {

/// The learner's parameters; README.md gives each one's meaning and range.
struct options_config {
  double alpha = 0.1;                         ///< step size of every update, [0, 1]
  double gamma = 0.9;                         ///< discount per environment step, [0, 1]
  double epsilon = 0.1;                       ///< probability of a random primitive per step, [0, 1]
  double terminal_value = 1.0;                ///< value of reaching an option's termination state
  double initial_behavior_value = 1.0;        ///< Q_B(s, a) for every primitive a, before learning
  double initial_option_behavior_value = 1.0; ///< Q_B(s, o) for every option o, before learning
  double initial_option_value = 0.0;          ///< Q_o(s, .) of a new option
  bool option_extrinsic_reward = true;        ///< option policies and their calls see r_ext
  bool initiation_from_termination = true;    ///< s_t joins I^o also when s_t+1 ends o
  bool behavior_chooses_options = true;       ///< Q_B ranges over the options besides the primitives
  bool options_call_options = true;           ///< each Q_o ranges over the other options too
  bool reward_model_intrinsic = false;        ///< R^o in planning carries r_int besides r_ext
};

/// Reads a complete params object (every key of the descriptor's schema present).
[[nodiscard]] options_config config_from_json(const nlohmann::json& params);

/// The options an agent is running, outermost first: the option the behaviour chose, then the
/// options it called. An option never appears twice, so max_events entries always suffice.
class execution_stack {
public:
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] event_id at(int level) const noexcept { return items_[static_cast<std::size_t>(level)]; }
  [[nodiscard]] event_id top() const noexcept { return at(size_ - 1); }
  /// The options on the stack as a bitset over event ids.
  [[nodiscard]] std::uint64_t members() const noexcept { return members_; }
  /// [precondition: `e` is not on the stack]
  void push(event_id e) noexcept;
  /// Ends the options at `level` and above.
  void truncate(int level) noexcept;
  void clear() noexcept { truncate(0); }

private:
  std::array<event_id, max_events> items_{};
  int size_ = 0;
  std::uint64_t members_ = 0;
};

/// The intrinsically motivated options learner of Singh, Barto & Chentanez (2004), tabular over
/// observation.state. The first occurrence of a salient event e creates the option o_e; every step
/// grows initiation sets backwards, updates each option's multi-time model and policy by
/// intra-option learning, and plans over the options (SMDP) in the behaviour values Q_B.
/// README.md states every update; the numbered steps below refer to it.
class options_learner final : public learner {
public:
  /// Throws std::invalid_argument when the environment has no states, no actions or more than
  /// max_events events.
  options_learner(const options_config& config, const environment_spec& env, std::uint64_t seed);
  // Its predictor and policies refer to it by address, so it stays where it was made.
  options_learner(const options_learner&) = delete;
  options_learner& operator=(const options_learner&) = delete;

  void begin_episode(const observation& first) override;
  action_id act(const observation& obs) override;
  void observe(const transition& t) override;
  [[nodiscard]] std::unique_ptr<policy> make_policy(const policy_request& request) const override;
  [[nodiscard]] const predictor* get_predictor() const noexcept override { return &predictor_; }
  [[nodiscard]] nlohmann::json report() const override;

  // What was learned, for tests and reports. States, actions and events must be in range; the
  // option accessors throw std::out_of_range when o_e does not exist yet.

  [[nodiscard]] bool has_option(event_id e) const noexcept;
  /// Q_B(s, a) for a primitive action a.
  [[nodiscard]] double behavior_value(state_id s, action_id a) const;
  /// Q_B(s, o_e); meaningful where s is in I^{o_e}.
  [[nodiscard]] double behavior_option_value(state_id s, event_id e) const;
  /// Q_{o_e}(s, a) for a primitive action a.
  [[nodiscard]] double option_value(event_id e, state_id s, action_id a) const;
  /// Q_{o_e}(s, o_callee): the value, to o_e, of calling o_callee in s.
  [[nodiscard]] double option_call_value(event_id e, state_id s, event_id callee) const;
  /// P^{o_e}(x | s); 0 unless x is a termination state of o_e.
  [[nodiscard]] double model_probability(event_id e, state_id s, state_id x) const;
  /// R^{o_e}(s), the discounted extrinsic reward until o_e terminates.
  [[nodiscard]] double model_reward(event_id e, state_id s) const;
  /// The discounted intrinsic reward until o_e terminates, which planning adds to R^{o_e}(s) with
  /// reward_model_intrinsic; 0 without it.
  [[nodiscard]] double model_intrinsic_reward(event_id e, state_id s) const;
  /// s in I^{o_e}; false when o_e does not exist yet.
  [[nodiscard]] bool in_initiation_set(event_id e, state_id s) const;
  /// The states where beta^{o_e} = 1, in the order they were found.
  [[nodiscard]] std::span<const state_id> termination_states(event_id e) const;

private:
  friend class behavior_policy;
  friend class skill_policy;

  /// The predictor capability: P^{o_e}(s' | s) from the learner's current models.
  class option_predictor final : public predictor {
  public:
    explicit option_predictor(const options_learner& owner) noexcept : owner_(owner) {}
    [[nodiscard]] double event_probability(event_id e, state_id state, state_id next) const override;

  private:
    const options_learner& owner_;
  };

  /// What an option o_e keeps besides its values per state, which live in the state rows.
  struct option_model {
    std::int64_t created_at_step = 0;
    std::int64_t initiation_size = 0;
    std::vector<state_id> terminations;            ///< beta^o = 1 exactly here, in the order they were found
    std::vector<std::uint32_t> termination_rows;   ///< the stored row of each termination state
    std::vector<const double*> termination_values; ///< the values of each termination state (rows never move)
    /// Per stored row r: k + 1 when r holds terminations[k], else 0; as long as the last such row.
    std::vector<std::uint32_t> termination_of_row;
    /// P^o(terminations[k] | s) at r * capacity + k for the stored row r of s: sparse over
    /// termination states, and only for states seen in training. Entries from K to capacity are 0;
    /// the capacity doubles when a termination state does not fit, so that the table is laid out
    /// anew only O(log K) times.
    std::vector<double> probability;
    std::size_t capacity = 0;
    std::int64_t invocations = 0;    ///< times the behaviour chose o
    std::int64_t steps_executed = 0; ///< training steps taken while o was running (itself or a callee)
    std::int64_t model_updates = 0;  ///< steps on which a_t was greedy for o
  };

  /// Per stored row: the options whose initiation set holds its state, and those ending there.
  struct state_flags {
    std::uint64_t available = 0; ///< bit e: the state is in I^{o_e}
    std::uint64_t ends = 0;      ///< bit e: beta^{o_e} = 1 in the state
  };

  /// What one act did: the primitive to take, whether the behaviour chose (no option was running),
  /// and the option it started, if any.
  struct decision {
    action_id action = 0;
    bool by_behavior = false;
    event_id started = -1;
  };

  // The values of one state form one row of `stride_` doubles, so that a step reads and writes a
  // few contiguous rows whatever the number of states:
  //   [0, columns)                 Q_B(s, c): primitives first, then one column per event's option
  //   columns                      max of Q_B(s, .) over the primitives and the options available in s
  //   slot(e) + [0, columns)       Q_{o_e}(s, c)
  //   slot(e) + columns            max of Q_{o_e}(s, .) over o_e's choices in s
  //   slot(e) + columns + 1        R^{o_e}(s)
  //   slot(e) + columns + 2        its intrinsic counterpart, only with reward_model_intrinsic
  // A row is stored the first time training sees its state (as s_t or s_t+1), as a copy of
  // `pristine_`, which holds the initial values; a state never seen reads `pristine_`. An option's
  // slot keeps its initial values until the option exists, so creating one touches no row.

  [[nodiscard]] std::size_t column_of_option(event_id e) const noexcept {
    return static_cast<std::size_t>(action_count_) + static_cast<std::size_t>(e);
  }
  [[nodiscard]] std::size_t slot(event_id e) const noexcept {
    return columns_ + 1 + static_cast<std::size_t>(e) * option_width_;
  }
  [[nodiscard]] const option_model& option(event_id e) const noexcept { return options_[static_cast<std::size_t>(e)]; }
  [[nodiscard]] option_model& option(event_id e) noexcept { return options_[static_cast<std::size_t>(e)]; }
  [[nodiscard]] const option_model& existing_option(event_id e) const;

  /// The stored row of s plus one, or 0 when training has not seen s.
  [[nodiscard]] std::uint32_t stored(state_id s) const noexcept { return row_of_[static_cast<std::size_t>(s)]; }
  /// The row of stored row index r (stored(s) - 1).
  [[nodiscard]] const double* row_at(std::uint32_t r) const noexcept {
    return chunks_[r >> rows_per_chunk_log2_].get() + (r & ((1U << rows_per_chunk_log2_) - 1)) * stride_;
  }
  [[nodiscard]] double* row_at(std::uint32_t r) noexcept {
    return chunks_[r >> rows_per_chunk_log2_].get() + (r & ((1U << rows_per_chunk_log2_) - 1)) * stride_;
  }
  /// The values of s: its stored row, or the initial values.
  [[nodiscard]] const double* values(state_id s) const noexcept {
    const std::uint32_t r = stored(s);
    return r == 0 ? pristine_.data() : row_at(r - 1);
  }
  [[nodiscard]] state_flags flags(state_id s) const noexcept {
    const std::uint32_t r = stored(s);
    return r == 0 ? state_flags{} : flags_[r - 1];
  }
  /// Stores a row for s if it has none; returns its index. Rows never move once stored.
  std::uint32_t store(state_id s);
  /// Where the state of stored row r is in o's terminations; [precondition: it is one]
  [[nodiscard]] static std::size_t termination_index(const option_model& o, std::uint32_t r) noexcept {
    return o.termination_of_row[r] - 1;
  }
  /// P^o(. | s) for the stored row r of s, one entry per termination state.
  [[nodiscard]] static const double* model_row(const option_model& o, std::uint32_t r) noexcept {
    return o.probability.data() + std::size_t{r} * o.capacity;
  }
  [[nodiscard]] static double* model_row(option_model& o, std::uint32_t r) noexcept {
    return o.probability.data() + std::size_t{r} * o.capacity;
  }

  /// The existing options whose initiation set holds s, as a bitset over event ids.
  [[nodiscard]] std::uint64_t available_at(state_id s) const noexcept { return flags(s).available; }
  /// Of the options `available` in a state, those the behaviour may choose (all, or none without
  /// behavior_chooses_options).
  [[nodiscard]] std::uint64_t behavior_choices(std::uint64_t available) const noexcept {
    return available & behavior_options_;
  }
  /// Of the options `available` in a state, those an option may call (all, or none without
  /// options_call_options).
  [[nodiscard]] std::uint64_t callable(std::uint64_t available) const noexcept { return available & callable_options_; }
  /// Whether o_e, running, goes on in s: s is not a termination state and s is in I^{o_e}.
  [[nodiscard]] bool continues(event_id e, state_id s) const noexcept;
  /// a is greedy for o_e in the state whose values are `row` and whose available options are
  /// `available`: Q_{o_e}(s, a) attains the maximum of o_e's choices there, or an option attaining
  /// it has a greedy in s (each option asked once per query, via `asked`).
  [[nodiscard]] bool is_greedy(event_id e, const double* row, std::uint64_t available, action_id a,
                               std::uint64_t& asked) const noexcept;
  /// The column of the largest of `values` over the primitives and the options in `options`,
  /// ties broken uniformly at random.
  [[nodiscard]] std::size_t pick_greedy(const double* values, std::uint64_t options, rng& random) const noexcept;

  void create_option(event_id e, std::uint32_t s_row, std::uint32_t next_row, state_id next, std::int64_t step);
  void add_termination(event_id e, std::uint32_t x_row, state_id x);
  void update_model(event_id e, std::uint32_t s_row, std::uint32_t next_row, double reward_ext, double reward_int,
                    double continuation) noexcept;
  /// What a step did to row s_t's values, maximum by maximum (each option's Q_o, and Q_B at
  /// behavior_max), so that refresh_values takes a maximum over the whole row again only when a
  /// value that may have attained it fell. Otherwise the new maximum is the larger of the old one
  /// and the values that rose or joined the maximum's range (options that became available).
  class row_changes {
  public:
    /// Only the entries of the options in `existing` (and Q_B's) are set, so that a step with few
    /// options does not pay for the whole catalogue.
    row_changes(std::uint64_t available_before, std::uint64_t existing) noexcept : available_before_(available_before) {
      const auto clear = [this](std::size_t i) {
        raised_[i] = -std::numeric_limits<double>::infinity();
        stale_[i] = false;
      };
      clear(behavior_max);
      for (std::uint64_t b = existing; b != 0; b &= b - 1)
        clear(static_cast<std::size_t>(std::countr_zero(b)));
    }
    /// Whether o_e became available in s_t on this step.
    [[nodiscard]] bool joined(event_id e) const noexcept { return (available_before_ & (std::uint64_t{1} << e)) == 0; }
    /// A value under maximum i went from `before` to `after`; `cached` is the maximum before the
    /// step. Without branches: whether a value rises is as good as random, and a mispredicted
    /// branch per update would cost more than the maxima it saves.
    void note(std::size_t i, double before, double after, double cached, bool joined) noexcept {
      const bool rises = joined | (after >= before);
      raised_[i] = std::max(raised_[i], rises ? after : -std::numeric_limits<double>::infinity());
      stale_[i] = stale_[i] | (!rises & (before == cached));
    }
    [[nodiscard]] bool is_stale(std::size_t i) const noexcept { return stale_[i]; }
    [[nodiscard]] double raised(std::size_t i) const noexcept { return raised_[i]; }

  private:
    std::uint64_t available_before_;
    std::array<double, max_events + 1> raised_; // NOLINT: set for the existing options and Q_B
    std::array<bool, max_events + 1> stale_;    // NOLINT: likewise
  };
  static constexpr std::size_t behavior_max = max_events;

  /// Step 4 for every option: its primitive a_t, then its calls of the options available in s_t.
  void update_option_policies(std::uint32_t s_row, std::uint32_t next_row, action_id a, double reward_ext,
                              double continuation, row_changes& changes) noexcept;
  /// Brings the cached maxima of row s of Q_B and of every Q_o, the only row a step changes, up to
  /// date with `changes`.
  void refresh_values(std::uint32_t s_row, const row_changes& changes) noexcept;

  // Option execution, shared by training and the evaluation policies; reads, never writes.
  /// Ends the running options, from `first_level` up, that do not continue in s.
  void end_finished(execution_stack& stack, state_id s, int first_level) const noexcept;
  /// Follows the running option's greedy choices down to a primitive, pushing the options it calls;
  /// counts each call in `calls` (caller * event count + callee) when it is given.
  [[nodiscard]] action_id descend(execution_stack& stack, state_id s, rng& random, std::int64_t* calls) const noexcept;
  /// One epsilon-greedy behaviour decision in s, continuing the running option if it goes on.
  [[nodiscard]] decision behave(execution_stack& stack, state_id s, rng& random, double epsilon,
                                std::int64_t* calls) const noexcept;
  /// One decision of o_root's skill: o_root itself never ends, the options it calls do.
  [[nodiscard]] action_id run_skill(execution_stack& stack, event_id root, state_id s, rng& random,
                                    double epsilon) const noexcept;

  void check_state(state_id s, const char* call) const;
  /// Throws std::out_of_range unless s is a state of the environment.
  void check_range(state_id s) const;

  options_config config_;
  const environment_spec& env_;
  state_id state_count_;
  action_id action_count_;
  event_id event_count_;
  std::size_t columns_;
  std::size_t option_width_;       ///< doubles per option in a row
  std::size_t stride_;             ///< doubles per row
  std::uint64_t behavior_options_; ///< a mask: every option, or none
  std::uint64_t callable_options_; ///< a mask: every option, or none
  unsigned rows_per_chunk_log2_;

  std::vector<double> pristine_;                  ///< a row of initial values
  std::vector<std::uint32_t> row_of_;             ///< per state: its stored row plus one, or 0
  std::vector<std::unique_ptr<double[]>> chunks_; ///< the stored rows, 2^rows_per_chunk_log2_ per chunk
  std::vector<state_flags> flags_;                ///< per stored row
  std::uint32_t rows_ = 0;                        ///< rows stored
  std::vector<option_model> options_;             ///< indexed by event id; only `existing_` ones are set
  event_set existing_;

  execution_stack running_;
  rng rng_;
  option_predictor predictor_{*this};
  /// Training calls of one option by another: calls_[caller * event count + callee].
  std::vector<std::int64_t> calls_;
  std::int64_t steps_ = 0;
  std::int64_t episodes_ = 0;
  std::int64_t decisions_ = 0; ///< act calls on which no option was running: the behaviour chose
};

const plugin_descriptor& descriptor();

} // namespace imrl::options
