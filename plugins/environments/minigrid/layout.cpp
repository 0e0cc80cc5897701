#include "layout.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace imrl::minigrid {

namespace {

using nlohmann::json;

/// The largest side a layout may have: Farama's own families stay at 25.
constexpr int max_side = 64;

[[noreturn]] void refuse(const std::string& where, std::string_view what) {
  throw std::invalid_argument(where + ": " + std::string(what));
}

int integer_in(const json& value, const std::string& where, int low, int high, std::string_view what) {
  if (!value.is_number_integer())
    refuse(where, std::string(what) + " must be an integer, not " + value.dump());
  const auto v = value.get<std::int64_t>();
  if (v < low || v > high)
    refuse(where, std::string(what) + " is " + std::to_string(v) + ", outside [" + std::to_string(low) + ", " +
                      std::to_string(high) + "]");
  return static_cast<int>(v);
}

const json& array_of(const json& value, std::size_t size, const std::string& where, std::string_view what) {
  if (!value.is_array() || value.size() != size)
    refuse(where, std::string(what) + " must be an array of " + std::to_string(size) + ", not " +
                      value.dump().substr(0, 80));
  return value;
}

bool is_item(int object) { return object == key || object == ball || object == box; }

/// A cell the agent may stand on: Farama asserts the start cell is empty or can be entered.
bool can_stand_on(const cell& c) {
  return c.object == empty || c.object == floor || c.object == goal || c.object == lava ||
         (c.object == door && c.state == door_open);
}

std::array<int, 2> cell_position(const json& value, const world& w, const std::string& where) {
  array_of(value, 2, where, "a position [x, y]");
  const int x = integer_in(value[0], where + "/0", 0, w.width() - 1, "x");
  const int y = integer_in(value[1], where + "/1", 0, w.height() - 1, "y");
  return {x, y};
}

} // namespace

world world_from_layout(const json& layout, bool see_through_walls, const std::string& where) {
  if (!layout.is_object()) refuse(where, "a layout must be an object, not " + layout.dump().substr(0, 80));
  static constexpr std::array<std::string_view, 8> known{"width",    "height",    "grid", "agent",
                                                         "carrying", "contents", "max_steps", "task"};
  for (const auto& entry : layout.items()) {
    bool found = false;
    for (const auto name : known) found |= entry.key() == name;
    if (!found)
      refuse(where + "/" + entry.key(),
             "unknown key; a layout has width, height, grid, agent, carrying, contents, max_steps and task");
  }
  for (const char* required : {"width", "height", "grid", "agent", "max_steps"})
    if (!layout.contains(required)) refuse(where, std::string("the layout has no \"") + required + "\"");

  const int width = integer_in(layout["width"], where + "/width", 3, max_side, "width");
  const int height = integer_in(layout["height"], where + "/height", 3, max_side, "height");
  world w(width, height);
  w.set_see_through_walls(see_through_walls);

  const std::string grid_at = where + "/grid";
  const json& grid = array_of(layout["grid"], static_cast<std::size_t>(width), grid_at, "grid (one column per x)");
  for (int x = 0; x < width; ++x) {
    const std::string column_at = grid_at + "/" + std::to_string(x);
    const json& column = array_of(grid[static_cast<std::size_t>(x)], static_cast<std::size_t>(height), column_at,
                                  "a grid column (one cell per y)");
    for (int y = 0; y < height; ++y) {
      const std::string cell_at = column_at + "/" + std::to_string(y);
      const json& encoded = array_of(column[static_cast<std::size_t>(y)], 3, cell_at, "a cell [object, colour, state]");
      const int object = integer_in(encoded[0], cell_at + "/0", empty, lava, "the object (1 empty .. 9 lava)");
      const int colour = integer_in(encoded[1], cell_at + "/1", 0, colour_count - 1, "the colour");
      const int state = integer_in(encoded[2], cell_at + "/2", 0, object == door ? door_locked : 0,
                                   object == door ? "a door's state" : "the state of an object that is not a door");
      if (object == empty && colour != 0) refuse(cell_at + "/1", "an empty cell has colour 0");
      if (is_item(object))
        w.put_item(x, y, static_cast<std::uint8_t>(object), static_cast<std::uint8_t>(colour));
      else
        w.set(x, y, cell{static_cast<std::uint8_t>(object), static_cast<std::uint8_t>(colour),
                         static_cast<std::uint8_t>(state), 0});
    }
  }

  const std::string agent_at = where + "/agent";
  array_of(layout["agent"], 3, agent_at, "the agent [x, y, direction]");
  const auto [ax, ay] = cell_position(json::array({layout["agent"][0], layout["agent"][1]}), w, agent_at);
  const int direction = integer_in(layout["agent"][2], agent_at + "/2", 0, 3, "the direction");
  if (!can_stand_on(w.at(ax, ay)))
    refuse(agent_at, "the agent stands on a cell it cannot enter (object " + std::to_string(w.at(ax, ay).object) + ")");
  w.place_agent(ax, ay, direction);

  if (layout.contains("carrying") && !layout["carrying"].is_null()) {
    const std::string carrying_at = where + "/carrying";
    array_of(layout["carrying"], 2, carrying_at, "what the agent carries, [object, colour] or null,");
    const int object = integer_in(layout["carrying"][0], carrying_at + "/0", key, box, "the object (5 key .. 7 box)");
    const int colour = integer_in(layout["carrying"][1], carrying_at + "/1", 0, colour_count - 1, "the colour");
    w.carry(w.new_item(static_cast<std::uint8_t>(object), static_cast<std::uint8_t>(colour)));
  }

  if (layout.contains("contents")) {
    const std::string contents_at = where + "/contents";
    const json& contents = layout["contents"];
    if (!contents.is_array()) refuse(contents_at, "contents must be an array of [x, y, object, colour]");
    for (std::size_t k = 0; k < contents.size(); ++k) {
      const std::string entry_at = contents_at + "/" + std::to_string(k);
      array_of(contents[k], 4, entry_at, "a box's contents [x, y, object, colour]");
      const auto [x, y] = cell_position(json::array({contents[k][0], contents[k][1]}), w, entry_at);
      const cell& holder = w.at(x, y);
      if (holder.object != box) refuse(entry_at, "there is no box at this cell");
      if (w.items()[holder.item].contents != 0) refuse(entry_at, "this box's contents are given twice");
      const int object = integer_in(contents[k][2], entry_at + "/2", key, box, "the object (5 key .. 7 box)");
      const int colour = integer_in(contents[k][3], entry_at + "/3", 0, colour_count - 1, "the colour");
      w.put_in_box(holder.item, w.new_item(static_cast<std::uint8_t>(object), static_cast<std::uint8_t>(colour)));
    }
  }

  const json& max_steps = layout["max_steps"];
  if (!max_steps.is_number_integer() || max_steps.get<std::int64_t>() < 1)
    refuse(where + "/max_steps", "max_steps must be a positive integer, not " + max_steps.dump());
  w.set_max_steps(max_steps.get<std::int64_t>());

  if (layout.contains("task") && !layout["task"].is_null()) {
    const std::string task_at = where + "/task";
    const json& task = layout["task"];
    if (!task.is_object() || !task.contains("kind") || !task["kind"].is_string())
      refuse(task_at, R"(a task is {"kind": "goal"}, {"kind": "pickup", "at": [x, y]} or {"kind": "open", "at": [x, y]})");
    const auto kind = task["kind"].get<std::string>();
    if (kind == "goal") {
      if (task.size() != 1) refuse(task_at, "a goal task has no other key");
    } else if (kind == "pickup" || kind == "open") {
      if (!task.contains("at") || task.size() != 2) refuse(task_at, "a " + kind + " task has exactly \"kind\" and \"at\"");
      const auto [x, y] = cell_position(task["at"], w, task_at + "/at");
      const cell& target = w.at(x, y);
      if (kind == "pickup") {
        if (!is_item(target.object)) refuse(task_at + "/at", "a pickup task's target must be a key, ball or box");
        w.set_task(task_kind::pickup, target.item);
      } else {
        if (target.object != door) refuse(task_at + "/at", "an open task's target must be a door");
        w.set_task(task_kind::open, w.index(x, y));
      }
    } else {
      refuse(task_at + "/kind", "the task kind is \"goal\", \"pickup\" or \"open\", not \"" + kind + "\"");
    }
  }
  return w;
}

json layout_of(const world& w) {
  json grid = json::array();
  json contents = json::array();
  for (int x = 0; x < w.width(); ++x) {
    json column = json::array();
    for (int y = 0; y < w.height(); ++y) {
      const cell& c = w.at(x, y);
      column.push_back({c.object, c.colour, c.state});
      if (c.object == box && w.items()[c.item].contents != 0) {
        const item& inside = w.items()[w.items()[c.item].contents];
        contents.push_back({x, y, inside.object, inside.colour});
      }
    }
    grid.push_back(std::move(column));
  }
  json carrying = nullptr;
  if (w.carrying() != 0) carrying = {w.items()[w.carrying()].object, w.items()[w.carrying()].colour};
  json task = {{"kind", "goal"}};
  if (w.task() == task_kind::pickup) {
    const std::int32_t at = w.items()[static_cast<std::size_t>(w.task_target())].position;
    if (at >= 0) task = {{"kind", "pickup"}, {"at", {w.x_of(at), w.y_of(at)}}};
  } else if (w.task() == task_kind::open) {
    task = {{"kind", "open"}, {"at", {w.x_of(w.task_target()), w.y_of(w.task_target())}}};
  }
  return json{{"width", w.width()},         {"height", w.height()},    {"grid", std::move(grid)},
              {"agent", {w.agent_x(), w.agent_y(), w.direction()}}, {"carrying", std::move(carrying)},
              {"contents", std::move(contents)}, {"max_steps", w.max_steps()}, {"task", std::move(task)}};
}

} // namespace imrl::minigrid
