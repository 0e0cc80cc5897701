#pragma once
/// Activation functions of a dense layer, with their derivatives written in terms of the layer's
/// output, so that a layer keeps only its output for the backward pass.

#include <imrl/nn/matrix.hpp>

#include <string_view>

namespace imrl::nn {

enum class activation : std::uint8_t {
  identity,
  relu, ///< max(0, z)
  tanh, ///< tanh(z)
  elu,  ///< z for z > 0, exp(z) - 1 otherwise (alpha 1, as Clevert et al. 2016 and PyTorch's default)
};

/// Applies `f` to `z` in place.
template <class T, class Block> void apply(activation f, Block&& z) {
  switch (f) {
  case activation::identity:
    break;
  case activation::relu:
    z = z.cwiseMax(T(0));
    break;
  case activation::tanh:
    z = z.array().tanh().matrix();
    break;
  case activation::elu:
    z = (z.array() > T(0)).select(z.array(), z.array().exp() - T(1)).matrix();
    break;
  }
}

/// Multiplies `grad` (dL/dy) in place by f'(z), expressed through y = f(z): relu' = [y > 0],
/// tanh' = 1 - y^2, elu' = 1 for y > 0 and y + 1 otherwise.
template <class T, class Block, class Output> void apply_derivative(activation f, Block&& grad, const Output& y) {
  switch (f) {
  case activation::identity:
    break;
  case activation::relu:
    grad = (y.array() > T(0)).select(grad.array(), T(0)).matrix();
    break;
  case activation::tanh:
    grad = (grad.array() * (T(1) - y.array().square())).matrix();
    break;
  case activation::elu:
    grad = (y.array() > T(0)).select(grad.array(), grad.array() * (y.array() + T(1))).matrix();
    break;
  }
}

/// The activation named `name` ("identity", "relu", "tanh", "elu"), or false when there is none.
inline bool parse_activation(std::string_view name, activation& out) noexcept {
  if (name == "identity") out = activation::identity;
  else if (name == "relu") out = activation::relu;
  else if (name == "tanh") out = activation::tanh;
  else if (name == "elu") out = activation::elu;
  else return false;
  return true;
}

} // namespace imrl::nn
