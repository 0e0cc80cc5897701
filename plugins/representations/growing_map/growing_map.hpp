#pragma once
#include <imrl/plugin.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace imrl::growing_map {

/// The parameters of one map (see README.md for ranges).
struct map_config {
  std::vector<std::string> features; ///< the world's features the map covers; empty: all of them
  double threshold;                  ///< a node is added where the nearest is farther than this
  std::int64_t max_nodes;            ///< the bound on nodes: the spec's state_count
  double learning_rate;              ///< the winner moves this fraction of the way to the observation
};

/// Reads parameters, checked again against the schema.
[[nodiscard]] map_config config_from_json(const nlohmann::json& params);

/// A learned topological map after the instantaneous topological map (Jockusch & Ritter 1999),
/// the layer of Konidaris & Hayes (2005). Each chosen feature is scaled to [0, 1] by its bounds,
/// z_j = (x_j - low_j) / (high_j - low_j), and distances are Euclidean in z. For each observation:
///   n, s = the nearest and second nearest nodes (ties: the lower id);
///   if there is no node, or |z - w_n| > threshold and fewer than max_nodes nodes:
///     add node k at z, link k and n; the state id is k;
///   otherwise: w_n += learning_rate * (z - w_n); link n and s; drop each link n-m whose Thales
///     sphere holds w_s ((w_n - w_s) . (w_m - w_s) < 0); the state id is n.
/// Nodes are numbered in order of creation and never removed, so a state id never moves.
/// encode_frozen gives the nearest node and changes nothing.
class topological_map final : public representation {
public:
  /// Throws std::invalid_argument when a feature is unknown, repeated or unbounded.
  topological_map(const map_config& config, const environment_spec& env);

  [[nodiscard]] const encoding_spec& spec() const noexcept override { return spec_; }
  observation encode(const observation& world_obs) override;
  [[nodiscard]] observation encode_frozen(const observation& world_obs) const override;
  void reset() override;
  /// {"nodes": count, "edges": count, "features": the mapped feature names}
  [[nodiscard]] nlohmann::json report() const override;

  [[nodiscard]] std::size_t node_count() const noexcept { return neighbours_.size(); }
  [[nodiscard]] std::size_t edge_count() const noexcept;
  /// Node k's reference vector, in scaled units.
  [[nodiscard]] std::span<const double> node(std::size_t k) const noexcept {
    return {weights_.data() + k * dimensions_, dimensions_};
  }
  /// Node k's neighbours, in no particular order.
  [[nodiscard]] const std::vector<std::int32_t>& neighbours(std::size_t k) const noexcept { return neighbours_[k]; }
  [[nodiscard]] bool linked(std::size_t a, std::size_t b) const noexcept;

private:
  struct nearest_two {
    std::int64_t first = -1;
    double first_distance = 0.0; ///< squared
    std::int64_t second = -1;
  };

  /// Writes the scaled observation into `out`.
  void scale(std::span<const double> features, std::vector<double>& out) const;
  [[nodiscard]] nearest_two nearest(const std::vector<double>& z) const noexcept;
  void link(std::size_t a, std::size_t b);
  void unlink(std::size_t a, std::size_t b) noexcept;

  map_config config_;
  encoding_spec spec_;
  std::vector<std::string> names_;
  std::vector<std::size_t> feature_of_; ///< per dimension: its index in the world's features
  std::vector<double> low_;             ///< per dimension
  std::vector<double> inverse_range_;   ///< per dimension: 1 / (high - low)
  std::size_t dimensions_;
  std::size_t world_features_;
  double threshold_squared_;
  std::vector<double> weights_; ///< node k's reference vector at [k * d, (k + 1) * d)
  std::vector<std::vector<std::int32_t>> neighbours_;
  std::vector<double> z_; ///< scratch: the scaled observation
  mutable std::vector<double> frozen_z_;
};

const plugin_descriptor& descriptor();

} // namespace imrl::growing_map
