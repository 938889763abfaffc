// Pinhole + equidistant fisheye distortion (Kannala & Brandt, PAMI 2006, 4-parameter form; Kalibr
// `equidistant`, OpenCV fisheye). With θ = atan2(√(x²+y²), z) the angle off the optical axis:
//   θd = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),   m = θd · (x, y)/√(x²+y²),   uv = (fx mx + cx, fy my + cy).
// θ is computed with atan2, so the model holds beyond 90° off axis (z < 0): a 195° lens reaches
// θ = 97.5°. The field of view is [0, max_theta]; projection and unprojection also refuse angles
// where θd(θ) stops increasing (the image would fold).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include <strata/factors/camera/pinhole_camera.hpp>

namespace strata {

struct EquidistantDistortion {
  double k1 = 0.0, k2 = 0.0, k3 = 0.0, k4 = 0.0;
};

class EquidistantCamera {
 public:
  EquidistantCamera() = default;
  /// `max_theta`: half the lens' field of view, radians (195° lens: 97.5° = 1.7017 rad).
  EquidistantCamera(const PinholeIntrinsics& k, const EquidistantDistortion& d, double max_theta = 1.7017)
      : k_(k), d_(d), max_theta_(max_theta) {
    k_.validate("EquidistantCamera");
    if (!(std::isfinite(d.k1) && std::isfinite(d.k2) && std::isfinite(d.k3) && std::isfinite(d.k4)))
      throw std::invalid_argument("EquidistantCamera: distortion coefficients must be finite");
    if (!(max_theta > 0.0 && max_theta < M_PI))
      throw std::invalid_argument("EquidistantCamera: max_theta must be in (0, pi), got " + std::to_string(max_theta));
  }

  const PinholeIntrinsics& intrinsics() const { return k_; }
  const EquidistantDistortion& distortion() const { return d_; }
  double maxTheta() const { return max_theta_; }
  double focalLength() const { return 0.5 * (k_.fx + k_.fy); }

  /// θd(θ) and dθd/dθ.
  double distortTheta(double t, double* dt = nullptr) const {
    const double t2 = t * t;
    const double poly = 1.0 + t2 * (d_.k1 + t2 * (d_.k2 + t2 * (d_.k3 + t2 * d_.k4)));
    if (dt) *dt = 1.0 + t2 * (3.0 * d_.k1 + t2 * (5.0 * d_.k2 + t2 * (7.0 * d_.k3 + t2 * 9.0 * d_.k4)));
    return t * poly;
  }

  bool project(const Eigen::Vector3d& p, Vector2& uv, Matrix23* H = nullptr) const {
    const double x = p.x(), y = p.y(), z = p.z();
    const double r2 = x * x + y * y, r = std::sqrt(r2);
    const double n2 = r2 + z * z;
    if (!(n2 > 1e-24) || !p.allFinite()) return false;
    const double theta = std::atan2(r, z);
    if (theta > max_theta_) return false;
    double dtd;
    const double td = distortTheta(theta, &dtd);
    if (!(dtd > 0.0)) return false;
    // m = s·(x, y), s = θd / r. On the axis (r → 0, z > 0) s → 1/z and the model is a pinhole.
    const bool on_axis = r < 1e-9 * std::abs(z);
    const double s = on_axis ? 1.0 / z : td / r;
    const Vector2 m(s * x, s * y);
    uv = k_.denormalize(m);
    if (H) {
      Matrix23 Jm;
      if (on_axis) {
        Jm << s, 0.0, -x * s * s, 0.0, s, -y * s * s;
      } else {
        // ∂s/∂r = (dθd·∂θ/∂r − s)/r with ∂θ/∂r = z/n², ∂s/∂z = dθd·∂θ/∂z/r with ∂θ/∂z = −r/n².
        const double ds_dr = (dtd * z / n2 - s) / r;
        const double ds_dz = -dtd / n2;
        const double ux = x / r, uy = y / r;
        Jm << s + x * ds_dr * ux, x * ds_dr * uy, x * ds_dz,  //
            y * ds_dr * ux, s + y * ds_dr * uy, y * ds_dz;
      }
      *H = Eigen::Vector2d(k_.fx, k_.fy).asDiagonal() * Jm;
    }
    return true;
  }

  /// θ of θd by Newton's method from θ = θd; none outside [0, max_theta] or where dθd/dθ ≤ 0.
  std::optional<double> undistortTheta(double td) const {
    if (!(td >= 0.0) || !std::isfinite(td)) return std::nullopt;
    double t = std::min(td, max_theta_);
    for (int it = 0; it < 50; ++it) {
      double dt;
      const double e = distortTheta(t, &dt) - td;
      if (!(dt > 1e-9)) return std::nullopt;
      const double step = e / dt;
      t -= step;
      if (!std::isfinite(t)) return std::nullopt;
      t = std::max(t, 0.0);
      if (std::abs(step) < 1e-14) break;
    }
    double dt;
    if (!(std::abs(distortTheta(t, &dt) - td) < 1e-10 * (1.0 + td)) || !(dt > 0.0)) return std::nullopt;
    if (t > max_theta_) return std::nullopt;
    return t;
  }

  std::optional<Eigen::Vector3d> unproject(const Vector2& uv) const {
    const Vector2 m = k_.normalize(uv);
    if (!m.allFinite()) return std::nullopt;
    const double td = m.norm();
    if (td < 1e-15) return Eigen::Vector3d(0.0, 0.0, 1.0);
    const auto theta = undistortTheta(td);
    if (!theta) return std::nullopt;
    const double st = std::sin(*theta) / td;
    return Eigen::Vector3d(st * m.x(), st * m.y(), std::cos(*theta));
  }

 private:
  PinholeIntrinsics k_;
  EquidistantDistortion d_;
  double max_theta_ = 1.7017;
};

}  // namespace strata
