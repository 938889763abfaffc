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
  if (scan.t_offset_ns.size() != scan.points.size())
    throw InputError("deskew: " + std::to_string(scan.t_offset_ns.size()) + " time offsets for " +
                     std::to_string(scan.points.size()) + " points, scan at " + std::to_string(scan.t_ns) +
                     " ns");
  const std::int64_t t_end = scan.endOffsetNs();
  PointCloud out(scan.points.size());
  // Consecutive points of one firing share a time stamp: reuse its transform.
  bool have_last = false;
  std::uint32_t last_t = 0;
  SE3 T_end_tau;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const std::uint32_t t = scan.t_offset_ns[i];
    if (!have_last || t != last_t) {
      T_end_tau =
          SE3::exp((1e-9 * static_cast<double>(static_cast<std::int64_t>(t) - t_end)) * body_twist_per_s);
      last_t = t;
      have_last = true;
    }
    out[i] = T_end_tau * scan.points[i];
  }
  return out;
}

}  // namespace strata::lidar
