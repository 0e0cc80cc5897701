#pragma once
#include <imrl/plugin.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace imrl::tile_coding {

/// The parameters of one tile coder (see README.md for ranges).
struct tile_config {
  std::vector<std::string> features; ///< the world's features to tile; empty: all of them
  std::int32_t tilings;              ///< n
  std::int32_t tiles;                ///< tiles across each feature's range
  std::int64_t size;                 ///< tiles in all, a multiple of n: size / n per tiling
};

/// Reads parameters, checked again against the schema.
[[nodiscard]] tile_config config_from_json(const nlohmann::json& params);

/// Sutton's tile coding with asymmetric offsets (Miller & Glanz 1996; Sutton & Barto 2018,
/// section 9.5.4). Feature j of the chosen ones is scaled to tile widths,
///   s_j = (x_j - low_j) * tiles / (high_j - low_j), clamped to [0, tiles],
/// and tiling i (0 <= i < n) puts it in the tile with coordinates
///   c_ij = floor(s_j + ((i * (2j + 1)) mod n) / n),  in [0, tiles],
/// so the tilings are displaced by 1, 3, 5, ... / n tile widths. Each tiling owns the indices
/// [i * m, (i + 1) * m), m = size / n: a tiling's (tiles + 1)^d coordinates are numbered directly
/// when they fit m, and hashed into m otherwise (an integer hash, the same on every platform).
/// So an observation has exactly n active tiles, one per tiling, in increasing order.
/// It learns nothing: encode and encode_frozen are the same function.
class tile_coder final : public representation {
public:
  /// Throws std::invalid_argument when a feature is unknown, repeated or unbounded, or the size is
  /// not a multiple of the tilings.
  tile_coder(const tile_config& config, const environment_spec& env);

  [[nodiscard]] const encoding_spec& spec() const noexcept override { return spec_; }
  observation encode(const observation& world_obs) override;
  [[nodiscard]] observation encode_frozen(const observation& world_obs) const override;
  void reset() override {}
  /// {"features": the tiled feature names, "hashed": whether tilings are hashed}
  [[nodiscard]] nlohmann::json report() const override;

  /// Whether a tiling's coordinates are hashed (they do not fit size / tilings).
  [[nodiscard]] bool hashed() const noexcept { return hashed_; }

  /// The active tiles of `features` (the world's feature values) into `out` (resized to n). Uses
  /// the object's scratch space: one call at a time.
  void tiles_of(std::span<const double> features, std::vector<feature_index>& out) const;

private:
  struct dimension {
    std::size_t feature; ///< index into the world's features
    double low;
    double scale; ///< tiles * n / (high - low)
  };

  encoding_spec spec_;
  std::vector<std::string> names_;
  std::vector<dimension> dimensions_;
  std::vector<std::uint32_t> offsets_; ///< tiling i, dimension j at i * d + j: (i (2j + 1)) mod n
  std::size_t world_features_;
  std::uint32_t tilings_;
  std::uint32_t tiles_;
  std::uint64_t magic_;              ///< divides by n: see divide_magic
  std::vector<std::uint64_t> salts_; ///< per tiling: mix(i)
  std::uint64_t per_tiling_;
  bool hashed_;
  std::vector<feature_index> active_;
  mutable std::vector<feature_index> frozen_active_;
  mutable std::vector<std::uint64_t> scratch_; ///< per dimension: quotient and remainder by n
};

const plugin_descriptor& descriptor();

} // namespace imrl::tile_coding
