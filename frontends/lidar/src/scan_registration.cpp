#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <strata/frontends/lidar/scan_registration.hpp>

namespace strata::lidar {

namespace {
struct Accumulated {
  Matrix6 H = Matrix6::Zero();
  Vector6 g = Vector6::Zero();
  int count = 0;
  double sum_r2 = 0.0;
};

// One linearisation: correspondences at T, then H = Σ w JᵀJ/σ², g = Σ w Jᵀr/σ² with
// J = nᵀ[−R p^, R] (∂(T p)/∂δ for T ⊕ δ = T·Exp(δ)).
Accumulated linearize(const PointCloud& source, const VoxelMap& map, const SE3& T, double gate,
                      const RegistrationParams& p, std::vector<Correspondence>* inliers) {
  Accumulated acc;
  const Matrix3 R = T.rotation().matrix();
  const Vector3 t = T.translation();
  const double inv_s2 = 1.0 / (p.sigma_m * p.sigma_m);
  Eigen::Matrix<double, 6, 6> H = Matrix6::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Vector3 q = R * source[i] + t;
    const VoxelMap::PointRef ref = map.nearest(q, gate);
    if (!ref.found()) continue;
    const MapPlane& mp = map.plane(ref);
    if (!mp.valid) continue;
    const double r = mp.plane.signedDistance(q);
    if (std::abs(r) > gate) continue;
    const double w = p.kernel.weight(r * r * inv_s2) * inv_s2;
    if (w <= 0.0) continue;
    // J = [ (R p) × n ; n ]ᵀ rotated into the body: nᵀ(−R p^) = (p × Rᵀn)ᵀ, nᵀR = (Rᵀn)ᵀ.
    const Vector3 nb = R.transpose() * mp.plane.normal;
    Vector6 J;
    J << source[i].cross(nb), nb;
    H.selfadjointView<Eigen::Lower>().rankUpdate(J, w);
    acc.g += (w * r) * J;
    acc.sum_r2 += r * r;
    ++acc.count;
    if (inliers) inliers->push_back({static_cast<int>(i), mp.plane, w / inv_s2});
  }
  acc.H = H.selfadjointView<Eigen::Lower>();
  return acc;
}
}  // namespace

RegistrationResult registerToMap(const PointCloud& source, const VoxelMap& map, const SE3& initial,
                                 const RegistrationParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(params.sigma_m > 0.0)) throw std::invalid_argument("registerToMap: sigma_m must be positive");
  const DegeneracyParams& dp = params.degeneracy;

  RegistrationResult res;
  res.T_map_source = initial;
  double gate = params.max_correspondence_m;
  Accumulated acc;
  // At the finest gate the associations can cycle through two or three sets (a few points
  // switching plane or gate side each step), each step's result the next one's start: the pose
  // returns to where it was a few steps back and would repeat until max_iterations. The poses
  // reached at the finest gate, newest last (a few: longer cycles were not seen).
  constexpr std::size_t kCycleMemory = 4;
  std::vector<SE3> at_finest;
  for (int it = 0; it < params.max_iterations; ++it) {
    acc = linearize(source, map, res.T_map_source, gate, params, nullptr);
    if (acc.count < params.min_correspondences)
      throw std::runtime_error("registerToMap: only " + std::to_string(acc.count) +
                               " point-to-plane correspondences at iteration " + std::to_string(it) +
                               " (need " + std::to_string(params.min_correspondences) + ")");
    res.degeneracy = analyzeDegeneracy(acc.H, dp);
    Vector6 step;
    if (params.solution_remapping) {
      Matrix6 Hd = acc.H;
      Hd.diagonal() *= 1.0 + params.lm_lambda;
      step = params.lm_lambda > 0.0 ? analyzeDegeneracy(Hd, dp).solveWellConstrained(acc.g)
                                    : res.degeneracy.solveWellConstrained(acc.g);
      res.remapped = res.remapped || res.degeneracy.degenerate();
    } else {
      Matrix6 Hd = acc.H;
      Hd.diagonal() *= 1.0 + params.lm_lambda;
      Hd.diagonal().array() += 1e-9 * Hd.diagonal().maxCoeff();  // keeps a singular H solvable
      step = -Hd.ldlt().solve(acc.g);
    }
    res.T_map_source = res.T_map_source * SE3::exp(step);
    res.iterations = it + 1;
    if (params.verbose)
      std::cerr << "iteration " << it << ": gate " << gate << " m, " << acc.count << " correspondences, rms "
                << std::sqrt(acc.sum_r2 / acc.count) << " m, step |w| " << step.head<3>().norm()
                << " rad |v| " << step.tail<3>().norm() << " m, degenerate " << res.degeneracy.numDegenerate()
                << ", condition " << res.degeneracy.condition_number << "\n";
    const bool at_finest_gate = gate <= params.min_correspondence_m;
    gate = std::max(params.min_correspondence_m, gate * params.gate_decay);
    const auto small = [&](const Vector6& d) {
      return d.head<3>().norm() < params.rotation_tol_rad && d.tail<3>().norm() < params.translation_tol_m;
    };
    if (at_finest_gate) {
      if (small(step)) {
        res.converged = true;
        break;
      }
      for (const SE3& T : at_finest) res.cycled = res.cycled || small((T.inverse() * res.T_map_source).log());
      if (res.cycled) break;
      if (at_finest.size() == kCycleMemory) at_finest.erase(at_finest.begin());
      at_finest.push_back(res.T_map_source);
    }
  }
  // The Hessian of the last linearisation, taken at the pose before the last step (converged: a
  // negligible step; cycled: another pose of the cycle): no extra correspondence pass.
  if (params.keep_correspondences) acc = linearize(source, map, res.T_map_source, gate, params, &res.inliers);
  res.hessian = acc.H;
  res.degeneracy = analyzeDegeneracy(acc.H, dp);
  res.correspondences = acc.count;
  res.rms_residual_m = acc.count ? std::sqrt(acc.sum_r2 / acc.count) : 0.0;
  res.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace strata::lidar
