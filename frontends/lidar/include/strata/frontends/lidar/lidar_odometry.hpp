// Scan-to-map LiDAR odometry: per sweep, deskew with the predicted (constant-velocity) motion,
// range-filter and voxel-downsample, register to the local map from the predicted pose
// (degeneracy-aware), insert the registered points, and trim the map around the sensor.
//
// Each result carries what a smoother needs: an absolute pose factor on X(i) in the map frame
// whose information is the registration Hessian (plus a tiny ridge so that degenerate directions
// are nearly free rather than singular), and optionally the raw point-to-plane factors.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <strata/core/key.hpp>
#include <strata/factors/point_to_plane_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/frontends/lidar/lidar_scan.hpp>
#include <strata/frontends/lidar/scan_registration.hpp>
#include <strata/frontends/lidar/voxel_map.hpp>

namespace strata::lidar {

struct LidarOdometryParams {
  double min_range_m = 1.0;
  double max_range_m = 100.0;
  /// Voxel size of the registered scan; the map has its own (map.voxel_m).
  double scan_voxel_m = 0.5;
  bool deskew = true;
  VoxelMapParams map{1.0, 20, 0.2, 100.0, 8, 5, 0.15, 0.1};
  RegistrationParams registration;
  /// Ridge added to the Hessian in the pose factor's information, relative to its largest
  /// eigenvalue.
  double information_ridge = 1e-9;
  /// Also return one PointToPlaneFactor per inlier correspondence.
  bool point_factors = false;
};

struct LidarOdometryResult {
  int index = 0;
  int64_t t_ns = 0;  // the scan end time, to which the pose and the deskewed points refer
  SE3 T_map_sensor;
  RegistrationResult registration;  // empty (identity, no Hessian) for the first scan
  bool first = false;
  int raw_points = 0, registered_points = 0;
  double time_ms = 0.0;
  std::shared_ptr<PriorFactor<SE3>> pose_factor;  // null for the first scan
  std::vector<std::shared_ptr<PointToPlaneFactor>> point_factors;
};

class LidarOdometry {
 public:
  explicit LidarOdometry(const LidarOdometryParams& params = {});

  /// Processes the next sweep (stamps must increase). `body_twist_per_s`, when given (from an
  /// IMU), is the sensor's motion during this sweep (deskew.hpp) and predicts the pose; otherwise
  /// both come from the last two poses (constant velocity; none for the first two scans, whose
  /// skew then stays in the map). Throws InputError on bad input and std::runtime_error when
  /// registration finds too few correspondences.
  LidarOdometryResult process(const LidarScan& scan,
                              const std::optional<Vector6>& body_twist_per_s = std::nullopt);

  const VoxelMap& map() const { return map_; }
  const std::vector<SE3>& poses() const { return poses_; }

 private:
  LidarOdometryParams params_;
  VoxelMap map_;
  std::vector<SE3> poses_;
  std::vector<int64_t> stamps_;
};

}  // namespace strata::lidar
