// Voxel-grid downsampling: one point (the centroid) per occupied cubic voxel of side `voxel_m`.
#pragma once

#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar {

/// Throws std::invalid_argument when voxel_m ≤ 0. Non-finite points are dropped. The output
/// order is deterministic (voxels in order of their first point).
PointCloud voxelDownsample(const PointCloud& points, double voxel_m);

/// Keeps points with min_range ≤ ‖p‖ ≤ max_range (and finite).
PointCloud rangeFilter(const PointCloud& points, double min_range_m, double max_range_m);

}  // namespace strata::lidar
