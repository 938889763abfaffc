#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <strata/core/key.hpp>
#include <strata/core/marginals.hpp>
#include <strata/frontends/fusion/consistency.hpp>

namespace strata::fusion {

namespace {
// Orthonormal basis of {x ∈ span(selected axes) : Uᵀx = 0}: the eigenvectors of
// S (I − UUᵀ) S with eigenvalue 1 (S the axis selector; U orthonormal).
Eigen::MatrixXd acceptedBasis(const Eigen::MatrixXd& U, const Vector6& selected) {
  const Matrix6 S = selected.asDiagonal();
  const Matrix6 M = S * (Matrix6::Identity() - U * U.transpose()) * S;
  const Eigen::SelfAdjointEigenSolver<Matrix6> es(M);
  const int n = static_cast<int>((es.eigenvalues().array() > 0.999).count());
  return es.eigenvectors().rightCols(n);
}

double neesIn(const Eigen::MatrixXd& V, const Vector6& e, const Matrix6& C) {
  if (V.cols() == 0) return 0.0;
  const Eigen::VectorXd ev = V.transpose() * e;
  return ev.dot((V.transpose() * C * V).ldlt().solve(ev));
}
}  // namespace

std::optional<SE3> truthPoseAt(const datasets::GroundTruth& gt, std::int64_t t_ns) {
  const auto& s = gt.states;
  if (s.empty() || t_ns < s.front().t_ns || t_ns > s.back().t_ns) return std::nullopt;
  auto hi = std::lower_bound(s.begin(), s.end(), t_ns,
                             [](const datasets::GroundTruthState& g, std::int64_t t) { return g.t_ns < t; });
  if (hi->t_ns == t_ns || hi == s.begin()) return hi->T_W_B();
  const auto lo = hi - 1;
  const double u = static_cast<double>(t_ns - lo->t_ns) / static_cast<double>(hi->t_ns - lo->t_ns);
  return interpolate(lo->T_W_B(), hi->T_W_B(), u);
}

PoseNees newestPoseNees(const Estimator& estimator, const SE3& T_W_B_true,
                        const std::vector<Vector6>& withheld) {
  // An orthonormal basis of span(withheld) (the directions need not be orthogonal).
  Eigen::MatrixXd U(6, static_cast<Eigen::Index>(withheld.size()));
  for (std::size_t j = 0; j < withheld.size(); ++j)
    U.col(static_cast<Eigen::Index>(j)) = withheld[j].normalized();
  if (U.cols() > 0) U = Eigen::MatrixXd(U.householderQr().householderQ()).leftCols(U.cols());
  const std::uint64_t k = static_cast<std::uint64_t>(estimator.numStates() - 1);
  const FixedLagSmoother& s = estimator.smoother();
  const Matrix6 C = Marginals(s.factors(), s.estimate()).covariance(X(k));
  const Vector6 e = estimator.estimate().nav.pose.localCoordinates(T_W_B_true);
  const Vector6 all = Vector6::Ones();
  const Vector6 rot = (Vector6() << 1, 1, 1, 0, 0, 0).finished();
  const Eigen::MatrixXd V = acceptedBasis(U, all), Vr = acceptedBasis(U, rot),
                        Vt = acceptedBasis(U, all - rot);
  PoseNees n;
  n.t_ns = estimator.estimate().t_ns;
  n.nees = neesIn(V, e, C);
  n.nees_rotation = neesIn(Vr, e, C);
  n.nees_translation = neesIn(Vt, e, C);
  n.error = e;
  n.sigma = C.diagonal().cwiseSqrt();
  n.dof = static_cast<int>(V.cols());
  n.dof_rotation = static_cast<int>(Vr.cols());
  n.dof_translation = static_cast<int>(Vt.cols());
  return n;
}

std::optional<PoseNees> newestPoseNees(const Estimator& estimator, const SE3& T_W_B_true) {
  if (estimator.lidarLog().empty()) return std::nullopt;
  const LidarRecord& rec = estimator.lidarLog().back();
  if (static_cast<int>(rec.state) != estimator.numStates() - 1 || !rec.gated ||
      rec.outcome == GateOutcome::kReject)
    return std::nullopt;
  // The withheld directions of this sweep's decision (partial only: with the gate off the log
  // says what would have been withheld, but the whole information entered).
  if (rec.outcome != GateOutcome::kPartial) return newestPoseNees(estimator, T_W_B_true, {});
  return newestPoseNees(estimator, T_W_B_true, estimator.gate().log().back().withheld);
}

double chiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

}  // namespace strata::fusion
