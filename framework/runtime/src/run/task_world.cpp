#include "task_world.hpp"

#include <imrl/runtime/loader.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace imrl::runtime {
namespace {

/// The world with the task's reward (and end) written into each step's result; see with_task.
class task_world final : public environment {
public:
  task_world(std::shared_ptr<environment> world, const task_settings& task, std::string_view world_id)
      : world_(std::move(world)), end_episode_(task.end_episode_on_reward), replace_(task.replace_world_reward) {
    const std::vector<std::string>& catalogue = world_->spec().events;
    // Before the runner's own check of the spec: an event past max_events has no bit of its own.
    if (catalogue.size() > static_cast<std::size_t>(max_events))
      throw plugin_error(
          std::string(world_id), "spec",
          fmt::format("declares {} salient events; at most {} are supported", catalogue.size(), max_events));
    for (const auto& reward : task.reward_events) {
      const auto found = std::find(catalogue.begin(), catalogue.end(), reward.first);
      if (found == catalogue.end())
        throw plugin_error(std::string(world_id), "spec",
                           fmt::format("declares no salient event '{}', which it declared when the manifest was "
                                       "resolved",
                                       reward.first));
      const auto e = static_cast<event_id>(found - catalogue.begin());
      rewarded_.insert(e);
      weights_[static_cast<std::size_t>(e)] = reward.second;
    }
  }

  const environment_spec& spec() const noexcept override { return world_->spec(); }
  observation reset(std::optional<std::uint64_t> seed) override { return world_->reset(seed); }

  step_result step(action_id action) override {
    step_result r = world_->step(action);
    const event_set earned{r.events.bits() & rewarded_.bits()};
    double reward = 0.0;
    earned.for_each([&](event_id e) { reward += weights_[static_cast<std::size_t>(e)]; });
    r.reward_ext = replace_ ? reward : r.reward_ext + reward;
    if (end_episode_ && !earned.empty()) r.terminated = true;
    return r;
  }

private:
  std::shared_ptr<environment> world_;
  event_set rewarded_;
  std::array<double, max_events> weights_{};
  bool end_episode_;
  bool replace_;
};

} // namespace

std::shared_ptr<environment> with_task(std::shared_ptr<environment> world, const std::optional<task_settings>& task,
                                       std::string_view world_id) {
  if (!task) return world;
  return std::make_shared<task_world>(std::move(world), *task, world_id);
}

} // namespace imrl::runtime
