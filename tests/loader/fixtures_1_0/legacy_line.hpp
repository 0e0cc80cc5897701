#pragma once
/// The rules of the legacy fixtures' world, shared by the world and by the learner and the signal
/// that check every field of what they are given: built against the 1.0 SDK only.
///
/// Six cells in a row; action 0 moves left, 1 right, 2 stays. Features: the cell and twice the
/// cell. Reward 0.5 + the new cell; event "moved" when the cell changed, "end" on reaching the last
/// cell, which terminates the episode; an episode is truncated after 7 steps.

#include <imrl/environment.hpp>

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace legacy {

inline constexpr imrl::state_id cells = 6;
inline constexpr std::int64_t episode_limit = 7;
inline constexpr imrl::event_id moved_event = 0;
inline constexpr imrl::event_id end_event = 1;
/// What the legacy signal returns every step, and so the learner's reward_int (weight 1).
inline constexpr double signal_reward = 0.25;

/// True for the spec of the legacy world: the learner and the signal check what they are given
/// only there (the conformance suite gives them other worlds).
inline bool is_legacy_world(const imrl::environment_spec& spec) {
  return spec.state_count == cells && spec.events == std::vector<std::string>{"moved", "end"};
}

inline imrl::state_id next_cell(imrl::state_id cell, imrl::action_id action) {
  if (action == 0) return std::max<imrl::state_id>(cell - 1, 0);
  if (action == 1) return std::min<imrl::state_id>(cell + 1, cells - 1);
  return cell;
}

/// What is wrong with `o` as an observation of cell `cell`, or "".
inline std::string observation_problem(const imrl::observation& o, imrl::state_id cell, const char* which) {
  std::ostringstream out;
  if (o.state != cell) out << which << ".state is " << o.state << ", expected " << cell << "; ";
  if (o.features.size() != 2) {
    out << which << ".features has " << o.features.size() << " entries, expected 2; ";
  } else if (o.features[0] != static_cast<double>(cell) || o.features[1] != 2.0 * static_cast<double>(cell)) {
    out << which << ".features is (" << o.features[0] << ", " << o.features[1] << "), expected (" << cell << ", "
        << 2 * cell << "); ";
  }
  return out.str();
}

/// Follows the transitions of a training run and says what is wrong with each.
class transition_checker {
public:
  /// `acted_in` and `action`: the state and action the checker expects (what act() was given and
  /// returned); `reward_int` what it must hold.
  std::string problem(const imrl::transition& t, imrl::state_id acted_in, imrl::action_id action, double reward_int) {
    const imrl::state_id next = next_cell(acted_in, action);
    ++in_episode_;
    const bool end = next == cells - 1;
    const bool cut = !end && in_episode_ == episode_limit;
    imrl::event_set events;
    if (next != acted_in) events.insert(moved_event);
    if (end) events.insert(end_event);
    std::ostringstream out;
    out << observation_problem(t.obs, acted_in, "obs") << observation_problem(t.next_obs, next, "next_obs");
    if (t.action != action) out << "action is " << t.action << ", expected " << action << "; ";
    if (t.reward_ext != 0.5 + static_cast<double>(next))
      out << "reward_ext is " << t.reward_ext << ", expected " << 0.5 + static_cast<double>(next) << "; ";
    if (t.reward_int != reward_int) out << "reward_int is " << t.reward_int << ", expected " << reward_int << "; ";
    if (t.events != events) out << "events are " << t.events.bits() << ", expected " << events.bits() << "; ";
    if (t.terminated != end) out << "terminated is " << t.terminated << ", expected " << end << "; ";
    if (t.truncated != cut) out << "truncated is " << t.truncated << ", expected " << cut << "; ";
    if (t.step != step_) out << "step is " << t.step << ", expected " << step_ << "; ";
    ++step_;
    if (end || cut) in_episode_ = 0;
    return out.str();
  }

  [[nodiscard]] std::int64_t checked() const noexcept { return step_; }

private:
  std::int64_t step_ = 0;
  std::int64_t in_episode_ = 0;
};

} // namespace legacy
