#include <strata/frontends/lidar/scan_to_map.hpp>
#include <strata/frontends/lidar/voxel_downsample.hpp>

#include <limits>
#include <vector>

namespace strata::lidar {

PointCloud prepareScan(const PointCloud& points_sensor, double min_range_m, double max_range_m,
                       double voxel_m) {
  return voxelDownsample(rangeFilter(points_sensor, min_range_m, max_range_m), voxel_m);
}

PointCloud prepareScan(const PointCloud& points_sensor, double min_range_m, double max_range_m,
                       double voxel_m, std::size_t min_points, double min_voxel_m) {
  const PointCloud in_range = rangeFilter(points_sensor, min_range_m, max_range_m);
  PointCloud out = voxelDownsample(in_range, voxel_m);
  while (out.size() < min_points && voxel_m * 0.5 >= min_voxel_m) {
    voxel_m *= 0.5;
    out = voxelDownsample(in_range, voxel_m);
  }
  return out;
}

void extendMap(VoxelMap& map, const PointCloud& points_sensor, const SE3& T_map_sensor) {
  PointCloud world(points_sensor.size());
  for (std::size_t i = 0; i < points_sensor.size(); ++i) world[i] = T_map_sensor * points_sensor[i];
  map.insert(world);
  map.removeFar(T_map_sensor.translation());
}

void addInlierLocalizability(DegeneracyReport& report, const PointCloud& source,
                             const RegistrationResult& reg, const SE3& T_F_sensor, const SO3& R_map_F,
                             double min_aligned_fraction) {
  std::vector<Vector3> points, normals;
  std::vector<double> weights;
  const Matrix3 R_F_map = R_map_F.matrix().transpose();
  double total = 0.0;
  for (const Correspondence& c : reg.inliers) {
    points.push_back(T_F_sensor * source[c.source_index]);
    normals.push_back((R_F_map * c.plane.normal).normalized());
    weights.push_back(c.weight);
    total += c.weight;
  }
  LocalizabilityParams lp;
  lp.min_high = min_aligned_fraction * total;
  lp.min_combined = std::numeric_limits<double>::infinity();
  addLocalizability(report, points, normals, weights, lp);
}

}  // namespace strata::lidar
