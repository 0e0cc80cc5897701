#include "growing_map.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

namespace {

using imrl::growing_map::topological_map;

nlohmann::json params_with(const nlohmann::json& patch) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : imrl::growing_map::descriptor().params)
    params[p.name] = nlohmann::json::parse(p.default_json);
  params.merge_patch(patch);
  return params;
}

/// a in [0, 1], b in [0, 2] (scaled: b / 2), c in [-1, 1].
imrl::environment_spec world() {
  imrl::environment_spec spec;
  spec.action_count = 2;
  spec.features = {{"a", 0.0, 1.0}, {"b", 0.0, 2.0}, {"c", -1.0, 1.0}};
  return spec;
}

std::unique_ptr<topological_map> make(const nlohmann::json& patch, const imrl::environment_spec& spec = world()) {
  auto made =
      imrl::growing_map::descriptor().make_representation(params_with(patch), imrl::representation_context{spec, 1});
  auto* concrete = dynamic_cast<topological_map*>(made.get());
  if (concrete == nullptr) throw std::logic_error("the factory did not make a topological_map");
  made.release();
  return std::unique_ptr<topological_map>(concrete);
}

/// The state id of the point with scaled coordinates (za, zb).
imrl::state_id at(topological_map& map, double za, double zb) {
  const std::vector<double> x{za, 2.0 * zb, 0.0};
  return map.encode(imrl::observation{0, x}).state;
}
imrl::state_id frozen_at(const topological_map& map, double za, double zb) {
  const std::vector<double> x{za, 2.0 * zb, 0.0};
  return map.encode_frozen(imrl::observation{0, x}).state;
}

const nlohmann::json two_d = {{"features", {"a", "b"}}, {"threshold", 0.25}, {"max_nodes", 10}};

TEST(GrowingMap, DescriptorIsARepresentationFromDenseFeaturesToStateIds) {
  const auto& d = imrl::growing_map::descriptor();
  EXPECT_EQ(d.kind, imrl::plugin_kind::representation);
  EXPECT_STREQ(d.id, "imrl/growing-map-v1");
  EXPECT_EQ(d.reads, imrl::observation_parts::dense_features);
  EXPECT_EQ(d.yields, imrl::observation_parts::state_ids);
  EXPECT_EQ(make(two_d)->spec().state_count, 10);
  EXPECT_EQ(make(two_d)->spec().sparse_features, 0U);
}

TEST(GrowingMap, NodesAreAddedWhereEveryNodeIsFartherThanTheThreshold) {
  const auto map = make(two_d);
  EXPECT_EQ(at(*map, 0.0, 0.0), 0); // the first observation makes node 0
  EXPECT_EQ(at(*map, 0.1, 0.1), 0); // 0.141 from node 0
  EXPECT_EQ(at(*map, 0.5, 0.0), 1); // 0.5 away: node 1, linked to node 0
  EXPECT_EQ(at(*map, 0.5, 0.5), 2); // 0.5 from node 1, 0.707 from node 0: node 2, linked to 1
  EXPECT_EQ(at(*map, 0.3, 0.0), 1); // 0.2 from node 1, 0.3 from node 0
  EXPECT_EQ(map->node_count(), 3U);
  EXPECT_TRUE(map->linked(0, 1));
  EXPECT_TRUE(map->linked(1, 2));
  EXPECT_FALSE(map->linked(0, 2));
  EXPECT_EQ(map->edge_count(), 2U);
  EXPECT_EQ(map->report(), (nlohmann::json{{"nodes", 3}, {"edges", 2}, {"features", {"a", "b"}}}));
  EXPECT_DOUBLE_EQ(map->node(2)[1], 0.5); // in scaled units: b = 1 of [0, 2]
}

TEST(GrowingMap, SecondNearestIsLinkedAndThalesSpheresPruneLinks) {
  const auto map = make({{"features", {"a", "b"}}, {"threshold", 0.3}, {"max_nodes", 10}});
  ASSERT_EQ(at(*map, 0.0, 0.0), 0);  // A
  ASSERT_EQ(at(*map, 0.6, 0.0), 1);  // B, linked to A
  ASSERT_EQ(at(*map, 0.3, 0.6), 2);  // C, as far from A as from B: linked to A, the lower id
  ASSERT_EQ(at(*map, 0.3, 0.05), 3); // D, 0.304 from A and from B: linked to A
  EXPECT_TRUE(map->linked(0, 1));
  EXPECT_TRUE(map->linked(0, 2));
  EXPECT_TRUE(map->linked(0, 3));
  // Near A, D second: D lies in the Thales spheres of A-B ((A - D).(B - D) = -0.0875) and of A-C
  // (-0.0275), so both links go; A-D stays.
  EXPECT_EQ(at(*map, 0.05, 0.0), 0);
  EXPECT_FALSE(map->linked(0, 1));
  EXPECT_FALSE(map->linked(0, 2));
  EXPECT_TRUE(map->linked(0, 3));
  EXPECT_EQ(map->edge_count(), 1U);
  // Near B, D second: B and D get linked; B has no other link to prune.
  EXPECT_EQ(at(*map, 0.6, 0.1), 1);
  EXPECT_TRUE(map->linked(1, 3));
  EXPECT_EQ(map->node_count(), 4U);
}

TEST(GrowingMap, TheWinnerMovesByTheLearningRate) {
  auto patch = two_d;
  patch["learning_rate"] = 0.5;
  const auto map = make(patch);
  at(*map, 0.0, 0.0);
  EXPECT_EQ(at(*map, 0.2, 0.1), 0);
  EXPECT_DOUBLE_EQ(map->node(0)[0], 0.1);
  EXPECT_DOUBLE_EQ(map->node(0)[1], 0.05);
}

TEST(GrowingMap, AFullMapAddsNoNodeAndMapsToTheNearest) {
  auto patch = two_d;
  patch["max_nodes"] = 2;
  const auto map = make(patch);
  at(*map, 0.0, 0.0);
  at(*map, 1.0, 0.0);
  EXPECT_EQ(at(*map, 0.0, 1.0), 0);
  EXPECT_EQ(at(*map, 0.9, 1.0), 1);
  EXPECT_EQ(map->node_count(), 2U);
}

TEST(GrowingMap, FrozenEncodingGivesTheNearestAndChangesNothing) {
  auto patch = two_d;
  patch["learning_rate"] = 0.5;
  const auto map = make(patch);
  EXPECT_EQ(frozen_at(*map, 0.5, 0.5), 0); // no node yet
  EXPECT_EQ(map->node_count(), 0U);
  at(*map, 0.0, 0.0);
  at(*map, 1.0, 1.0);
  EXPECT_EQ(frozen_at(*map, 0.9, 0.9), 1);
  EXPECT_EQ(frozen_at(*map, 0.5, 0.4), 0);
  EXPECT_EQ(frozen_at(*map, 0.5, 0.5), 0); // equally near: the lower id
  EXPECT_EQ(map->node_count(), 2U);
  EXPECT_EQ(map->node(0)[0], 0.0);
  EXPECT_EQ(map->edge_count(), 1U);
}

TEST(GrowingMap, ResetForgetsTheMap) {
  const auto map = make(two_d);
  at(*map, 0.0, 0.0);
  at(*map, 1.0, 0.0);
  map->reset();
  EXPECT_EQ(map->node_count(), 0U);
  EXPECT_EQ(at(*map, 1.0, 0.0), 0);
  EXPECT_EQ(map->edge_count(), 0U);
}

TEST(GrowingMap, AllFeaturesByDefaultAndOutOfBoundsValuesStayFinite) {
  const auto map = make({{"threshold", 0.5}});
  const std::vector<double> x{0.0, 0.0, -1.0};
  EXPECT_EQ(map->encode(imrl::observation{0, x}).state, 0);
  EXPECT_EQ(map->node(0).size(), 3U);
  const std::vector<double> far{5.0, 0.0, -1.0};
  EXPECT_EQ(map->encode(imrl::observation{0, far}).state, 1);
}

TEST(GrowingMap, RefusesBadFeatureListsAndObservations) {
  EXPECT_THROW(make({{"features", {"a", "z"}}}), std::invalid_argument);
  EXPECT_THROW(make({{"features", {"b", "b"}}}), std::invalid_argument);
  EXPECT_THROW(make({{"features", 3}}), std::invalid_argument);
  EXPECT_THROW(make({{"threshold", -1.0}}), std::invalid_argument);
  auto unbounded = world();
  unbounded.features[0].low = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(make({{"features", {"a"}}}, unbounded), std::invalid_argument);
  EXPECT_NO_THROW(make({{"features", {"b"}}}, unbounded));
  const auto map = make(two_d);
  const std::vector<double> short_obs{0.1};
  EXPECT_THROW((void)map->encode(imrl::observation{0, short_obs}), std::invalid_argument);
}

} // namespace
