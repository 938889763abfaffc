// The factor interface: a function of a few variables whose whitened residual r gives the cost
// ½‖r‖² (½ρ(‖r‖²) with a robust kernel). Virtual at this boundary only; concrete factors derive
// from NoiseModelFactor<R, Vars...> and write one typed `evaluate` with fixed-size Jacobians.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <strata/core/key.hpp>
#include <strata/core/manifold.hpp>
#include <strata/core/noise_model.hpp>
#include <strata/core/values.hpp>

namespace strata {

/// A factor linearised at a point: whitened residual b and Jacobian A = [A_1 … A_n], one column
/// block per key (in key order), so that the local cost is ½‖A δ + b‖².
struct LinearizedFactor {
  Eigen::VectorXd b;
  Eigen::MatrixXd A;
};

class Factor {
 public:
  explicit Factor(std::vector<Key> keys) : keys_(std::move(keys)) {}
  virtual ~Factor() = default;

  const std::vector<Key>& keys() const { return keys_; }
  /// Residual dimension.
  virtual int dim() const = 0;
  /// Fills `out` (reusing its storage) and returns the cost at `values`.
  virtual double linearize(const Values& values, LinearizedFactor& out) const = 0;
  /// ½ρ(‖r‖²) at `values`.
  virtual double error(const Values& values) const = 0;
  /// For messages: "BetweenFactor<SE3>".
  virtual std::string name() const { return "Factor"; }
  /// "BetweenFactor<SE3>(x1, x2)".
  std::string describe() const;

 protected:
  std::vector<Key> keys_;
};

using FactorPtr = std::shared_ptr<Factor>;

/// Base of factors with a fixed residual size R on variables of types Vars...: derived classes
/// implement `evaluate` (the unwhitened residual and, when asked, its Jacobians with respect to the
/// right-perturbation tangent of each variable); whitening and robust reweighting happen here.
template <int R, class... Vars>
class NoiseModelFactor : public Factor {
 public:
  static constexpr int kResidualDim = R;
  static constexpr int kNumVars = sizeof...(Vars);
  using Residual = Eigen::Matrix<double, R, 1>;
  template <class T>
  using Jacobian = Eigen::Matrix<double, R, Manifold<T>::kDim>;

  NoiseModelFactor(const NoiseModel& noise, const std::array<Key, sizeof...(Vars)>& keys)
      : Factor(std::vector<Key>(keys.begin(), keys.end())), noise_(noise) {
    if (noise.dim() != R)
      throw std::invalid_argument("factor has residual dimension " + std::to_string(R) +
                                  " but its noise model has dimension " + std::to_string(noise.dim()));
  }

  /// Unwhitened residual; each non-null H receives d r / d δ for that variable.
  virtual Residual evaluate(const Vars&... x, Jacobian<Vars>*... H) const = 0;

  int dim() const override { return R; }
  const NoiseModel& noiseModel() const { return noise_; }

  double linearize(const Values& values, LinearizedFactor& out) const override {
    return linearizeImpl(values, out, std::index_sequence_for<Vars...>{});
  }
  double error(const Values& values) const override {
    return errorImpl(values, std::index_sequence_for<Vars...>{});
  }

  /// Whitened residual (no robust kernel) and whitened Jacobians, from typed variables: what a
  /// wrapper for another solver (a ceres::CostFunction in the benchmarks) needs.
  Residual whitenedEvaluate(const Vars&... x, Jacobian<Vars>*... H) const {
    Residual r = evaluate(x..., H...);
    noise_.whitenInPlace(r);
    (whitenJacobian(H), ...);
    return r;
  }

 private:
  template <class J>
  void whitenJacobian(J* H) const {
    if (!H) return;
    Residual unused = Residual::Zero();
    noise_.whitenInPlace(unused, *H);
  }

  template <std::size_t... I>
  double linearizeImpl(const Values& values, LinearizedFactor& out, std::index_sequence<I...>) const {
    constexpr int kCols = (0 + ... + Manifold<Vars>::kDim);
    std::tuple<Jacobian<Vars>...> H;
    Residual r = evaluate(values.at<Vars>(keys_[I])..., &std::get<I>(H)...);
    Eigen::Matrix<double, R, kCols> A;
    int col = 0;
    ((A.template middleCols<Manifold<Vars>::kDim>(col) = std::get<I>(H), col += Manifold<Vars>::kDim), ...);
    noise_.whitenInPlace(r, A);
    const double cost = noise_.robustifyInPlace(r, A);
    // Element copies: GCC 12's -Warray-bounds misfires on Eigen's packet copy out of a 1 × 1 fixed
    // matrix (one-dimensional factors on a scalar).
    out.b.resize(R);
    out.A.resize(R, kCols);
    std::copy_n(r.data(), R, out.b.data());
    std::copy_n(A.data(), R * kCols, out.A.data());
    return cost;
  }

  template <std::size_t... I>
  double errorImpl(const Values& values, std::index_sequence<I...>) const {
    Residual r = evaluate(values.at<Vars>(keys_[I])..., static_cast<Jacobian<Vars>*>(nullptr)...);
    noise_.whitenInPlace(r);
    return noise_.cost(r.squaredNorm());
  }

  NoiseModel noise_;
};

}  // namespace strata
