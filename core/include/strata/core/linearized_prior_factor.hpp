// LinearizedPriorFactor (a marginal factor): the Gaussian left on a set of variables when others
// are marginalised out, kept at a frozen linearisation point x̄ (first-estimate Jacobians, so the
// information the prior carries never changes with later estimates and the estimator stays
// consistent; Huang, Mourikis & Roumeliotis, "First-estimates Jacobian EKF", ICRA 2008).
//
// Given the quadratic model ½δᵀHδ + gᵀδ of the marginal at x̄ (δ stacked in key order), the cost is
//   ½‖R·(x ⊖ x̄) + r₀‖²,   RᵀR = H,  Rᵀr₀ = g,   x ⊖ x̄ = Values::local (x̄⁻¹x chart per variable),
// equal to the model up to a constant at x = x̄ ⊕ δ to first order in the chart. R comes from the
// eigen-decomposition H = VΛVᵀ keeping the eigenvalues above a relative threshold: R = Λ₊^{1/2}V₊ᵀ,
// r₀ = Λ₊^{-1/2}V₊ᵀg, so a rank-deficient marginal (a gauge freedom left in it) has fewer residual
// rows instead of a singular square root.
//
// The Jacobian is exact for the cost above: ∂r/∂δ_k = R_k·J_k with J_k = ∂(x̄_k⁻¹·x_k·Exp(δ))/∂δ
// the right-Jacobian inverse of the chart at x_k ⊖ x̄_k (SO3, SE3, SE2), identity for vectors and
// scalars. Other variable types are rejected when the factor is made.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include <strata/core/factor.hpp>
#include <strata/core/values.hpp>

namespace strata {

class LinearizedPriorFactor final : public Factor {
 public:
  /// `linearization_point` must hold every key (extra keys are ignored); H is the information
  /// (symmetric positive semi-definite, size Σ dim(k)) and g the gradient of the marginal cost at
  /// that point, both with blocks in the order of `keys`. Throws std::invalid_argument on wrong
  /// sizes, a non-finite or non-symmetric H, or a variable type without a known chart Jacobian,
  /// ValuesError on a key missing from `linearization_point`.
  LinearizedPriorFactor(std::vector<Key> keys, const Values& linearization_point, const Eigen::MatrixXd& H,
                        const Eigen::VectorXd& g);

  int dim() const override { return static_cast<int>(R_.rows()); }
  double linearize(const Values& values, LinearizedFactor& out) const override;
  double error(const Values& values) const override;
  std::string name() const override { return "LinearizedPriorFactor"; }

  /// The information RᵀR (H with the eigenvalues below the threshold removed).
  Eigen::MatrixXd information() const { return R_.transpose() * R_; }
  /// Rᵀr₀: the gradient of the cost at the linearisation point.
  Eigen::VectorXd gradient() const { return R_.transpose() * r0_; }
  const Eigen::MatrixXd& sqrtInformation() const { return R_; }
  const Values& linearizationPoint() const { return xbar_; }

 private:
  enum class Chart { kVector, kSO3, kSE3, kSE2 };
  /// x ⊖ x̄ stacked in key order.
  Eigen::VectorXd delta(const Values& values) const;

  Values xbar_;  // only the factor's keys
  std::vector<Chart> chart_;
  std::vector<int> offset_;
  int total_dim_ = 0;
  Eigen::MatrixXd R_;
  Eigen::VectorXd r0_;
};

}  // namespace strata
