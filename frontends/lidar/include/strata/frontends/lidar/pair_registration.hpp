// Registration of one scan against another: both voxel-downsampled, the target made into a
// VoxelMap, then registerToMap; coarse to fine over `levels` resolutions (voxel sizes
// voxel_m·2^k, k = levels−1 … 0), each level starting from the previous one's estimate. Coarse
// levels smooth the objective: on the real pair a 5° tilt falls into a local minimum 1.2° off at
// 0.25 m alone and into the right one through 0.5 m first. T_map_source is T_target_source.
#pragma once

#include <strata/frontends/lidar/scan_registration.hpp>

namespace strata::lidar {

struct PairRegistrationParams {
  double voxel_m = 0.25;  // downsampling of both clouds
  /// The target map's voxels are map_voxel_factor × voxel_m (exact nearest neighbours and plane
  /// neighbourhoods up to that radius).
  double map_voxel_factor = 2.0;
  int levels = 2;
  /// Correspondence gate at the start of the levels after the first (they start close).
  double refine_gate_m = 1.0;
  VoxelMapParams map{0.5, 20, 0.0, 1e9, 8, 5, 0.1, 0.1};
  RegistrationParams registration;
};

struct PairRegistrationResult {
  RegistrationResult registration;           // of the finest level; iterations summed over levels
  int source_points = 0, target_points = 0;  // after downsampling
  double time_s = 0.0;                       // downsampling, map, registration
};

PairRegistrationResult registerScans(const PointCloud& source, const PointCloud& target, const SE3& initial,
                                     const PairRegistrationParams& params = {});

}  // namespace strata::lidar
