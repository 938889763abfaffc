// SO(3): rotations as unit quaternions, with the Lie-group API of Sophus (exp, log, hat, vee, Adj)
// and right Jacobians. Conventions (../shared/CONVENTIONS.md): right perturbation R ⊕ δ = R·Exp(δ).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace strata {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

/// Skew-symmetric matrix [w]× with [w]× v = w × v.
inline Matrix3 hat3(const Vector3& w) {
  Matrix3 m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// Inverse of hat3: the vector of a skew-symmetric matrix (antisymmetric part of any matrix).
inline Vector3 vee3(const Matrix3& m) {
  return 0.5 * Vector3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

class SO3 {
 public:
  static constexpr int kDim = 3;
  using Tangent = Vector3;

  SO3() : q_(Eigen::Quaterniond::Identity()) {}
  /// Normalises `q`; the quaternion's sign is irrelevant.
  explicit SO3(const Eigen::Quaterniond& q) : q_(q.normalized()) {}
  /// Projects `R` onto SO(3) through the quaternion (R must be close to a rotation).
  explicit SO3(const Matrix3& R) : q_(Eigen::Quaterniond(R).normalized()) {}

  static SO3 identity() { return SO3(); }

  /// Exp(w) = I + sin θ/θ [w]× + (1 − cos θ)/θ² [w]×², computed through the quaternion
  /// q = (cos θ/2, sin(θ/2)/θ · w), with a Taylor series for θ → 0.
  static SO3 exp(const Vector3& w) {
    const double theta2 = w.squaredNorm();
    double real, imag_factor;
    if (theta2 < 1e-12) {
      real = 1.0 - theta2 / 8.0;
      imag_factor = 0.5 - theta2 / 48.0;
    } else {
      const double theta = std::sqrt(theta2);
      real = std::cos(0.5 * theta);
      imag_factor = std::sin(0.5 * theta) / theta;
    }
    SO3 r;
    r.q_ = Eigen::Quaterniond(real, imag_factor * w.x(), imag_factor * w.y(), imag_factor * w.z());
    return r;
  }

  /// Log(R) ∈ (−π, π]·axis. θ = 2·atan2(|v|, w) on the quaternion with w ≥ 0 is accurate both near
  /// zero and near π, where the matrix formula acos((tr R − 1)/2) loses all precision.
  Vector3 log() const {
    const Eigen::Quaterniond q = q_.w() < 0.0 ? Eigen::Quaterniond(-q_.coeffs()) : q_;
    const Vector3 v = q.vec();
    const double n2 = v.squaredNorm();
    if (n2 < 1e-16) {
      // atan2(n, w)/n ≈ (1/w)(1 − n²/(3w²)), w ≈ 1.
      const double w = q.w();
      return (2.0 / w - 2.0 * n2 / (3.0 * w * w * w)) * v;
    }
    const double n = std::sqrt(n2);
    return (2.0 * std::atan2(n, q.w()) / n) * v;
  }

  SO3 inverse() const {
    SO3 r;
    r.q_ = q_.conjugate();
    return r;
  }
  SO3 operator*(const SO3& other) const {
    SO3 r;
    r.q_ = q_ * other.q_;
    // Renormalise so that long products do not drift off the manifold.
    r.q_.normalize();
    return r;
  }
  Vector3 operator*(const Vector3& p) const { return q_ * p; }

  Matrix3 matrix() const { return q_.toRotationMatrix(); }
  const Eigen::Quaterniond& quaternion() const { return q_; }
  /// Adjoint: R·Exp(w)·R⁻¹ = Exp(Adj·w), Adj = R.
  Matrix3 Adj() const { return matrix(); }

  /// Composition with Jacobians w.r.t. right perturbations of each factor:
  /// d(A·B)/dA = Adj(B⁻¹) = Bᵀ, d(A·B)/dB = I.
  SO3 compose(const SO3& b, Matrix3* H_this, Matrix3* H_b) const {
    if (H_this) *H_this = b.matrix().transpose();
    if (H_b) H_b->setIdentity();
    return *this * b;
  }
  /// d(R⁻¹)/dR = −Adj(R) = −R.
  SO3 inverse(Matrix3* H) const {
    if (H) *H = -matrix();
    return inverse();
  }
  /// R·p with d/dR = −R[p]×, d/dp = R.
  Vector3 act(const Vector3& p, Eigen::Matrix3d* H_R, Eigen::Matrix3d* H_p) const {
    const Matrix3 R = matrix();
    if (H_R) *H_R = -R * hat3(p);
    if (H_p) *H_p = R;
    return R * p;
  }

  /// Right Jacobian Jr(w): Exp(w + δ) ≈ Exp(w)·Exp(Jr(w)δ).
  /// Jr = I − (1 − cos θ)/θ² [w]× + (θ − sin θ)/θ³ [w]×²  (Chirikjian 2011, eq. 10.86).
  static Matrix3 rightJacobian(const Vector3& w) {
    const double theta2 = w.squaredNorm();
    const Matrix3 W = hat3(w);
    double a, b;
    if (theta2 < 1e-8) {
      a = 0.5 - theta2 / 24.0;
      b = 1.0 / 6.0 - theta2 / 120.0;
    } else {
      const double theta = std::sqrt(theta2);
      a = (1.0 - std::cos(theta)) / theta2;
      b = (theta - std::sin(theta)) / (theta2 * theta);
    }
    return Matrix3::Identity() - a * W + b * W * W;
  }
  /// Jr⁻¹(w) = I + ½[w]× + (1/θ² − (1 + cos θ)/(2θ sin θ)) [w]×², with
  /// (1 + cos θ)/sin θ = cot(θ/2) so that the formula stays finite up to θ = π.
  static Matrix3 rightJacobianInverse(const Vector3& w) {
    const double theta2 = w.squaredNorm();
    const Matrix3 W = hat3(w);
    double c;
    if (theta2 < 1e-8) {
      c = 1.0 / 12.0 + theta2 / 720.0;
    } else {
      const double theta = std::sqrt(theta2);
      const double half = 0.5 * theta;
      c = 1.0 / theta2 - std::cos(half) / (2.0 * theta * std::sin(half));
    }
    return Matrix3::Identity() + 0.5 * W + c * W * W;
  }
  /// Left Jacobian Jl(w) = Jr(−w): Exp(w + δ) ≈ Exp(Jl(w)δ)·Exp(w).
  static Matrix3 leftJacobian(const Vector3& w) { return rightJacobian(-w); }
  static Matrix3 leftJacobianInverse(const Vector3& w) { return rightJacobianInverse(-w); }

  /// Exp with its right Jacobian.
  static SO3 exp(const Vector3& w, Matrix3* H) {
    if (H) *H = rightJacobian(w);
    return exp(w);
  }
  /// Log with dLog/dR = Jr⁻¹(Log R).
  Vector3 log(Matrix3* H) const {
    const Vector3 w = log();
    if (H) *H = rightJacobianInverse(w);
    return w;
  }

  /// R ⊕ δ = R·Exp(δ) and its inverse chart.
  SO3 retract(const Vector3& d) const { return *this * exp(d); }
  Vector3 localCoordinates(const SO3& other) const { return (inverse() * other).log(); }

  bool isApprox(const SO3& other, double tol = 1e-9) const {
    return localCoordinates(other).norm() < tol;
  }

 private:
  Eigen::Quaterniond q_;
};

}  // namespace strata
