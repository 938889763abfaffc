// Pinhole + radial-tangential distortion (OpenCV's 4-parameter "plumb bob", Kalibr `radtan`,
// EuRoC cam0/cam1). With m = (x/z, y/z), r² = |m|²:
//   d(m) = (1 + k1 r² + k2 r⁴)·m + [2 p1 mx my + p2 (r² + 2 mx²),  p1 (r² + 2 my²) + 2 p2 mx my]
//   uv   = (fx dx + cx, fy dy + cy).
// Unprojection inverts d by Newton's method; it fails (nullopt) when Newton does not converge or
// lands where the map folds over (det ∂d/∂m ≤ 0), i.e. outside the model's valid field of view.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <optional>

#include <strata/factors/camera/pinhole_camera.hpp>

namespace strata {

struct RadTanDistortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
};

class RadTanCamera {
 public:
  RadTanCamera() = default;
  RadTanCamera(const PinholeIntrinsics& k, const RadTanDistortion& d) : k_(k), d_(d) {
    k_.validate("RadTanCamera");
    if (!(std::isfinite(d.k1) && std::isfinite(d.k2) && std::isfinite(d.p1) && std::isfinite(d.p2)))
      throw std::invalid_argument("RadTanCamera: distortion coefficients must be finite");
  }

  const PinholeIntrinsics& intrinsics() const { return k_; }
  const RadTanDistortion& distortion() const { return d_; }
  double focalLength() const { return 0.5 * (k_.fx + k_.fy); }

  /// Distorted normalised coordinates and ∂d/∂m.
  Vector2 distort(const Vector2& m, Eigen::Matrix2d* J = nullptr) const {
    const double x = m.x(), y = m.y(), x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
    const double radial = 1.0 + r2 * (d_.k1 + d_.k2 * r2);
    const Vector2 out(radial * x + 2.0 * d_.p1 * xy + d_.p2 * (r2 + 2.0 * x2),
                      radial * y + d_.p1 * (r2 + 2.0 * y2) + 2.0 * d_.p2 * xy);
    if (J) {
      const double dradial = 2.0 * (d_.k1 + 2.0 * d_.k2 * r2);  // ∂radial/∂(r²)·2
      (*J)(0, 0) = radial + dradial * x2 + 2.0 * d_.p1 * y + 6.0 * d_.p2 * x;
      (*J)(0, 1) = dradial * xy + 2.0 * d_.p1 * x + 2.0 * d_.p2 * y;
      (*J)(1, 0) = dradial * xy + 2.0 * d_.p1 * x + 2.0 * d_.p2 * y;
      (*J)(1, 1) = radial + dradial * y2 + 6.0 * d_.p1 * y + 2.0 * d_.p2 * x;
    }
    return out;
  }

  bool project(const Eigen::Vector3d& p, Vector2& uv, Matrix23* H = nullptr) const {
    if (!(p.z() > PinholeCamera::kMinDepth)) return false;
    const double iz = 1.0 / p.z();
    const Vector2 m(p.x() * iz, p.y() * iz);
    Eigen::Matrix2d Jd;
    const Vector2 md = distort(m, H ? &Jd : nullptr);
    uv = k_.denormalize(md);
    if (H) {
      Matrix23 Jm;
      Jm << iz, 0.0, -m.x() * iz, 0.0, iz, -m.y() * iz;
      Eigen::Matrix2d K = Eigen::Vector2d(k_.fx, k_.fy).asDiagonal();
      *H = K * Jd * Jm;
    }
    return true;
  }

  /// Undistorted normalised coordinates of distorted ones: Newton on d(m) = md from m = md.
  std::optional<Vector2> undistort(const Vector2& md) const {
    if (!md.allFinite()) return std::nullopt;
    Vector2 m = md;
    for (int it = 0; it < 30; ++it) {
      Eigen::Matrix2d J;
      const Vector2 e = distort(m, &J) - md;
      const double det = J.determinant();
      if (!(det > 1e-9)) return std::nullopt;  // the map folds: beyond the valid field of view
      if (e.norm() < 1e-13 * (1.0 + md.norm())) return m;
      m -= J.inverse() * e;
      if (!m.allFinite()) return std::nullopt;
    }
    Eigen::Matrix2d J;
    const Vector2 e = distort(m, &J) - md;
    if (e.norm() < 1e-10 * (1.0 + md.norm()) && J.determinant() > 1e-9) return m;
    return std::nullopt;
  }

  std::optional<Eigen::Vector3d> unproject(const Vector2& uv) const {
    const auto m = undistort(k_.normalize(uv));
    if (!m) return std::nullopt;
    return Eigen::Vector3d(m->x(), m->y(), 1.0).normalized();
  }

 private:
  PinholeIntrinsics k_;
  RadTanDistortion d_;
};

}  // namespace strata
