// Relative-pose outlier rejection on unit bearings, so that it works through any lens, a 190°
// fisheye included (rays beyond 90° have no normalised image coordinates, which OpenCV's
// findEssentialMat / findFundamentalMat need).
// Epipolar constraint for a point seen along b₀ in frame 0 and b₁ in frame 1, with
// p₁ = R p₀ + t:  b₁ᵀ E b₀ = 0, E = [t]ₓ R (Hartley & Zisserman, "Multiple View Geometry", §9.6).
// E is fitted by the linear 8-point algorithm on bearings (§11.1; unit vectors need no Hartley
// normalisation), projected onto the essential manifold (singular values (s, s, 0)), inside RANSAC
// (Fischler & Bolles 1981) with the adaptive iteration count N = log(1 − p) / log(1 − w⁸).
// The error of a pair is the angle between b₁ and the epipolar plane of b₀ (normal E b₀), and
// symmetrically; the larger of the two is compared with the threshold.
// Pure rotation (t = 0) makes E a family {R [t]ₓ}: every member still satisfies the inliers, so
// the test keeps working for a turning camera, but RANSAC then picks the member that absorbs the
// most outliers (those displaced along its epipolar lines): a few more slip through than with
// translation. No two-view test sees a displacement along the epipolar line. So a rotation
// b₁ = R b₀ is fitted too (2-point RANSAC, Horn / Kabsch on the pairs): when it explains at least
// rotation_share of E's inliers, the motion is a rotation as far as the threshold can tell, and
// the stricter rotation model classifies the pairs (a 2D test where E's is 1D).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace strata::visual {

struct BearingRansacOptions {
  double threshold_rad = 1.0 / 460.0;  ///< epipolar angle of an inlier (≈ 1 px at f = 460 px)
  double confidence = 0.99;            ///< probability of drawing one outlier-free sample
  int max_iterations = 200;            ///< bounds the time at high outlier shares
  /// A rotation explaining this share of E's inliers classifies instead of E. Lower: more frames
  /// judged rotation-only, near points with parallax beyond the threshold dropped there.
  double rotation_share = 0.9;
  std::uint64_t seed = 1;  ///< deterministic sampling
};

struct BearingRansacResult {
  bool estimated = false;  ///< false with fewer than 8 pairs: every pair is kept
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  std::vector<char> inlier;  ///< per pair
  int inliers = 0;
  int iterations = 0;
  bool rotation_only = false;                       ///< the rotation model classified the pairs
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< b₁ ≈ R b₀, when rotation_only
};

/// Angle (radians) between b₁ and the epipolar plane E b₀, and between b₀ and Eᵀ b₁: the larger.
double epipolarAngle(const Eigen::Matrix3d& E, const Eigen::Vector3d& b0, const Eigen::Vector3d& b1);

/// The essential matrix of ≥ 8 pairs (least squares over all of them), rank 2, unit Frobenius norm.
Eigen::Matrix3d essentialFromBearings(const std::vector<Eigen::Vector3d>& b0,
                                      const std::vector<Eigen::Vector3d>& b1,
                                      const std::vector<int>& indices);

/// The rotation R minimising Σ‖b₁ − R b₀‖² over the pairs (Kabsch: SVD of Σ b₁ b₀ᵀ).
Eigen::Matrix3d rotationFromBearings(const std::vector<Eigen::Vector3d>& b0,
                                     const std::vector<Eigen::Vector3d>& b1, const std::vector<int>& indices);

/// RANSAC over the pairs (b0[i], b1[i]); the final E is refitted on all inliers.
BearingRansacResult ransacEssential(const std::vector<Eigen::Vector3d>& b0,
                                    const std::vector<Eigen::Vector3d>& b1,
                                    const BearingRansacOptions& options = {});

}  // namespace strata::visual
