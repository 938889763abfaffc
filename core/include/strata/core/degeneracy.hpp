// Degeneracy analysis of a 6×6 SE(3) information matrix H (a registration's Gauss-Newton Hessian
// JᵀJ, or a pose's marginal information), in the tangent order [rotation; translation].
//
// Rotation and translation have different units, so H is first scaled to
//   H_s = D⁻¹ H D⁻¹,  D = diag(L·I₃, I₃),
// i.e. the rotation coordinates become ω·L, the displacement (m) of a point at distance L (m)
// from the origin. With L the scene's typical lever arm, eigenvalues of H_s compare like for like.
// The automatic choice (rotation_scale_m ≤ 0) is the information-balanced L = √(tr H_ωω / tr H_ρρ):
// for a point-to-plane Hessian tr H_ρρ = Σwᵢ‖nᵢ‖² and tr H_ωω = Σwᵢ‖pᵢ×nᵢ‖², so L is the RMS
// lever arm ‖p×n‖ of the residuals themselves — the range at which the scene measures rotation.
// The degenerate directions are eigenvectors v of H_s with
//   λ < min_eigenvalue            (absolute: too little information), or
//   λmax / λ > max_condition      (relative: much weaker than the best-constrained direction).
// Zhang, Kaess & Singh, "On degeneracy of optimization-based state estimation problems", ICRA
// 2016, update a solution only in the well-constrained subspace ("solution remapping"):
//   δ' = P δ,  P = D⁻¹ V_w V_wᵀ D,
// V_w the well-constrained eigenvectors of H_s. Since H_s is symmetric its eigenvectors are
// orthonormal, so their V_f⁻¹ V_u is V_w V_wᵀ.
//
// The second signal, the spatial distribution of the correspondences (Tuna et al., "X-ICP:
// Localizability-Aware LiDAR Registration for Robust Localization in Extreme Environments", T-RO
// 2023): for each eigenvector v of the rotation block and of the translation block, how many
// correspondences (points pᵢ, unit normals nᵢ) are aligned with it. Correspondence i contributes
// wᵢ·|cos| of the angle between v and nᵢ (translation) or pᵢ × nᵢ (rotation), counted as
// "combined" when the angle is ≤ 80° and as "high" when ≤ 45°; v is localizable when
// combined ≥ 300 or high ≥ 150 (X-ICP's defaults). Unlike an eigenvalue this ignores how
// strongly a misaligned correspondence pulls: a corridor's axis stays unlocalizable however many
// slightly tilted wall normals the noise produces, where its eigenvalue grows with their number.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include <strata/core/se3.hpp>

namespace strata {

struct DegeneracyParams {
  /// L (m): the length that converts rotation (rad) into displacement (m). 1 = no scaling;
  /// ≤ 0 = automatic, information-balanced (see above).
  double rotation_scale_m = 1.0;
  /// Absolute threshold on the scaled eigenvalues, in the units of H (for a whitened registration
  /// Hessian: number of unit-weight point-to-plane residuals). 1e-6 catches exact null spaces
  /// (numerical zeros of a Hessian whose entries are O(1) or larger) and nothing else.
  double min_eigenvalue = 1e-6;
  /// Relative threshold λmax/λ: a direction is degenerate when its information is under 0.1 %
  /// of the strongest one's — its standard deviation over ~32× the best one's. Not lower: in a
  /// narrow corridor the roll (lever arms ~1 m) is legitimately ~200× weaker than pitch and yaw
  /// (lever arms of the far floor and walls, ~10 m) yet determined to a few hundredths of a degree.
  double max_condition = 1000.0;
};

struct LocalizabilityParams {
  /// A correspondence counts towards "combined" when its normal (or p × n) is within this angle
  /// of the direction, towards "high" within high_angle_deg. X-ICP's defaults.
  double combined_angle_deg = 80.0;
  double high_angle_deg = 45.0;
  /// Localizable when combined ≥ min_combined or high ≥ min_high (X-ICP's defaults). Both are
  /// effective numbers of aligned unit-weight correspondences, so they scale with point count:
  /// a sparse scan of a well-shaped room can fall below them.
  double min_combined = 300.0;
  double min_high = 150.0;
};

/// Per-direction localizability of one registration (X-ICP). Index j of each array refers to
/// column j of DegeneracyReport::eigenvectors_rotation / eigenvectors_translation.
struct Localizability {
  Eigen::Vector3d rotation_combined = Eigen::Vector3d::Zero(), rotation_high = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_combined = Eigen::Vector3d::Zero(), translation_high = Eigen::Vector3d::Zero();
  std::array<bool, 3> rotation_localizable{}, translation_localizable{};
  /// The directions that are not localizable, [v; 0] (rotation) or [0; v] (translation), unit
  /// length, rotation first.
  std::vector<Vector6> non_localizable_directions;
  int correspondences = 0;
  LocalizabilityParams params;

  bool degenerate() const { return !non_localizable_directions.empty(); }
  int numNonLocalizable() const { return static_cast<int>(non_localizable_directions.size()); }
};

/// The analysis of one information matrix. Eigenvalues ascend. A condition number is +∞ when
/// the smallest eigenvalue is ≤ 0.
struct DegeneracyReport {
  Matrix6 information;                        // H as given (unscaled)
  Vector6 eigenvalues;                        // of H_s, ascending
  Matrix6 eigenvectors;                       // of H_s, columns, unit length (scaled coordinates)
  Eigen::Vector3d eigenvalues_rotation;       // of the 3×3 rotation block of H_s, ascending
  Eigen::Vector3d eigenvalues_translation;    // of the 3×3 translation block of H, ascending
  Matrix3 eigenvectors_rotation;              // of the rotation block, columns, matching eigenvalues_rotation
  Matrix3 eigenvectors_translation;           // of the translation block, columns
  double condition_number = 0.0;              // λmax/λmin of H_s
  double condition_number_rotation = 0.0;     // of the rotation block
  double condition_number_translation = 0.0;  // of the translation block
  /// Degenerate directions in the original tangent coordinates [ω; ρ], each unit length, in
  /// ascending order of eigenvalue.
  std::vector<Vector6> degenerate_directions;
  /// Indices (into eigenvalues) of the degenerate eigenvectors.
  std::vector<int> degenerate_indices;
  /// P = D⁻¹ V_w V_wᵀ D: maps a tangent update onto the well-constrained subspace. Identity when
  /// nothing is degenerate.
  Matrix6 projector = Matrix6::Identity();
  DegeneracyParams params;  // as used: rotation_scale_m holds the resolved L
  /// Filled by addLocalizability (the correspondences are not part of H).
  std::optional<Localizability> localizability;

  bool degenerate() const { return !degenerate_directions.empty(); }
  int numDegenerate() const { return static_cast<int>(degenerate_directions.size()); }
  /// Eigenvector i of H_s as a unit tangent direction [ω; ρ] (D⁻¹v, normalised).
  Vector6 direction(int i) const;

  /// The Gauss-Newton step restricted to the well-constrained subspace: the δ minimising
  /// ½δᵀHδ + gᵀδ over span(D⁻¹V_w), i.e. δ = −D⁻¹ Σ_w v vᵀ (D⁻¹ g) / λ. Well defined when H is
  /// singular, which the plain solve −H⁻¹g is not. Equals P·(−H⁻¹g) when H is invertible.
  Vector6 solveWellConstrained(const Vector6& gradient) const;
};

/// Analyses a symmetric 6×6 information matrix (only its lower triangle is read). Throws
/// std::invalid_argument on a non-finite entry or rotation scale.
DegeneracyReport analyzeDegeneracy(const Matrix6& information, const DegeneracyParams& params = {});

/// X-ICP localizability of the correspondences (points pᵢ and unit normals nᵢ in the frame of
/// the pose's tangent, i.e. the body or sensor frame the Hessian was built in; optional weights
/// wᵢ ≥ 0, e.g. the robust IRLS weights, empty = 1) along the report's rotation and translation
/// eigenvectors. Throws std::invalid_argument on mismatched sizes, a non-finite point, a normal
/// that is not unit length (to 1e-3) or a negative weight, naming the index.
Localizability analyzeLocalizability(const DegeneracyReport& report, const std::vector<Vector3>& points,
                                     const std::vector<Vector3>& normals,
                                     const std::vector<double>& weights = {},
                                     const LocalizabilityParams& params = {});
/// report.localizability = analyzeLocalizability(report, …).
void addLocalizability(DegeneracyReport& report, const std::vector<Vector3>& points,
                       const std::vector<Vector3>& normals, const std::vector<double>& weights = {},
                       const LocalizabilityParams& params = {});

/// Condition number λmax/λmin of a symmetric matrix's eigenvalues (ascending); +∞ when λmin ≤ 0.
double conditionNumber(double lambda_min, double lambda_max);

}  // namespace strata
