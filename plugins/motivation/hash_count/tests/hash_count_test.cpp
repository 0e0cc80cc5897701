#include "hash_count.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using imrl::hash_count::hash_count_config;
using imrl::hash_count::hash_count_motivation;

imrl::environment_spec world_2d() {
  imrl::environment_spec spec;
  spec.action_count = 1;
  spec.features = {{"x", 0.0, 10.0}, {"y", -1.0, 1.0}};
  return spec;
}

struct step_into {
  explicit step_into(std::vector<double> x) : next(std::move(x)) { t.next_obs.features = t.world_next_obs.features = next; }
  std::vector<double> next;
  imrl::transition t;
};

TEST(hash_count, the_key_is_the_sign_pattern_of_the_projection_of_the_scaled_features) {
  const imrl::environment_spec world = world_2d();
  hash_count_config c;
  c.key_bits = 1;
  hash_count_motivation signal(c, {world, nullptr, 5, &world});
  // With one hyperplane a through the origin of the scaled space, x and its mirror image about the
  // centre (5, 0) get opposite keys, and the centre itself sits on no side (key 0, as a . 0 = 0).
  const std::uint64_t k1 = signal.key(std::vector<double>{8.0, 0.5});
  const std::uint64_t k2 = signal.key(std::vector<double>{2.0, -0.5});
  EXPECT_NE(k1, k2);
  EXPECT_EQ(k1 ^ k2, 1U);
  EXPECT_EQ(signal.key(std::vector<double>{5.0, 0.0}), 0U);
}

TEST(hash_count, rewards_beta_over_the_root_of_the_keys_visits) {
  const imrl::environment_spec world = world_2d();
  hash_count_config c;
  c.beta = 0.5;
  hash_count_motivation signal(c, {world, nullptr, 5, &world});
  EXPECT_DOUBLE_EQ(signal.reward(step_into({8.0, 0.5}).t), 0.5);
  EXPECT_DOUBLE_EQ(signal.reward(step_into({8.0, 0.5}).t), 0.5 / std::sqrt(2.0));
  // A point close by shares the key (no hyperplane between two nearly equal points) ...
  EXPECT_DOUBLE_EQ(signal.reward(step_into({8.0001, 0.5}).t), 0.5 / std::sqrt(3.0));
  // ... and the mirror image does not.
  EXPECT_DOUBLE_EQ(signal.reward(step_into({2.0, -0.5}).t), 0.5);
  signal.reset();
  EXPECT_DOUBLE_EQ(signal.reward(step_into({8.0, 0.5}).t), 0.5);
}

TEST(hash_count, the_table_keeps_every_count_as_it_grows) {
  imrl::hash_count::key_counts counts;
  for (std::uint64_t k = 0; k < 5000; ++k) counts.add(k * 0x10000);
  for (std::uint64_t k = 0; k < 5000; k += 7) counts.add(k * 0x10000);
  EXPECT_EQ(counts.size(), 5000U);
  EXPECT_EQ(counts.count(0), 2U);
  EXPECT_EQ(counts.count(7 * 0x10000), 2U);
  EXPECT_EQ(counts.count(8 * 0x10000), 1U);
  EXPECT_EQ(counts.count(123456789), 0U);
}

TEST(hash_count, the_same_seed_draws_the_same_hyperplanes) {
  const imrl::environment_spec world = world_2d();
  hash_count_motivation a({}, {world, nullptr, 9, &world}), b({}, {world, nullptr, 9, &world}),
      c({}, {world, nullptr, 10, &world});
  const std::vector<double> x{3.0, 0.2};
  EXPECT_EQ(a.key(x), b.key(x));
  int differ = 0;
  for (int i = 0; i < 20; ++i) {
    const std::vector<double> y{0.5 * i, std::sin(i)};
    differ += a.key(y) != c.key(y);
  }
  EXPECT_GT(differ, 0);
}

} // namespace
