#include "grid.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

using json = nlohmann::json;

// A world with three features: a in [0, 10], b in [-1, 1], c in [0, 1].
const imrl::environment_spec& world() {
  static const imrl::environment_spec spec = [] {
    imrl::environment_spec s;
    s.action_count = 1;
    s.action_names = {"wait"};
    s.features = {{"a", 0.0, 10.0}, {"b", -1.0, 1.0}, {"c", 0.0, 1.0}};
    return s;
  }();
  return spec;
}

std::unique_ptr<imrl::representation> make(const json& features, std::int64_t bins = 2) {
  return imrl::grid::descriptor().make_representation({{"features", features}, {"bins", bins}},
                                                      imrl::representation_context{world(), 1});
}

imrl::state_id encode(imrl::representation& layer, std::array<double, 3> values) {
  const imrl::observation out = layer.encode(imrl::observation{0, values, {}});
  EXPECT_TRUE(out.features.empty());
  EXPECT_TRUE(out.active.empty());
  EXPECT_EQ(layer.encode_frozen(imrl::observation{0, values, {}}).state, out.state);
  return out.state;
}

TEST(Grid, NamedFeaturesFirstMostSignificant) {
  const auto layer = make(json::array({{{"name", "a"}, {"bins", 5}}, {{"name", "b"}, {"bins", 4}}}));
  EXPECT_EQ(layer->spec().state_count, 20);
  EXPECT_TRUE(layer->spec().features.empty());
  EXPECT_EQ(layer->spec().sparse_features, 0U);
  // a = 3.9: bin floor(3.9 * 5 / 10) = 1; b = 0.6: bin floor(1.6 * 4 / 2) = 3; id 1 * 4 + 3.
  EXPECT_EQ(encode(*layer, {3.9, 0.6, 0.0}), 7);
  EXPECT_EQ(encode(*layer, {0.0, -1.0, 0.5}), 0);
  // The upper bound falls in the last bin; values outside the bounds in the nearest bin.
  EXPECT_EQ(encode(*layer, {10.0, 1.0, 0.0}), 19);
  EXPECT_EQ(encode(*layer, {-5.0, 7.0, 0.0}), 3);
  EXPECT_EQ(encode(*layer, {12.0, -3.0, 0.0}), 16);
  EXPECT_EQ(encode(*layer, {std::numeric_limits<double>::quiet_NaN(), 0.1, 0.0}), 2);
  // A bin's edge belongs to the bin above it: a = 2 is the start of bin 1.
  EXPECT_EQ(encode(*layer, {2.0, -0.5, 0.0}), 5);
  EXPECT_EQ(encode(*layer, {1.999, -0.5001, 0.0}), 0);
}

TEST(Grid, EmptyListTakesEveryFeatureWithTheDefaultBins) {
  const auto layer = make(json::array(), 2);
  EXPECT_EQ(layer->spec().state_count, 8);
  // a = 5 -> 1, b = 0 -> 1, c = 1 -> 1 (the last bin): 1 * 4 + 1 * 2 + 1.
  EXPECT_EQ(encode(*layer, {5.0, 0.0, 1.0}), 7);
  EXPECT_EQ(encode(*layer, {4.99, -0.01, 0.49}), 0);
  EXPECT_EQ(encode(*layer, {0.0, 0.5, 0.0}), 2);
}

TEST(Grid, AnEntryMayNarrowTheInterval) {
  const auto layer = make(json::array({{{"name", "a"}, {"low", 2.0}, {"high", 4.0}}, {{"name", "c"}, {"bins", 3}}}));
  EXPECT_EQ(layer->spec().state_count, 6);
  // a = 3.5: (3.5 - 2) * 2 / 2 = 1.5 -> bin 1; c = 0.5: 1.5 -> bin 1; id 1 * 3 + 1.
  EXPECT_EQ(encode(*layer, {3.5, 0.0, 0.5}), 4);
  EXPECT_EQ(encode(*layer, {1.0, 0.0, 0.2}), 0);
  layer->reset();
  EXPECT_EQ(encode(*layer, {3.5, 0.0, 0.5}), 4);
}

void expect_refused(const json& features, const std::string& words, std::int64_t bins = 2) {
  try {
    make(features, bins);
    FAIL() << "accepted " << features.dump();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("grid: ", 0), 0U) << e.what();
  }
}

TEST(Grid, RefusesWhatCannotBeAGrid) {
  expect_refused(json::array({{{"name", "z"}}}), "its features are a, b, c");
  expect_refused(json::array({{{"name", "a"}}, {{"name", "a"}}}), "entry 1 (\"a\") repeats");
  expect_refused(json::array({{{"name", "a"}, {"bins", 0}}}), "\"bins\" must be an integer of at least 1");
  expect_refused(json::array({{{"name", "a"}, {"low", 3.0}, {"high", 3.0}}}), "low must be below high");
  expect_refused(json::array({{{"name", "a"}, {"width", 3}}}), "has the key \"width\"");
  expect_refused(json::array({"a"}), "entry 0 must be an object");
  expect_refused(json::array(), "more than 2^40 states", 1048576);
  expect_refused(json::object(), "must be an array");
}

} // namespace
