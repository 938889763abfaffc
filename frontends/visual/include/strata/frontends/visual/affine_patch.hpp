// Affine Lucas-Kanade on one patch, inverse compositional (Baker & Matthews, "Lucas-Kanade 20 Years
// On", IJCV 2004, §3.2; the affine model of Shi & Tomasi, CVPR 1994, §4): the patch a feature had
// when it was first seen, T(a + d) for d on a square grid, is found in a later image I at c + A·d,
// with a brightness offset β, by Gauss-Newton on
//   Σ_d (T(a + W(d; Δ)) + β + Δβ − I(c + A·d))²,   W(d; Δ) = Δc + (1 + ΔA)·d,
// then c + A·d ← (c + A·d) ∘ W(d; Δ)⁻¹. The Jacobian is the template's, so the Hessian is computed
// once per patch and each iteration only samples I. The 2 × 2 A follows the patch's growth and shear
// under motion along the view, which a frame-to-frame translational model leaves as a drift that
// builds up along the track.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace strata::visual::detail {

struct Patch {
  int half = 0;               ///< the grid is d ∈ [−half, half]², row-major
  std::vector<float> values;  ///< T(a + d)
  /// Per grid point the template Jacobian row [Tu·du, Tu·dv, Tv·du, Tv·dv, Tu, Tv, 1] (central
  /// differences), and the inverse of Σ JᵀJ; empty when the patch does not fit in the image or has
  /// no texture in some direction (singular Σ JᵀJ).
  std::vector<Eigen::Matrix<double, 7, 1>> jacobian;
  Eigen::Matrix<double, 7, 7> hessian_inverse = Eigen::Matrix<double, 7, 7>::Zero();
  bool usable() const { return !jacobian.empty(); }
};

/// The patch of CV_8UC1 `image` around `px` (bilinear), with its Jacobian and inverse Hessian.
Patch samplePatch(const cv::Mat& image, const Eigen::Vector2d& px, int half);

struct AffineFit {
  bool converged = false;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();  ///< c
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  double rms = 0.0;  ///< photometric residual of the last iteration, grey levels
};

/// Gauss-Newton from (c0, A0); converged when the step moves c by less than `epsilon_px` within
/// `iterations`; not converged when the patch is not usable, the warped patch leaves the image or
/// A becomes singular.
AffineFit alignAffine(const Patch& T, const cv::Mat& image, const Eigen::Vector2d& c0,
                      const Eigen::Matrix2d& A0, int iterations, double epsilon_px);

}  // namespace strata::visual::detail
