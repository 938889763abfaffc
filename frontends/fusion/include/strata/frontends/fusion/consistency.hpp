// The estimator's consistency against a ground truth (issue 21): the normalised estimation error
// squared (NEES; Bar-Shalom, Li & Kirubarajan 2001, §5.4) of the newest pose, restricted to the
// directions the LiDAR gate let information in for it. A consistent estimator has E[NEES] = dof;
// the sum of independent NEES values is χ² with the summed dof.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>
#include <strata/frontends/fusion/estimator.hpp>

namespace strata::fusion {

struct PoseNees {
  std::int64_t t_ns = 0;
  /// eᵀ V (Vᵀ C V)⁻¹ Vᵀ e over the accepted subspace V, and over its rotation and translation
  /// parts alone (the accepted directions that are pure rotations / pure translations).
  double nees = 0.0, nees_rotation = 0.0, nees_translation = 0.0;
  int dof = 0, dof_rotation = 0, dof_translation = 0;
  /// The error Log(T̂⁻¹·T_true) and the marginal standard deviations, per tangent axis (body).
  Vector6 error = Vector6::Zero(), sigma = Vector6::Zero();
};

/// The true T_W_B at t by geodesic interpolation between the two neighbouring ground-truth states
/// (sweep ends fall between the 200 Hz truth samples: the nearest one is off by up to 6 mm at
/// 2.5 m/s, more than the registration's σ). nullopt outside the ground truth's span.
std::optional<SE3> truthPoseAt(const datasets::GroundTruth& gt, std::int64_t t_ns);

/// NEES of the newest state's pose (error and covariance as below) in the orthogonal complement
/// of `withheld` (tangent directions [ω; ρ], need not be unit or independent; none: all six).
PoseNees newestPoseNees(const Estimator& estimator, const SE3& T_W_B_true,
                        const std::vector<Vector6>& withheld);

/// NEES of the newest state's pose, error e = Log(T̂⁻¹·T_true) ([ω; ρ], the smoother's
/// right-perturbation tangent), covariance C its marginal over the smoother's window (marginal
/// prior included), restricted to the orthogonal complement of the directions the gate withheld
/// for that state's sweep (all six when the sweep was accepted whole). nullopt when the newest
/// state is not a sweep's whose registration entered (rejected, the map's first, empty).
std::optional<PoseNees> newestPoseNees(const Estimator& estimator, const SE3& T_W_B_true);

/// The p-quantile of χ²(dof) for the standard normal quantile z of p (Wilson & Hilferty 1931:
/// (χ²/k)^{1/3} ≈ N(1 − 2/(9k), 2/(9k)); within 0.5 % of the exact value for k ≥ 5 at z = ±1.96).
double chiSquareQuantile(double dof, double z);

}  // namespace strata::fusion
