#include "distractor.hpp"

#include <imrl/param_reader.hpp>

#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace imrl::distractor {

namespace {

// The room and the sound counts are capped so that the state table stays small for tabular
// learners: at the caps 32 * (32 * 32 + 32 + 2) = 33,856 states.
constexpr double max_side = 32;
constexpr double max_sounds = 32;

const std::array<param_spec, 18> schema{{
    {"width", param_type::integer, "5", 2, max_side, "", "cells", "Columns of the room"},
    {"height", param_type::integer, "5", 2, max_side, "", "cells", "Rows of the room"},
    {"random_x", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Column of the random station, 0 at the west wall"},
    {"random_y", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Row of the random station, 0 at the north wall"},
    {"learnable_x", param_type::integer, "4", 0, max_side - 1, "", "cells",
     "Column of the learnable station"},
    {"learnable_y", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Row of the learnable station"},
    {"trivial_x", param_type::integer, "0", 0, max_side - 1, "", "cells",
     "Column of the trivial station"},
    {"trivial_y", param_type::integer, "4", 0, max_side - 1, "", "cells",
     "Row of the trivial station"},
    {"random_sounds", param_type::integer, "4", 2, max_sounds, "", "sounds",
     "Number of sounds the random station chooses from, uniformly and afresh at every press"},
    {"learnable_sounds", param_type::integer, "4", 2, max_sounds, "", "sounds",
     "Number of sounds of the learnable station: a press plays sound (earlier presses mod this)"},
    {"cost_of_living", param_type::real, "0", -unbounded, unbounded, "", "reward",
     "Extrinsic reward of every step"},
    {"random_reward", param_type::real, "0", -unbounded, unbounded, "", "reward",
     "Extrinsic reward added on a step that sounds the random station"},
    {"learnable_reward", param_type::real, "0", -unbounded, unbounded, "", "reward",
     "Extrinsic reward added on a step that sounds the learnable station"},
    {"trivial_reward", param_type::real, "0", -unbounded, unbounded, "", "reward",
     "Extrinsic reward added on a step that sounds the trivial station"},
    {"time_limit", param_type::integer, "500", 1, unbounded, "", "steps",
     "Steps from a reset to the step that is truncated"},
    {"start", param_type::string, "\"random_cell\"", -unbounded, unbounded, "random_cell|fixed",
     "", "Start of every episode: a uniformly random cell of the room, or start_x, start_y"},
    {"start_x", param_type::integer, "2", 0, max_side - 1, "", "cells",
     "Column of the fixed start"},
    {"start_y", param_type::integer, "2", 0, max_side - 1, "", "cells", "Row of the fixed start"},
}};

[[noreturn]] void reject(const std::string& message) {
  throw std::invalid_argument("distractor: " + message);
}

cell read_cell(const param_reader& read, const char* x_name, const char* y_name) {
  return {read.small_integer(x_name), read.small_integer(y_name)};
}

std::string cell_text(cell c) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "(" + std::string.
  std::string text = std::to_string(c.x);
  text.insert(0, 1, '(');
  text += ", ";
  text += std::to_string(c.y);
  text += ')';
  return text;
}

void check_inside(const distractor_config& c, cell place, const char* x_name, const char* y_name,
                  const char* what) {
  if (place.x >= c.width)
    reject(std::string(x_name) + " " + std::to_string(place.x) + " places the " + what +
           " outside the room: with width " + std::to_string(c.width) + " it must be in [0, " +
           std::to_string(c.width - 1) + "]");
  if (place.y >= c.height)
    reject(std::string(y_name) + " " + std::to_string(place.y) + " places the " + what +
           " outside the room: with height " + std::to_string(c.height) + " it must be in [0, " +
           std::to_string(c.height - 1) + "]");
}

using env = distractor_environment;

/// What the agent heard in the last step.
enum class heard : std::uint8_t { silence, random, learnable, trivial };

/// Everything that makes up a state.
struct situation {
  cell at;
  std::int32_t counter; ///< the learnable station's presses so far, mod learnable_sounds
  heard sound_source;
  std::int32_t sound;   ///< the random station's sound, with heard::random; 0 otherwise
};

/// What one action does in one situation.
struct effect {
  situation next;        ///< for a press at the random station, with its sound 0
  std::uint8_t events;   ///< event_set bits
  std::uint8_t spread;   ///< the random station's sound is drawn from [0, spread) when above 1
  double reward;
};

/// The geometry and the rules of one configuration; used once, to fill the tables.
///
/// State ids: counter * P + place, P = W H + random_sounds + 2, where place is
///   y W + x                 standing at (x, y) after a step without a sound;
///   W H + j                 at the random station, having just heard its sound j;
///   W H + random_sounds     at the learnable station, having just heard it;
///   W H + random_sounds + 1 at the trivial station, having just heard it.
class world_rules {
public:
  explicit world_rules(const distractor_config& c)
      : c_(c), cells_(c.width * c.height), places_(cells_ + c.random_sounds + 2) {}

  [[nodiscard]] state_id state_count() const {
    return state_id{c_.learnable_sounds} * places_;
  }
  [[nodiscard]] state_id encode(const situation& s) const {
    const state_id block = state_id{s.counter} * places_;
    switch (s.sound_source) {
    case heard::silence:
      return block + s.at.y * c_.width + s.at.x;
    case heard::random:
      return block + cells_ + s.sound;
    case heard::learnable:
      return block + cells_ + c_.random_sounds;
    case heard::trivial:
      break;
    }
    return block + cells_ + c_.random_sounds + 1;
  }

  [[nodiscard]] situation decode(state_id id) const {
    situation s{};
    s.counter = static_cast<std::int32_t>(id / places_);
    const auto place = static_cast<std::int32_t>(id % places_);
    if (place < cells_) {
      s.at = {place % c_.width, place / c_.width};
      s.sound_source = heard::silence;
    } else if (place < cells_ + c_.random_sounds) {
      s.at = c_.random_station;
      s.sound_source = heard::random;
      s.sound = place - cells_;
    } else if (place == cells_ + c_.random_sounds) {
      s.at = c_.learnable_station;
      s.sound_source = heard::learnable;
    } else {
      s.at = c_.trivial_station;
      s.sound_source = heard::trivial;
    }
    return s;
  }

  /// The station at a cell: one of env::no_station .. env::trivial_station.
  [[nodiscard]] int station_at(cell at) const {
    if (at == c_.random_station) return env::random_station;
    if (at == c_.learnable_station) return env::learnable_station;
    if (at == c_.trivial_station) return env::trivial_station;
    return env::no_station;
  }

  /// The sound feature of a situation: which of its station's sounds was heard.
  [[nodiscard]] std::int32_t sound_index(const situation& s) const {
    if (s.sound_source == heard::random) return s.sound;
    // The counter was advanced by the press that played the sound.
    if (s.sound_source == heard::learnable)
      return (s.counter + c_.learnable_sounds - 1) % c_.learnable_sounds;
    return 0;
  }

  /// What `action` does in `s`.
  [[nodiscard]] effect apply(situation s, action_id action) const {
    effect o{s, 0, 1, c_.cost_of_living};
    if (action == env::press) {
      switch (station_at(s.at)) {
      case env::random_station:
        s.sound_source = heard::random;
        s.sound = 0;
        o.spread = static_cast<std::uint8_t>(c_.random_sounds);
        o.events = event_bit(env::random_sound);
        o.reward += c_.random_reward;
        break;
      case env::learnable_station:
        s.sound_source = heard::learnable;
        s.counter = (s.counter + 1) % c_.learnable_sounds;
        o.events = event_bit(env::learnable_sound);
        o.reward += c_.learnable_reward;
        break;
      case env::trivial_station:
        s.sound_source = heard::trivial;
        o.events = event_bit(env::trivial_sound);
        o.reward += c_.trivial_reward;
        break;
      default:
        break; // nothing to press here: nothing happens, in silence as before
      }
    } else {
      constexpr std::array<std::int32_t, 4> dx{0, 1, 0, -1};
      constexpr std::array<std::int32_t, 4> dy{-1, 0, 1, 0};
      const cell ahead{s.at.x + dx[static_cast<std::size_t>(action)],
                       s.at.y + dy[static_cast<std::size_t>(action)]};
      if (ahead.x >= 0 && ahead.x < c_.width && ahead.y >= 0 && ahead.y < c_.height) s.at = ahead;
      s.sound_source = heard::silence;
      s.sound = 0;
    }
    o.next = s;
    return o;
  }

private:
  static constexpr std::uint8_t event_bit(event_id e) {
    return static_cast<std::uint8_t>(1U << static_cast<unsigned>(e));
  }

  distractor_config c_;
  std::int32_t cells_;
  std::int32_t places_;
};

environment_spec make_spec(const distractor_config& c, state_id state_count) {
  environment_spec spec;
  spec.state_count = state_count;
  spec.action_count = env::action_count;
  spec.action_names = {"north", "east", "south", "west", "press"};
  spec.features = {{"x", 0.0, c.width - 1.0},
                   {"y", 0.0, c.height - 1.0},
                   {"station", 0.0, 3.0},
                   {"counter", 0.0, c.learnable_sounds - 1.0},
                   {"sound_source", 0.0, 3.0},
                   {"sound", 0.0, std::max(c.random_sounds, c.learnable_sounds) - 1.0}};
  spec.events = {"random_sound", "learnable_sound", "trivial_sound"};
  return spec;
}

} // namespace

distractor_config config_from_json(const nlohmann::json& params) {
  const param_reader read("distractor", schema, params);
  distractor_config c{};
  c.width = read.small_integer("width");
  c.height = read.small_integer("height");
  c.random_station = read_cell(read, "random_x", "random_y");
  c.learnable_station = read_cell(read, "learnable_x", "learnable_y");
  c.trivial_station = read_cell(read, "trivial_x", "trivial_y");
  c.random_sounds = read.small_integer("random_sounds");
  c.learnable_sounds = read.small_integer("learnable_sounds");
  c.cost_of_living = read.real("cost_of_living");
  c.random_reward = read.real("random_reward");
  c.learnable_reward = read.real("learnable_reward");
  c.trivial_reward = read.real("trivial_reward");
  c.time_limit = read.integer("time_limit");
  c.start = static_cast<start_mode>(read.choice("start"));
  c.start_cell = read_cell(read, "start_x", "start_y");

  check_inside(c, c.random_station, "random_x", "random_y", "random station");
  check_inside(c, c.learnable_station, "learnable_x", "learnable_y", "learnable station");
  check_inside(c, c.trivial_station, "trivial_x", "trivial_y", "trivial station");
  if (c.start == start_mode::fixed)
    check_inside(c, c.start_cell, "start_x", "start_y", "fixed start");
  if (c.learnable_station == c.random_station)
    reject("learnable_x, learnable_y put the learnable station on the random station's cell " +
           cell_text(c.random_station) + "; every station needs a cell of its own");
  if (c.trivial_station == c.random_station)
    reject("trivial_x, trivial_y put the trivial station on the random station's cell " +
           cell_text(c.random_station) + "; every station needs a cell of its own");
  if (c.trivial_station == c.learnable_station)
    reject("trivial_x, trivial_y put the trivial station on the learnable station's cell " +
           cell_text(c.learnable_station) + "; every station needs a cell of its own");
  return c;
}

distractor_environment::distractor_environment(const distractor_config& config)
    : config_(config) {
  const world_rules rules(config);
  const state_id count = rules.state_count();
  spec_ = make_spec(config, count);
  outcomes_.resize(static_cast<std::size_t>(count * action_count));
  state_features_.resize(static_cast<std::size_t>(count) * feature_count);
  for (state_id s = 0; s < count; ++s) {
    const situation now = rules.decode(s);
    for (action_id a = 0; a < action_count; ++a) {
      const effect e = rules.apply(now, a);
      outcomes_[static_cast<std::size_t>(s * action_count + a)] = {
          e.reward, static_cast<std::int32_t>(rules.encode(e.next)), e.events, e.spread};
    }
    double* row = &state_features_[static_cast<std::size_t>(s) * feature_count];
    row[feature_x] = now.at.x;
    row[feature_y] = now.at.y;
    row[feature_station] = rules.station_at(now.at);
    row[feature_counter] = now.counter;
    row[feature_sound_source] = static_cast<double>(now.sound_source);
    row[feature_sound] = rules.sound_index(now);
  }
}

observation distractor_environment::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_.reseed(*seed);
  // A silent state with the counter at 0 is y W + x (see world_rules), so one uniform draw over
  // the cells picks the start.
  const auto cells = static_cast<std::uint64_t>(config_.width) *
                     static_cast<std::uint64_t>(config_.height);
  state_ = config_.start == start_mode::random_cell
               ? static_cast<state_id>(rng_.below(cells))
               : state_id{config_.start_cell.y} * config_.width + config_.start_cell.x;
  episode_steps_ = 0;
  phase_ = phase::running;
  return observation{state_, std::span<const double>(
                                 &state_features_[static_cast<std::size_t>(state_) * feature_count],
                                 feature_count)};
}

step_result distractor_environment::step(action_id action) {
  if (phase_ != phase::running) throw_not_running();
  if (action < 0 || action >= action_count) throw_invalid_action(action);
  const outcome& o = outcomes_[static_cast<std::size_t>(state_ * action_count + action)];
  state_ = o.spread > 1 ? o.next + static_cast<state_id>(rng_.below(o.spread)) : o.next;
  ++episode_steps_;

  step_result result;
  result.events = event_set{o.events};
  result.reward_ext = o.reward;
  result.obs = observation{
      state_, std::span<const double>(
                  &state_features_[static_cast<std::size_t>(state_) * feature_count],
                  feature_count)};
  if (episode_steps_ >= config_.time_limit) {
    result.truncated = true;
    phase_ = phase::truncated;
  }
  return result;
}

void distractor_environment::throw_not_running() const {
  if (phase_ == phase::before_reset)
    throw std::logic_error("distractor: step() was called before reset(); call reset() to start "
                           "an episode");
  throw std::logic_error("distractor: step() was called after the episode was truncated (the "
                         "time limit is " + std::to_string(config_.time_limit) +
                         " steps); call reset() before stepping again");
}

void distractor_environment::throw_invalid_action(action_id action) {
  throw std::invalid_argument("distractor: action " + std::to_string(action) +
                              " is not valid; actions are 0 to " +
                              std::to_string(action_count - 1) +
                              " (north, east, south, west, press)");
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "imrl/distractor-v1";
    p.version = "1.0.0";
    p.summary = "A noisy-TV room: a random, a learnable and a trivial sound station";
    p.params = schema;
    p.make_environment = [](const nlohmann::json& params) -> std::unique_ptr<environment> {
      return std::make_unique<distractor_environment>(config_from_json(params));
    };
    return p;
  }();
  return d;
}

} // namespace imrl::distractor
