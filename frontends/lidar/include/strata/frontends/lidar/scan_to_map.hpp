// The steps of scan-to-map registration that do not depend on where the prediction comes from,
// so that an estimator can run them with its own absolute prediction (an IMU-propagated pose) and
// extend its own map only with the poses it trusts:
//   prepareScan   range filter + voxel downsampling of a deskewed sweep
//   registerToMap (scan_registration.hpp) from any predicted T_map_sensor
//   extendMap     insert the registered points at a chosen pose and trim the map around it;
//   addInlierLocalizability  X-ICP localizability of the registration's inliers on its report.
// LidarOdometry chains the same three with its constant-velocity prediction.
#pragma once

#include <strata/core/se3.hpp>
#include <strata/frontends/lidar/lidar_scan.hpp>
#include <strata/frontends/lidar/scan_registration.hpp>
#include <strata/frontends/lidar/voxel_map.hpp>

namespace strata::lidar {

/// Keeps min_range_m ≤ ‖p‖ ≤ max_range_m, then one point per voxel of side voxel_m.
PointCloud prepareScan(const PointCloud& points_sensor, double min_range_m, double max_range_m,
                       double voxel_m);

/// prepareScan with the voxel halved (down to min_voxel_m) until at least min_points remain: a
/// narrow scene (a 2.5 m shaft: ~150 points at 0.25 m from a 16-beam sweep) keeps enough points
/// for plane correspondences and for the localizability counts, a wide one keeps the cheap voxel.
PointCloud prepareScan(const PointCloud& points_sensor, double min_range_m, double max_range_m,
                       double voxel_m, std::size_t min_points, double min_voxel_m);

/// Inserts the sensor-frame points at T_map_sensor and drops voxels beyond the map's
/// max_distance_m from the sensor position.
void extendMap(VoxelMap& map, const PointCloud& points_sensor, const SE3& T_map_sensor);

/// X-ICP localizability (core/degeneracy.hpp, Tuna et al. 2023) of a registration's inliers, added
/// to `report`, in the frame F of the report's tangent: points T_F_sensor·p, normals
/// R_map_Fᵀ·n. X-ICP's thresholds are absolute counts (150 points within 45°, 300 within 80°) for
/// dense 64–128-beam sweeps; a 16-beam sweep of 300–1000 inliers is judged by the share of its
/// inlier weight within 45° of a direction instead (`min_aligned_fraction`); the 80° count is not
/// used. LiDAR odometry passes F = the sensor (identity, T_map_source's rotation), an estimator its
/// body (T_B_L, R_W_B).
void addInlierLocalizability(DegeneracyReport& report, const PointCloud& source,
                             const RegistrationResult& reg, const SE3& T_F_sensor, const SO3& R_map_F,
                             double min_aligned_fraction);

}  // namespace strata::lidar
