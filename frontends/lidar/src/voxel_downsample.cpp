#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <strata/frontends/lidar/voxel_downsample.hpp>

namespace strata::lidar {

double LidarScan::endOffset() const {
  if (end_offset_s > 0.0 || time_offsets_s.empty()) return std::max(0.0, end_offset_s);
  return static_cast<double>(*std::max_element(time_offsets_s.begin(), time_offsets_s.end()));
}

PointCloud voxelDownsample(const PointCloud& points, double voxel_m) {
  if (!(voxel_m > 0.0)) throw std::invalid_argument("voxelDownsample: voxel size must be positive");
  const double inv = 1.0 / voxel_m;
  // Sort (key, index) pairs and average runs of equal keys: no hash map, deterministic output.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (!p.allFinite()) continue;
    const auto q = [&](double v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1FFFFF;
    };
    keyed.emplace_back((q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z()), static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  PointCloud out;
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (b < keyed.size() && keyed[b].first == keyed[a].first) sum += points[keyed[b++].second];
    out.push_back(sum / static_cast<double>(b - a));
    a = b;
  }
  return out;
}

PointCloud rangeFilter(const PointCloud& points, double min_range_m, double max_range_m) {
  PointCloud out;
  out.reserve(points.size());
  const double lo = min_range_m * min_range_m, hi = max_range_m * max_range_m;
  for (const auto& p : points) {
    const double r2 = p.squaredNorm();
    if (std::isfinite(r2) && r2 >= lo && r2 <= hi) out.push_back(p);
  }
  return out;
}

}  // namespace strata::lidar
