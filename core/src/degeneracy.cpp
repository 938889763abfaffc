#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <strata/core/degeneracy.hpp>

namespace strata {

double conditionNumber(double lambda_min, double lambda_max) {
  if (!(lambda_min > 0.0)) return std::numeric_limits<double>::infinity();
  return lambda_max / lambda_min;
}

namespace {
Eigen::Vector3d blockEigenvalues(const Matrix3& block) {
  Eigen::SelfAdjointEigenSolver<Matrix3> es(block, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}
}  // namespace

DegeneracyReport analyzeDegeneracy(const Matrix6& information, const DegeneracyParams& params) {
  if (!information.allFinite())
    throw std::invalid_argument("analyzeDegeneracy: the information matrix has a non-finite entry");
  if (!std::isfinite(params.rotation_scale_m))
    throw std::invalid_argument("analyzeDegeneracy: rotation_scale_m must be finite");
  DegeneracyReport rep;
  rep.params = params;
  const Matrix6 H = information.selfadjointView<Eigen::Lower>();
  rep.information = H;
  if (!(params.rotation_scale_m > 0.0)) {
    const double tr_rot = H.topLeftCorner<3, 3>().trace(), tr_trans = H.bottomRightCorner<3, 3>().trace();
    rep.params.rotation_scale_m = (tr_rot > 0.0 && tr_trans > 0.0) ? std::sqrt(tr_rot / tr_trans) : 1.0;
  }
  const DegeneracyParams& used = rep.params;

  // H_s = D⁻¹ H D⁻¹ with D = diag(L, L, L, 1, 1, 1).
  Vector6 dinv;
  dinv << Eigen::Vector3d::Constant(1.0 / used.rotation_scale_m), Eigen::Vector3d::Ones();
  const Matrix6 Hs = dinv.asDiagonal() * H * dinv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6> es(Hs);
  rep.eigenvalues = es.eigenvalues();
  rep.eigenvectors = es.eigenvectors();
  rep.eigenvalues_rotation = blockEigenvalues(Hs.topLeftCorner<3, 3>());
  rep.eigenvalues_translation = blockEigenvalues(Hs.bottomRightCorner<3, 3>());
  const double lmax = rep.eigenvalues(5);
  rep.condition_number = conditionNumber(rep.eigenvalues(0), lmax);
  rep.condition_number_rotation = conditionNumber(rep.eigenvalues_rotation(0), rep.eigenvalues_rotation(2));
  rep.condition_number_translation =
      conditionNumber(rep.eigenvalues_translation(0), rep.eigenvalues_translation(2));

  Matrix6 Vw_VwT = Matrix6::Zero();
  for (int i = 0; i < 6; ++i) {
    const double l = rep.eigenvalues(i);
    const Vector6 v = rep.eigenvectors.col(i);
    const bool weak = !(l >= used.min_eigenvalue) || conditionNumber(l, lmax) > used.max_condition;
    if (weak) {
      // Back to [ω; ρ]: a scaled-coordinate direction v is the tangent D⁻¹ v.
      rep.degenerate_indices.push_back(i);
      rep.degenerate_directions.push_back((dinv.asDiagonal() * v).normalized());
    } else {
      Vw_VwT += v * v.transpose();
    }
  }
  Vector6 d = dinv.cwiseInverse();
  rep.projector = dinv.asDiagonal() * Vw_VwT * d.asDiagonal();
  return rep;
}

Vector6 DegeneracyReport::solveWellConstrained(const Vector6& gradient) const {
  Vector6 dinv;
  dinv << Eigen::Vector3d::Constant(1.0 / params.rotation_scale_m), Eigen::Vector3d::Ones();
  const Vector6 gs = dinv.asDiagonal() * gradient;
  Vector6 step_s = Vector6::Zero();
  int k = 0;
  for (int i = 0; i < 6; ++i) {
    if (k < static_cast<int>(degenerate_indices.size()) && degenerate_indices[k] == i) {
      ++k;
      continue;
    }
    const Vector6 v = eigenvectors.col(i);
    step_s -= v * (v.dot(gs) / eigenvalues(i));
  }
  return dinv.asDiagonal() * step_s;
}

}  // namespace strata
