// A LiDAR sweep: points in the sensor frame L with per-point time offsets (Velodyne / Ouster
// style), relative to the scan stamp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace strata::lidar {

using PointCloud = std::vector<Eigen::Vector3d>;

struct LidarScan {
  int64_t stamp_ns = 0;             // time of the first point (offsets are relative to it)
  PointCloud points;                // sensor frame
  std::vector<float> time_offsets_s;  // empty, or one per point, ≥ 0
  /// Duration of the sweep: the time the deskewed cloud refers to is stamp + end_offset_s. ≤ 0
  /// means "the largest time offset".
  double end_offset_s = 0.0;

  bool hasTimes() const { return !time_offsets_s.empty(); }
  /// end_offset_s, or the largest offset when it is not set (0 without times).
  double endOffset() const;
};

}  // namespace strata::lidar
