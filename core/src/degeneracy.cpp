#include <Eigen/Eigenvalues>
#include <algorithm>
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
Vector6 inverseScale(double rotation_scale_m) {
  Vector6 dinv;
  dinv << Eigen::Vector3d::Constant(1.0 / rotation_scale_m), Eigen::Vector3d::Ones();
  return dinv;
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
  const Vector6 dinv = inverseScale(used.rotation_scale_m);
  const Matrix6 Hs = dinv.asDiagonal() * H * dinv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6> es(Hs);
  rep.eigenvalues = es.eigenvalues();
  rep.eigenvectors = es.eigenvectors();
  const Eigen::SelfAdjointEigenSolver<Matrix3> rot(Hs.topLeftCorner<3, 3>()),
      trans(Hs.bottomRightCorner<3, 3>());
  rep.eigenvalues_rotation = rot.eigenvalues();
  rep.eigenvectors_rotation = rot.eigenvectors();
  rep.eigenvalues_translation = trans.eigenvalues();
  rep.eigenvectors_translation = trans.eigenvectors();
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
      rep.degenerate_indices.push_back(i);
      rep.degenerate_directions.push_back(rep.direction(i));
    } else {
      Vw_VwT += v * v.transpose();
    }
  }
  Vector6 d = dinv.cwiseInverse();
  rep.projector = dinv.asDiagonal() * Vw_VwT * d.asDiagonal();
  return rep;
}

Vector6 DegeneracyReport::direction(int i) const {
  if (i < 0 || i > 5) throw std::out_of_range("DegeneracyReport::direction: index " + std::to_string(i));
  return (inverseScale(params.rotation_scale_m).asDiagonal() * eigenvectors.col(i)).normalized();
}

Vector6 DegeneracyReport::solveWellConstrained(const Vector6& gradient) const {
  const Vector6 dinv = inverseScale(params.rotation_scale_m);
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

namespace {
constexpr double kPi = 3.14159265358979323846;

void checkCorrespondences(const std::vector<Vector3>& points, const std::vector<Vector3>& normals,
                          const std::vector<double>& weights, const LocalizabilityParams& params) {
  if (points.size() != normals.size() || (!weights.empty() && weights.size() != points.size()))
    throw std::invalid_argument("analyzeLocalizability: " + std::to_string(points.size()) + " points, " +
                                std::to_string(normals.size()) + " normals and " +
                                std::to_string(weights.size()) +
                                " weights (need as many normals, and as many weights or none)");
  if (!(params.high_angle_deg > 0.0 && params.high_angle_deg <= params.combined_angle_deg &&
        params.combined_angle_deg < 90.0))
    throw std::invalid_argument("analyzeLocalizability: need 0 < high_angle_deg <= combined_angle_deg < 90");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite() || !normals[i].allFinite())
      throw std::invalid_argument("analyzeLocalizability: correspondence " + std::to_string(i) +
                                  " is not finite");
    if (std::abs(normals[i].norm() - 1.0) > 1e-3)
      throw std::invalid_argument("analyzeLocalizability: normal " + std::to_string(i) +
                                  " is not unit length");
    if (!weights.empty() && !(weights[i] >= 0.0))
      throw std::invalid_argument("analyzeLocalizability: weight " + std::to_string(i) +
                                  " is negative or NaN");
  }
}

// Adds w·|cos∠(a, v_j)| to combined(j) / high(j) for each basis column v_j within the angles.
void accumulate(const Vector3& a_unit, double w, const Matrix3& basis, double cos_combined, double cos_high,
                Eigen::Vector3d& combined, Eigen::Vector3d& high) {
  const Eigen::Vector3d c = (basis.transpose() * a_unit).cwiseAbs();
  for (int j = 0; j < 3; ++j) {
    if (c(j) >= cos_combined) combined(j) += w * c(j);
    if (c(j) >= cos_high) high(j) += w * c(j);
  }
}
}  // namespace

Localizability analyzeLocalizability(const DegeneracyReport& report, const std::vector<Vector3>& points,
                                     const std::vector<Vector3>& normals, const std::vector<double>& weights,
                                     const LocalizabilityParams& params) {
  checkCorrespondences(points, normals, weights, params);
  Localizability loc;
  loc.params = params;
  loc.correspondences = static_cast<int>(points.size());
  const double cos_combined = std::cos(params.combined_angle_deg * kPi / 180.0);
  const double cos_high = std::cos(params.high_angle_deg * kPi / 180.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Vector3 n = normals[i].normalized();
    accumulate(n, w, report.eigenvectors_translation, cos_combined, cos_high, loc.translation_combined,
               loc.translation_high);
    // p × n is the rotation row of the point-to-plane Jacobian; its length is the lever arm. A
    // normal through the origin (|p × n| ≈ 0 relative to |p|) measures no rotation.
    const Vector3 m = points[i].cross(n);
    if (m.norm() > 1e-9 * std::max(1.0, points[i].norm()))
      accumulate(m.normalized(), w, report.eigenvectors_rotation, cos_combined, cos_high,
                 loc.rotation_combined, loc.rotation_high);
  }
  for (int j = 0; j < 3; ++j) {
    loc.rotation_localizable[j] =
        loc.rotation_combined(j) >= params.min_combined || loc.rotation_high(j) >= params.min_high;
    loc.translation_localizable[j] =
        loc.translation_combined(j) >= params.min_combined || loc.translation_high(j) >= params.min_high;
  }
  for (int j = 0; j < 3; ++j)
    if (!loc.rotation_localizable[j])
      loc.non_localizable_directions.push_back(
          (Vector6() << report.eigenvectors_rotation.col(j), Vector3::Zero()).finished());
  for (int j = 0; j < 3; ++j)
    if (!loc.translation_localizable[j])
      loc.non_localizable_directions.push_back(
          (Vector6() << Vector3::Zero(), report.eigenvectors_translation.col(j)).finished());
  return loc;
}

void addLocalizability(DegeneracyReport& report, const std::vector<Vector3>& points,
                       const std::vector<Vector3>& normals, const std::vector<double>& weights,
                       const LocalizabilityParams& params) {
  report.localizability = analyzeLocalizability(report, points, normals, weights, params);
}

}  // namespace strata
