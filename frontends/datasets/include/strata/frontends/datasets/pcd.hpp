// Point clouds with per-point time in PCD v0.7 (the PCL format). Written as binary with fields
// x y z intensity (F4), ring (U2), t (U4, ns after the scan stamp — Ouster's convention); read back
// from ascii or binary files holding at least x y z (other fields optional).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace strata::datasets {

struct LidarPoint {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();  ///< m, LiDAR frame at the point's time
  float intensity = 0.0f;
  std::uint16_t ring = 0;
  std::uint32_t t_offset_ns = 0;  ///< after the scan stamp
};

struct LidarScan {
  std::int64_t t_ns = 0;  ///< sweep start
  std::vector<LidarPoint> points;
  bool has_time = false;  ///< the file carried the t field
  bool has_ring = false;
};

void writePcd(const std::string& path, const std::vector<LidarPoint>& points);
/// InputError naming the file (and header line) for a malformed header or truncated data.
LidarScan readPcd(const std::string& path);

}  // namespace strata::datasets
