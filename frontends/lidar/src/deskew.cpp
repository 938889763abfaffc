#include <cmath>
#include <string>

#include <strata/core/errors.hpp>
#include <strata/frontends/lidar/deskew.hpp>

namespace strata::lidar {

Vector6 constantVelocityTwist(const SE3& T_W_start, const SE3& T_W_end, double duration_s) {
  if (!(duration_s > 0.0)) return Vector6::Zero();
  return (T_W_start.inverse() * T_W_end).log() / duration_s;
}

PointCloud deskew(const LidarScan& scan, const Vector6& body_twist_per_s) {
  if (!scan.hasTimes()) return scan.points;
  if (scan.time_offsets_s.size() != scan.points.size())
    throw InputError("deskew: " + std::to_string(scan.time_offsets_s.size()) + " time offsets for " +
                     std::to_string(scan.points.size()) + " points, scan at " + std::to_string(scan.stamp_ns) + " ns");
  const double t_end = scan.endOffset();
  PointCloud out(scan.points.size());
  // Consecutive points of one firing share a time stamp: reuse its transform.
  float last_t = std::nanf("");
  SE3 T_end_tau;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const float t = scan.time_offsets_s[i];
    if (t == last_t) {
      out[i] = T_end_tau * scan.points[i];
      continue;
    }
    if (!std::isfinite(t) || t < 0.0f)
      throw InputError("deskew: time offset " + std::to_string(t) + " s of point " + std::to_string(i) +
                       " is negative or not finite, scan at " + std::to_string(scan.stamp_ns) + " ns");
    T_end_tau = SE3::exp((static_cast<double>(t) - t_end) * body_twist_per_s);
    last_t = t;
    out[i] = T_end_tau * scan.points[i];
  }
  return out;
}

}  // namespace strata::lidar
