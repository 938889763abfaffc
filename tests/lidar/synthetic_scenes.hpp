// Synthetic LiDAR scenes for the tests and the benchmark: scenes made of rectangles, a dense
// surface sampling for the map, and a ray-cast multi-beam scanner (Velodyne-like rings).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar::synthetic {

/// {c + a·u + b·v : |a| ≤ half_u, |b| ≤ half_v}, u ⟂ v unit.
struct Rect {
  Eigen::Vector3d center, u, v;
  double half_u, half_v;
  Eigen::Vector3d normal() const { return u.cross(v).normalized(); }
};
using Scene = std::vector<Rect>;

/// Axis-aligned rectangle with normal along `axis` at coordinate `at`, spanning [lo, hi] on the
/// two other axes.
inline Rect axisRect(int axis, double at, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  Rect r;
  r.center = 0.5 * (lo + hi);
  r.center(axis) = at;
  r.u = Eigen::Vector3d::Unit(a);
  r.v = Eigen::Vector3d::Unit(b);
  r.half_u = 0.5 * (hi(a) - lo(a));
  r.half_v = 0.5 * (hi(b) - lo(b));
  return r;
}

/// The six faces of the box [lo, hi].
inline Scene box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Scene s;
  for (int axis = 0; axis < 3; ++axis) {
    s.push_back(axisRect(axis, lo(axis), lo, hi));
    s.push_back(axisRect(axis, hi(axis), lo, hi));
  }
  return s;
}
/// A box room: six faces.
inline Scene boxRoom() { return box({-6, -4, -1.5}, {5, 3.5, 1.7}); }
/// A corridor along x (much longer than the sensor range): floor, ceiling, two walls, no ends.
inline Scene corridor() {
  const Eigen::Vector3d lo(-60, -1.1, -1.2), hi(60, 1.0, 1.4);
  Scene s = box(lo, hi);
  s.erase(s.begin(), s.begin() + 2);  // drop the x = const end walls
  return s;
}
/// An elevator shaft: four vertical walls, open far above and below the sensor.
inline Scene elevatorShaft() {
  const Eigen::Vector3d lo(-1.2, -1.0, -60), hi(1.1, 1.3, 60);
  Scene s = box(lo, hi);
  s.pop_back();
  s.pop_back();  // drop floor and ceiling
  return s;
}
/// One large horizontal plane below the sensor.
inline Scene groundPlane() { return {axisRect(2, -1.5, {-80, -80, 0}, {80, 80, 0})}; }

/// Points on every rectangle on a grid of `spacing`, keeping those within `radius` of `center`.
inline PointCloud sampleSurfaces(const Scene& scene, double spacing, const Eigen::Vector3d& center, double radius) {
  PointCloud out;
  for (const Rect& r : scene) {
    const int nu = static_cast<int>(std::floor(r.half_u / spacing)), nv = static_cast<int>(std::floor(r.half_v / spacing));
    for (int i = -nu; i <= nu; ++i)
      for (int j = -nv; j <= nv; ++j) {
        const Eigen::Vector3d p = r.center + i * spacing * r.u + j * spacing * r.v;
        if ((p - center).norm() <= radius) out.push_back(p);
      }
  }
  return out;
}

struct ScannerModel {
  int beams = 16;
  double min_elevation_deg = -15.0, max_elevation_deg = 15.0;
  int azimuth_steps = 720;
  double max_range_m = 50.0;
  double range_noise_m = 0.0;
  double sweep_s = 0.1;  // time offsets spread over one revolution
};

/// First hit along a ray from `origin` in direction `d` (unit), or a negative value.
inline double castRay(const Scene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& d, double max_range) {
  double best = -1.0;
  for (const Rect& r : scene) {
    const Eigen::Vector3d n = r.normal();
    const double den = n.dot(d);
    if (std::abs(den) < 1e-12) continue;
    const double t = n.dot(r.center - origin) / den;
    if (t <= 1e-6 || t > max_range || (best > 0 && t >= best)) continue;
    const Eigen::Vector3d h = origin + t * d - r.center;
    if (std::abs(h.dot(r.u)) <= r.half_u && std::abs(h.dot(r.v)) <= r.half_v) best = t;
  }
  return best;
}

/// A sweep by a sensor moving with the constant body twist ξ̇ and at T_W_end at the sweep's end:
/// T_W(τ) = T_W_end·Exp((τ − sweep_s)·ξ̇). Points in the sensor frame at their own firing time,
/// column by column (all beams of one azimuth share a time offset, as in a Velodyne firing).
inline LidarScan scanMoving(const Scene& scene, const SE3& T_W_end, const Vector6& twist, const ScannerModel& m,
                            std::mt19937* rng = nullptr) {
  LidarScan s;
  std::normal_distribution<double> noise(0.0, m.range_noise_m);
  for (int a = 0; a < m.azimuth_steps; ++a) {
    const double az = 2.0 * M_PI * a / m.azimuth_steps;
    const auto t_ns = static_cast<std::uint32_t>(std::llround(1e9 * m.sweep_s * a / m.azimuth_steps));
    const SE3 T_W_L = T_W_end * SE3::exp((1e-9 * t_ns - m.sweep_s) * twist);
    const Eigen::Matrix3d R = T_W_L.rotation().matrix();
    for (int b = 0; b < m.beams; ++b) {
      const double el = (m.min_elevation_deg + (m.max_elevation_deg - m.min_elevation_deg) * b / (m.beams - 1)) * M_PI / 180.0;
      const Eigen::Vector3d d_L(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double range = castRay(scene, T_W_L.translation(), R * d_L, m.max_range_m);
      if (range <= 0) continue;
      const double noisy = range + (rng && m.range_noise_m > 0 ? noise(*rng) : 0.0);
      s.points.push_back(noisy * d_L);
      s.t_offset_ns.push_back(t_ns);
    }
  }
  s.end_offset_ns = std::llround(1e9 * m.sweep_s);
  return s;
}

/// A sweep from a static pose.
inline LidarScan scan(const Scene& scene, const SE3& T_W_L, const ScannerModel& m, std::mt19937* rng = nullptr) {
  return scanMoving(scene, T_W_L, Vector6::Zero(), m, rng);
}

}  // namespace strata::lidar::synthetic
