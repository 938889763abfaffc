// SE(3) rigid transforms T_a_b = (R, t), p_a = R p_b + t. Tangent ξ = [ω; ρ] (rotation first, as in
// GTSAM), right perturbation T ⊕ ξ = T·Exp(ξ).
#pragma once

#include <strata/core/so3.hpp>

namespace strata {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

class SE3 {
 public:
  static constexpr int kDim = 6;
  using Tangent = Vector6;

  SE3() : t_(Vector3::Zero()) {}
  SE3(const SO3& R, const Vector3& t) : R_(R), t_(t) {}
  SE3(const Eigen::Quaterniond& q, const Vector3& t) : R_(q), t_(t) {}
  /// From a 4×4 homogeneous matrix (the rotation block is re-orthonormalised).
  explicit SE3(const Eigen::Matrix4d& T) : R_(Matrix3(T.topLeftCorner<3, 3>())), t_(T.topRightCorner<3, 1>()) {}

  static SE3 identity() { return SE3(); }

  const SO3& rotation() const { return R_; }
  const Vector3& translation() const { return t_; }
  Eigen::Quaterniond quaternion() const { return R_.quaternion(); }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R_.matrix();
    T.topRightCorner<3, 1>() = t_;
    return T;
  }

  /// [ω; ρ]^ as a 4×4 matrix.
  static Eigen::Matrix4d hat(const Vector6& xi) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m.topLeftCorner<3, 3>() = hat3(xi.head<3>());
    m.topRightCorner<3, 1>() = xi.tail<3>();
    return m;
  }
  static Vector6 vee(const Eigen::Matrix4d& m) {
    Vector6 xi;
    xi << vee3(m.topLeftCorner<3, 3>()), m.topRightCorner<3, 1>();
    return xi;
  }

  /// Exp([ω; ρ]) = (Exp ω, Jl(ω) ρ)  (Barfoot, "State Estimation for Robotics", eq. 7.83).
  static SE3 exp(const Vector6& xi) {
    const Vector3 w = xi.head<3>();
    return SE3(SO3::exp(w), SO3::leftJacobian(w) * xi.tail<3>());
  }
  /// Log(T) = [ω; Jl(ω)⁻¹ t], ω = Log R.
  Vector6 log() const {
    const Vector3 w = R_.log();
    Vector6 xi;
    xi << w, SO3::leftJacobianInverse(w) * t_;
    return xi;
  }

  SE3 inverse() const {
    const SO3 Ri = R_.inverse();
    return SE3(Ri, -(Ri * t_));
  }
  SE3 operator*(const SE3& o) const { return SE3(R_ * o.R_, R_ * o.t_ + t_); }
  Vector3 operator*(const Vector3& p) const { return R_ * p + t_; }

  /// Adj(T) = [[R, 0], [t^ R, R]] in [ω; ρ] order: T·Exp(ξ)·T⁻¹ = Exp(Adj·ξ).
  Matrix6 Adj() const {
    const Matrix3 R = R_.matrix();
    Matrix6 A;
    A << R, Matrix3::Zero(), hat3(t_) * R, R;
    return A;
  }

  /// Jacobians w.r.t. right perturbations: d(A·B)/dA = Adj(B⁻¹), d(A·B)/dB = I.
  SE3 compose(const SE3& b, Matrix6* H_this, Matrix6* H_b) const {
    if (H_this) *H_this = b.inverse().Adj();
    if (H_b) H_b->setIdentity();
    return *this * b;
  }
  /// d(T⁻¹)/dT = −Adj(T).
  SE3 inverse(Matrix6* H) const {
    if (H) *H = -Adj();
    return inverse();
  }
  /// T·p with d/dT = [−R p^, R] and d/dp = R.
  Vector3 act(const Vector3& p, Eigen::Matrix<double, 3, 6>* H_T, Matrix3* H_p) const {
    const Matrix3 R = R_.matrix();
    if (H_T) {
      H_T->leftCols<3>() = -R * hat3(p);
      H_T->rightCols<3>() = R;
    }
    if (H_p) *H_p = R;
    return R * p + t_;
  }

  /// Barfoot's Q(ρ, φ), the off-diagonal block of the SE(3) left Jacobian (eq. 7.86b).
  static Matrix3 leftJacobianQ(const Vector3& rho, const Vector3& phi) {
    const Matrix3 P = hat3(phi), Rh = hat3(rho);
    const double t2 = phi.squaredNorm();
    double a, b, c;
    if (t2 < 1e-6) {
      // Taylor expansions of the coefficients below.
      a = 1.0 / 6.0 - t2 / 120.0;
      b = 1.0 / 24.0 - t2 / 720.0;
      c = 1.0 / 120.0 - t2 / 2520.0;
    } else {
      const double t = std::sqrt(t2), s = std::sin(t), co = std::cos(t);
      a = (t - s) / (t2 * t);
      b = (t2 + 2.0 * co - 2.0) / (2.0 * t2 * t2);
      c = (2.0 * t - 3.0 * s + t * co) / (2.0 * t2 * t2 * t);
    }
    const Matrix3 PR = P * Rh, RP = Rh * P, PRP = PR * P;
    return 0.5 * Rh + a * (PR + RP + PRP) + b * (P * PR + RP * P - 3.0 * PRP) + c * (PRP * P + P * PRP);
  }

  /// Right Jacobian of Exp in [ω; ρ] order: [[Jr(ω), 0], [Q(−ρ, −ω), Jr(ω)]].
  static Matrix6 rightJacobian(const Vector6& xi) {
    const Vector3 w = xi.head<3>(), r = xi.tail<3>();
    const Matrix3 J = SO3::rightJacobian(w);
    Matrix6 H;
    H << J, Matrix3::Zero(), leftJacobianQ(-r, -w), J;
    return H;
  }
  /// [[Jr⁻¹, 0], [−Jr⁻¹ Q Jr⁻¹, Jr⁻¹]].
  static Matrix6 rightJacobianInverse(const Vector6& xi) {
    const Vector3 w = xi.head<3>(), r = xi.tail<3>();
    const Matrix3 Ji = SO3::rightJacobianInverse(w);
    Matrix6 H;
    H << Ji, Matrix3::Zero(), -Ji * leftJacobianQ(-r, -w) * Ji, Ji;
    return H;
  }
  static Matrix6 leftJacobian(const Vector6& xi) { return rightJacobian(-xi); }
  static Matrix6 leftJacobianInverse(const Vector6& xi) { return rightJacobianInverse(-xi); }

  static SE3 exp(const Vector6& xi, Matrix6* H) {
    if (H) *H = rightJacobian(xi);
    return exp(xi);
  }
  Vector6 log(Matrix6* H) const {
    const Vector6 xi = log();
    if (H) *H = rightJacobianInverse(xi);
    return xi;
  }

  SE3 retract(const Vector6& d) const { return *this * exp(d); }
  Vector6 localCoordinates(const SE3& other) const { return (inverse() * other).log(); }

  bool isApprox(const SE3& other, double tol = 1e-9) const {
    return localCoordinates(other).norm() < tol;
  }

 private:
  SO3 R_;
  Vector3 t_;
};

/// The pose a fraction `s` of the way from `a` to `b` along the geodesic of SE(3):
/// a·Exp(s·Log(a⁻¹·b)) (constant body-frame twist; s = 0 gives a, s = 1 gives b, s outside [0, 1]
/// extrapolates). The rotation is the slerp of a's and b's; the translation follows the screw
/// motion, not the straight line between the positions (the two agree to first order in the
/// rotation angle).
inline SE3 interpolate(const SE3& a, const SE3& b, double s) {
  return a * SE3::exp(s * (a.inverse() * b).log());
}

}  // namespace strata
