// Gaussian noise models, whitening r ↦ L r with LᵀL = Σ⁻¹ (L upper triangular, the Cholesky factor
// of the information matrix), plus an optional robust kernel on the whitened residual.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <stdexcept>
#include <string>

#include <strata/core/robust_kernel.hpp>

namespace strata {

class NoiseModel {
 public:
  enum class Kind { kIsotropic, kDiagonal, kFull };

  NoiseModel() = default;

  /// σ·I.
  static NoiseModel isotropic(int dim, double sigma);
  /// diag(σ₁², …, σₙ²).
  static NoiseModel diagonal(const Eigen::VectorXd& sigmas);
  static NoiseModel covariance(const Eigen::MatrixXd& cov);
  static NoiseModel information(const Eigen::MatrixXd& info);
  /// Unit noise: the residual is whitened already.
  static NoiseModel unit(int dim) { return isotropic(dim, 1.0); }

  /// The same Gaussian with a robust kernel.
  NoiseModel robust(const RobustKernel& kernel) const {
    NoiseModel m = *this;
    m.kernel_ = kernel;
    return m;
  }

  int dim() const { return dim_; }
  Kind kind() const { return kind_; }
  const RobustKernel& kernel() const { return kernel_; }
  /// L with LᵀL = Σ⁻¹.
  Eigen::MatrixXd sqrtInformation() const;
  Eigen::MatrixXd information() const {
    const Eigen::MatrixXd L = sqrtInformation();
    return L.transpose() * L;
  }
  Eigen::MatrixXd covariance() const { return information().inverse(); }

  /// r ← L r and J ← L J (J has dim() rows).
  template <class R, class J>
  void whitenInPlace(Eigen::MatrixBase<R>& r, Eigen::MatrixBase<J>& jac) const {
    whitenInPlace(r);
    whitenInPlace(jac);
  }
  /// M ← L M for any matrix with dim() rows. With a compile-time row count the product is unrolled
  /// on a fixed-size view of L (Eigen's general triangular product allocates and dominates the cost
  /// of a small factor otherwise).
  template <class M>
  void whitenInPlace(Eigen::MatrixBase<M>& m) const {
    switch (kind_) {
      case Kind::kIsotropic: m *= inv_sigmas_(0); break;
      case Kind::kDiagonal: m = inv_sigmas_.asDiagonal() * m; break;
      case Kind::kFull: {
        constexpr int N = M::RowsAtCompileTime;
        if constexpr (N != Eigen::Dynamic) {
          const Eigen::Map<const Eigen::Matrix<double, N, N>> L(sqrt_info_.data());
          m = L.lazyProduct(m).eval();
        } else {
          m = sqrt_info_.triangularView<Eigen::Upper>() * m;
        }
        break;
      }
    }
  }

  /// Applies the robust kernel to a whitened residual / Jacobian pair (scales both by √ρ'(s)) and
  /// returns the cost ½ρ(s).
  template <class R, class J>
  double robustifyInPlace(Eigen::MatrixBase<R>& r, Eigen::MatrixBase<J>& jac) const {
    const double s = r.squaredNorm();
    if (!kernel_.active()) return 0.5 * s;
    const double sw = std::sqrt(kernel_.weight(s));
    r *= sw;
    jac *= sw;
    return 0.5 * kernel_.rho(s);
  }
  /// ½ρ(‖r_w‖²) of an already whitened residual.
  double cost(double squared_whitened_norm) const { return 0.5 * kernel_.rho(squared_whitened_norm); }

 private:
  Kind kind_ = Kind::kIsotropic;
  int dim_ = 0;
  Eigen::VectorXd inv_sigmas_;
  Eigen::MatrixXd sqrt_info_;
  RobustKernel kernel_;
};

}  // namespace strata
