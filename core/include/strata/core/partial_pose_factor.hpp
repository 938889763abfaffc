// Information about one pose restricted to a subspace: what a degenerate measurement (a corridor
// or shaft scan) may still say, and nothing along the directions it cannot observe.
//
// Withholding directions U = [u₁ … u_m] (tangent [ω; ρ]) from the quadratic model
// q(δ) = ½δᵀHδ + gᵀδ means minimising q over the component along U (a Schur complement):
//   q_w(δ) = min_a q(δ + U a),   H_w = H − HU(UᵀHU)⁻¹UᵀH,   g_w = g − HU(UᵀHU)⁻¹Uᵀg,
// so q_w(δ + U b) = q_w(δ) for every b: H_w U = 0 and Uᵀg_w = 0 exactly, the batch adds no
// information along U whatever their coupling to the rest. When U are eigenvectors of the scaled
// Hessian (DegeneracyReport) this is the eigen-truncation H_w = D Σ_kept λ v vᵀ D of Zhang et al.
// (ICRA 2016). It is computed on a square root H = RᵀR: with Π the orthogonal projector onto
// range(R U), R_w = (I − Π)R, so the inverse of a nearly singular UᵀHU is never formed (the
// "partially constrained factor" of Hinduja, Ho & Kaess, IROS 2019, in information form).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include <strata/core/factor.hpp>
#include <strata/core/linearized_prior_factor.hpp>
#include <strata/core/se3.hpp>

namespace strata {

using SqrtInformation6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;

struct SubspaceInformation {
  Matrix6 information = Matrix6::Zero();  // H_w: H_w u = 0 for every withheld u
  Vector6 gradient = Vector6::Zero();     // g_w: uᵀg_w = 0
  /// P = I − U(KᵀU)⁻¹Kᵀ, K = (H + μD²)U, D = diag(L·I₃, I₃), μ = 1e-9·tr(D⁻¹HD⁻¹): P² = P,
  /// P u = 0, and its range is {x : Uᵀ(H + μD²)x = 0}, the H-orthogonal complement of U (μ keeps
  /// it defined when U is an exact null space of H, choosing there the complement orthogonal in
  /// the scaled coordinates). For U the degenerate eigen-directions of a DegeneracyReport with
  /// lever arm L it is the report's projector D⁻¹V_wV_wᵀD.
  Matrix6 projector = Matrix6::Identity();
  /// Dimension of span(U) (dependent or repeated directions count once) and of the rest.
  int withheld = 0;
  int kept() const { return 6 - withheld; }
};

/// Withholds span(U) from ½δᵀHδ + gᵀδ (see above). H symmetric positive semi-definite (only
/// its lower triangle is read); directions need not be unit or independent (span is taken with a
/// 1e-9 relative rank threshold). `rotation_scale_m` is the lever arm L of the projector only
/// (DegeneracyReport::params.rotation_scale_m); the information does not depend on it. Throws
/// std::invalid_argument on non-finite input or L ≤ 0.
SubspaceInformation withholdDirections(const Matrix6& H, const Vector6& g,
                                       const std::vector<Vector6>& withheld, double rotation_scale_m = 1.0);

/// W with WᵀW = H for a symmetric positive semi-definite H: rows √λ vᵀ of the eigenpairs with
/// λ > 1e-12·λmax (fewer rows than 6 when H is singular; none when H = 0).
SqrtInformation6 sqrtInformation(const Matrix6& H);

/// A pose measurement Z = (R_z, t_z) of X = (R, t) (T_W_B, or any SE3 variable) with a possibly
/// singular information H_w, on the rotation and translation errors in Z's frame:
///   r = W·e,  e = [Log(R_zᵀR); R_zᵀ(t − t_z)],  WᵀW = H_w,
/// one row per direction H_w constrains. To first order e = Log(Z⁻¹X) (both are δ at X = Z·Exp(δ)),
/// so its information at X = Z is exactly H_w, in the tangent of the registration's Hessian.
/// This chart rather than the full SE(3) log: moving X along a withheld translation (the
/// corridor's axis, the shaft's vertical, in Z's frame) changes e only along that axis whatever
/// the rotation error, so the factor exerts no pull there anywhere, where Log(Z⁻¹X) mixes its
/// translation with the rotation error (V(ω)⁻¹). Jacobian (right perturbation):
///   ∂e/∂δ = [[J_r⁻¹(Log(R_zᵀR)), 0], [0, R_zᵀR]].
class PartialPoseFactor final : public Factor {
 public:
  /// Throws std::invalid_argument when H_w is non-finite, not symmetric or has no direction
  /// above the threshold of sqrtInformation (a factor that constrains nothing is a caller's bug:
  /// the gate rejects such a batch instead).
  PartialPoseFactor(Key key, const SE3& measured, const Matrix6& information);

  int dim() const override { return static_cast<int>(W_.rows()); }
  double linearize(const Values& values, LinearizedFactor& out) const override;
  double error(const Values& values) const override;
  std::string name() const override { return "PartialPoseFactor"; }

  const SE3& measured() const { return measured_; }
  const SqrtInformation6& sqrtInformation() const { return W_; }
  Matrix6 information() const { return W_.transpose() * W_; }

 private:
  SE3 measured_;
  SqrtInformation6 W_;
};

/// The Gauss-Newton model (H = ΣAᵀA, g = ΣAᵀb, robust factors with their IRLS weights) of
/// factors whose only variable is the SE3 `key`, linearised at `pose`. Throws
/// std::invalid_argument naming the factor when one touches another variable.
void linearizeOnPose(const std::vector<FactorPtr>& factors, Key key, const SE3& pose, Matrix6& H, Vector6& g);

/// restrictFactors on a batch already linearised at `pose` (H, g from linearizeOnPose), so that a
/// caller that analysed the batch does not linearise it again.
std::shared_ptr<LinearizedPriorFactor> restrictLinearization(Key key, const SE3& pose, const Matrix6& H,
                                                             const Vector6& g,
                                                             const std::vector<Vector6>& withheld);

/// A batch of arbitrary factors on one pose summarised by its linearisation at `pose` with the
/// directions `withheld` marginalised out: a LinearizedPriorFactor frozen at `pose` whose
/// information is H_w (withholdDirections). Null when nothing is left.
std::shared_ptr<LinearizedPriorFactor> restrictFactors(const std::vector<FactorPtr>& factors, Key key,
                                                       const SE3& pose, const std::vector<Vector6>& withheld);

}  // namespace strata
