// Pinhole camera: u = fx·x/z + cx, v = fy·y/z + cy for a point p = (x, y, z) in the camera frame
// (z along the optical axis). Valid only in front of the camera (z > min_depth).
//
// Every camera model in strata/factors/camera/ has the same value-type interface, used by the
// reprojection factors as a template parameter:
//   bool project(const Vector3& p_c, Vector2& uv, Matrix23* H_p) const;  // false: outside the FOV
//   std::optional<Vector3> unproject(const Vector2& uv) const;            // unit bearing, or none
//   double focalLength() const;                                          // for penalties / pixels
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace strata {

using Vector2 = Eigen::Vector2d;
using Matrix23 = Eigen::Matrix<double, 2, 3>;

/// Focal lengths and principal point, in pixels.
struct PinholeIntrinsics {
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;

  void validate(const char* who) const {
    if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0.0 && fy > 0.0 && std::isfinite(cx) && std::isfinite(cy)))
      throw std::invalid_argument(std::string(who) + ": focal lengths must be positive and finite (fx " +
                                  std::to_string(fx) + ", fy " + std::to_string(fy) + ")");
  }
  /// Normalised image coordinates of a pixel.
  Vector2 normalize(const Vector2& uv) const { return {(uv.x() - cx) / fx, (uv.y() - cy) / fy}; }
  /// Pixel of normalised coordinates m.
  Vector2 denormalize(const Vector2& m) const { return {fx * m.x() + cx, fy * m.y() + cy}; }
};

class PinholeCamera {
 public:
  /// Points closer to the image plane than this (in z) do not project.
  static constexpr double kMinDepth = 1e-6;

  PinholeCamera() = default;
  explicit PinholeCamera(const PinholeIntrinsics& k) : k_(k) { k_.validate("PinholeCamera"); }

  const PinholeIntrinsics& intrinsics() const { return k_; }
  double focalLength() const { return 0.5 * (k_.fx + k_.fy); }

  bool project(const Eigen::Vector3d& p, Vector2& uv, Matrix23* H = nullptr) const {
    if (!(p.z() > kMinDepth)) return false;
    const double iz = 1.0 / p.z();
    const Vector2 m(p.x() * iz, p.y() * iz);
    uv = k_.denormalize(m);
    if (H) {
      *H << k_.fx * iz, 0.0, -k_.fx * m.x() * iz,  //
          0.0, k_.fy * iz, -k_.fy * m.y() * iz;
    }
    return true;
  }

  std::optional<Eigen::Vector3d> unproject(const Vector2& uv) const {
    const Vector2 m = k_.normalize(uv);
    if (!m.allFinite()) return std::nullopt;
    return Eigen::Vector3d(m.x(), m.y(), 1.0).normalized();
  }

 private:
  PinholeIntrinsics k_;
};

}  // namespace strata
