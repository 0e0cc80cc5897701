#include "playroom.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace imrl::playroom {

namespace {

// The grid is capped at 8 x 8 so that a cell fits a byte of the decoded state and the state table
// stays within a million states (4 * 64^3) for tabular learners.
constexpr double max_side = 8;

const std::array<param_spec, 23> schema{{
    {"width", param_type::integer, "3", 2, max_side, "", "cells", "Columns of the grid"},
    {"height", param_type::integer, "3", 2, max_side, "", "cells", "Rows of the grid"},
    {"layout", param_type::string, "\"fixed\"", -unbounded, unbounded, "fixed|random", "",
     "Where the toys are: at the cells given below, or on distinct uniformly random cells drawn "
     "anew at every reset"},
    {"light_switch_x", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Column of the light switch in the fixed layout, 0 at the west"},
    {"light_switch_y", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Row of the light switch in the fixed layout, 0 at the north"},
    {"ball_x", param_type::integer, "1", 0, max_side - 1, "", "cells", "Column of the ball"},
    {"ball_y", param_type::integer, "1", 0, max_side - 1, "", "cells", "Row of the ball"},
    {"bell_x", param_type::integer, "2", 0, max_side - 1, "", "cells", "Column of the bell"},
    {"bell_y", param_type::integer, "2", 0, max_side - 1, "", "cells", "Row of the bell"},
    {"blue_block_x", param_type::integer, "2", 0, max_side - 1, "", "cells",
     "Column of the blue block, which turns the music on"},
    {"blue_block_y", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Row of the blue block"},
    {"red_block_x", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Column of the red block, which turns the music off"},
    {"red_block_y", param_type::integer, "2", 0, max_side - 1, "", "cells", "Row of the red block"},
    {"toy_monkey_x", param_type::integer, "2", 0, max_side - 1, "", "cells",
     "Column of the toy monkey"},
    {"toy_monkey_y", param_type::integer, "1", 0, max_side - 1, "", "cells",
     "Row of the toy monkey"},
    {"blocks_work_in_dark", param_type::boolean, "false", -unbounded, unbounded, "", "",
     "Whether a block can be pushed with the light off; by default not, since in the dark the "
     "blocks look alike"},
    {"monkey_reward", param_type::real, "1", -unbounded, unbounded, "", "reward",
     "Extrinsic reward of the step on which the monkey cries out"},
    {"cost_of_living", param_type::real, "0", -unbounded, unbounded, "", "reward",
     "Extrinsic reward of every step"},
    {"monkey_ends_episode", param_type::boolean, "true", -unbounded, unbounded, "", "",
     "Whether the monkey's cry terminates the episode"},
    {"time_limit", param_type::integer, "1000", 1, unbounded, "", "steps",
     "Steps from a reset to the step that is truncated"},
    {"start", param_type::string, "\"random_cells\"", -unbounded, unbounded, "random_cells|fixed",
     "",
     "Start of every episode, always in the dark without music: eye, hand and marker each on a "
     "uniformly random cell, or all three on start_x, start_y"},
    {"start_x", param_type::integer, "1", 0, max_side - 1, "", "cells",
     "Column of the fixed start"},
    {"start_y", param_type::integer, "2", 0, max_side - 1, "", "cells", "Row of the fixed start"},
}};

constexpr std::array<const char*, toy_count> toy_names{"light switch", "ball",      "bell",
                                                       "blue block",   "red block", "toy monkey"};
constexpr std::array<std::pair<const char*, const char*>, toy_count> toy_params{{
    {"light_switch_x", "light_switch_y"},
    {"ball_x", "ball_y"},
    {"bell_x", "bell_y"},
    {"blue_block_x", "blue_block_y"},
    {"red_block_x", "red_block_y"},
    {"toy_monkey_x", "toy_monkey_y"},
}};

[[noreturn]] void reject(const std::string& message) {
  throw std::invalid_argument("playroom: " + message);
}

cell read_cell(const param_reader& read, const char* x_name, const char* y_name) {
  return {read.small_integer(x_name), read.small_integer(y_name)};
}

void check_inside(const playroom_config& c, cell place, const char* x_name, const char* y_name,
                  const char* what) {
  if (place.x >= c.width)
    reject(std::string(x_name) + " " + std::to_string(place.x) + " places the " + what +
           " outside the grid: with width " + std::to_string(c.width) + " it must be in [0, " +
           std::to_string(c.width - 1) + "]");
  if (place.y >= c.height)
    reject(std::string(y_name) + " " + std::to_string(place.y) + " places the " + what +
           " outside the grid: with height " + std::to_string(c.height) + " it must be in [0, " +
           std::to_string(c.height - 1) + "]");
}

using env = playroom_environment;

environment_spec make_spec(const playroom_config& c, state_id state_count) {
  environment_spec spec;
  spec.state_count = state_count;
  spec.action_count = env::action_count;
  spec.action_names = {"eye_to_hand", "eye_to_marker",     "eye_north",   "eye_south",
                       "eye_east",    "eye_west",          "eye_to_random_toy",
                       "hand_to_eye", "marker_to_eye",     "act"};
  const double right = c.width - 1.0;
  const double bottom = c.height - 1.0;
  const double last_object = env::sees_unlit_block;
  spec.features = {{"eye_x", 0.0, right},
                   {"eye_y", 0.0, bottom},
                   {"hand_x", 0.0, right},
                   {"hand_y", 0.0, bottom},
                   {"marker_x", 0.0, right},
                   {"marker_y", 0.0, bottom},
                   {"light", 0.0, 1.0},
                   {"music", 0.0, 1.0},
                   {"eye_object", 0.0, last_object},
                   {"hand_object", 0.0, last_object},
                   {"marker_object", 0.0, last_object},
                   {"bell_sound", 0.0, 1.0},
                   {"monkey_sound", 0.0, 1.0}};
  spec.events = {"light_on", "light_off", "music_on", "music_off", "bell", "monkey"};
  return spec;
}

constexpr std::uint64_t event_bit(event_id e) { return std::uint64_t{1} << e; }

} // namespace

playroom_config config_from_json(const nlohmann::json& params) {
  const param_reader read("playroom", schema, params);
  playroom_config c{};
  c.width = read.small_integer("width");
  c.height = read.small_integer("height");
  c.layout = static_cast<layout_mode>(read.choice("layout"));
  for (std::size_t t = 0; t < toy_count; ++t)
    c.places[t] = read_cell(read, toy_params[t].first, toy_params[t].second);
  c.blocks_work_in_dark = read.boolean("blocks_work_in_dark");
  c.monkey_reward = read.real("monkey_reward");
  c.cost_of_living = read.real("cost_of_living");
  c.monkey_ends_episode = read.boolean("monkey_ends_episode");
  c.time_limit = read.integer("time_limit");
  c.start = static_cast<start_mode>(read.choice("start"));
  c.start_cell = read_cell(read, "start_x", "start_y");

  if (c.width * c.height < toy_count)
    reject("a " + std::to_string(c.width) + " x " + std::to_string(c.height) + " grid has " +
           std::to_string(c.width * c.height) +
           " cells, too few for the six toys: width * height must be at least 6");
  // The places of the fixed layout and the fixed start matter only when they are used.
  if (c.layout == layout_mode::fixed) {
    for (std::size_t t = 0; t < toy_count; ++t)
      check_inside(c, c.places[t], toy_params[t].first, toy_params[t].second, toy_names[t]);
    for (std::size_t t = 1; t < toy_count; ++t)
      for (std::size_t u = 0; u < t; ++u)
        if (c.places[t] == c.places[u])
          reject(std::string(toy_params[t].first) + ", " + toy_params[t].second + " put the " +
                 toy_names[t] + " on the cell of the " + toy_names[u] + " (" +
                 std::to_string(c.places[u].x) + ", " + std::to_string(c.places[u].y) +
                 "); every toy needs a cell of its own");
  }
  if (c.start == start_mode::fixed)
    check_inside(c, c.start_cell, "start_x", "start_y", "fixed start");
  return c;
}

playroom_environment::playroom_environment(const playroom_config& config)
    : config_(config), cells_(config.width * config.height),
      eye_stride_(4 * state_id{cells_} * cells_), hand_stride_(4 * state_id{cells_}),
      toy_at_(static_cast<std::size_t>(cells_), no_toy),
      cell_order_(static_cast<std::size_t>(cells_)) {
  const state_id count = cells_ * eye_stride_;
  spec_ = make_spec(config, count);

  // One step of the eye in each direction of the actions eye_north .. eye_west, or none at a wall.
  const auto neighbour = [&](std::int32_t from, action_id move) {
    std::int32_t x = from % config.width;
    std::int32_t y = from / config.width;
    if (move == eye_north && y > 0) --y;
    if (move == eye_south && y < config.height - 1) ++y;
    if (move == eye_east && x < config.width - 1) ++x;
    if (move == eye_west && x > 0) --x;
    return y * config.width + x;
  };

  transitions_.resize(static_cast<std::size_t>(count * action_count));
  situations_.resize(static_cast<std::size_t>(count));
  for (state_id s = 0; s < count; ++s) {
    const auto eye = static_cast<std::int32_t>(s / eye_stride_);
    const auto hand = static_cast<std::int32_t>(s / hand_stride_ % cells_);
    const auto marker = static_cast<std::int32_t>(s / 4 % cells_);
    const state_id lights = s % 4;
    situations_[static_cast<std::size_t>(s)] = {
        static_cast<std::uint8_t>(eye), static_cast<std::uint8_t>(hand),
        static_cast<std::uint8_t>(marker), static_cast<std::uint8_t>(lights)};
    const auto encode = [&](std::int32_t e, std::int32_t h, std::int32_t m) {
      return static_cast<std::int32_t>(e * eye_stride_ + h * hand_stride_ + m * 4 + lights);
    };
    std::int32_t* row = &transitions_[static_cast<std::size_t>(s * action_count)];
    row[eye_to_hand] = encode(hand, hand, marker);
    row[eye_to_marker] = encode(marker, hand, marker);
    for (action_id move : {eye_north, eye_south, eye_east, eye_west})
      row[move] = encode(neighbour(eye, move), hand, marker);
    row[eye_to_random_toy] = encode(0, hand, marker);
    row[hand_to_eye] = encode(eye, eye, marker);
    row[marker_to_eye] = encode(eye, hand, eye);
    row[act] = static_cast<std::int32_t>(s);
  }

  // With the random layout every reset places the toys before they are used.
  if (config.layout == layout_mode::fixed) {
    for (std::size_t t = 0; t < toy_count; ++t) {
      const cell at = config.places[t];
      toy_cell_[t] = static_cast<std::uint8_t>(at.y * config.width + at.x);
      toy_at_[toy_cell_[t]] = static_cast<std::uint8_t>(t);
    }
  }
}

void playroom_environment::place_toys() {
  // A partial Fisher-Yates shuffle from the identity, so the draw depends on the stream alone.
  std::iota(cell_order_.begin(), cell_order_.end(), std::uint8_t{0});
  std::fill(toy_at_.begin(), toy_at_.end(), no_toy);
  const auto cells = static_cast<std::uint64_t>(cells_);
  for (std::size_t t = 0; t < toy_count; ++t) {
    const auto pick = static_cast<std::size_t>(t + rng_.below(cells - t));
    std::swap(cell_order_[t], cell_order_[pick]);
    toy_cell_[t] = cell_order_[t];
    toy_at_[cell_order_[t]] = static_cast<std::uint8_t>(t);
  }
}

observation playroom_environment::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.reseed(*seed);
  if (config_.layout == layout_mode::random) place_toys();
  state_id eye = 0;
  state_id hand = 0;
  state_id marker = 0;
  if (config_.start == start_mode::random_cells) {
    const auto cells = static_cast<std::uint64_t>(cells_);
    eye = static_cast<state_id>(rng_.below(cells));
    hand = static_cast<state_id>(rng_.below(cells));
    marker = static_cast<state_id>(rng_.below(cells));
  } else {
    eye = hand = marker = state_id{config_.start_cell.y} * config_.width + config_.start_cell.x;
  }
  // Dark and silent: the light and music bits are 0.
  state_ = eye * eye_stride_ + hand * hand_stride_ + marker * 4;
  episode_steps_ = 0;
  phase_ = phase::running;
  write_features(situations_[static_cast<std::size_t>(state_)], 0);
  return observation{state_, features_};
}

state_id playroom_environment::act_on_toy(const situation& s, state_id state,
                                          std::uint64_t& events) const {
  // Every toy is acted on with the eye and the hand on it.
  if (s.eye != s.hand) return state;
  const bool light = (s.lights & light_bit) != 0;
  const bool music = (s.lights & music_bit) != 0;
  const bool block_usable = light || config_.blocks_work_in_dark;
  switch (toy_at_[s.eye]) {
  case light_switch:
    events = event_bit(light ? env::light_off : env::light_on);
    return state ^ light_bit;
  case blue_block:
    if (!block_usable || music) return state;
    events = event_bit(env::music_on);
    return state | music_bit;
  case red_block:
    if (!block_usable || !music) return state;
    events = event_bit(env::music_off);
    return state & ~music_bit;
  case ball:
    // The kick sends the ball towards the marker; it rings the bell when the marker is on it.
    if (s.marker != toy_cell_[bell]) return state;
    events = event_bit(env::bell_rings);
    if (!light && music) events |= event_bit(env::monkey_cries);
    return state;
  default:
    return state; // the bell, the monkey, an empty cell: nothing to do
  }
}

double playroom_environment::seen_at(std::int32_t cell_index, bool light) const {
  const std::uint8_t t = toy_at_[static_cast<std::size_t>(cell_index)];
  if (t == no_toy) return sees_nothing;
  if (!light && (t == blue_block || t == red_block)) return sees_unlit_block;
  return t + 1.0;
}

void playroom_environment::write_features(const situation& s, std::uint64_t events) {
  const std::int32_t w = config_.width;
  const bool light = (s.lights & light_bit) != 0;
  features_[feature_eye_x] = s.eye % w;
  features_[feature_eye_y] = s.eye / w;
  features_[feature_hand_x] = s.hand % w;
  features_[feature_hand_y] = s.hand / w;
  features_[feature_marker_x] = s.marker % w;
  features_[feature_marker_y] = s.marker / w;
  features_[feature_light] = light ? 1.0 : 0.0;
  features_[feature_music] = (s.lights & music_bit) != 0 ? 1.0 : 0.0;
  features_[feature_eye_object] = seen_at(s.eye, light);
  features_[feature_hand_object] = seen_at(s.hand, light);
  features_[feature_marker_object] = seen_at(s.marker, light);
  features_[feature_bell_sound] = (events & event_bit(bell_rings)) != 0 ? 1.0 : 0.0;
  features_[feature_monkey_sound] = (events & event_bit(monkey_cries)) != 0 ? 1.0 : 0.0;
}

step_result playroom_environment::step(action_id action) {
  if (phase_ != phase::running) throw_not_running();
  if (action < 0 || action >= action_count) throw_invalid_action(action);
  const situation& now = situations_[static_cast<std::size_t>(state_)];
  std::uint64_t events = 0;
  const state_id listed = transitions_[static_cast<std::size_t>(state_ * action_count + action)];
  if (action == act) {
    state_ = act_on_toy(now, listed, events);
  } else if (action == eye_to_random_toy) {
    state_ = listed + toy_cell_[rng_.below(toy_count)] * eye_stride_;
  } else {
    state_ = listed;
  }
  ++episode_steps_;

  step_result result;
  result.events = event_set{events};
  const bool cried = result.events.contains(monkey_cries);
  result.reward_ext = cried ? config_.cost_of_living + config_.monkey_reward
                            : config_.cost_of_living;
  write_features(situations_[static_cast<std::size_t>(state_)], events);
  result.obs = observation{state_, features_};
  if (cried && config_.monkey_ends_episode) {
    result.terminated = true;
    phase_ = phase::ended;
  } else if (episode_steps_ >= config_.time_limit) {
    result.truncated = true;
    phase_ = phase::ended;
  }
  return result;
}

void playroom_environment::throw_not_running() const {
  if (phase_ == phase::before_reset)
    throw std::logic_error("playroom: step() was called before reset(); call reset() to start an "
                           "episode");
  throw std::logic_error("playroom: step() was called after the episode ended (a step returned "
                         "terminated=true when the monkey cried out, or truncated=true at the "
                         "time limit of " + std::to_string(config_.time_limit) +
                         " steps); call reset() before stepping again");
}

void playroom_environment::throw_invalid_action(action_id action) {
  throw std::invalid_argument("playroom: action " + std::to_string(action) +
                              " is not valid; actions are 0 to " +
                              std::to_string(action_count - 1) +
                              " (eye_to_hand, eye_to_marker, eye_north, eye_south, eye_east, "
                              "eye_west, eye_to_random_toy, hand_to_eye, marker_to_eye, act)");
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "imrl/playroom-v1";
    p.version = "1.0.0";
    p.summary = "The playroom of Singh, Barto & Chentanez (2004): eye, hand, marker, light, music, "
                "bell and a toy monkey";
    p.params = schema;
    p.make_environment = [](const nlohmann::json& params) -> std::unique_ptr<environment> {
      return std::make_unique<playroom_environment>(config_from_json(params));
    };
    return p;
  }();
  return d;
}

} // namespace imrl::playroom
