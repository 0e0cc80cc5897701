#include "state_index.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

namespace imrl::minigrid {

namespace {

/// Cells the agent can ever stand on: everything but walls (doors once open, goals and lava ends).
bool agent_may_stand(const cell& c) { return c.object != wall; }
/// Cells an item can ever lie on: where one lies now, or empty floor (drop needs a truly empty cell).
bool item_may_lie(const cell& c) { return c.object == empty || c.object == key || c.object == ball || c.object == box; }

} // namespace

state_index::state_index(std::span<const world> starts, std::int64_t limit) {
  // Counted in floating point first, so a count past any integer type is still named.
  double total = 0;
  std::vector<double> layout_states;
  for (const world& w : starts) {
    layout_index li;
    const std::size_t cells = static_cast<std::size_t>(w.stride() * (w.height() + 2 * world::pad));
    li.agent_digit.assign(cells, -1);
    li.item_digit.assign(cells, -1);
    for (int y = 0; y < w.height(); ++y)
      for (int x = 0; x < w.width(); ++x) {
        const cell& c = w.at(x, y);
        const auto at = static_cast<std::size_t>(w.index(x, y));
        if (agent_may_stand(c)) li.agent_digit[at] = li.agent_radix++;
        if (item_may_lie(c)) li.item_digit[at] = li.item_cells++;
        if (c.object == door) {
          li.door_cells.push_back(w.index(x, y));
          li.door_radix.push_back(c.state == door_locked ? 3 : 2);
        }
      }
    double states = double{4} * li.agent_radix;
    for (const std::int32_t r : li.door_radix) states *= r;
    li.items.resize(w.items().size());
    for (std::size_t slot = 1; slot < w.items().size(); ++slot) {
      const item& it = w.items()[slot];
      item_places& places = li.items[slot];
      places.radix = li.item_cells + 1; // the cells, then carried
      places.in_box_digit = it.position == in_box ? places.radix++ : -1;
      places.gone_digit = it.object == box ? places.radix++ : -1;
      states *= places.radix;
    }
    total += states;
    layout_states.push_back(states);
    layouts_.push_back(std::move(li));
  }
  if (total > static_cast<double>(limit)) {
    char count[32];
    std::snprintf(count, sizeof count, "%.4g", total);
    throw std::invalid_argument(
        std::string("the fixed layouts have ") + count + " states (agent cell and heading x door states x item places" +
        (starts.size() > 1 ? ", summed over " + std::to_string(starts.size()) + " layouts" : std::string()) +
        "), more than max_states " + std::to_string(limit) +
        " allows: raise max_states, or use fewer layouts or a smaller world");
  }
  // Exact from here on: every count is below the limit, which is below 2^53.
  for (std::size_t k = 0; k < layouts_.size(); ++k) {
    layouts_[k].offset = count_;
    count_ += static_cast<std::int64_t>(layout_states[k]);
  }
}

std::int64_t state_index::id(std::size_t layout, const world& w) const noexcept {
  const layout_index& li = layouts_[layout];
  std::int64_t id = li.agent_digit[static_cast<std::size_t>(w.agent())];
  id = id * 4 + w.direction();
  for (std::size_t d = 0; d < li.door_cells.size(); ++d)
    id = id * li.door_radix[d] + w.at(li.door_cells[d]).state;
  for (std::size_t slot = 1; slot < li.items.size(); ++slot) {
    const item_places& places = li.items[slot];
    const std::int32_t position = w.items()[slot].position;
    std::int32_t digit = 0;
    if (position >= 0) digit = li.item_digit[static_cast<std::size_t>(position)];
    else if (position == carried) digit = li.item_cells;
    else if (position == in_box) digit = places.in_box_digit;
    else digit = places.gone_digit;
    id = id * places.radix + digit;
  }
  return li.offset + id;
}

} // namespace imrl::minigrid
