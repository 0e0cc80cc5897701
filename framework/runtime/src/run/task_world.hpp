#pragma once
/// A task over a world: the world as the runner sees it when the manifest gives a `task`, for
/// training and evaluation alike.

#include <imrl/environment.hpp>
#include <imrl/runtime/manifest.hpp>

#include <memory>
#include <optional>
#include <string_view>

namespace imrl::runtime {

/// `world` itself without a task, else `world` with `task` applied to every step's result: the
/// task's reward (the sum of the weights of the step's events it names, in event-id order) is
/// added to the world's reward, or replaces it; with end_episode_on_reward a step that earns one
/// is terminated. Throws plugin_error when the world's spec lacks an event the task names
/// (the manifest found it there).
[[nodiscard]] std::shared_ptr<environment>
with_task(std::shared_ptr<environment> world, const std::optional<task_settings>& task, std::string_view world_id);

} // namespace imrl::runtime
