#pragma once
/// The Eigen types of the small networks, declared once: one sample per column, as in MiniDNN, so a
/// mini-batch is a matrix of `batch` columns and a single transition a matrix of one column.

#include <Eigen/Core>

#include <cstdint>

// Linking imrl::nn sets it; a file that includes Eigen before imrl/nn without it gets Eigen's default.
#if EIGEN_FAST_MATH
#error "imrl/nn needs EIGEN_FAST_MATH=0 (link the imrl::nn target): Eigen's fast float sqrt differs between CPU makers"
#endif

namespace imrl::nn {

using index = Eigen::Index;
template <class T> using matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <class T> using vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
/// A read-only view of a batch: any matrix, block or map of the right scalar, without a copy.
template <class T> using batch_view = Eigen::Ref<const matrix<T>>;
/// The first `n` columns of a buffer sized for the largest batch: writing through it never allocates.
template <class T> using batch_block = Eigen::Block<matrix<T>, Eigen::Dynamic, Eigen::Dynamic, true>;

} // namespace imrl::nn
