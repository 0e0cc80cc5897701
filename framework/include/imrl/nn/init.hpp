#pragma once
/// Weight initialisation drawn from a plugin's own seeded stream (imrl::rng), never from a global
/// generator, so a network starts the same on every machine and standard library.

#include <imrl/nn/matrix.hpp>
#include <imrl/random.hpp>

#include <Eigen/QR>

#include <cmath>
#include <numbers>

namespace imrl::nn {

/// A standard normal draw (Box-Muller on two uniform draws; the second value is not kept, so each
/// call consumes exactly two draws of `random`).
inline double standard_normal(rng& random) noexcept {
  const double u1 = 1.0 - random.uniform(); // in (0, 1]: log stays finite
  const double u2 = random.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// Glorot (Xavier) uniform: each weight from U(-a, a), a = gain * sqrt(6 / (fan_in + fan_out))
/// (Glorot & Bengio 2010), drawn in column-major order. `w` is outputs x inputs.
template <class T> void init_glorot_uniform(matrix<T>& w, rng& random, double gain = 1.0) {
  const double a = gain * std::sqrt(6.0 / static_cast<double>(w.rows() + w.cols()));
  for (index j = 0; j < w.cols(); ++j)
    for (index i = 0; i < w.rows(); ++i) w(i, j) = static_cast<T>(a * (2.0 * random.uniform() - 1.0));
}

/// Orthogonal (Saxe, McClelland & Ganguli 2014; PyTorch's orthogonal_): the Q factor of a Gaussian
/// matrix with the signs of R's diagonal folded in, times `gain`; rows orthonormal when there are
/// fewer rows than columns, columns otherwise. RND's reference uses gain sqrt(2).
template <class T> void init_orthogonal(matrix<T>& w, rng& random, double gain = 1.0) {
  const bool wide = w.rows() < w.cols();
  const index rows = wide ? w.cols() : w.rows();
  const index cols = wide ? w.rows() : w.cols();
  Eigen::MatrixXd gaussian(rows, cols);
  for (index j = 0; j < cols; ++j)
    for (index i = 0; i < rows; ++i) gaussian(i, j) = standard_normal(random);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussian);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
  const Eigen::MatrixXd r = qr.matrixQR().topRows(cols).template triangularView<Eigen::Upper>();
  for (index j = 0; j < cols; ++j)
    if (r(j, j) < 0) q.col(j) = -q.col(j);
  q *= gain;
  if (wide) w = q.transpose().cast<T>();
  else w = q.cast<T>();
}

} // namespace imrl::nn
