// The small networks of imrl/nn: gradients against finite differences, initialisation, the
// optimisers' updates against hand-worked values, the running statistics, and no allocation per
// step (Eigen's own allocation guard turned into an exception for the test).
#include <stdexcept>
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                                                                            \
  if (!(x)) throw std::runtime_error("Eigen: " #x)

#include <imrl/nn/mlp.hpp>
#include <imrl/nn/normalizer.hpp>
#include <imrl/nn/optimizer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {

using imrl::nn::activation;
using imrl::nn::layer_shape;
using mlp = imrl::nn::mlp<double>;
using matrix = imrl::nn::matrix<double>;

// L = 0.5 * sum (y - target)^2 over the batch.
double loss(mlp& net, const matrix& x, const matrix& target) {
  return 0.5 * (net.forward(x) - target).squaredNorm();
}

class gradients : public ::testing::TestWithParam<activation> {};

TEST_P(gradients, match_central_differences_for_weights_biases_and_inputs) {
  const activation f = GetParam();
  matrix batch(3, 3);
  batch << 0.5, -1.0, 0.3, 1.5, 0.2, -0.7, -0.4, 0.9, 1.1;
  matrix targets(2, 3);
  targets << 0.1, -0.2, 0.3, 0.4, 0.0, -0.5;
  // A batch of three and a single sample, whose weight gradient is a rank-one update.
  for (const imrl::nn::index n : {3, 1}) {
    SCOPED_TRACE(::testing::Message() << "batch of " << n);
    mlp net(3, {{5, f}, {4, f}, {2, activation::identity}}, 3);
    imrl::rng random(7);
    net.init(random, imrl::nn::initialisation::glorot_uniform);
    for (auto& l : net.layers()) l.bias().setConstant(0.1); // away from relu's kink at 0
    const matrix x = batch.leftCols(n);
    const matrix target = targets.leftCols(n);

    net.zero_grad();
    const matrix y = net.forward(x);
    const matrix grad_x = net.backward(y - target);

    const double h = 1e-6;
    for (auto& l : net.layers()) {
      for (imrl::nn::index i = 0; i < l.weights().size(); ++i) {
        const double kept = l.weights().data()[i];
        l.weights().data()[i] = kept + h;
        const double up = loss(net, x, target);
        l.weights().data()[i] = kept - h;
        const double down = loss(net, x, target);
        l.weights().data()[i] = kept;
        EXPECT_NEAR(l.grad_weights().data()[i], (up - down) / (2 * h), 1e-6) << "weight " << i;
      }
      for (imrl::nn::index i = 0; i < l.bias().size(); ++i) {
        const double kept = l.bias()[i];
        l.bias()[i] = kept + h;
        const double up = loss(net, x, target);
        l.bias()[i] = kept - h;
        const double down = loss(net, x, target);
        l.bias()[i] = kept;
        EXPECT_NEAR(l.grad_bias()[i], (up - down) / (2 * h), 1e-6) << "bias " << i;
      }
    }
    for (imrl::nn::index i = 0; i < x.size(); ++i) {
      matrix moved = x;
      moved.data()[i] += h;
      const double up = loss(net, moved, target);
      moved.data()[i] -= 2 * h;
      const double down = loss(net, moved, target);
      EXPECT_NEAR(grad_x.data()[i], (up - down) / (2 * h), 1e-6) << "input " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(nn, gradients,
                         ::testing::Values(activation::identity, activation::relu, activation::tanh, activation::elu));

TEST(nn_activation, values_by_hand) {
  matrix z(1, 3);
  z << -1.0, 0.0, 2.0;
  matrix r = z, t = z, e = z;
  imrl::nn::apply<double>(activation::relu, r);
  imrl::nn::apply<double>(activation::tanh, t);
  imrl::nn::apply<double>(activation::elu, e);
  EXPECT_EQ(r(0, 0), 0.0);
  EXPECT_EQ(r(0, 2), 2.0);
  EXPECT_DOUBLE_EQ(t(0, 2), std::tanh(2.0));
  EXPECT_DOUBLE_EQ(e(0, 0), std::exp(-1.0) - 1.0);
  EXPECT_EQ(e(0, 2), 2.0);
}

TEST(nn_init, orthogonal_rows_or_columns_are_orthonormal_times_the_gain) {
  imrl::rng random(3);
  matrix wide(4, 9), tall(9, 4);
  imrl::nn::init_orthogonal(wide, random, std::sqrt(2.0));
  imrl::nn::init_orthogonal(tall, random, 1.0);
  EXPECT_TRUE((wide * wide.transpose()).isApprox(2.0 * matrix::Identity(4, 4), 1e-12));
  EXPECT_TRUE((tall.transpose() * tall).isApprox(matrix::Identity(4, 4), 1e-12));
}

TEST(nn_init, the_same_seed_draws_the_same_weights_and_another_seed_others) {
  matrix a(6, 5), b(6, 5), c(6, 5);
  imrl::rng r1(11), r2(11), r3(12);
  imrl::nn::init_orthogonal(a, r1);
  imrl::nn::init_orthogonal(b, r2);
  imrl::nn::init_orthogonal(c, r3);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(nn_init, glorot_uniform_stays_inside_its_bound) {
  matrix w(30, 50);
  imrl::rng random(5);
  imrl::nn::init_glorot_uniform(w, random);
  const double bound = std::sqrt(6.0 / 80.0);
  EXPECT_LE(w.cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.9 * bound); // 1,500 draws reach near the bound
  EXPECT_NEAR(w.mean(), 0.0, 0.02);
}

// One weight w = 1 with gradient g; its bias has gradient 0.
mlp single_weight(double w) {
  mlp net(1, {{1, activation::identity}}, 1);
  net.layers()[0].weights()(0, 0) = w;
  return net;
}

TEST(nn_adam, first_two_steps_by_hand) {
  mlp net = single_weight(1.0);
  imrl::nn::adam<double> opt(net, {.learning_rate = 0.1});
  // Step 1, g = 2: m = 0.2, v = 0.004; m_hat = 2, v_hat = 4: w = 1 - 0.1 * 2 / (2 + 1e-8).
  net.layers()[0].grad_weights()(0, 0) = 2.0;
  opt.step();
  const double w1 = 1.0 - 0.1 * 2.0 / (2.0 + 1e-8);
  EXPECT_NEAR(net.layers()[0].weights()(0, 0), w1, 1e-15);
  EXPECT_EQ(net.layers()[0].grad_weights()(0, 0), 0.0); // zeroed by the step
  // Step 2, g = -1: m = 0.9*0.2 - 0.1 = 0.08, v = 0.999*0.004 + 0.001 = 0.004996;
  // m_hat = 0.08 / 0.19, v_hat = 0.004996 / 0.001999.
  net.layers()[0].grad_weights()(0, 0) = -1.0;
  opt.step();
  const double m_hat = 0.08 / (1 - 0.81), v_hat = 0.004996 / (1 - 0.998001);
  EXPECT_NEAR(net.layers()[0].weights()(0, 0), w1 - 0.1 * m_hat / (std::sqrt(v_hat) + 1e-8), 1e-12);
  EXPECT_EQ(net.layers()[0].bias()[0], 0.0);
}

// Float square roots are correctly rounded, as std::sqrt's: Eigen's fast square root (an estimate
// whose bits depend on the processor's maker, refined once) is off in the last bit for many inputs.
TEST(nn_float, array_square_roots_are_correctly_rounded) {
  Eigen::ArrayXf x(4096);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = 1.0f + 0.37f * static_cast<float>(i);
  const Eigen::ArrayXf roots = x.sqrt();
  for (Eigen::Index i = 0; i < x.size(); ++i) ASSERT_EQ(roots[i], std::sqrt(x[i])) << x[i];
}

// The optimiser's AVX2 loop, chosen at run time where the processor has it, must give the bits
// of the portable one, or a run would depend on the node it ran on.
TEST(nn_float, adam_gives_the_same_bits_with_and_without_avx2) {
#if IMRL_NN_X86 && defined(__GNUC__)
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this processor has no AVX2";
  const imrl::nn::index n = 1003; // not a multiple of any vector width
  imrl::rng random(11);
  std::vector<float> theta(n), g(n), m(n), v(n);
  for (imrl::nn::index i = 0; i < n; ++i) {
    theta[i] = static_cast<float>(random.uniform() - 0.5);
    m[i] = static_cast<float>(0.1 * (random.uniform() - 0.5));
    v[i] = static_cast<float>(0.01 * random.uniform());
  }
  std::vector<float> theta2 = theta, m2 = m, v2 = v;
  const imrl::nn::detail::adam_constants<float> c{1e-3f, 1e-8f, 0.9f, 0.999f, 1.0f - 0.9f, 1.0f - 0.999f};
  for (int step = 0; step < 50; ++step) {
    for (imrl::nn::index i = 0; i < n; ++i) g[i] = static_cast<float>(random.uniform() - 0.5);
    std::vector<float> g2 = g;
    imrl::nn::detail::adam_kernel(theta.data(), g.data(), m.data(), v.data(), n, c);
    imrl::nn::detail::adam_kernel_avx2(theta2.data(), g2.data(), m2.data(), v2.data(), n, c);
    ASSERT_EQ(g2, std::vector<float>(n, 0.0f));
  }
  EXPECT_EQ(theta, theta2);
  EXPECT_EQ(m, m2);
  EXPECT_EQ(v, v2);
#else
  GTEST_SKIP() << "x86 only";
#endif
}

TEST(nn_float, subnormals_are_flushed_while_the_guard_lives_and_not_after) {
#if IMRL_NN_X86
  volatile float smallest = std::numeric_limits<float>::min();
  {
    const imrl::nn::subnormals_flushed flushed;
    EXPECT_EQ(smallest * 0.5f, 0.0f);
  }
  EXPECT_GT(smallest * 0.5f, 0.0f);
#else
  GTEST_SKIP() << "x86 only: elsewhere the guard changes nothing";
#endif
}

TEST(nn_sgd, momentum_by_hand) {
  mlp net = single_weight(1.0);
  imrl::nn::sgd<double> opt(net, {.learning_rate = 0.5, .momentum = 0.9});
  net.layers()[0].grad_weights()(0, 0) = 1.0;
  opt.step(); // v = 1, w = 0.5
  net.layers()[0].grad_weights()(0, 0) = 1.0;
  opt.step(); // v = 1.9, w = 0.5 - 0.95
  EXPECT_DOUBLE_EQ(net.layers()[0].weights()(0, 0), -0.45);
}

TEST(nn_normalizer, batches_merge_to_the_moments_of_all_samples) {
  matrix all(2, 6);
  all << 1, 2, 3, 4, 5, 6, -1, 0, 4, 4, 2, 9;
  imrl::nn::running_moments m(2);
  m.update(all.leftCols(2));
  m.update(all.middleCols(2, 3));
  m.update(all.rightCols(1));
  const Eigen::VectorXd mean = all.rowwise().mean();
  EXPECT_NEAR(m.mean()[0], mean[0], 1e-12);
  EXPECT_NEAR(m.mean()[1], mean[1], 1e-12);
  EXPECT_NEAR(m.variance(0), (all.row(0).array() - mean[0]).square().mean(), 1e-12);
  EXPECT_NEAR(m.variance(1), (all.row(1).array() - mean[1]).square().mean(), 1e-12);
  EXPECT_EQ(m.count(), 6.0);

  imrl::nn::running_moments scalar(1);
  for (double v : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) scalar.update(v);
  EXPECT_NEAR(scalar.variance(0), 35.0 / 12.0, 1e-12);
}

TEST(nn_normalizer, whitens_and_clips) {
  imrl::nn::running_normalizer<double> norm(1, 1.5);
  matrix seen(1, 4);
  seen << 0, 2, 4, 6; // mean 3, variance 5
  norm.update(seen);
  matrix x(1, 3), out(1, 3);
  x << 3, 5, 30;
  norm.normalize(x, out);
  EXPECT_NEAR(out(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(out(0, 1), 2.0 / std::sqrt(5.0 + 1e-8), 1e-12);
  EXPECT_EQ(out(0, 2), 1.5);
}

TEST(nn_steps, forward_backward_and_optimiser_steps_allocate_nothing) {
  imrl::nn::mlp<float> net(16, {{64, activation::relu}, {64, activation::relu}, {32, activation::identity}}, 8);
  imrl::rng random(1);
  net.init(random, imrl::nn::initialisation::orthogonal, std::sqrt(2.0));
  imrl::nn::adam<float> opt(net, {});
  imrl::nn::running_normalizer<float> norm(16);
  imrl::nn::matrix<float> x = imrl::nn::matrix<float>::Random(16, 8);
  imrl::nn::matrix<float> whitened(16, 8);
  imrl::nn::matrix<float> grad(32, 8);
  const auto one_step_of_each_batch_size = [&] {
    for (int batch : {1, 8, 3}) {
      norm.update(x.leftCols(batch));
      auto w = whitened.leftCols(batch);
      norm.normalize(x.leftCols(batch), w);
      auto y = net.forward(w);
      grad.leftCols(batch) = y;
      net.backward(grad.leftCols(batch));
      opt.step();
    }
  };
  Eigen::internal::set_is_malloc_allowed(false);
  // The guard is live: an allocation inside it throws.
  EXPECT_THROW(imrl::nn::vector<float>(10), std::runtime_error);
  EXPECT_NO_THROW(one_step_of_each_batch_size());
  Eigen::internal::set_is_malloc_allowed(true);
}

} // namespace
