// Sim(3) similarity transforms S = (s, R, t), x ↦ s·R·x + t, with the small group API of Sophus'
// Sim3 (compose, inverse, act). Used to align trajectories whose scale is unobservable
// (monocular vision) and, at s = 1, rigid alignments.
#pragma once

#include <stdexcept>
#include <strata/core/se3.hpp>

namespace strata {

class Similarity3 {
 public:
  Similarity3() : t_(Vector3::Zero()) {}
  /// std::invalid_argument unless scale > 0.
  Similarity3(double scale, const SO3& R, const Vector3& t) : s_(scale), R_(R), t_(t) {
    if (!(scale > 0.0)) throw std::invalid_argument("Similarity3: the scale must be positive");
  }
  /// From a 4×4 matrix [[s·R, t], [0, 1]] (as Eigen::umeyama returns): s = cbrt(det(s·R)).
  static Similarity3 fromMatrix(const Eigen::Matrix4d& M) {
    const Matrix3 sR = M.topLeftCorner<3, 3>();
    const double s = std::cbrt(sR.determinant());
    return Similarity3(s, SO3(Matrix3(sR / s)), M.topRightCorner<3, 1>());
  }
  static Similarity3 identity() { return Similarity3(); }

  double scale() const { return s_; }
  const SO3& rotation() const { return R_; }
  const Vector3& translation() const { return t_; }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = s_ * R_.matrix();
    M.topRightCorner<3, 1>() = t_;
    return M;
  }

  /// (S₁·S₂)(x) = S₁(S₂(x)) = s₁s₂·R₁R₂·x + s₁R₁t₂ + t₁.
  Similarity3 operator*(const Similarity3& o) const {
    return Similarity3(s_ * o.s_, R_ * o.R_, s_ * (R_ * o.t_) + t_);
  }
  /// S⁻¹ = (1/s, R⁻¹, −(1/s)·R⁻¹·t).
  Similarity3 inverse() const {
    const SO3 Ri = R_.inverse();
    return Similarity3(1.0 / s_, Ri, -(Ri * t_) / s_);
  }
  /// S(x) = s·R·x + t.
  Vector3 operator*(const Vector3& p) const { return s_ * (R_ * p) + t_; }
  /// The pose of a body whose frame is carried by S: rotation R·R_b, position S(p_b). Scale acts
  /// on positions only; the result is a rigid pose again.
  SE3 transformPose(const SE3& T) const { return SE3(R_ * T.rotation(), *this * T.translation()); }

  bool isApprox(const Similarity3& o, double tol = 1e-9) const {
    return std::abs(s_ - o.s_) < tol && R_.isApprox(o.R_, tol) && (t_ - o.t_).norm() < tol;
  }

 private:
  double s_ = 1.0;
  SO3 R_;
  Vector3 t_;
};

}  // namespace strata
