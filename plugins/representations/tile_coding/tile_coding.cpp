#include "tile_coding.hpp"

#include <imrl/named_features.hpp>
#include <imrl/param_reader.hpp>
#include <imrl/random.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imrl::tile_coding {

namespace {

constexpr const char* plugin_id = "imrl/tile-coding-v1";

constexpr param_spec schema[] = {
    {.name = "features",
     .type = param_type::array,
     .default_json = "[]",
     .description = "Names of the world's features to tile, each with finite bounds; [] tiles all of them"},
    {.name = "tilings",
     .type = param_type::integer,
     .default_json = "8",
     .min = 1,
     .max = 256,
     .description = "Number of tilings n, each displaced by 1, 3, 5, ... / n tile widths along the tiled features; "
                    "a power of 2 of at least 4 times their count spreads the displacements best"},
    {.name = "tiles",
     .type = param_type::integer,
     .default_json = "8",
     .min = 1,
     .max = 4096,
     .unit = "tiles per feature",
     .description = "Tiles across each tiled feature's range [low, high]; a tiling has one more, for its offset"},
    {.name = "size",
     .type = param_type::integer,
     .default_json = "4096",
     .min = 1,
     .max = std::numeric_limits<std::int32_t>::max(),
     .unit = "tiles",
     .description = "Tiles in all: the sparse features the learner sees; a multiple of tilings. Each tiling gets "
                    "size / tilings indices, numbered directly when its tiles fit, hashed into them otherwise"},
};

/// q / n exactly, by a product and a shift, for every q < 2^21 and n <= 256 (q * magic < 2^63, and
/// the rounding error of magic = ceil(2^42 / n) stays below 1 / n for q < 2^34).
constexpr int divide_shift = 42;
constexpr std::uint64_t divide_magic(std::uint64_t n) noexcept {
  return ((std::uint64_t{1} << divide_shift) + n - 1) / n;
}

} // namespace

tile_config config_from_json(const nlohmann::json& params) {
  const param_reader read(plugin_id, schema, params);
  tile_config config{
      .features = feature_names(read, "features", params.at("features")),
      .tilings = read.small_integer("tilings"),
      .tiles = read.small_integer("tiles"),
      .size = read.integer("size"),
  };
  if (config.size % config.tilings != 0)
    read.reject("parameter 'size' is " + std::to_string(config.size) + ", not a multiple of tilings (" +
                std::to_string(config.tilings) + "); each tiling gets size / tilings tiles");
  return config;
}

tile_coder::tile_coder(const tile_config& config, const environment_spec& env)
    : names_(config.features), world_features_(env.features.size()),
      tilings_(static_cast<std::uint32_t>(config.tilings)), tiles_(static_cast<std::uint32_t>(config.tiles)),
      magic_(divide_magic(tilings_)), per_tiling_(static_cast<std::uint64_t>(config.size / config.tilings)) {
  for (const named_feature& f :
       named_bounded_features(env, names_, plugin_id, "tile",
                              "tile coding needs finite bounds with low < high, so leave it out of 'features'"))
    dimensions_.push_back(dimension{f.index, f.low, static_cast<double>(tiles_) * tilings_ / (f.high - f.low)});
  const std::size_t d = dimensions_.size();
  for (std::uint32_t i = 0; i < tilings_; ++i)
    for (std::size_t j = 0; j < d; ++j)
      offsets_.push_back(static_cast<std::uint32_t>((std::uint64_t{i} * (2 * j + 1)) % tilings_));
  // A tiling has (tiles + 1)^d tiles; numbered directly when they fit its share of the indices.
  const double per_grid = std::pow(static_cast<double>(tiles_) + 1.0, static_cast<double>(d));
  hashed_ = per_grid > static_cast<double>(per_tiling_);
  spec_.sparse_features = static_cast<feature_index>(config.size);
  for (std::uint32_t i = 0; i < tilings_; ++i)
    salts_.push_back(mix_seed(i));
  scratch_.resize(2 * d);
  active_.resize(tilings_);
  frozen_active_.resize(tilings_);
}

void tile_coder::tiles_of(std::span<const double> features, std::vector<feature_index>& out) const {
  if (features.size() != world_features_)
    throw std::invalid_argument(std::string(plugin_id) + ": an observation has " + std::to_string(features.size()) +
                                " features, but the world's spec declares " + std::to_string(world_features_));
  const std::size_t d = dimensions_.size();
  std::uint64_t* const quotient = scratch_.data();
  std::uint64_t* const remainder = quotient + d;
  const double top = static_cast<double>(tiles_) * tilings_;
  for (std::size_t j = 0; j < d; ++j) {
    // In 1/n tile widths; one subtraction and one product, so no fused multiply-add can change it.
    double s = (features[dimensions_[j].feature] - dimensions_[j].low) * dimensions_[j].scale;
    s = s > 0.0 ? std::min(s, top) : 0.0; // also maps NaN to 0
    const auto q = static_cast<std::uint64_t>(s);
    quotient[j] = (q * magic_) >> divide_shift;
    remainder[j] = q - quotient[j] * tilings_;
  }
  out.resize(tilings_);
  const std::uint64_t side = std::uint64_t{tiles_} + 1;
  for (std::uint32_t i = 0; i < tilings_; ++i) {
    const std::uint32_t* offset = offsets_.data() + std::size_t{i} * d;
    std::uint64_t index = 0;
    for (std::size_t j = d; j-- > 0;)
      index = index * side + quotient[j] + (remainder[j] + offset[j] >= tilings_ ? 1 : 0);
    // Hashed: the tile's number (wrapping past 2^64, unsigned, so the same everywhere) mixed with
    // the tiling's salt, reduced to [0, m) by a product instead of a division.
    if (hashed_)
      index = static_cast<std::uint64_t>((static_cast<uint128>(mix_seed(index ^ salts_[i])) * per_tiling_) >> 64);
    out[i] = static_cast<feature_index>(std::uint64_t{i} * per_tiling_ + index);
  }
}

observation tile_coder::encode(const observation& world_obs) {
  tiles_of(world_obs.features, active_);
  return observation{0, {}, active_};
}

observation tile_coder::encode_frozen(const observation& world_obs) const {
  tiles_of(world_obs.features, frozen_active_);
  return observation{0, {}, frozen_active_};
}

nlohmann::json tile_coder::report() const { return {{"features", names_}, {"hashed", hashed_}}; }

const plugin_descriptor& descriptor() {
  static const plugin_descriptor d = [] {
    plugin_descriptor p;
    p.kind = plugin_kind::representation;
    p.id = plugin_id;
    p.version = "1.0.0";
    p.summary = "Sutton's tile coding: tilings with asymmetric offsets over chosen features, hashed into a fixed size";
    p.params = schema;
    p.reads = observation_parts::dense_features;
    p.yields = observation_parts::sparse_features;
    p.make_representation = [](const nlohmann::json& params,
                               const representation_context& ctx) -> std::unique_ptr<representation> {
      return std::make_unique<tile_coder>(config_from_json(params), ctx.env);
    };
    return p;
  }();
  return d;
}

} // namespace imrl::tile_coding
