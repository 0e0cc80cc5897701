#pragma once
// Deterministic runs of one plugin object, summarised by a digest, so that two runs that should be
// the same (same seed, another instance, another thread) can be compared by one number.

#include "check_world.hpp"
#include "context.hpp"

#include <imrl/plugin.hpp>

#include <bit>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace imrl::conformance::detail {

/// FNV-1a over the bits of what a run produced.
class digest {
public:
  void add(std::uint64_t x) noexcept {
    for (int i = 0; i < 8; ++i, x >>= 8)
      value_ = (value_ ^ (x & 0xffU)) * 0x100000001b3ULL;
  }
  void add(double x) noexcept { add(std::bit_cast<std::uint64_t>(x)); }
  void add(const observation& o) noexcept {
    add(static_cast<std::uint64_t>(o.state));
    for (double f : o.features)
      add(f);
    add(static_cast<std::uint64_t>(o.active.size()));
    for (feature_index i : o.active)
      add(static_cast<std::uint64_t>(i));
  }
  void add(const step_result& r) noexcept {
    add(r.obs);
    add(r.reward_ext);
    add(r.events.bits());
    add(static_cast<std::uint64_t>(r.terminated) * 2 + static_cast<std::uint64_t>(r.truncated));
  }
  [[nodiscard]] std::uint64_t value() const noexcept { return value_; }

private:
  std::uint64_t value_ = 0xcbf29ce484222325ULL;
};

/// What the suite throws when a learner or a policy picks an action outside the environment's range.
class action_out_of_range : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

/// Copies of observations whose feature views outlive the environment's next call, as the host's
/// runner keeps them: two buffers, for s_t and s_t+1.
class observation_copies {
public:
  explicit observation_copies(std::size_t features)
      : buffers_{std::vector<double>(features), std::vector<double>(features)} {}
  /// `o` with its features copied into the buffer not holding the last copy.
  observation hold(const observation& o);

private:
  std::vector<double> buffers_[2];
  int newest_ = 1;
};

/// Trains a learner in an environment by the host's protocol: begin_episode, then act, step,
/// observe (with a small intrinsic reward on steps with events), and a new episode after each end.
/// A strict driver throws action_out_of_range when the learner picks an action outside the
/// environment's range; a lenient one (for the checks that judge other things) steps that action
/// modulo the range instead and returns it as it was.
class learner_driver {
public:
  learner_driver(std::shared_ptr<learner> agent, std::shared_ptr<environment> world, std::uint64_t world_seed,
                 bool strict = true);
  /// One training step; returns the action taken.
  action_id step();
  [[nodiscard]] learner& agent() noexcept { return *agent_; }
  [[nodiscard]] std::int64_t events_seen() const noexcept { return events_; }

private:
  std::shared_ptr<learner> agent_;
  std::shared_ptr<environment> world_;
  observation_copies copies_;
  observation obs_;
  bool strict_;
  std::int64_t steps_ = 0;
  std::int64_t events_ = 0;
};

/// Runs an evaluation episode as the host does: `world` reset with `seed`, then `pi` acting for at
/// most `horizon` steps or until the episode ends. Throws action_out_of_range for an action out
/// of range. Returns the actions taken.
std::vector<action_id> run_policy(policy& pi, environment& world, std::uint64_t seed, int horizon);

/// One object of the plugin checked and the stream of calls that drives it: an environment stepped
/// with random actions, a signal fed random transitions, or a learner trained in its world.
class workload {
public:
  virtual ~workload() = default;
  virtual void advance(std::int64_t steps) = 0;
  [[nodiscard]] std::uint64_t value() const noexcept { return digest_.value(); }

protected:
  digest digest_;
};

/// Observations of the check world under uniformly random actions, copied so that they outlive the
/// world: what the suite feeds a representation.
class world_observations {
public:
  world_observations(std::uint64_t seed, std::int64_t count);
  [[nodiscard]] const environment_spec& spec() const noexcept { return world_.spec(); }
  [[nodiscard]] std::size_t size() const noexcept { return states_.size(); }
  [[nodiscard]] observation at(std::size_t i) const noexcept {
    return {states_[i], std::span<const double>(features_).subspan(i * width_, width_)};
  }

private:
  check_world world_;
  std::size_t width_;
  std::vector<state_id> states_;
  std::vector<double> features_;
};

/// The layer's output, copied.
struct encoded {
  state_id state = 0;
  std::vector<double> features;
  std::vector<feature_index> active;
  explicit encoded(const observation& o)
      : state(o.state), features(o.features.begin(), o.features.end()), active(o.active.begin(), o.active.end()) {}
  friend bool operator==(const encoded&, const encoded&) = default;
};

/// A workload of the checked plugin's kind, with `params` (complete) and `seed`.
[[nodiscard]] std::unique_ptr<workload> make_workload(check_context& ctx, const nlohmann::json& params,
                                                      std::uint64_t seed);

/// Calls the plugin's own factory with `params` (not through the loader, which rewraps what a
/// factory throws) and destroys what it made. False when the factory returned no object; an
/// exception from the factory goes through as it is.
bool create_with_factory(check_context& ctx, const nlohmann::json& params);

/// How many steps make a meaningful run of each kind: environments are cheap, learners are not.
[[nodiscard]] std::int64_t typical_steps(plugin_kind kind) noexcept;

} // namespace imrl::conformance::detail
