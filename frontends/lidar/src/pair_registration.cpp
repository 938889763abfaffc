#include <chrono>
#include <cmath>
#include <stdexcept>

#include <strata/frontends/lidar/pair_registration.hpp>
#include <strata/frontends/lidar/voxel_downsample.hpp>

namespace strata::lidar {

PairRegistrationResult registerScans(const PointCloud& source, const PointCloud& target, const SE3& initial,
                                     const PairRegistrationParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  if (params.levels < 1) throw std::invalid_argument("registerScans: levels must be ≥ 1");
  PairRegistrationResult out;
  const PointCloud src = voxelDownsample(source, params.voxel_m);
  const PointCloud tgt = voxelDownsample(target, params.voxel_m);
  out.source_points = static_cast<int>(src.size());
  out.target_points = static_cast<int>(tgt.size());
  SE3 T = initial;
  int iterations = 0;
  for (int level = params.levels - 1; level >= 0; --level) {
    const double voxel = params.voxel_m * std::ldexp(1.0, level);
    // Coarse clouds from the fine ones: fewer points to sort through.
    const PointCloud s = level ? voxelDownsample(src, voxel) : src;
    const PointCloud t = level ? voxelDownsample(tgt, voxel) : tgt;
    VoxelMapParams mp = params.map;
    mp.voxel_m = params.map_voxel_factor * voxel;
    VoxelMap map(mp);
    map.insert(t);
    RegistrationParams rp = params.registration;
    rp.min_correspondence_m *= std::ldexp(1.0, level);
    if (level != params.levels - 1) rp.max_correspondence_m = std::max(rp.min_correspondence_m, params.refine_gate_m);
    if (level > 0) {
      // A coarse level only has to land in the fine level's basin.
      rp.rotation_tol_rad *= 10.0;
      rp.translation_tol_m *= 10.0;
    }
    out.registration = registerToMap(s, map, T, rp);
    T = out.registration.T_map_source;
    iterations += out.registration.iterations;
  }
  out.registration.iterations = iterations;
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace strata::lidar
