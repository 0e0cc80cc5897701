#pragma once
/// A fully connected layer y = f(W x + b) over a batch (one sample per column), with the backward
/// pass that accumulates dL/dW and dL/db and returns dL/dx. Every buffer is sized once for the
/// largest batch, so forward and backward never allocate.

#include <imrl/nn/activation.hpp>
#include <imrl/nn/matrix.hpp>

#include <cassert>
#include <stdexcept>

namespace imrl::nn {

template <class T> class dense {
public:
  /// A layer from `inputs` to `outputs` units, for batches of at most `max_batch` samples. Weights
  /// and bias start at zero: initialise them (init.hpp) before use.
  dense(index inputs, index outputs, activation f, index max_batch)
      : f_(f), w_(matrix<T>::Zero(outputs, inputs)), b_(vector<T>::Zero(outputs)), grad_w_(matrix<T>::Zero(outputs, inputs)),
        grad_b_(vector<T>::Zero(outputs)), x_(inputs, max_batch), y_(outputs, max_batch), delta_(outputs, max_batch),
        grad_x_(inputs, max_batch) {
    if (inputs <= 0 || outputs <= 0 || max_batch <= 0)
      throw std::invalid_argument("dense layer: inputs, outputs and max_batch must be positive");
  }

  [[nodiscard]] index inputs() const noexcept { return w_.cols(); }
  [[nodiscard]] index outputs() const noexcept { return w_.rows(); }
  [[nodiscard]] index max_batch() const noexcept { return x_.cols(); }
  [[nodiscard]] activation function() const noexcept { return f_; }

  /// y = f(W x + b) for the samples of `x` (inputs x n, n <= max_batch). The result views this
  /// layer's buffer and stays valid until the next forward.
  batch_block<T> forward(const batch_view<T>& x) {
    assert(x.rows() == inputs() && x.cols() <= max_batch());
    const index n = x.cols();
    x_.leftCols(n) = x;
    auto y = y_.leftCols(n);
    y.noalias() = w_ * x_.leftCols(n);
    y.colwise() += b_;
    apply<T>(f_, y);
    return y;
  }

  /// Given dL/dy for the samples of the last forward (outputs x n), adds dL/dW and dL/db to the
  /// gradients (summed over the batch) and returns dL/dx (inputs x n), valid until the next backward.
  batch_block<T> backward(const batch_view<T>& grad_y) {
    const index n = grad_y.cols();
    assert(grad_y.rows() == outputs() && n <= max_batch());
    auto delta = delta_.leftCols(n);
    delta = grad_y;
    apply_derivative<T>(f_, delta, y_.leftCols(n));
    if (n == 1) {
      // One sample: a rank-one update, which Eigen's general product would pack and block for.
      grad_w_.noalias() += delta.col(0) * x_.col(0).transpose();
      grad_b_ += delta.col(0);
    } else {
      grad_w_.noalias() += delta * x_.leftCols(n).transpose();
      grad_b_ += delta.rowwise().sum();
    }
    auto grad_x = grad_x_.leftCols(n);
    grad_x.noalias() = w_.transpose() * delta;
    return grad_x;
  }

  /// The output of the last forward, for its `n` samples.
  [[nodiscard]] batch_block<T> output(index n) noexcept { return y_.leftCols(n); }
  /// dL/dx of the last backward, for its `n` samples.
  [[nodiscard]] batch_block<T> input_gradient(index n) noexcept { return grad_x_.leftCols(n); }

  void zero_grad() noexcept {
    grad_w_.setZero();
    grad_b_.setZero();
  }

  [[nodiscard]] matrix<T>& weights() noexcept { return w_; }
  [[nodiscard]] const matrix<T>& weights() const noexcept { return w_; }
  [[nodiscard]] vector<T>& bias() noexcept { return b_; }
  [[nodiscard]] const vector<T>& bias() const noexcept { return b_; }
  [[nodiscard]] matrix<T>& grad_weights() noexcept { return grad_w_; }
  [[nodiscard]] const matrix<T>& grad_weights() const noexcept { return grad_w_; }
  [[nodiscard]] vector<T>& grad_bias() noexcept { return grad_b_; }
  [[nodiscard]] const vector<T>& grad_bias() const noexcept { return grad_b_; }

private:
  activation f_;
  matrix<T> w_;      // outputs x inputs
  vector<T> b_;      // outputs
  matrix<T> grad_w_; // dL/dW, accumulated until zero_grad
  vector<T> grad_b_;
  matrix<T> x_;      // the last forward's input, for dL/dW
  matrix<T> y_;      // the last forward's output, for f'
  matrix<T> delta_;  // dL/dz of the last backward
  matrix<T> grad_x_; // dL/dx of the last backward
};

} // namespace imrl::nn
