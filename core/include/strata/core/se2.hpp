// SE(2) planar poses (x, y, θ). Tangent order [x, y, θ] (g2o and GTSAM Pose2), right perturbation
// T ⊕ ξ = T·Exp(ξ).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <utility>

namespace strata {

/// Wraps an angle to (−π, π].
inline double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

class SO2 {
 public:
  static constexpr int kDim = 1;
  SO2() = default;
  explicit SO2(double theta) : c_(std::cos(theta)), s_(std::sin(theta)) {}
  static SO2 exp(double theta) { return SO2(theta); }
  double log() const { return std::atan2(s_, c_); }
  SO2 inverse() const { return fromCosSin(c_, -s_); }
  SO2 operator*(const SO2& o) const { return fromCosSin(c_ * o.c_ - s_ * o.s_, s_ * o.c_ + c_ * o.s_); }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    return {c_ * p.x() - s_ * p.y(), s_ * p.x() + c_ * p.y()};
  }
  Eigen::Matrix2d matrix() const {
    Eigen::Matrix2d R;
    R << c_, -s_, s_, c_;
    return R;
  }
  double cos() const { return c_; }
  double sin() const { return s_; }

 private:
  static SO2 fromCosSin(double c, double s) {
    // Renormalise: repeated products would otherwise leave the unit circle.
    const double n = std::hypot(c, s);
    SO2 r;
    r.c_ = c / n;
    r.s_ = s / n;
    return r;
  }
  double c_ = 1.0, s_ = 0.0;
};

class SE2 {
 public:
  static constexpr int kDim = 3;
  using Tangent = Eigen::Vector3d;

  SE2() : t_(Eigen::Vector2d::Zero()) {}
  SE2(double x, double y, double theta) : R_(theta), t_(x, y) {}
  SE2(const SO2& R, const Eigen::Vector2d& t) : R_(R), t_(t) {}
  static SE2 identity() { return SE2(); }

  double x() const { return t_.x(); }
  double y() const { return t_.y(); }
  double theta() const { return R_.log(); }
  const SO2& rotation() const { return R_; }
  const Eigen::Vector2d& translation() const { return t_; }
  Eigen::Matrix3d matrix() const {
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    T.topLeftCorner<2, 2>() = R_.matrix();
    T.topRightCorner<2, 1>() = t_;
    return T;
  }
  /// (x, y, θ) of the transform, θ ∈ (−π, π].
  Eigen::Vector3d vector() const { return {t_.x(), t_.y(), theta()}; }

  /// Exp([v; ω]) = (R(ω), V(ω) v), V = [[a, −b], [b, a]], a = sin ω/ω, b = (1 − cos ω)/ω.
  static SE2 exp(const Eigen::Vector3d& xi) {
    const auto [a, b] = vCoefficients(xi.z());
    return SE2(SO2(xi.z()), Eigen::Vector2d(a * xi.x() - b * xi.y(), b * xi.x() + a * xi.y()));
  }
  /// Log(T) = [V(θ)⁻¹ t; θ].
  Eigen::Vector3d log() const {
    const double w = theta();
    const auto [a, b] = vCoefficients(w);
    const double det = a * a + b * b;
    return {(a * t_.x() + b * t_.y()) / det, (-b * t_.x() + a * t_.y()) / det, w};
  }

  SE2 inverse() const {
    const SO2 Ri = R_.inverse();
    return SE2(Ri, -(Ri * t_));
  }
  SE2 operator*(const SE2& o) const { return SE2(R_ * o.R_, R_ * o.t_ + t_); }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return R_ * p + t_; }

  /// Adj(T) = [[R, (y, −x)ᵀ], [0, 1]]: T·Exp(ξ)·T⁻¹ = Exp(Adj·ξ).
  Eigen::Matrix3d Adj() const {
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    A.topLeftCorner<2, 2>() = R_.matrix();
    A(0, 2) = t_.y();
    A(1, 2) = -t_.x();
    return A;
  }

  /// Jacobians w.r.t. right perturbations: d(A·B)/dA = Adj(B⁻¹), d(A·B)/dB = I.
  SE2 compose(const SE2& b, Eigen::Matrix3d* H_this, Eigen::Matrix3d* H_b) const {
    if (H_this) *H_this = b.inverse().Adj();
    if (H_b) H_b->setIdentity();
    return *this * b;
  }
  SE2 inverse(Eigen::Matrix3d* H) const {
    if (H) *H = -Adj();
    return inverse();
  }
  /// T·p with d/dT = [R, R·(−p_y, p_x)ᵀ] and d/dp = R.
  Eigen::Vector2d act(const Eigen::Vector2d& p, Eigen::Matrix<double, 2, 3>* H_T,
                      Eigen::Matrix2d* H_p) const {
    const Eigen::Matrix2d R = R_.matrix();
    if (H_T) {
      H_T->leftCols<2>() = R;
      H_T->col(2) = R * Eigen::Vector2d(-p.y(), p.x());
    }
    if (H_p) *H_p = R;
    return R * p + t_;
  }

  SE2 retract(const Eigen::Vector3d& d) const { return *this * exp(d); }
  Eigen::Vector3d localCoordinates(const SE2& other) const { return (inverse() * other).log(); }

  bool isApprox(const SE2& other, double tol = 1e-9) const {
    return localCoordinates(other).norm() < tol;
  }

 private:
  /// (sin ω/ω, (1 − cos ω)/ω), by Taylor series near ω = 0.
  static std::pair<double, double> vCoefficients(double w) {
    if (std::abs(w) < 1e-6) return {1.0 - w * w / 6.0, 0.5 * w};
    return {std::sin(w) / w, (1.0 - std::cos(w)) / w};
  }

  SO2 R_;
  Eigen::Vector2d t_;
};

}  // namespace strata
