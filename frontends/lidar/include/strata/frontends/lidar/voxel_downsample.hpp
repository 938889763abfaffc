// Voxel-grid downsampling: one point per occupied cubic voxel of side `voxel_m`, the measured
// point nearest the voxel's centroid. Not the centroid itself: in a voxel that holds two surfaces
// (a floor meeting a wall) it lies on neither, and those phantom points entered the map and its
// plane fits (room: the height drifted 0.28 m in 60 s with centroids, 0.12 m with measured points).
#pragma once

#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar {

/// Throws std::invalid_argument when voxel_m ≤ 0. Non-finite points are dropped. The output
/// order is deterministic (voxels in order of their first point); of two points equally near a
/// centroid the first is kept.
PointCloud voxelDownsample(const PointCloud& points, double voxel_m);

/// Keeps points with min_range ≤ ‖p‖ ≤ max_range (and finite).
PointCloud rangeFilter(const PointCloud& points, double min_range_m, double max_range_m);

}  // namespace strata::lidar
