#pragma once
/// A multilayer perceptron: a stack of dense layers, its forward pass, its backward pass (dL/dx is
/// returned too, for a loss that trains what feeds the network, as an ICM encoder), and its
/// initialisation from a seeded stream.

#include <imrl/nn/dense.hpp>
#include <imrl/nn/init.hpp>

#include <initializer_list>
#include <span>
#include <stdexcept>
#include <vector>

namespace imrl::nn {

/// One layer of an MLP: its width and its activation.
struct layer_shape {
  index outputs;
  activation f;
};

enum class initialisation : std::uint8_t {
  glorot_uniform, ///< Glorot & Bengio 2010, gain 1
  orthogonal,     ///< Saxe et al. 2014, with the gain given
};

template <class T> class mlp {
public:
  /// `inputs` features into the layers in order (the last is the output), for batches of at most
  /// `max_batch` samples.
  mlp(index inputs, std::span<const layer_shape> layers, index max_batch = 1) : inputs_(inputs) {
    if (layers.empty()) throw std::invalid_argument("mlp: at least one layer");
    index width = inputs;
    layers_.reserve(layers.size());
    for (const layer_shape& l : layers) {
      layers_.emplace_back(width, l.outputs, l.f, max_batch);
      width = l.outputs;
    }
  }
  mlp(index inputs, std::initializer_list<layer_shape> layers, index max_batch = 1)
      : mlp(inputs, std::span<const layer_shape>(layers.begin(), layers.size()), max_batch) {}

  /// Draws every weight from `random` (layer by layer, in order) and sets every bias to zero.
  void init(rng& random, initialisation scheme, double gain = 1.0) {
    for (dense<T>& l : layers_) {
      if (scheme == initialisation::orthogonal) init_orthogonal(l.weights(), random, gain);
      else init_glorot_uniform(l.weights(), random, gain);
      l.bias().setZero();
    }
  }

  [[nodiscard]] index inputs() const noexcept { return inputs_; }
  [[nodiscard]] index outputs() const noexcept { return layers_.back().outputs(); }
  [[nodiscard]] index max_batch() const noexcept { return layers_.front().max_batch(); }

  /// The network's output for the samples of `x` (inputs x n), valid until the next forward.
  batch_block<T> forward(const batch_view<T>& x) {
    const index n = x.cols();
    layers_.front().forward(x);
    for (std::size_t i = 1; i < layers_.size(); ++i) layers_[i].forward(layers_[i - 1].output(n));
    return layers_.back().output(n);
  }

  /// Given dL/d(output) for the last forward, accumulates every layer's gradients and returns
  /// dL/dx (inputs x n), valid until the next backward.
  batch_block<T> backward(const batch_view<T>& grad_output) {
    const index n = grad_output.cols();
    layers_.back().backward(grad_output);
    for (std::size_t i = layers_.size() - 1; i-- > 0;) layers_[i].backward(layers_[i + 1].input_gradient(n));
    return layers_.front().input_gradient(n);
  }

  void zero_grad() noexcept {
    for (dense<T>& l : layers_) l.zero_grad();
  }

  [[nodiscard]] std::span<dense<T>> layers() noexcept { return layers_; }
  [[nodiscard]] std::span<const dense<T>> layers() const noexcept { return layers_; }

private:
  index inputs_;
  std::vector<dense<T>> layers_;
};

} // namespace imrl::nn
