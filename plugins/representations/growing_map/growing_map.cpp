#include "growing_map.hpp"

#include <imrl/named_features.hpp>
#include <imrl/param_reader.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imrl::growing_map {

namespace {

constexpr const char* plugin_id = "imrl/growing-map-v1";

constexpr param_spec schema[] = {
    {.name = "features",
     .type = param_type::array,
     .default_json = "[]",
     .description = "Names of the world's features the map covers, each with finite bounds; [] maps all of them"},
    {.name = "threshold",
     .type = param_type::real,
     .default_json = "0.1",
     .min = 0.0,
     .unit = "scaled distance",
     .description = "A node is added where an observation is farther than this from every node; features are "
                    "scaled to [0, 1] by their bounds, so 0.1 is a tenth of each feature's range"},
    {.name = "max_nodes",
     .type = param_type::integer,
     .default_json = "1000",
     .min = 1,
     .max = 1'000'000,
     .unit = "nodes",
     .description = "The most nodes the map grows to: the state count the learner sizes its tables for. A full "
                    "map adds no node; an observation then maps to its nearest node"},
    {.name = "learning_rate",
     .type = param_type::real,
     .default_json = "0.0",
     .min = 0.0,
     .max = 1.0,
     .description = "The nearest node moves this fraction of the way to each observation it wins without adding "
                    "a node; 0 keeps every node where it was created, so a state's region never drifts"},
};

} // namespace

map_config config_from_json(const nlohmann::json& params) {
  const param_reader read(plugin_id, schema, params);
  map_config config{
      .features = feature_names(read, "features", params.at("features")),
      .threshold = read.real("threshold"),
      .max_nodes = read.integer("max_nodes"),
      .learning_rate = read.real("learning_rate"),
  };
  if (!(config.threshold >= 0.0) || !std::isfinite(config.threshold))
    read.reject("parameter 'threshold' is " + std::to_string(config.threshold) + "; it must be a finite number >= 0");
  if (!(config.learning_rate >= 0.0 && config.learning_rate <= 1.0))
    read.reject("parameter 'learning_rate' is " + std::to_string(config.learning_rate) + ", outside [0, 1]");
  return config;
}

topological_map::topological_map(const map_config& config, const environment_spec& env)
    : config_(config), names_(config.features), world_features_(env.features.size()),
      threshold_squared_(config.threshold * config.threshold) {
  for (const named_feature& f : named_bounded_features(env, names_, plugin_id, "map",
                                                      "the map scales features by their bounds, which must be finite "
                                                      "with low < high, so leave it out of 'features'")) {
    feature_of_.push_back(f.index);
    low_.push_back(f.low);
    inverse_range_.push_back(1.0 / (f.high - f.low));
  }
  dimensions_ = feature_of_.size();
  spec_.state_count = config.max_nodes;
  // Growth allocates only past this many nodes.
  const auto reserved = static_cast<std::size_t>(std::min<std::int64_t>(config.max_nodes, 4096));
  weights_.reserve(reserved * dimensions_);
  neighbours_.reserve(reserved);
  z_.resize(dimensions_);
  frozen_z_.resize(dimensions_);
}

void topological_map::scale(std::span<const double> features, std::vector<double>& out) const {
  if (features.size() != world_features_)
    throw std::invalid_argument(std::string(plugin_id) + ": an observation has " + std::to_string(features.size()) +
                                " features, but the world's spec declares " + std::to_string(world_features_));
  for (std::size_t j = 0; j < dimensions_; ++j)
    out[j] = (features[feature_of_[j]] - low_[j]) * inverse_range_[j];
}

topological_map::nearest_two topological_map::nearest(const std::vector<double>& z) const noexcept {
  nearest_two best;
  double second_distance = 0.0;
  const std::size_t nodes = neighbours_.size();
  const double* w = weights_.data();
  for (std::size_t k = 0; k < nodes; ++k, w += dimensions_) {
    double distance = 0.0;
    for (std::size_t j = 0; j < dimensions_; ++j) {
      const double diff = z[j] - w[j];
      distance += diff * diff;
    }
    // Strict comparisons: of equally near nodes the lower id wins.
    const auto id = static_cast<std::int64_t>(k);
    if (best.first < 0 || distance < best.first_distance) {
      best.second = best.first;
      second_distance = best.first_distance;
      best.first = id;
      best.first_distance = distance;
    } else if (best.second < 0 || distance < second_distance) {
      best.second = id;
      second_distance = distance;
    }
  }
  return best;
}

bool topological_map::linked(std::size_t a, std::size_t b) const noexcept {
  const auto& list = neighbours_[a];
  return std::find(list.begin(), list.end(), static_cast<std::int32_t>(b)) != list.end();
}

void topological_map::link(std::size_t a, std::size_t b) {
  if (linked(a, b)) return;
  neighbours_[a].push_back(static_cast<std::int32_t>(b));
  neighbours_[b].push_back(static_cast<std::int32_t>(a));
}

void topological_map::unlink(std::size_t a, std::size_t b) noexcept {
  for (auto [from, to] : {std::pair{a, b}, std::pair{b, a}}) {
    auto& list = neighbours_[from];
    list.erase(std::remove(list.begin(), list.end(), static_cast<std::int32_t>(to)), list.end());
  }
}

std::size_t topological_map::edge_count() const noexcept {
  std::size_t ends = 0;
  for (const auto& list : neighbours_)
    ends += list.size();
  return ends / 2;
}

observation topological_map::encode(const observation& world_obs) {
  scale(world_obs.features, z_);
  const nearest_two near = nearest(z_);
  const bool room = static_cast<std::int64_t>(neighbours_.size()) < config_.max_nodes;
  if (room && (near.first < 0 || near.first_distance > threshold_squared_)) {
    const std::size_t added = neighbours_.size();
    weights_.insert(weights_.end(), z_.begin(), z_.end());
    neighbours_.emplace_back();
    if (near.first >= 0) link(added, static_cast<std::size_t>(near.first));
    return observation{static_cast<state_id>(added), {}};
  }
  const auto n = static_cast<std::size_t>(near.first);
  double* const wn = weights_.data() + n * dimensions_;
  for (std::size_t j = 0; j < dimensions_; ++j)
    wn[j] += config_.learning_rate * (z_[j] - wn[j]);
  if (near.second >= 0) {
    const auto s = static_cast<std::size_t>(near.second);
    link(n, s);
    const double* const ws = weights_.data() + s * dimensions_;
    // A neighbour m whose Thales sphere with n holds s is better reached through s.
    for (std::size_t k = 0; k < neighbours_[n].size();) {
      const auto m = static_cast<std::size_t>(neighbours_[n][k]);
      const double* const wm = weights_.data() + m * dimensions_;
      double dot = 0.0;
      for (std::size_t j = 0; j < dimensions_; ++j)
        dot += (wn[j] - ws[j]) * (wm[j] - ws[j]);
      if (m != s && dot < 0.0)
        unlink(n, m); // the list shrank at k: look at k again
      else
        ++k;
    }
  }
  return observation{static_cast<state_id>(n), {}};
}

observation topological_map::encode_frozen(const observation& world_obs) const {
  scale(world_obs.features, frozen_z_);
  const nearest_two near = nearest(frozen_z_);
  return observation{near.first < 0 ? 0 : static_cast<state_id>(near.first), {}};
}

void topological_map::reset() {
  weights_.clear();
  neighbours_.clear();
}

nlohmann::json topological_map::report() const {
  return {{"nodes", node_count()}, {"edges", edge_count()}, {"features", names_}};
}

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::representation;
    p.id = plugin_id;
    p.version = "1.0.0";
    p.summary = "A learned topological map (instantaneous topological map): the nearest node is the state id";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.yields = observation_parts::state_ids;
    p.make_representation = [](const nlohmann::json& params,
                               const representation_context& ctx) -> std::unique_ptr<representation> {
      return std::make_unique<topological_map>(config_from_json(params), ctx.env);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::growing_map
