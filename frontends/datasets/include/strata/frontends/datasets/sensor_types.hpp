// The sensor data types every frontend reads and consumes: one definition each. Readers (euroc.hpp,
// scan_io.hpp, trajectory.hpp) return them and the frontends (imu, lidar, camera) take them as they
// are, so that a stream goes from file to factor without conversion. Times are int64 ns
// (CONVENTIONS.md, "Time").
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <strata/core/se3.hpp>
#include <strata/factors/imu_bias.hpp>
#include <strata/factors/imu_nav_state.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata::datasets {

// IMU samples are strata::ImuSample (factors/imu_preintegrator.hpp: t_ns, gyro, accel in the
// sensor frame), the type integrateImuInterval and ImuPreintegrator take.

/// A ground-truth state: pose and velocity as the IMU factors' NavState, biases as their ImuBias,
/// so that a state seeds ImuPreintegrator / predictNavState directly.
struct GroundTruthState {
  std::int64_t t_ns = 0;
  NavState state;                  ///< T_W_B and v_W
  ImuBias bias = ImuBias::Zero();  ///< [gyro; accel], zero when the file has none

  const SE3& T_W_B() const { return state.pose; }
  const Vector3& v_W() const { return state.velocity; }
};

/// A ground-truth file: its states and which columns it had.
struct GroundTruth {
  std::vector<GroundTruthState> states;
  bool has_velocity = false;
  bool has_bias = false;
  std::string layout;  ///< "euroc", "openvins" or "plain" (no recognised header)
};

/// A pose at a time (trajectory files, estimates).
struct StampedPose {
  std::int64_t t_ns = 0;
  SE3 T_W_B;
};
using Trajectory = std::vector<StampedPose>;

struct CameraFrame {
  std::int64_t t_ns = 0;
  std::string image_path;  ///< absolute path of the image file
};

/// A sweep on disk: scan_io.hpp's readScan(ref) turns it into a LidarScan.
struct LidarScanRef {
  std::int64_t t_ns = 0;  ///< the sweep stamp (data.csv, times.txt or the file name)
  std::string scan_path;  ///< absolute path of the .pcd / .ply / .bin file
};

using PointCloud = std::vector<Eigen::Vector3d>;

/// A LiDAR sweep: points in the sensor frame L, each measured at its own time
/// t_ns + t_offset_ns[i]. The stamp is int64 ns and the offsets are ns after it, so absolute point
/// times keep ns resolution (a float of absolute seconds resolves 128 s at 1.6e9 s).
struct LidarScan {
  std::int64_t t_ns = 0;                   ///< sweep start: the earliest point time when there are offsets
  PointCloud points;                       ///< m, LiDAR frame at each point's time
  std::vector<std::uint32_t> t_offset_ns;  ///< empty, or one per point (up to 4.29 s)
  std::vector<float> intensity;            ///< empty, or one per point
  std::vector<std::uint16_t> ring;         ///< empty, or one per point (beam index)
  /// Duration of the sweep: the deskewed cloud refers to t_ns + end_offset_ns. 0 means "the
  /// largest point offset" (a sweep ends with its last point).
  std::int64_t end_offset_ns = 0;

  bool hasTimes() const { return !t_offset_ns.empty(); }
  /// end_offset_ns, or the largest offset when it is not set (0 without times).
  std::int64_t endOffsetNs() const {
    if (end_offset_ns > 0 || t_offset_ns.empty()) return std::max<std::int64_t>(0, end_offset_ns);
    return *std::max_element(t_offset_ns.begin(), t_offset_ns.end());
  }
  double endOffset() const { return 1e-9 * static_cast<double>(endOffsetNs()); }  ///< seconds
  /// Offset of point i in seconds (0 without times).
  double offsetSeconds(std::size_t i) const { return hasTimes() ? 1e-9 * t_offset_ns[i] : 0.0; }
};

}  // namespace strata::datasets
