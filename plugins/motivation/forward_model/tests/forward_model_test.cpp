#include "forward_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using imrl::forward_model::feature_space;
using imrl::forward_model::forward_model_config;
using imrl::forward_model::forward_model_motivation;

imrl::environment_spec world(std::size_t features, imrl::action_id actions) {
  imrl::environment_spec spec;
  spec.action_count = actions;
  const char* names[] = {"a", "b", "c"};
  for (std::size_t i = 0; i < features; ++i) spec.features.push_back({names[i], -2.0, 2.0});
  return spec;
}

struct step {
  step(std::vector<double> from, imrl::action_id a, std::vector<double> to) : now(std::move(from)), next(std::move(to)) {
    t.obs.features = t.world_obs.features = now;
    t.next_obs.features = t.world_next_obs.features = next;
    t.action = a;
  }
  std::vector<double> now, next;
  imrl::transition t;
};

double mean_reward(forward_model_motivation& signal, int steps, const auto& make) {
  double sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    auto s = make(i);
    sum += signal.reward(s.t);
  }
  return sum / steps;
}

TEST(forward_model, same_seed_same_first_error_and_a_repeated_transition_is_learned_until_its_error_vanishes) {
  const imrl::environment_spec spec = world(2, 3);
  forward_model_config c;
  c.scale = 2.0;
  forward_model_motivation signal(c, {spec, nullptr, 5, &spec});
  // The model before the step, reproduced: a fresh signal of the same seed predicts as this one does.
  forward_model_motivation twin(c, {spec, nullptr, 5, &spec});
  const double first = signal.reward(step({1.0, -1.0}, 2, {0.0, 2.0}).t);
  EXPECT_EQ(first, twin.reward(step({1.0, -1.0}, 2, {0.0, 2.0}).t));
  // Scaled by the bounds [-2, 2]: x = (0.5, -0.5), x' = (0, 1). With scale 2 the reward is
  // ||f(x, a) - x'||^2; a model that has learned x' exactly from x earns ~0, so after many steps on
  // this one transition the reward is far below the first.
  double last = 0.0;
  for (int i = 0; i < 500; ++i) last = signal.reward(step({1.0, -1.0}, 2, {0.0, 2.0}).t);
  EXPECT_GT(first, 0.0);
  EXPECT_LT(last, 1e-3 * first + 1e-6);
}

TEST(forward_model, a_learnable_world_loses_its_error_and_a_noisy_one_keeps_it) {
  const imrl::environment_spec spec = world(1, 2);
  forward_model_motivation learnable({}, {spec, nullptr, 1, &spec}), noisy({}, {spec, nullptr, 1, &spec});
  imrl::rng random(3);
  const auto deterministic = [](int i) {
    const double x = -1.0 + 0.01 * (i % 200);
    const imrl::action_id a = i % 2;
    return step({x}, a, {x + (a == 0 ? 0.5 : -0.5)});
  };
  const auto random_next = [&](int i) { return step({-1.0 + 0.01 * (i % 200)}, i % 2, {4.0 * random.uniform() - 2.0}); };
  const double learnable_early = mean_reward(learnable, 200, deterministic);
  const double noisy_early = mean_reward(noisy, 200, random_next);
  mean_reward(learnable, 4000, deterministic);
  mean_reward(noisy, 4000, random_next);
  const double learnable_late = mean_reward(learnable, 500, deterministic);
  const double noisy_late = mean_reward(noisy, 500, random_next);
  EXPECT_LT(learnable_late, 0.05 * learnable_early);
  // Uniform on [-1, 1] after scaling: the best prediction (0) still errs 0.5 * E[u^2] = 1/6.
  EXPECT_GT(noisy_late, 0.5 * (1.0 / 6.0));
  EXPECT_GT(noisy_late, 0.3 * noisy_early);
}

TEST(forward_model, icm_features_are_detached_from_the_forward_loss_by_default) {
  const imrl::environment_spec spec = world(2, 2);
  forward_model_config c;
  c.space = feature_space::icm;
  c.forward_weight = 1.0; // the inverse loss has no weight: only the forward loss could move phi
  forward_model_config attached = c;
  attached.detach_features = false;
  forward_model_motivation detached_signal(c, {spec, nullptr, 2, &spec}), attached_signal(attached, {spec, nullptr, 2, &spec});
  const auto encoder_weights = [](const forward_model_motivation& m) {
    std::vector<imrl::nn::matrix<float>> w;
    for (const auto& l : m.encoder()->layers()) w.push_back(l.weights());
    return w;
  };
  const auto start = encoder_weights(detached_signal);
  ASSERT_EQ(start, encoder_weights(attached_signal)); // same seed, same encoder
  for (int i = 0; i < 20; ++i) {
    detached_signal.reward(step({0.1 * i, 0.2}, i % 2, {0.3, -0.1 * i}).t);
    attached_signal.reward(step({0.1 * i, 0.2}, i % 2, {0.3, -0.1 * i}).t);
  }
  EXPECT_EQ(encoder_weights(detached_signal), start);
  EXPECT_NE(encoder_weights(attached_signal), start);
}

TEST(forward_model, the_inverse_loss_trains_the_encoder) {
  const imrl::environment_spec spec = world(1, 2);
  forward_model_config c;
  c.space = feature_space::icm;
  c.forward_weight = 0.0;
  forward_model_motivation signal(c, {spec, nullptr, 6, &spec});
  const auto start = signal.encoder()->layers()[0].weights();
  for (int i = 0; i < 10; ++i) {
    const double x = -1.0 + 0.1 * i;
    signal.reward(step({x}, i % 2, {x + (i % 2 == 0 ? 0.5 : -0.5)}).t);
  }
  EXPECT_NE(signal.encoder()->layers()[0].weights(), start);
  EXPECT_EQ(forward_model_motivation(c, {spec, nullptr, 6, &spec}).encoder()->layers()[0].weights(), start);
}

TEST(forward_model, the_same_seed_gives_the_same_rewards_and_reset_starts_over) {
  const imrl::environment_spec spec = world(3, 4);
  for (const feature_space space : {feature_space::raw, feature_space::icm}) {
    forward_model_config c;
    c.space = space;
    forward_model_motivation a(c, {spec, nullptr, 8, &spec}), b(c, {spec, nullptr, 8, &spec});
    std::vector<double> first;
    const auto make = [](int i) { return step({std::sin(i), std::cos(i), 0.1}, i % 4, {std::sin(i + 1), std::cos(i + 1), 0.1}); };
    for (int i = 0; i < 30; ++i) {
      auto s = make(i);
      first.push_back(a.reward(s.t));
      EXPECT_EQ(first.back(), b.reward(s.t));
    }
    a.reset();
    for (int i = 0; i < 30; ++i) {
      auto s = make(i);
      EXPECT_EQ(a.reward(s.t), first[static_cast<std::size_t>(i)]);
    }
  }
}

} // namespace
