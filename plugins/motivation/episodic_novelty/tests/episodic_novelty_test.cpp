#include "episodic_novelty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using imrl::episodic_novelty::episodic_novelty_config;
using imrl::episodic_novelty::episodic_novelty_motivation;

imrl::environment_spec line() {
  imrl::environment_spec spec;
  spec.action_count = 1;
  spec.features = {{"x", 0.0, 10.0}};
  return spec;
}

struct step_into {
  explicit step_into(double x, bool truncated = false) : next{x} {
    t.next_obs.features = t.world_next_obs.features = next;
    t.truncated = truncated;
  }
  std::vector<double> next;
  imrl::transition t;
};

// k 2, xi 0, eps 1, c 0: the kernel is 1 / (d_n + 1) of the normalised squared distance d_n.
episodic_novelty_config simple() {
  episodic_novelty_config c;
  c.neighbours = 2;
  c.cluster_distance = 0.0;
  c.kernel_epsilon = 1.0;
  c.pseudo_count = 0.0;
  c.max_similarity = 100.0;
  return c;
}

TEST(episodic_novelty, inverse_kernel_pseudo_count_by_hand) {
  const imrl::environment_spec world = line();
  episodic_novelty_motivation signal(simple(), {world, nullptr, 1, &world});
  // An empty memory counts as one neighbour at distance 0: 1 / (1 + c).
  EXPECT_DOUBLE_EQ(signal.reward(step_into(1.0).t), 1.0);
  // {1}: d^2 = 4, mean of distances 4, d_n = 1, kernel 1/2, s = sqrt(1/2).
  EXPECT_DOUBLE_EQ(signal.reward(step_into(3.0).t), 1.0 / std::sqrt(0.5));
  // {1, 3}: d^2 = {0, 4}; distances seen {4, 0, 4}, mean 8/3; d_n = {0, 1.5}; kernel 1 + 0.4.
  EXPECT_NEAR(signal.reward(step_into(3.0).t), 1.0 / std::sqrt(1.4), 1e-12);
  EXPECT_EQ(signal.memory_size(), 3U);
  EXPECT_NEAR(signal.mean_squared_distance(), 8.0 / 3.0, 1e-12);
}

TEST(episodic_novelty, a_similarity_above_the_maximum_earns_nothing) {
  const imrl::environment_spec world = line();
  episodic_novelty_config c = simple();
  c.max_similarity = 1.1;
  episodic_novelty_motivation signal(c, {world, nullptr, 1, &world});
  signal.reward(step_into(1.0).t);
  signal.reward(step_into(3.0).t);                 // s = 0.707
  EXPECT_EQ(signal.reward(step_into(3.0).t), 0.0); // s = 1.183 > 1.1
}

TEST(episodic_novelty, the_memory_is_the_episodes_and_holds_at_most_its_capacity) {
  const imrl::environment_spec world = line();
  episodic_novelty_config c = simple();
  c.max_memory = 3;
  episodic_novelty_motivation signal(c, {world, nullptr, 1, &world});
  for (double x : {1.0, 2.0, 3.0, 4.0, 5.0}) signal.reward(step_into(x).t);
  EXPECT_EQ(signal.memory_size(), 3U);
  signal.reward(step_into(6.0, true).t); // the last step of the episode
  EXPECT_EQ(signal.memory_size(), 3U);
  EXPECT_DOUBLE_EQ(signal.reward(step_into(6.0).t), 1.0); // a new episode: an empty memory
  EXPECT_EQ(signal.memory_size(), 1U);
}

TEST(episodic_novelty, lifelong_novelty_multiplies_by_a_factor_between_1_and_L) {
  const imrl::environment_spec world = line();
  episodic_novelty_config plain = simple();
  episodic_novelty_config modulated = plain;
  modulated.lifelong = true;
  modulated.max_modulation = 2.0;
  episodic_novelty_motivation a(plain, {world, nullptr, 4, &world}), b(modulated, {world, nullptr, 4, &world});
  // Learned on [1, 3], the lifelong predictor errs most on a far observation: its factor rises.
  for (int i = 0; i < 300; ++i) {
    const double x = 2.0 + std::sin(0.37 * i);
    const double ra = a.reward(step_into(x).t), rb = b.reward(step_into(x).t);
    ASSERT_GE(rb, ra - 1e-12);
    ASSERT_LE(rb, 2.0 * ra + 1e-12);
  }
  const double ra = a.reward(step_into(9.5).t), rb = b.reward(step_into(9.5).t);
  EXPECT_GT(rb, 1.5 * ra);
  EXPECT_LE(rb, 2.0 * ra + 1e-12);
  b.reset();
  episodic_novelty_motivation fresh(modulated, {world, nullptr, 4, &world});
  for (int i = 0; i < 20; ++i) EXPECT_EQ(b.reward(step_into(0.5 * i).t), fresh.reward(step_into(0.5 * i).t));
}

} // namespace
