// A bounded local map for scan-to-map registration: a hash map of cubic voxels (side
// `voxel_m`), each holding at most `max_points_per_voxel` points (a new point is also dropped
// when it is closer than `min_point_distance_m` to one already stored), and voxels farther than
// `max_distance_m` from the sensor are removed (removeFar). Memory is therefore bounded by
// (voxels in a ball of max_distance_m) × max_points_per_voxel.
//
// Correspondences: the nearest map point within a radius (searching the 27 voxels around the
// query, so exact up to voxel_m), and the plane through the k nearest map points of that point
// (through all within sparse_plane_radius_m where those are too sparse), cached per map point and
// refitted when a new point would join its k nearest (grown fits: when one arrives within a voxel).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include <strata/factors/point_to_plane_factor.hpp>
#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar {

struct VoxelMapParams {
  double voxel_m = 0.5;
  int max_points_per_voxel = 20;
  double min_point_distance_m = 0.05;
  double max_distance_m = 100.0;
  /// Plane fit: k nearest neighbours (at least min_plane_points of them, all within voxel_m).
  int plane_neighbors = 8;
  int min_plane_points = 5;
  /// Planarity: the fit is kept when every neighbour is within plane_max_distance_m of the plane,
  /// λ₀ ≤ max_flatness·λ₁ and λ₁ ≥ min_spread·λ₂ (eigenvalues of the neighbours' covariance,
  /// ascending): thin across the plane (no blobs), wide in both in-plane directions (no lines,
  /// whose normal would be arbitrary). A single ring arc of a sparse scanner is nearly a line: its
  /// normal tilts, with range noise, about the arc's tangent. Far down a corridor that tangent is
  /// across the axis, so such planes leak information into the degenerate axis (1/300 of the
  /// strongest with 0.05 in the 16-beam example test, under 1/1500 with 0.2). 0.2, however,
  /// drops the floor rings that pin height in a large hall (7 cm drift over 4 m in the benchmark
  /// against 2 mm with 0.05), hence the default 0.05.
  double plane_max_distance_m = 0.1;
  double max_flatness = 0.1;
  double min_spread = 0.05;
  /// Off here (0, LidarOdometry's default); the fusion estimator's map uses 1 m
  /// (LidarSourceParams::map). With 1.5 m a 6 s shaft flight (seed 7) loses 16 of 59 sweeps to
  /// registrations that end > 1 m from the prediction, 6 with 1 m, none with 0 (cause not found:
  /// lidar-report.md).
  /// A neighbourhood too sparse for a plane within voxel_m (too few points, a line, or thin but
  /// too narrow for λ₀ ≤ max_flatness·λ₁) is grown over the map points within this radius (0 or
  /// ≤ voxel_m: off): from the plane through the line that most points around lie on, points
  /// within plane_max_distance_m are added and the plane refitted; the result passes the same
  /// tests, holds the first neighbours, and has the points off it on one side (a surface seen from
  /// its free side). Why: a 16-beam scanner's floor and ceiling rings lie 1–2 m apart (2° beams
  /// meeting a floor 1.5–2 m below at 5–10 m), each a line within voxel_m, so a room's floor and
  /// ceiling carried almost no plane and its height was held by wall normals that tilt with noise
  /// (room: 18 % of sweeps flagged vertical, 6 % with 1.5 m). Trade: far down a corridor, where
  /// rings are metres apart, arcs of two surfaces can be joined into a plane that is not there
  /// (a sparse 6-sweep 16-beam map in test_lidar_examples runs with 0); planes of a dense map
  /// are unchanged. Grown fits are refreshed by arrivals within one voxel, as the fine ones.
  double sparse_plane_radius_m = 0.0;
};

/// A map point's plane, as cached.
struct MapPlane {
  Plane plane;
  bool valid = false;
};

class VoxelMap {
 public:
  explicit VoxelMap(const VoxelMapParams& params = {});

  const VoxelMapParams& params() const { return params_; }
  /// Adds map-frame points (subject to the per-voxel cap and spacing).
  void insert(const PointCloud& points_map);
  /// Drops voxels whose centre is farther than max_distance_m from `center`.
  void removeFar(const Eigen::Vector3d& center);
  void clear();

  std::size_t numVoxels() const { return voxels_.size(); }
  std::size_t numPoints() const;
  bool empty() const { return voxels_.empty(); }

  /// A map point, addressed by voxel slot and index inside the voxel.
  struct PointRef {
    int voxel = -1;
    int index = -1;
    double squared_distance = 0.0;
    bool found() const { return voxel >= 0; }
  };
  /// The nearest map point within max_distance (≤ voxel_m for an exact answer).
  PointRef nearest(const Eigen::Vector3d& query, double max_distance) const;
  /// The (cached) plane through the k nearest neighbours of a map point; `valid` is false when the
  /// neighbourhood fails the planarity check. Not thread-safe (fills the cache).
  const MapPlane& plane(const PointRef& ref) const;
  const Eigen::Vector3d& point(const PointRef& ref) const { return voxels_[ref.voxel].points[ref.index]; }

 private:
  struct Voxel {
    Eigen::Vector3i coord;
    std::vector<Eigen::Vector3d> points;
    mutable std::vector<MapPlane> planes;
    mutable std::vector<std::uint8_t> plane_state;  // 0 unknown, 1 computed
    // A new point this close (squared, m²) to a computed plane's map point refits it.
    mutable std::vector<double> refit_r2;
  };
  Eigen::Vector3i coordOf(const Eigen::Vector3d& p) const;
  int find(const Eigen::Vector3i& c) const;
  int findOrCreate(const Eigen::Vector3i& c);
  void rebuildIndex();
  void invalidatePlanesAround(const Eigen::Vector3i& c);
  void invalidatePlanesReaching(const Eigen::Vector3d& p);
  // Also sets refit_r2: how close a new point must come to `center` to change this fit.
  MapPlane fitPlane(const Eigen::Vector3d& center, double& refit_r2) const;
  // Appends every map point within `radius` of `center`.
  void gatherWithin(const Eigen::Vector3d& center, double radius,
                    std::vector<const Eigen::Vector3d*>& out) const;

  VoxelMapParams params_;
  double inv_voxel_;
  std::vector<Voxel> voxels_;
  // Open-addressing hash table (linear probing) from packed voxel coordinates to slots in
  // voxels_; capacity a power of two, kept at most half full. Key and slot side by side: one
  // cache line per probe.
  struct Entry {
    std::uint64_t key;
    int slot;
  };
  std::vector<Entry> table_;
  // Planes fitted since the last clear: while none is, insertion has nothing to invalidate.
  mutable bool any_plane_ = false;
};

}  // namespace strata::lidar
