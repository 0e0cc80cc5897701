#include <imrl/plugin.hpp>
#include <imrl/random.hpp>
#include <imrl/types.hpp>

#include <gtest/gtest.h>

#include <array>
#include <string_view>
#include <vector>

namespace {

TEST(EventSet, InsertsErasesAndVisitsInIdOrder) {
  imrl::event_set s;
  EXPECT_TRUE(s.empty());
  s.insert(5);
  s.insert(0);
  s.insert(63);
  EXPECT_TRUE(s.contains(5));
  EXPECT_FALSE(s.contains(4));
  EXPECT_EQ(s.size(), 3);
  std::vector<imrl::event_id> seen;
  s.for_each([&](imrl::event_id e) { seen.push_back(e); });
  EXPECT_EQ(seen, (std::vector<imrl::event_id>{0, 5, 63}));
  s.erase(5);
  EXPECT_FALSE(s.contains(5));
  EXPECT_EQ(s.bits(), (std::uint64_t{1} << 63) | 1U);
}

TEST(Rng, SameSeedSameStreamAndKnownFirstValues) {
  imrl::rng a(42), b(42), c(43);
  std::array<std::uint64_t, 4> first{};
  for (auto& x : first) x = a();
  for (auto x : first) EXPECT_EQ(x, b());
  EXPECT_NE(first[0], c());
  // Pinned: a change of generator would silently change every published result.
  imrl::rng pinned(1);
  EXPECT_EQ(pinned(), 0xc5883e370b0926c3ULL);
}

TEST(Rng, BelowAndUniformStayInRangeAndCoverIt) {
  imrl::rng r(7);
  std::array<int, 6> counts{};
  for (int i = 0; i < 60000; ++i) {
    const auto k = r.below(6);
    ASSERT_LT(k, 6U);
    ++counts[k];
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

TEST(ArgmaxWithRandomTies, PicksEachTiedMaximumAlikeAndDrawsOnlyAtTies) {
  const std::vector<double> values{1.0, 3.0, 2.0, 3.0, 3.0};
  imrl::rng random(7);
  std::array<int, 5> picked{};
  for (int i = 0; i < 3000; ++i) ++picked[imrl::argmax_with_random_ties(values, random)];
  EXPECT_EQ(picked[0] + picked[2], 0);
  for (const std::size_t tied : {1U, 3U, 4U}) EXPECT_NEAR(picked[tied], 1000, 100) << tied;

  const std::vector<double> distinct{0.5, 2.0, -1.0};
  imrl::rng untouched(7);
  const imrl::rng before = untouched;
  EXPECT_EQ(imrl::argmax_with_random_ties(distinct, untouched), 1U);
  EXPECT_EQ(untouched(), imrl::rng(before)()) << "no tie, no draw";
}

TEST(DeriveSeed, DistinctTagsAndIndicesGiveDistinctStreams) {
  EXPECT_NE(imrl::derive_seed(1, "environment"), imrl::derive_seed(1, "learner"));
  EXPECT_NE(imrl::derive_seed(1, std::uint64_t{0}), imrl::derive_seed(1, std::uint64_t{1}));
  EXPECT_NE(imrl::derive_seed(1, "learner"), imrl::derive_seed(2, "learner"));
  EXPECT_EQ(imrl::derive_seed(9, "x"), imrl::derive_seed(9, "x"));
}

TEST(Fingerprint, DescribesThisBuild) {
  const imrl::build_fingerprint& f = imrl::this_build_fingerprint;
  EXPECT_EQ(std::string_view(f.cxx_standard), "202002L");
  EXPECT_EQ(std::string_view(f.json_abi).substr(0, 2), "3.");
  EXPECT_NE(std::string_view(f.compiler), "unknown");
  const imrl::plugin_descriptor d;
  EXPECT_EQ(d.abi_major, static_cast<std::uint32_t>(IMRL_ABI_MAJOR));
  EXPECT_EQ(std::string_view(d.fingerprint.stdlib), std::string_view(f.stdlib));
}

} // namespace
