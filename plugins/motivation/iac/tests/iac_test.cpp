#include "iac.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using imrl::iac::iac_config;
using imrl::iac::iac_motivation;
using imrl::iac::progress_kind;

imrl::environment_spec line(imrl::action_id actions = 1) {
  imrl::environment_spec spec;
  spec.action_count = actions;
  spec.features = {{"x", -1.0, 1.0}};
  return spec;
}

struct step {
  step(double from, double to, imrl::action_id a = 0) : now{from}, next{to} {
    t.obs.features = t.world_obs.features = now;
    t.next_obs.features = t.world_next_obs.features = next;
    t.action = a;
  }
  std::vector<double> now, next;
  imrl::transition t;
};

TEST(iac, progress_compares_the_older_and_the_newer_half_of_the_window) {
  const std::vector<double> falling{4, 4, 2, 2}, rising{2, 2, 4, 4}, longer{1, 5, 3, 9};
  EXPECT_DOUBLE_EQ(iac_motivation::progress(falling, 4, progress_kind::absolute), 2.0);
  EXPECT_DOUBLE_EQ(iac_motivation::progress(falling, 4, progress_kind::signed_), 2.0);
  EXPECT_DOUBLE_EQ(iac_motivation::progress(rising, 4, progress_kind::absolute), 2.0);
  EXPECT_DOUBLE_EQ(iac_motivation::progress(rising, 4, progress_kind::signed_), 0.0);
  // Window 2 of {1, 5, 3, 9}: {3, 9}.
  EXPECT_DOUBLE_EQ(iac_motivation::progress(longer, 2, progress_kind::absolute), 6.0);
  // An odd window: the older half is the shorter: {5 | 3, 9}.
  EXPECT_DOUBLE_EQ(iac_motivation::progress(longer, 3, progress_kind::signed_), 0.0);
  EXPECT_DOUBLE_EQ(iac_motivation::progress(std::vector<double>{7.0}, 4, progress_kind::absolute), 0.0);
}

TEST(iac, a_full_region_splits_where_the_progress_of_its_parts_differs_most) {
  const imrl::environment_spec spec = line();
  iac_config c;
  c.max_region_size = 6;
  c.min_region_size = 3;
  c.window = 6;
  iac_motivation signal(c, {spec, nullptr, 1, &spec});
  // Below 0 the error falls (4, 3, 2), above 0 it stays (1, 1, 1): any cut between them scores
  // 3 * 3 * |2 - 0|; a cut elsewhere leaves a part smaller than 3.
  const float xs[] = {-0.9F, 0.9F, -0.8F, 0.8F, -0.7F, 0.7F, -0.6F};
  const double es[] = {4, 1, 3, 1, 2, 1, 1};
  double last = 0.0;
  for (int i = 0; i < 7; ++i) {
    const float point[] = {xs[i], 0.0F};
    last = signal.add(point, es[i]);
    EXPECT_EQ(signal.region_count(), i < 6 ? 1U : 2U) << i;
  }
  // The newest exemplar (-0.6, error 1) is in the falling part: errors {4, 3, 2, 1}, halves 3.5 and 1.5.
  EXPECT_DOUBLE_EQ(last, 2.0);
}

TEST(iac, in_a_random_region_progress_falls_far_below_the_error_that_never_does) {
  const imrl::environment_spec spec = line();
  iac_config c;
  c.progress = progress_kind::signed_;
  iac_motivation signal(c, {spec, nullptr, 2, &spec});
  imrl::rng random(5);
  double early_learnable = 0.0, late_learnable = 0.0, late_noisy = 0.0;
  int late_noisy_steps = 0;
  for (int i = 0; i < 8000; ++i) {
    const double x = -1.0 + 2.0 * random.uniform();
    // Left: the next x follows from this one; right: it is noise, uniform on [-1, 1].
    const double next = x < 0 ? 0.5 * x : 2.0 * random.uniform() - 1.0;
    const double r = signal.reward(step(x, next).t);
    if (x < 0 && i < 1000) early_learnable += r;
    if (x < 0 && i >= 7000) late_learnable += r;
    if (x >= 0 && i >= 6000) {
      late_noisy += r;
      ++late_noisy_steps;
    }
  }
  EXPECT_GT(signal.region_count(), 2U);
  // The forward model's error on noise cannot fall below 0.5 Var(u) = 1/6 per step; the progress
  // there is only the sampling noise of two window means.
  EXPECT_LT(late_noisy / late_noisy_steps, 0.25 / 6.0);
  // The learnable region's progress comes while it is being learned, and fades once it is.
  EXPECT_GT(early_learnable, 2.0 * late_learnable);
}

TEST(iac, the_same_seed_gives_the_same_rewards_and_reset_starts_over) {
  const imrl::environment_spec spec = line(3);
  iac_config c;
  c.max_region_size = 30;
  c.min_region_size = 5;
  iac_motivation a(c, {spec, nullptr, 4, &spec}), b(c, {spec, nullptr, 4, &spec});
  std::vector<double> first;
  for (int i = 0; i < 300; ++i) {
    const step s(std::sin(i), std::sin(i + 1), i % 3);
    first.push_back(a.reward(s.t));
    EXPECT_EQ(first.back(), b.reward(s.t));
  }
  EXPECT_GT(a.region_count(), 1U);
  a.reset();
  EXPECT_EQ(a.region_count(), 1U);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(a.reward(step(std::sin(i), std::sin(i + 1), i % 3).t), first[static_cast<std::size_t>(i)]);
}

} // namespace
