#include <cmath>
#include <string>

#include <strata/core/errors.hpp>
#include <strata/frontends/lidar/deskew.hpp>

namespace strata::lidar {

Vector6 constantVelocityTwist(const SE3& T_W_start, const SE3& T_W_end, double duration_s) {
  if (!(duration_s > 0.0)) return Vector6::Zero();
  return (T_W_start.inverse() * T_W_end).log() / duration_s;
}

namespace {
// Applies T_end_τ(offset) to every point; consecutive points of one firing share a time stamp,
// so the transform is computed once per run of equal offsets.
template <class EndFromOffset>
PointCloud moveToScanEnd(const LidarScan& scan, const EndFromOffset& T_end_tau_of) {
  if (scan.t_offset_ns.size() != scan.points.size())
    throw InputError("deskew: " + std::to_string(scan.t_offset_ns.size()) + " time offsets for " +
                     std::to_string(scan.points.size()) + " points, scan at " + std::to_string(scan.t_ns) +
                     " ns");
  PointCloud out(scan.points.size());
  bool have_last = false;
  std::uint32_t last_t = 0;
  SE3 T_end_tau;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const std::uint32_t t = scan.t_offset_ns[i];
    if (!have_last || t != last_t) {
      T_end_tau = T_end_tau_of(t);
      last_t = t;
      have_last = true;
    }
    out[i] = T_end_tau * scan.points[i];
  }
  return out;
}
}  // namespace

PointCloud deskew(const LidarScan& scan, const Vector6& body_twist_per_s) {
  if (!scan.hasTimes()) return scan.points;
  const std::int64_t t_end = scan.endOffsetNs();
  return moveToScanEnd(scan, [&](std::uint32_t t) {
    return SE3::exp((1e-9 * static_cast<double>(static_cast<std::int64_t>(t) - t_end)) * body_twist_per_s);
  });
}

PointCloud deskew(const LidarScan& scan, const PoseAtTime& T_W_L_at) {
  if (!scan.hasTimes()) return scan.points;
  const SE3 T_L_W_end = T_W_L_at(scan.t_ns + scan.endOffsetNs()).inverse();
  return moveToScanEnd(scan, [&](std::uint32_t t) { return T_L_W_end * T_W_L_at(scan.t_ns + t); });
}

}  // namespace strata::lidar
