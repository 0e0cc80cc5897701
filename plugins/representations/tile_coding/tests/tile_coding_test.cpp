#include "tile_coding.hpp"

#include <imrl/random.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

namespace {

using imrl::feature_index;

nlohmann::json params_with(const nlohmann::json& patch = nlohmann::json::object()) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : imrl::tile_coding::descriptor().params)
    params[p.name] = nlohmann::json::parse(p.default_json);
  params.merge_patch(patch);
  return params;
}

/// a in [0, 1], b in [0, 2], c in [-1, 1].
imrl::environment_spec world() {
  imrl::environment_spec spec;
  spec.action_count = 2;
  spec.features = {{"a", 0.0, 1.0}, {"b", 0.0, 2.0}, {"c", -1.0, 1.0}};
  return spec;
}

std::unique_ptr<imrl::representation> make(const nlohmann::json& patch, const imrl::environment_spec& spec = world()) {
  return imrl::tile_coding::descriptor().make_representation(params_with(patch), imrl::representation_context{spec, 1});
}

std::vector<feature_index> active(imrl::representation& r, const std::vector<double>& x) {
  const auto obs = r.encode(imrl::observation{0, x});
  return {obs.active.begin(), obs.active.end()};
}

// Features a and b, 4 tilings of 4 tiles: a tiling has 5 x 5 = 25 tiles, size 128 gives each 32
// indices, so tiles are numbered directly: c_a + 5 c_b. Offsets (i (2j + 1)) mod 4 are
// (0, 0), (1, 3), (2, 2), (3, 1) quarters of a tile width.
const nlohmann::json two_d = {{"features", {"a", "b"}}, {"tilings", 4}, {"tiles", 4}, {"size", 128}};

TEST(TileCoding, DescriptorIsARepresentationFromDenseToSparseFeatures) {
  const auto& d = imrl::tile_coding::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::representation);
  EXPECT_STREQ(d.id, "imrl/tile-coding-v1");
  EXPECT_EQ(d.reads, imrl::observation_parts::dense_features);
  EXPECT_EQ(d.yields, imrl::observation_parts::sparse_features);
}

TEST(TileCoding, SpecDeclaresSizeSparseFeaturesAndNothingElse) {
  const auto r = make(two_d);
  EXPECT_EQ(r->spec().sparse_features, 128U);
  EXPECT_EQ(r->spec().state_count, 0);
  EXPECT_TRUE(r->spec().features.empty());
}

TEST(TileCoding, ActiveTilesMatchHandComputedOffsets) {
  const auto r = make(two_d);
  // a = 0.45 is s_a = 1.8 tile widths, b = 0.9 is s_b = 1.8. Tiling 0: (1, 1) -> 6; tiling 1:
  // floor(1.8 + 1/4) = 2, floor(1.8 + 3/4) = 2 -> 12; tiling 2: (2, 2); tiling 3: (2, 2).
  EXPECT_EQ(active(*r, {0.45, 0.9, 0.0}), (std::vector<feature_index>{6, 32 + 12, 64 + 12, 96 + 12}));
  // s = (1.2, 1.2): tiling 0 (1, 1); 1: floor(1.45) = 1, floor(1.95) = 1; 2: (1, 1); 3: floor(1.95)
  // = 1, floor(1.45) = 1: every tiling in (1, 1).
  EXPECT_EQ(active(*r, {0.3, 0.6, 0.0}), (std::vector<feature_index>{6, 38, 70, 102}));
  // s = (1.6, 1.2): tiling 1: floor(1.85) = 1, floor(1.95) = 1 -> 6; tiling 2: floor(2.1) = 2,
  // floor(1.7) = 1 -> 7; tiling 3: floor(2.35) = 2, floor(1.45) = 1 -> 7.
  EXPECT_EQ(active(*r, {0.4, 0.6, 0.0}), (std::vector<feature_index>{6, 38, 64 + 7, 96 + 7}));
}

TEST(TileCoding, ValuesOutsideTheBoundsAreClampedToThem) {
  const auto r = make(two_d);
  // s = (4, 0): every tiling has c_a = 4 and c_b = floor(0 + offset) = 0.
  EXPECT_EQ(active(*r, {5.0, -3.0, 0.0}), (std::vector<feature_index>{4, 36, 68, 100}));
  EXPECT_EQ(active(*r, {1.0, 0.0, 0.0}), active(*r, {5.0, -3.0, 0.0}));
  EXPECT_EQ(active(*r, {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}), active(*r, {0.0, 0.0, 0.0}));
}

TEST(TileCoding, NearbyPointsShareMoreTilesThanDistantOnes) {
  const auto r = make({{"features", {"a"}}, {"tilings", 8}, {"tiles", 4}, {"size", 64}});
  const auto shared = [&](double x, double y) {
    const auto p = active(*r, {x, 0.0, 0.0});
    const auto q = active(*r, {y, 0.0, 0.0});
    int n = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      n += p[i] == q[i] ? 1 : 0;
    return n;
  };
  // One tile is 0.25 wide and the 8 tilings are 1/32 apart: points d apart share 8 - 32 d tilings.
  EXPECT_EQ(shared(0.5, 0.5), 8);
  EXPECT_EQ(shared(0.5, 0.5 + 1.0 / 32), 7);
  EXPECT_EQ(shared(0.5, 0.5 + 4.0 / 32), 4);
  EXPECT_EQ(shared(0.5, 0.75), 0);
}

TEST(TileCoding, HashedTilingsStayInTheirShareAndMatchTheDocumentedHash) {
  // 3 features of 8 tiles: 9^3 = 729 tiles per tiling, more than 512 / 8 = 64: hashed.
  const auto r = make({{"tilings", 8}, {"tiles", 8}, {"size", 512}});
  auto* coder = dynamic_cast<imrl::tile_coding::tile_coder*>(r.get());
  ASSERT_NE(coder, nullptr);
  EXPECT_TRUE(coder->hashed());
  const auto tiles = active(*r, {0.0, 0.0, -1.0});
  ASSERT_EQ(tiles.size(), 8U);
  for (std::uint64_t i = 0; i < 8; ++i) {
    EXPECT_GE(tiles[i], i * 64);
    EXPECT_LT(tiles[i], (i + 1) * 64);
    // At the lower bounds every coordinate is 0, so the tile's number is 0: mix(0 xor mix(i)),
    // reduced to [0, 64) by its top 6 bits.
    EXPECT_EQ(tiles[i], i * 64 + (imrl::mix_seed(imrl::mix_seed(i)) >> 58));
  }
  // s = (1, 1, 0.5) tile widths, tiling 0 unshifted: tile number 1 + 9 * (1 + 9 * 0) = 10.
  const auto other = active(*r, {0.125, 0.25, -1.0 + 0.125});
  EXPECT_EQ(other[0], imrl::mix_seed(10 ^ imrl::mix_seed(0)) >> 58);
  EXPECT_FALSE(dynamic_cast<imrl::tile_coding::tile_coder*>(make(two_d).get())->hashed());
}

TEST(TileCoding, FrozenEncodingEqualsTrainingEncoding) {
  const auto r = make(nlohmann::json::object());
  const std::vector<double> x{0.2, 1.7, -0.4};
  const auto frozen = r->encode_frozen(imrl::observation{0, x});
  const std::vector<feature_index> expected(frozen.active.begin(), frozen.active.end());
  EXPECT_EQ(active(*r, x), expected);
  EXPECT_EQ(expected.size(), 8U);
  EXPECT_TRUE(std::is_sorted(expected.begin(), expected.end()));
}

TEST(TileCoding, RefusesBadFeatureListsAndSizes) {
  EXPECT_THROW(make({{"features", {"a", "z"}}}), std::invalid_argument);
  EXPECT_THROW(make({{"features", {"a", "a"}}}), std::invalid_argument);
  EXPECT_THROW(make({{"features", "a"}}), std::invalid_argument);
  EXPECT_THROW(make({{"features", {1}}}), std::invalid_argument);
  EXPECT_THROW(make({{"tilings", 8}, {"size", 100}}), std::invalid_argument);
  auto unbounded = world();
  unbounded.features[1].high = std::numeric_limits<double>::infinity();
  EXPECT_THROW(make({{"features", {"b"}}}, unbounded), std::invalid_argument);
  EXPECT_NO_THROW(make({{"features", {"a"}}}, unbounded));
  EXPECT_THROW(make(nlohmann::json::object(), imrl::environment_spec{}), std::invalid_argument);
  const auto r = make(nlohmann::json::object());
  EXPECT_THROW((void)active(*r, {0.1, 0.2}), std::invalid_argument);
}

} // namespace
