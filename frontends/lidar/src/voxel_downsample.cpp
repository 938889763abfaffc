#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <strata/frontends/lidar/voxel_downsample.hpp>

namespace strata::lidar {

PointCloud voxelDownsample(const PointCloud& points, double voxel_m) {
  if (!(voxel_m > 0.0)) throw std::invalid_argument("voxelDownsample: voxel size must be positive");
  const double inv = 1.0 / voxel_m;
  // Open-addressing accumulation (linear probing, ≤ 50 % full): one pass, no sort; the output is
  // in order of each voxel's first point, so deterministic.
  std::size_t cap = 1024;
  while (cap < 2 * points.size()) cap *= 2;
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> keys(cap, kEmpty);
  std::vector<std::uint32_t> slot(cap);
  std::vector<Eigen::Vector3d> sums;
  std::vector<std::uint32_t> counts;
  std::vector<std::uint32_t> voxel_of(points.size(), ~std::uint32_t{0});
  const std::size_t mask = cap - 1;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Eigen::Vector3d& p = points[n];
    if (!p.allFinite()) continue;
    const auto q = [&](double v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) &
             0x1FFFFF;
    };
    const std::uint64_t key = (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
    std::uint64_t h = key * 0x9E3779B97F4A7C15ULL;
    std::size_t i = static_cast<std::size_t>(h >> 20) & mask;
    while (keys[i] != kEmpty && keys[i] != key) i = (i + 1) & mask;
    if (keys[i] == kEmpty) {
      keys[i] = key;
      slot[i] = static_cast<std::uint32_t>(sums.size());
      sums.push_back(p);
      counts.push_back(1);
    } else {
      sums[slot[i]] += p;
      ++counts[slot[i]];
    }
    voxel_of[n] = slot[i];
  }
  // The measured point nearest each voxel's centroid: the centroid itself of a voxel that holds
  // two surfaces (a floor meeting a wall, two beam rings of an edge) lies on neither.
  std::vector<double> best(sums.size(), std::numeric_limits<double>::infinity());
  PointCloud out(sums.size());
  for (std::size_t k = 0; k < sums.size(); ++k) sums[k] /= static_cast<double>(counts[k]);
  for (std::size_t n = 0; n < points.size(); ++n) {
    const std::uint32_t k = voxel_of[n];
    if (k == ~std::uint32_t{0}) continue;
    const double d2 = (points[n] - sums[k]).squaredNorm();
    if (d2 < best[k]) {
      best[k] = d2;
      out[k] = points[n];
    }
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
