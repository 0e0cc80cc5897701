#include "minigrid.hpp"

#include "layout.hpp"

#include <imrl/param_reader.hpp>

#include <stdexcept>
#include <string>

namespace imrl::minigrid {

namespace {

constexpr const char* plugin_name = "minigrid";

/// Every family's name, as families() lists them (a unit test holds the two together).
constexpr const char* env_choices =
    "Empty-5x5|Empty-6x6|Empty-8x8|Empty-16x16|Empty-Random-5x5|Empty-Random-6x6|FourRooms|"
    "DoorKey-5x5|DoorKey-6x6|DoorKey-8x8|DoorKey-16x16|MultiRoom-N2-S4|MultiRoom-N4-S5|"
    "MultiRoom-N6|KeyCorridorS3R1|KeyCorridorS3R2|KeyCorridorS3R3|KeyCorridorS4R3|"
    "KeyCorridorS5R3|KeyCorridorS6R3|Unlock|UnlockPickup|BlockedUnlockPickup|"
    "ObstructedMaze-1Dl|ObstructedMaze-1Dlh|ObstructedMaze-1Dlhb|ObstructedMaze-2Dl|"
    "ObstructedMaze-2Dlh|ObstructedMaze-2Dlhb|ObstructedMaze-Full|LavaCrossingS9N1|"
    "LavaCrossingS9N2|LavaCrossingS9N3|LavaCrossingS11N5|SimpleCrossingS9N1|"
    "SimpleCrossingS9N2|SimpleCrossingS9N3|SimpleCrossingS11N5|LavaGapS5|LavaGapS6|LavaGapS7";

constexpr param_spec schema[] = {
    {.name = "env",
     .type = param_type::string,
     .default_json = "\"DoorKey-8x8\"",
     .choices = env_choices,
     .description = "The MiniGrid environment, as Farama names it without \"MiniGrid-\" and \"-v0\": its grid, "
                    "layout generator, step limit and sight rule"},
    {.name = "layout",
     .type = param_type::object,
     .default_json = "{}",
     .description = "A fixed start state every episode begins from, in Farama's grid.encode() format: width, "
                    "height, grid [x][y] -> [object, colour, state], agent [x, y, direction], carrying, contents, "
                    "max_steps, task (docs/minigrid.md); {}: a new layout each episode. Gives state ids"},
    {.name = "layout_seeds",
     .type = param_type::array,
     .default_json = "[]",
     .description = "Layout seeds the episodes cycle through in order, as Farama's ReseedWrapper does, starting "
                    "at the reset seed modulo their number: each seed's layout is generated once by the family's "
                    "rules. Gives state ids. []: a new layout each episode from the environment's random stream"},
    {.name = "max_steps",
     .type = param_type::integer,
     .default_json = "0",
     .min = 0,
     .unit = "steps",
     .description = "Steps after which an episode is truncated; 0: the family's own (the layout's with a layout)"},
    {.name = "max_states",
     .type = param_type::integer,
     .default_json = "1000000",
     .min = 1,
     .max = 1e12,
     .unit = "states",
     .description = "With fixed layouts, the most states the enumeration of the full state may count; more is "
                    "refused with the count"},
};

constexpr const char* action_labels[action_count] = {"left", "right", "forward", "pickup", "drop", "toggle", "done"};
constexpr const char* channel_names[3] = {"object", "color", "state"};
constexpr double channel_high[3] = {agent_object, colour_count - 1, door_locked};

/// The layout seeds: non-negative integers, at most this many.
constexpr std::size_t max_layout_seeds = 10000;

std::vector<std::uint64_t> seeds_from(const nlohmann::json& value) {
  if (!value.is_array()) throw std::invalid_argument("minigrid: layout_seeds must be an array of seeds");
  if (value.size() > max_layout_seeds)
    throw std::invalid_argument("minigrid: layout_seeds holds " + std::to_string(value.size()) + " seeds; at most " +
                                std::to_string(max_layout_seeds));
  std::vector<std::uint64_t> seeds;
  for (std::size_t k = 0; k < value.size(); ++k) {
    if (!value[k].is_number_unsigned() && !(value[k].is_number_integer() && value[k].get<std::int64_t>() >= 0))
      throw std::invalid_argument("minigrid: layout_seeds/" + std::to_string(k) +
                                  ": a layout seed is a non-negative integer, not " + value[k].dump());
    seeds.push_back(value[k].get<std::uint64_t>());
  }
  return seeds;
}

} // namespace

minigrid_config config_from_json(const nlohmann::json& params) {
  const param_reader read(plugin_name, schema, params);
  minigrid_config config;
  config.world_family = &families()[read.choice("env")];
  config.max_steps = read.integer("max_steps");
  config.max_states = read.integer("max_states");
  const nlohmann::json& layout = params.at("layout");
  if (!layout.is_object()) throw std::invalid_argument("minigrid: parameter 'layout' must be an object");
  const std::vector<std::uint64_t> seeds = seeds_from(params.at("layout_seeds"));
  if (!layout.empty() && !seeds.empty())
    throw std::invalid_argument("minigrid: give either a layout or layout_seeds, not both");
  try {
    if (!layout.empty()) config.starts.push_back(world_from_layout(layout, config.world_family->see_through_walls));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("minigrid: ") + e.what());
  }
  for (const std::uint64_t seed : seeds) {
    rng random(seed);
    config.starts.push_back(generate(*config.world_family, random));
  }
  return config;
}

minigrid_environment::minigrid_environment(minigrid_config config) : config_(std::move(config)) {
  spec_.action_count = action_count;
  spec_.action_names.assign(std::begin(action_labels), std::end(action_labels));
  spec_.features.reserve(feature_count);
  for (int i = 0; i < view_size; ++i)
    for (int j = 0; j < view_size; ++j)
      for (int c = 0; c < 3; ++c)
        spec_.features.push_back(feature_spec{"view_" + std::to_string(i) + "_" + std::to_string(j) + "_" +
                                                  channel_names[c],
                                              0.0, channel_high[c]});
  spec_.features.push_back(feature_spec{"direction", 0.0, 3.0});
  bool own_task = config_.starts.empty() && has_own_task(*config_.world_family);
  for (const world& start : config_.starts) own_task |= start.task() != task_kind::goal;
  const auto names = event_names();
  const std::size_t reported = own_task ? names.size() : names.size() - 1; // task_success is the last
  static_assert(task_success == event_count - 1);
  spec_.events.assign(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(reported));
  event_mask_ = (std::uint64_t{1} << reported) - 1;
  if (!config_.starts.empty()) {
    try {
      states_.emplace(config_.starts, config_.max_states);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("minigrid: ") + e.what());
    }
    spec_.state_count = states_->count();
  }
}

observation minigrid_environment::current_observation(bool view_changed) noexcept {
  // A step that changed nothing the agent sees (a turn always does; a blocked move, a failed pickup
  // or `done` does not) leaves the features as they are.
  if (view_changed) {
    world_.observe(std::span<double, image_size>(features_.data(), image_size));
    features_[image_size] = world_.direction();
  }
  return observation{states_ ? states_->id(layout_, world_) : 0, features_};
}

observation minigrid_environment::reset(std::optional<std::uint64_t> seed) {
  if (seed) {
    rng_.reseed(*seed);
    // Fixed layouts are cycled through in order, from a place the seed chooses, so the runs of
    // different seeds do not all meet the same layout first.
    if (!config_.starts.empty()) next_layout_ = static_cast<std::size_t>(*seed % config_.starts.size());
  }
  if (config_.starts.empty()) {
    world_ = generate(*config_.world_family, rng_);
  } else {
    layout_ = next_layout_;
    next_layout_ = (next_layout_ + 1) % config_.starts.size();
    world_ = config_.starts[layout_];
  }
  if (config_.max_steps > 0) world_.set_max_steps(config_.max_steps);
  phase_ = phase::running;
  return current_observation();
}

step_result minigrid_environment::step(action_id action) {
  if (phase_ == phase::before_reset)
    throw std::logic_error("minigrid: step() was called before reset(); call reset() to start an episode.");
  if (phase_ == phase::ended)
    throw std::logic_error("minigrid: step() was called after the episode ended (terminated or truncated); "
                           "call reset() to start a new one.");
  if (action < 0 || action >= action_count)
    throw std::invalid_argument("minigrid: action " + std::to_string(action) +
                                " is not valid; valid actions are 0..6 (left, right, forward, pickup, drop, toggle, "
                                "done).");
  const step_outcome outcome = world_.step(action);
  step_result result;
  result.obs = current_observation(outcome.view_changed);
  result.reward_ext = outcome.reward;
  result.events = event_set(outcome.events & event_mask_);
  result.terminated = outcome.terminated;
  result.truncated = outcome.truncated;
  if (result.terminated || result.truncated) phase_ = phase::ended;
  return result;
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::environment;
    p.id = "imrl/minigrid-v1";
    p.version = "1.0.0";
    p.summary = "Farama MiniGrid 3.x's worlds (Empty, FourRooms, DoorKey, MultiRoom, KeyCorridor, Unlock, "
                "ObstructedMaze, crossings, LavaGap) step for step, with the 7x7 view as 148 features";
    p.params = schema;
    // State ids exactly when the layouts are fixed (layout or layout_seeds): the spec then declares
    // their count, and 0 otherwise.
    p.yields = observation_parts::state_ids | observation_parts::dense_features;
    p.make_environment = [](const nlohmann::json& params) -> std::unique_ptr<environment> {
      return std::make_unique<minigrid_environment>(config_from_json(params));
    };
    return p;
  }();
  return d;
}

} // namespace imrl::minigrid
