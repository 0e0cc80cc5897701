#pragma once
/// Running statistics for whitening inputs and scaling rewards, as RND's reference does
/// (RunningMeanStd): a mean and variance over every sample seen, merged batch by batch with Chan et
/// al.'s parallel update, kept in double whatever the network's scalar.

#include <imrl/nn/matrix.hpp>

#include <cmath>
#include <stdexcept>

namespace imrl::nn {

/// Per-dimension running mean and (population) variance.
class running_moments {
public:
  explicit running_moments(index dims)
      : mean_(Eigen::VectorXd::Zero(dims)), m2_(Eigen::VectorXd::Zero(dims)), batch_mean_(dims), batch_m2_(dims) {
    if (dims <= 0) throw std::invalid_argument("running_moments: dims must be positive");
  }

  /// Adds the samples of `batch` (dims x n, any scalar). Allocates nothing.
  template <class Derived> void update(const Eigen::MatrixBase<Derived>& batch) {
    const auto n = static_cast<double>(batch.cols());
    if (n == 0) return;
    batch_mean_ = batch.template cast<double>().rowwise().sum() / n;
    batch_m2_ = (batch.template cast<double>().colwise() - batch_mean_).rowwise().squaredNorm();
    const double total = count_ + n;
    batch_mean_ -= mean_; // now the difference of the means
    mean_ += batch_mean_ * (n / total);
    m2_ += batch_m2_ + batch_mean_.cwiseProduct(batch_mean_) * (count_ * n / total);
    count_ = total;
  }

  /// Adds one value (dims == 1), without building a matrix.
  void update(double x) {
    const double total = count_ + 1.0;
    const double delta = x - mean_[0];
    mean_[0] += delta / total;
    m2_[0] += delta * (x - mean_[0]);
    count_ = total;
  }

  [[nodiscard]] index dims() const noexcept { return mean_.size(); }
  [[nodiscard]] double count() const noexcept { return count_; }
  [[nodiscard]] const Eigen::VectorXd& mean() const noexcept { return mean_; }
  /// The population variance of dimension i over what was seen (0 before anything).
  [[nodiscard]] double variance(index i) const noexcept { return count_ > 0 ? m2_[i] / count_ : 0.0; }

private:
  Eigen::VectorXd mean_;
  Eigen::VectorXd m2_; // sum of squared deviations from the mean
  Eigen::VectorXd batch_mean_, batch_m2_; // scratch of update()
  double count_ = 0.0;
};

/// Whitens observations: (x - mean) / sqrt(var + epsilon), clipped to [-clip, clip] (RND: clip 5).
template <class T> class running_normalizer {
public:
  running_normalizer(index dims, double clip = 5.0, double epsilon = 1e-8)
      : moments_(dims), clip_(clip), epsilon_(epsilon), scale_(vector<T>::Ones(dims)), shift_(vector<T>::Zero(dims)) {}

  /// Adds the samples of `batch` to the statistics and refreshes the whitening.
  template <class Derived> void update(const Eigen::MatrixBase<Derived>& batch) {
    moments_.update(batch);
    for (index i = 0; i < moments_.dims(); ++i) {
      scale_[i] = static_cast<T>(1.0 / std::sqrt(moments_.variance(i) + epsilon_));
      shift_[i] = static_cast<T>(moments_.mean()[i]);
    }
  }

  /// Writes the whitened, clipped `x` into `out` (same shape).
  template <class In, class Out> void normalize(const Eigen::MatrixBase<In>& x, Eigen::MatrixBase<Out>& out) const {
    const T c = static_cast<T>(clip_);
    out.derived() = ((x.template cast<T>().colwise() - shift_).array().colwise() * scale_.array()).cwiseMax(-c).cwiseMin(c).matrix();
  }

  [[nodiscard]] const running_moments& moments() const noexcept { return moments_; }

private:
  running_moments moments_;
  double clip_;
  double epsilon_;
  vector<T> scale_; // 1 / sqrt(var + epsilon)
  vector<T> shift_; // the mean
};

} // namespace imrl::nn
