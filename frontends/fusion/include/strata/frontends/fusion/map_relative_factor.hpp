// A scan-to-map registration entered relative to the pose that built the map (the map's anchor).
//
// The estimator's LiDAR map is made of sweeps inserted at its own estimates, so a registration
// against it measures the pose relative to the map, not to the world: the map's error (the error
// of the poses that built it) is in the registered pose and in no covariance. Entered as a
// PartialPoseFactor on X_k it is an absolute constraint with the registration's mm-level
// information, and the estimate's covariance stops growing while its error drifts with the map
// (nees-report.md: NEES ~1e4 per dof in the shaft). Entered relative to the anchor X_a, the map's
// error is the anchor's, which the smoother's covariance carries: the absolute covariance grows
// like an odometry's. Adding the anchor's covariance to a unary factor instead would count the
// anchor twice (its error is in the map and in X_a's estimate): the covariance would converge to
// √(Q·R) (Q the IMU's, R the registration's per sweep), not grow.
//
// Measurement Z = T̂_a⁻¹·T_reg (T̂_a the anchor's estimate when the sweep is registered), the
// relative pose T_rel = X_a⁻¹·X_k, the PartialPoseFactor's chart and (possibly singular, the
// gate's) information H_w on the right perturbation of X_k:
//   r = W·e(Z, T_rel),  WᵀW = H_w,
//   ∂T_rel/∂δ_k = I,  ∂T_rel/∂δ_a = −Adj(T_rel⁻¹)   (right perturbations).
#pragma once

#include <strata/core/partial_pose_factor.hpp>

namespace strata::fusion {

class MapRelativeFactor final : public Factor {
 public:
  /// `registered` is the gate's PartialPoseFactor on `key` (measurement T_reg, information H_w);
  /// `anchor_estimate` the anchor's estimate T̂_a at registration time.
  MapRelativeFactor(Key anchor, const SE3& anchor_estimate, const PartialPoseFactor& registered);

  int dim() const override { return relative_.dim(); }
  double linearize(const Values& values, LinearizedFactor& out) const override;
  double error(const Values& values) const override;
  std::string name() const override { return "MapRelativeFactor"; }

 private:
  Values relativeValues(const Values& values, SE3* T_rel) const;
  PartialPoseFactor relative_;  // on keys_[1], measurement Z, evaluated at T_rel
};

}  // namespace strata::fusion
