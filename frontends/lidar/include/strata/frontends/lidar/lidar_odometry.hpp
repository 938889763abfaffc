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
  /// ... halved (down to min_scan_voxel_m) while fewer than min_scan_points remain
  /// (prepareScan, scan_to_map.hpp), the rule of the fusion estimator. A wide scene keeps the
  /// cheap voxel; a narrow one (a 2.5 m shaft: ~150 points at 0.25 m from a 16-beam sweep) keeps
  /// enough points for the registration's minimum correspondences and for the localizability
  /// counts, at the cost of more points (time) per sweep there. 0 = fixed scan_voxel_m.
  std::size_t min_scan_points = 500;
  double min_scan_voxel_m = 0.0625;
  bool deskew = true;
  VoxelMapParams map{1.0, 20, 0.2, 100.0, 8, 5, 0.15, 0.1};
  RegistrationParams registration;
  /// X-ICP localizability (core/degeneracy.hpp) of the inliers, relative to the sweep: a direction
  /// is not localizable when less than this share of the inlier weight has its normal (or p × n)
  /// within 45° of it. X-ICP's absolute counts (150 / 300 points) are for dense 64–128-beam
  /// sweeps; a 16-beam sweep has 300–1000 inliers. The eigenvalue test alone misses a shaft's
  /// vertical: the beam rings of the walls lock to the map's rings and give it false information
  /// (condition number ~500 < 1000). 0.005 is the fusion estimator's value (LidarSourceParams).
  /// Costs one pass over the inliers; 0 = eigenvalue test only.
  double min_aligned_fraction = 0.005;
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

/// The result's degenerate directions [ω; ρ] in the sensor frame, unit length: the eigenvalue
/// test's, then the non-localizable ones (empty for the first scan).
std::vector<Vector6> degenerateDirections(const LidarOdometryResult& result);

/// Whether a degenerate translation lies within max_angle_deg of axis_map (map frame), e.g. a
/// shaft's vertical.
bool translationDegenerateAlong(const LidarOdometryResult& result, const Vector3& axis_map,
                                double max_angle_deg = 15.0);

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
