// Triangulation of a point from ≥ 2 unit bearings in posed cameras: a linear (DLT) estimate, then
// Gauss-Newton on the tangent-plane bearing error, with the checks that tell a usable point from a
// degenerate one (Hartley & Zisserman, "Multiple View Geometry", §12.2 and §12.6).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>

namespace strata {

struct BearingObservation {
  SE3 T_W_C;          ///< camera pose (world from camera)
  Vector3 bearing_C;  ///< unit direction of the point in that camera (any norm; normalised)
};

enum class TriangulationStatus {
  kOk,
  kTooFewViews,     ///< fewer than two observations
  kLowParallax,     ///< the largest angle between two rays at the point is below min_parallax
  kIllConditioned,  ///< the DLT system is (near) rank-deficient: rays (near) parallel or cameras coincide
  kBehindCamera,    ///< the point lies behind some camera along its bearing (cheirality)
  kNotConverged,    ///< Gauss-Newton did not converge
  kInconsistent,    ///< some bearing misses the refined point by more than max_angular_error
};

std::string toString(TriangulationStatus s);

struct TriangulationParams {
  /// Smallest acceptable angle between two viewing rays at the point, radians (1°).
  double min_parallax = 1.0 * M_PI / 180.0;
  /// Largest acceptable σ_max/σ_min of the DLT's 3 × 3 normal matrix.
  double max_condition = 1e8;
  /// Largest tolerated angle between an observed bearing and the direction to the point, radians.
  double max_angular_error = 5.0 * M_PI / 180.0;
  int max_iterations = 30;
};

struct TriangulationResult {
  TriangulationStatus status = TriangulationStatus::kTooFewViews;
  Vector3 point_W = Vector3::Zero();
  double parallax = 0.0;            ///< largest ray angle at the point, radians
  double condition = 0.0;           ///< condition number of the DLT normal matrix
  double max_angular_error = 0.0;   ///< after refinement, radians
  int iterations = 0;
  bool ok() const { return status == TriangulationStatus::kOk; }
};

/// DLT: each view gives b × (R_WCᵀ(p − t_WC)) = 0, two independent rows per view; the stacked system is solved in least squares. Then Gauss-Newton minimises
/// Σ ‖B_iᵀ (R_WCᵢᵀ(p − tᵢ))/‖·‖ ‖² with B_i a tangent basis at the observed bearing bᵢ, which is
/// defined for bearings at any angle (fisheye rays beyond 90°).
TriangulationResult triangulate(const std::vector<BearingObservation>& views, const TriangulationParams& params = {});

}  // namespace strata
