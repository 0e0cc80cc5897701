#pragma once
/// State ids for MiniGrid worlds that start from known layouts: the full state (which layout, the
/// agent's cell and heading, each door's state, where each key, ball and box is, which includes
/// what the agent carries) as one mixed-radix number, so tabular learners and counts run on it.

#include "world.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace imrl::minigrid {

class state_index {
public:
  /// Enumerates the states reachable in principle from each of `starts` (an episode begins from one
  /// of them). Throws std::invalid_argument when they number more than `limit`, naming the count.
  state_index(std::span<const world> starts, std::int64_t limit);

  [[nodiscard]] std::int64_t count() const noexcept { return count_; }
  /// The id of `w`, which started from starts[layout].
  [[nodiscard]] std::int64_t id(std::size_t layout, const world& w) const noexcept;

private:
  struct item_places {
    std::int32_t radix; ///< the shared item cells, then carried, then in_box or gone where possible
    std::int32_t in_box_digit;
    std::int32_t gone_digit;
  };
  struct layout_index {
    std::int64_t offset = 0;
    std::vector<std::int32_t> agent_digit; ///< per cell index: the agent's digit, -1 where it cannot be
    std::int32_t agent_radix = 0;
    std::vector<std::int32_t> door_cells;
    std::vector<std::int32_t> door_radix; ///< 3 for a door that starts locked, 2 otherwise
    std::vector<std::int32_t> item_digit; ///< per cell index: the digit of an item lying there
    std::int32_t item_cells = 0;
    std::vector<item_places> items;       ///< per item slot from 1
  };
  std::vector<layout_index> layouts_;
  std::int64_t count_ = 0;
};

} // namespace imrl::minigrid
