#include "grid.hpp"

#include <imrl/param_reader.hpp>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

namespace imrl::grid {

namespace {

const std::array<param_spec, 2> schema{{
    {"features", param_type::array, "[]", -unbounded, unbounded, "", "",
     "The world features to discretise, in order, each {\"name\": ..., \"bins\": n, \"low\": a, \"high\": b} "
     "(bins, low and high optional: bins defaults to the parameter bins, low and high to the feature's bounds); "
     "[] discretises every feature of the world"},
    {"bins", param_type::integer, "2", 1, 1048576, "", "bins", "Bins of each feature whose entry does not say"},
}};

std::string list_names(const environment_spec& world) {
  std::string names;
  for (const feature_spec& f : world.features)
    names += (names.empty() ? "" : ", ") + f.name;
  return names.empty() ? "none" : names;
}

} // namespace

std::vector<axis> axes_from_json(const nlohmann::json& params, const environment_spec& world) {
  const param_reader read("grid", schema, params);
  const std::int64_t default_bins = read.integer("bins");
  const auto found = params.find("features");
  if (found == params.end()) read.reject("parameter 'features' is missing");
  const nlohmann::json& entries = *found;
  if (!entries.is_array()) read.reject("parameter 'features' must be an array, not " + entries.dump());

  struct wanted {
    std::size_t feature;
    std::int64_t bins;
    double low;
    double high;
  };
  std::vector<wanted> chosen;
  if (entries.empty()) {
    if (world.features.empty()) read.reject("the world has no dense features to discretise");
    for (std::size_t i = 0; i < world.features.size(); ++i)
      chosen.push_back({i, default_bins, world.features[i].low, world.features[i].high});
  }
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const nlohmann::json& e = entries[k];
    const std::string where = "parameter 'features' entry " + std::to_string(k);
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string())
      read.reject(where + " must be an object with a string \"name\", not " + e.dump());
    const auto& name = e["name"].get_ref<const std::string&>();
    const std::string named = where + " (\"" + name + "\")";
    for (const auto& [key, value] : e.items())
      if (key != "name" && key != "bins" && key != "low" && key != "high")
        read.reject(named + " has the key \"" + key + "\"; the keys are name, bins, low and high");
    std::size_t feature = world.features.size();
    for (std::size_t i = 0; i < world.features.size(); ++i)
      if (world.features[i].name == name) feature = i;
    if (feature == world.features.size())
      read.reject(named + " names no feature of the world; its features are " + list_names(world));
    for (const wanted& w : chosen)
      if (w.feature == feature) read.reject(named + " repeats a feature already discretised");
    std::int64_t bins = default_bins;
    if (e.contains("bins")) {
      if (!e["bins"].is_number_integer() || e["bins"].get<std::int64_t>() < 1)
        read.reject(named + ": \"bins\" must be an integer of at least 1, not " + e["bins"].dump());
      bins = e["bins"].get<std::int64_t>();
    }
    double bound[2] = {world.features[feature].low, world.features[feature].high};
    const std::array<const char*, 2> keys{"low", "high"};
    for (std::size_t b = 0; b < 2; ++b) {
      if (!e.contains(keys[b])) continue;
      if (!e[keys[b]].is_number())
        read.reject(named + ": \"" + keys[b] + "\" must be a number, not " + e[keys[b]].dump());
      bound[b] = e[keys[b]].get<double>();
    }
    if (!(bound[0] < bound[1]))
      read.reject(named + ": the interval [" + std::to_string(bound[0]) + ", " + std::to_string(bound[1]) +
                  "] is empty; low must be below high");
    chosen.push_back({feature, bins, bound[0], bound[1]});
  }

  std::vector<axis> axes(chosen.size());
  state_id stride = 1;
  for (std::size_t k = chosen.size(); k-- > 0;) {
    const wanted& w = chosen[k];
    axes[k] = {w.feature, w.low, static_cast<double>(w.bins) / (w.high - w.low), w.bins, stride};
    if (stride > max_states / w.bins)
      read.reject("the grid has more than 2^40 states (the product of the bins); use fewer features or bins");
    stride *= w.bins;
  }
  return axes;
}

grid::grid(std::vector<axis> axes) : axes_(std::move(axes)) {
  spec_.state_count = axes_.empty() ? 1 : axes_.front().stride * axes_.front().bins;
}

state_id grid::state_of(std::span<const double> features) const noexcept {
  state_id state = 0;
  for (const axis& a : axes_) {
    // Values below low fall in the first bin, high and above in the last, NaN in the first; the
    // comparisons come before the conversion, so it never overflows.
    const double t = (features[a.feature] - a.low) * a.bins_per_unit;
    const std::int64_t bin = t >= static_cast<double>(a.bins) ? a.bins - 1 : t > 0 ? static_cast<std::int64_t>(t) : 0;
    state += bin * a.stride;
  }
  return state;
}

observation grid::encode_frozen(const observation& world_obs) const {
  return observation{state_of(world_obs.features), {}, {}};
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::representation;
    p.id = "imrl/grid-v1";
    p.version = "1.0.0";
    p.summary = "Uniform discretisation of chosen dense features into one state id";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.yields = observation_parts::state_ids;
    p.make_representation = [](const nlohmann::json& params,
                               const representation_context& ctx) -> std::unique_ptr<representation> {
      return std::make_unique<grid>(axes_from_json(params, ctx.env));
    };
    return p;
  }();
  return d;
}

} // namespace imrl::grid
