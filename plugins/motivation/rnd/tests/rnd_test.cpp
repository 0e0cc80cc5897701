#include "rnd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using imrl::rnd::rnd_config;
using imrl::rnd::rnd_motivation;

imrl::environment_spec world_of(std::size_t features) {
  imrl::environment_spec spec;
  spec.action_count = 2;
  const char* names[] = {"x0", "x1", "x2", "x3"};
  for (std::size_t i = 0; i < features; ++i) spec.features.push_back({names[i], -10.0, 10.0});
  return spec;
}

// A transition into features `x` (the world's observation; no layer).
struct step_into {
  explicit step_into(std::vector<double> x) : next(std::move(x)) {
    t.next_obs.features = next;
    t.world_next_obs.features = next;
  }
  std::vector<double> next;
  imrl::transition t;
};

// One feature straight into one output: target w_t z, predictor w_p z, with z the whitened feature.
rnd_config tiny() {
  rnd_config c;
  c.hidden = 1;
  c.outputs = 1;
  c.target_hidden_layers = 0;
  c.predictor_hidden_layers = 0;
  c.warmup_steps = 2;
  c.normalize_reward = false;
  c.learning_rate = 0.1;
  return c;
}

TEST(rnd, warmup_earns_nothing_then_the_error_is_measured_on_whitened_features_before_learning) {
  const imrl::environment_spec world = world_of(1);
  rnd_motivation signal(tiny(), imrl::motivation_context{world, nullptr, 42, &world});
  const float wt = signal.target().layers()[0].weights()(0, 0);
  const float wp = signal.predictor().layers()[0].weights()(0, 0);
  // Orthogonal 1 x 1 with gain sqrt(2): +-sqrt(2).
  EXPECT_NEAR(std::abs(wt), std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(std::abs(wp), std::sqrt(2.0), 1e-6);

  EXPECT_EQ(signal.reward(step_into({1.0}).t), 0.0);
  EXPECT_EQ(signal.reward(step_into({3.0}).t), 0.0);
  // Statistics of {1, 3}: mean 2, variance 1, so 4 whitens to 2 / sqrt(1 + 1e-8).
  const double z = 2.0 / std::sqrt(1.0 + 1e-8);
  const double expected = std::pow((static_cast<double>(wp) - wt) * z, 2);
  EXPECT_NEAR(signal.reward(step_into({4.0}).t), expected, 1e-4 * (1 + expected));

  // Adam's first step moves w_p by lr against the sign of its gradient 2 (p - t) z.
  const float moved = signal.predictor().layers()[0].weights()(0, 0);
  const double gradient = 2.0 * (static_cast<double>(wp) - wt) * z * z;
  if (gradient != 0.0) {
    EXPECT_NEAR(moved, wp - 0.1 * (gradient > 0 ? 1.0 : -1.0), 1e-5);
  } else {
    EXPECT_EQ(moved, wp);
  }
}

TEST(rnd, a_predictor_that_never_trains_keeps_its_error_and_one_that_trains_shrinks_it) {
  const imrl::environment_spec world = world_of(4);
  rnd_config frozen;
  frozen.warmup_steps = 0;
  frozen.train_fraction = 0.0;
  frozen.normalize_reward = false;
  rnd_config trained = frozen;
  trained.train_fraction = 1.0;
  rnd_motivation a(frozen, {world, nullptr, 1, &world});
  rnd_motivation b(trained, {world, nullptr, 1, &world});
  const std::vector<double> x{0.5, -0.2, 0.1, 0.9};
  // Fill both normalisers identically with a spread of observations first.
  for (int i = 0; i < 50; ++i) {
    const std::vector<double> y{0.1 * i, -0.05 * i, std::sin(i), std::cos(i)};
    a.reward(step_into(y).t);
    b.reward(step_into(y).t);
  }
  const auto frozen_weights = a.predictor().layers()[0].weights();
  const double first = b.error(x);
  double last = 0.0;
  for (int i = 0; i < 300; ++i) {
    a.reward(step_into(x).t);
    last = b.reward(step_into(x).t);
  }
  EXPECT_GT(first, 0.0);
  EXPECT_LT(last, 0.1 * first);
  EXPECT_EQ(a.predictor().layers()[0].weights(), frozen_weights);
}

TEST(rnd, a_batch_trains_only_when_full) {
  const imrl::environment_spec world = world_of(2);
  rnd_config c;
  c.warmup_steps = 0;
  c.batch_size = 3;
  c.normalize_reward = false;
  rnd_motivation signal(c, {world, nullptr, 9, &world});
  const auto weights = [&] { return signal.predictor().layers()[0].weights(); };
  const auto start = weights();
  signal.reward(step_into({1.0, 2.0}).t);
  signal.reward(step_into({0.0, 1.0}).t);
  EXPECT_EQ(weights(), start);
  signal.reward(step_into({2.0, -1.0}).t);
  EXPECT_NE(weights(), start);
}

TEST(rnd, reward_normalisation_divides_by_the_spread_of_the_discounted_return) {
  const imrl::environment_spec world = world_of(1);
  rnd_config c;
  c.warmup_steps = 0;
  c.train_fraction = 0.0; // errors then depend only on the whitening
  c.normalize_reward = true;
  c.return_gamma = 0.5;
  rnd_motivation raw_signal([&] { auto r = c; r.normalize_reward = false; return r; }(), {world, nullptr, 3, &world});
  rnd_motivation signal(c, {world, nullptr, 3, &world});
  const double e1 = raw_signal.reward(step_into({1.0}).t), e2 = raw_signal.reward(step_into({2.0}).t);
  EXPECT_DOUBLE_EQ(signal.reward(step_into({1.0}).t), e1); // one return seen: no spread yet
  const double r1 = e1, r2 = 0.5 * e1 + e2;
  const double variance = (r1 - r2) * (r1 - r2) / 4.0; // population variance of two values
  const double normalised = signal.reward(step_into({2.0}).t);
  ASSERT_GT(variance, 0.0);
  EXPECT_NEAR(normalised, e2 / std::sqrt(variance), 1e-9 * (1 + normalised));
}

TEST(rnd, the_same_seed_gives_the_same_rewards_and_reset_starts_over) {
  const imrl::environment_spec world = world_of(3);
  rnd_config c;
  c.warmup_steps = 5;
  c.train_fraction = 0.5;
  rnd_motivation a(c, {world, nullptr, 77, &world}), b(c, {world, nullptr, 77, &world});
  std::vector<double> first;
  for (int i = 0; i < 40; ++i) {
    const std::vector<double> x{std::sin(i), std::cos(2 * i), 0.1 * i};
    const double ra = a.reward(step_into(x).t);
    EXPECT_EQ(ra, b.reward(step_into(x).t));
    first.push_back(ra);
  }
  a.reset();
  for (int i = 0; i < 40; ++i) {
    const std::vector<double> x{std::sin(i), std::cos(2 * i), 0.1 * i};
    EXPECT_EQ(a.reward(step_into(x).t), first[static_cast<std::size_t>(i)]);
  }
}

TEST(rnd, reads_the_layers_features_when_asked_and_refuses_an_input_without_features) {
  const imrl::environment_spec world = world_of(2);
  imrl::environment_spec tiles;
  tiles.action_count = 2;
  tiles.sparse_features = 64;
  rnd_config c;
  c.input = "layer";
  EXPECT_THROW(rnd_motivation(c, {tiles, nullptr, 1, &world}), std::invalid_argument);
  c.input = "world";
  EXPECT_NO_THROW(rnd_motivation(c, {tiles, nullptr, 1, &world}));
}

TEST(rnd, descriptor_reads_dense_features) {
  EXPECT_EQ(imrl::rnd::descriptor().reads, imrl::observation_parts::dense_features);
  EXPECT_STREQ(imrl::rnd::descriptor().id, "imrl/rnd-v1");
}

} // namespace
