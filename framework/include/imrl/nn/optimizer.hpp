#pragma once
/// Optimisers over an MLP's accumulated gradients: plain SGD (with optional momentum) and Adam
/// (Kingma & Ba 2015, with PyTorch's defaults). Their state is sized once, when they are made for a
/// network, so a step never allocates. A step applies the gradients and zeroes them.

#include <imrl/nn/mlp.hpp>

#include <cmath>
#include <vector>

namespace imrl::nn {

template <class T> class sgd {
public:
  struct settings {
    double learning_rate = 1e-2;
    double momentum = 0.0; ///< 0: plain gradient descent
  };

  sgd(mlp<T>& net, settings s) : net_(net), s_(s) {
    for (const dense<T>& l : net.layers()) {
      velocity_w_.push_back(matrix<T>::Zero(l.outputs(), l.inputs()));
      velocity_b_.push_back(vector<T>::Zero(l.outputs()));
    }
  }

  /// v <- momentum v + g; theta <- theta - lr v; then the gradients are zeroed.
  void step() {
    const T lr = static_cast<T>(s_.learning_rate);
    const T mu = static_cast<T>(s_.momentum);
    for (std::size_t i = 0; i < velocity_w_.size(); ++i) {
      dense<T>& l = net_.layers()[i];
      velocity_w_[i] = mu * velocity_w_[i] + l.grad_weights();
      velocity_b_[i] = mu * velocity_b_[i] + l.grad_bias();
      l.weights() -= lr * velocity_w_[i];
      l.bias() -= lr * velocity_b_[i];
      l.zero_grad();
    }
  }

private:
  mlp<T>& net_;
  settings s_;
  std::vector<matrix<T>> velocity_w_;
  std::vector<vector<T>> velocity_b_;
};

template <class T> class adam {
public:
  struct settings {
    double learning_rate = 1e-3;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double epsilon = 1e-8;
  };

  adam(mlp<T>& net, settings s) : net_(net), s_(s) {
    for (const dense<T>& l : net.layers()) {
      m_w_.push_back(matrix<T>::Zero(l.outputs(), l.inputs()));
      v_w_.push_back(matrix<T>::Zero(l.outputs(), l.inputs()));
      m_b_.push_back(vector<T>::Zero(l.outputs()));
      v_b_.push_back(vector<T>::Zero(l.outputs()));
    }
  }

  /// m <- b1 m + (1 - b1) g; v <- b2 v + (1 - b2) g^2;
  /// theta <- theta - lr_t m / (sqrt(v) + eps_t), with the bias corrections folded into
  /// lr_t = lr sqrt(1 - b2^t) / (1 - b1^t) and eps_t = eps sqrt(1 - b2^t): PyTorch's update
  /// rearranged (equal in exact arithmetic; one multiplication per weight fewer); then the
  /// gradients are zeroed.
  void step() {
    ++t_;
    const double correction1 = 1.0 - std::pow(s_.beta1, static_cast<double>(t_));
    const double root_correction2 = std::sqrt(1.0 - std::pow(s_.beta2, static_cast<double>(t_)));
    const T lr = static_cast<T>(s_.learning_rate * root_correction2 / correction1);
    const T eps = static_cast<T>(s_.epsilon * root_correction2);
    const T b1 = static_cast<T>(s_.beta1);
    const T b2 = static_cast<T>(s_.beta2);
    for (std::size_t i = 0; i < m_w_.size(); ++i) {
      dense<T>& l = net_.layers()[i];
      update(l.weights().array(), l.grad_weights().array(), m_w_[i].array(), v_w_[i].array(), lr, eps, b1, b2);
      update(l.bias().array(), l.grad_bias().array(), m_b_[i].array(), v_b_[i].array(), lr, eps, b1, b2);
      l.zero_grad();
    }
  }

  [[nodiscard]] std::int64_t steps() const noexcept { return t_; }

private:
  template <class P, class G, class M, class V>
  static void update(P&& theta, const G& g, M&& m, V&& v, T lr, T eps, T b1, T b2) {
    m = b1 * m + (T(1) - b1) * g;
    v = b2 * v + (T(1) - b2) * g.square();
    theta -= lr * m / (v.sqrt() + eps);
  }

  mlp<T>& net_;
  settings s_;
  std::int64_t t_ = 0;
  std::vector<matrix<T>> m_w_, v_w_;
  std::vector<vector<T>> m_b_, v_b_;
};

} // namespace imrl::nn
