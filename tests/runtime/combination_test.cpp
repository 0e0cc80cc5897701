#include <imrl/runtime/combination.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace imrl::runtime;

TEST(SignalCombiner, WeightsARawRewardWithoutNormalisationOrDecay) {
  signal_combiner c(0.5, normalization::none, {});
  EXPECT_DOUBLE_EQ(c.contribution(0.8, 0), 0.4);
  EXPECT_DOUBLE_EQ(c.contribution(-2.0, 999999), -1.0);
}

TEST(SignalCombiner, DecaysExponentiallyWithTheHalfLifeInSteps) {
  signal_combiner c(1.0, normalization::none, {decay_schedule::kind::exponential, 100.0});
  EXPECT_DOUBLE_EQ(c.decay_factor(0), 1.0);
  EXPECT_DOUBLE_EQ(c.decay_factor(100), 0.5);
  EXPECT_DOUBLE_EQ(c.decay_factor(300), 0.125);
  EXPECT_DOUBLE_EQ(c.contribution(2.0, 200), 0.5);
}

TEST(SignalCombiner, DecaysAsTheInverseSquareRoot) {
  signal_combiner c(2.0, normalization::none, {decay_schedule::kind::inverse_sqrt, 10.0});
  EXPECT_DOUBLE_EQ(c.decay_factor(0), 1.0);
  EXPECT_DOUBLE_EQ(c.decay_factor(30), 0.5);  // 1/sqrt(1 + 3)
  EXPECT_DOUBLE_EQ(c.contribution(1.0, 80), 2.0 / 3.0); // 2/sqrt(9)
}

TEST(SignalCombiner, DividesByTheRunningStandardDeviation) {
  signal_combiner c(1.0, normalization::running_std, {});
  EXPECT_DOUBLE_EQ(c.contribution(2.0, 0), 2.0) << "one sample: no spread yet, raw passes";
  // Samples 2, 4: sample sd = sqrt(2).
  EXPECT_DOUBLE_EQ(c.contribution(4.0, 1), 4.0 / std::sqrt(2.0));
  // Samples 2, 4, 6: sample sd = 2.
  EXPECT_DOUBLE_EQ(c.contribution(6.0, 2), 3.0);
}

TEST(SignalCombiner, ScalesIntoTheRangeSeenSoFar) {
  signal_combiner c(1.0, normalization::min_max, {});
  EXPECT_DOUBLE_EQ(c.contribution(5.0, 0), 0.0) << "a single value has no range";
  EXPECT_DOUBLE_EQ(c.contribution(15.0, 1), 1.0);
  EXPECT_DOUBLE_EQ(c.contribution(7.5, 2), 0.25);
  EXPECT_DOUBLE_EQ(c.contribution(25.0, 3), 1.0) << "a new maximum widens the range";
  EXPECT_DOUBLE_EQ(c.contribution(15.0, 4), 0.5);
}

} // namespace
