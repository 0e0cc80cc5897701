#pragma once
/// A MiniGrid state as JSON, in the format of Farama's grid.encode() (see docs/minigrid.md): what
/// the `layout` parameter holds, what the reference traces record, and what tests compare.

#include "world.hpp"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace imrl::minigrid {

/// The world a layout describes, step count 0. Throws std::invalid_argument naming the part that is
/// wrong as a JSON pointer below the parameter (e.g. "layout/agent: ..."); `where` is that prefix.
[[nodiscard]] world world_from_layout(const nlohmann::json& layout, bool see_through_walls,
                                      const std::string& where = "layout");

/// The layout of `w` as it stands: grid, agent, carrying, contents, max_steps and task.
[[nodiscard]] nlohmann::json layout_of(const world& w);

} // namespace imrl::minigrid
