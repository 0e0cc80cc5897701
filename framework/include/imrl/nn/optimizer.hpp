#pragma once
/// Optimisers over an MLP's accumulated gradients: plain SGD (with optional momentum) and Adam
/// (Kingma & Ba 2015, with PyTorch's defaults). Their state is sized once, when they are made for a
/// network, so a step never allocates. A step applies the gradients and zeroes them.

#include <imrl/nn/mlp.hpp>

#include <cmath>
#include <vector>

#if defined(__SSE__)
#define IMRL_NN_X86 1
#include <xmmintrin.h>
#else
#define IMRL_NN_X86 0
#endif

namespace imrl::nn {

/// While alive, this thread's float arithmetic flushes subnormal results and inputs to zero (x86's
/// FTZ and DAZ, as torch.set_flush_denormal(True)); the previous mode comes back at its end. An
/// optimiser's moments decay geometrically where a weight's gradient stays zero (a dead ReLU), into
/// the subnormal range, where each operation on them costs tens of cycles: measured on the RND
/// predictor's step, 9 us instead of 15. What is flushed is below 1.2e-38 and moves no weight.
class subnormals_flushed {
public:
#if IMRL_NN_X86
  subnormals_flushed() noexcept : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | ftz_daz); }
  ~subnormals_flushed() { _mm_setcsr(saved_); }
#else
  subnormals_flushed() noexcept = default;
#endif
  subnormals_flushed(const subnormals_flushed&) = delete;
  subnormals_flushed& operator=(const subnormals_flushed&) = delete;

private:
#if IMRL_NN_X86
  static constexpr unsigned ftz_daz = 0x8040U; // MXCSR bits 15 and 6
  unsigned saved_;
#endif
};

namespace detail {

template <class T> struct adam_constants {
  T lr, eps, b1, b2, one_minus_b1, one_minus_b2;
};

/// Adam's update of `n` weights in one pass, which also zeroes their gradients. Element by element
/// with no reduction, so any vector width gives the same bits (sqrt and division are correctly
/// rounded; no multiply-add is fused where the instruction set has none).
template <class T>
[[gnu::always_inline]] inline void adam_kernel(T* __restrict theta, T* __restrict g, T* __restrict m, T* __restrict v,
                                               index n, const adam_constants<T>& c) {
  for (index i = 0; i < n; ++i) {
    const T gi = g[i];
    const T mi = c.b1 * m[i] + c.one_minus_b1 * gi;
    const T vi = c.b2 * v[i] + c.one_minus_b2 * (gi * gi);
    m[i] = mi;
    v[i] = vi;
    theta[i] -= c.lr * mi / (std::sqrt(vi) + c.eps);
    g[i] = T(0);
  }
}

#if IMRL_NN_X86 && defined(__GNUC__)
// The same loop compiled for AVX2 (without FMA), chosen at run time: square roots and divisions,
// the step's cost, go eight at a time instead of four. A portable build assumes only SSE2.
template <class T>
[[gnu::target("avx2")]] void adam_kernel_avx2(T* __restrict theta, T* __restrict g, T* __restrict m,
                                              T* __restrict v, index n, const adam_constants<T>& c) {
  adam_kernel(theta, g, m, v, n, c);
}
#endif

template <class T> void adam_update(T* theta, T* g, T* m, T* v, index n, const adam_constants<T>& c) {
#if IMRL_NN_X86 && defined(__GNUC__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) {
    adam_kernel_avx2(theta, g, m, v, n, c);
    return;
  }
#endif
  adam_kernel(theta, g, m, v, n, c);
}

} // namespace detail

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
    const subnormals_flushed flushed;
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
    const subnormals_flushed flushed;
    ++t_;
    const double correction1 = 1.0 - std::pow(s_.beta1, static_cast<double>(t_));
    const double root_correction2 = std::sqrt(1.0 - std::pow(s_.beta2, static_cast<double>(t_)));
    const T lr = static_cast<T>(s_.learning_rate * root_correction2 / correction1);
    const T eps = static_cast<T>(s_.epsilon * root_correction2);
    const T b1 = static_cast<T>(s_.beta1);
    const T b2 = static_cast<T>(s_.beta2);
    const detail::adam_constants<T> c{lr, eps, b1, b2, T(1) - b1, T(1) - b2};
    for (std::size_t i = 0; i < m_w_.size(); ++i) {
      dense<T>& l = net_.layers()[i];
      detail::adam_update(l.weights().data(), l.grad_weights().data(), m_w_[i].data(), v_w_[i].data(),
                          l.weights().size(), c);
      detail::adam_update(l.bias().data(), l.grad_bias().data(), m_b_[i].data(), v_b_[i].data(), l.bias().size(), c);
    }
  }

  [[nodiscard]] std::int64_t steps() const noexcept { return t_; }

private:
  mlp<T>& net_;
  settings s_;
  std::int64_t t_ = 0;
  std::vector<matrix<T>> m_w_, v_w_;
  std::vector<vector<T>> m_b_, v_b_;
};

} // namespace imrl::nn
