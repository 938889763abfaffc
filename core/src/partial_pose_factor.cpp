#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <strata/core/partial_pose_factor.hpp>

namespace strata {

namespace {

// An orthonormal basis (columns) of span(U), rank by a 1e-9 relative threshold.
Eigen::MatrixXd orthonormalSpan(const std::vector<Vector6>& U) {
  if (U.empty()) return Eigen::MatrixXd(6, 0);
  Eigen::MatrixXd M(6, static_cast<Eigen::Index>(U.size()));
  for (std::size_t j = 0; j < U.size(); ++j) {
    if (!U[j].allFinite())
      throw std::invalid_argument("withholdDirections: direction " + std::to_string(j) + " is not finite");
    const double n = U[j].norm();
    M.col(static_cast<Eigen::Index>(j)) = n > 0.0 ? Vector6(U[j] / n) : Vector6::Zero();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index r = 0;
  while (r < s.size() && s(r) > 1e-9 * std::max(1.0, s(0))) ++r;
  return svd.matrixU().leftCols(r);
}

// H = RᵀR from the eigenpairs with λ > 1e-12·λmax (rows √λ vᵀ), and, given g, r₀ with Rᵀr₀ = g
// (rows vᵀg/√λ; the part of g outside range(H) carries no Gauss-Newton information and is
// dropped, as in LinearizedPriorFactor). One eigen-solve serves both.
SqrtInformation6 squareRoot(const Matrix6& H, const Vector6* g, Eigen::VectorXd* r0) {
  const Eigen::SelfAdjointEigenSolver<Matrix6> es(Matrix6(H.selfadjointView<Eigen::Lower>()));
  const Vector6& l = es.eigenvalues();
  const double threshold = std::max(1e-12 * l(5), 1e-300);
  int first = 0;
  while (first < 6 && !(l(first) > threshold)) ++first;
  SqrtInformation6 R(6 - first, 6);
  if (r0) r0->resize(6 - first);
  for (int i = first; i < 6; ++i) {
    const Vector6 v = es.eigenvectors().col(i);
    const double s = std::sqrt(l(i));
    R.row(i - first) = s * v.transpose();
    if (r0) (*r0)(i - first) = v.dot(*g) / s;
  }
  return R;
}

}  // namespace

SqrtInformation6 sqrtInformation(const Matrix6& H) { return squareRoot(H, nullptr, nullptr); }

SubspaceInformation withholdDirections(const Matrix6& H_in, const Vector6& g,
                                       const std::vector<Vector6>& withheld, double rotation_scale_m) {
  if (!H_in.allFinite() || !g.allFinite())
    throw std::invalid_argument("withholdDirections: non-finite H or g");
  if (!(rotation_scale_m > 0.0) || !std::isfinite(rotation_scale_m))
    throw std::invalid_argument("withholdDirections: rotation_scale_m must be positive and finite");
  const Matrix6 H = H_in.selfadjointView<Eigen::Lower>();
  SubspaceInformation out;
  const Eigen::MatrixXd U = orthonormalSpan(withheld);
  out.withheld = static_cast<int>(U.cols());
  if (out.withheld == 0) {
    out.information = H;
    out.gradient = g;
    return out;
  }
  // Step 1: square root H = RᵀR and r₀ with Rᵀr₀ = g.
  Eigen::VectorXd r0;
  const SqrtInformation6 R = squareRoot(H, &g, &r0);
  const double lmax = R.rows() > 0 ? R.row(R.rows() - 1).squaredNorm() : 0.0;
  // Step 2: remove from the residual space what the withheld directions can change:
  // Π = QQᵀ, Q an orthonormal basis of range(R U).
  if (R.rows() > 0) {
    const Eigen::MatrixXd B = R * U;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeThinU);
    const Eigen::VectorXd& s = svd.singularValues();
    Eigen::Index rank = 0;
    while (rank < s.size() && s(rank) > 1e-10 * std::sqrt(lmax)) ++rank;
    const Eigen::MatrixXd Q = svd.matrixU().leftCols(rank);
    const Eigen::MatrixXd Rw = R - Q * (Q.transpose() * R);
    const Eigen::VectorXd rw = r0 - Q * (Q.transpose() * r0);
    out.information = Rw.transpose() * Rw;
    out.gradient = Rw.transpose() * rw;
  }
  // Step 3: the projector with null space span(U), range ⟂ U in the metric H + μD².
  Vector6 dinv;
  dinv << Eigen::Vector3d::Constant(1.0 / rotation_scale_m), Eigen::Vector3d::Ones();
  const Matrix6 Hs = dinv.asDiagonal() * H * dinv.asDiagonal();
  // μ only keeps the metric definite along an exact null space: tr(H_s) (between λmax and 6·λmax
  // of H_s) sets its scale without a second eigen-solve.
  const Vector6 d2 = dinv.cwiseInverse().cwiseAbs2();
  const Eigen::MatrixXd K = (H + std::max(1e-9 * Hs.trace(), 1e-300) * Matrix6(d2.asDiagonal())) * U;
  out.projector = Matrix6::Identity() - U * (K.transpose() * U).ldlt().solve(K.transpose());
  return out;
}

PartialPoseFactor::PartialPoseFactor(Key key, const SE3& measured, const Matrix6& information)
    : Factor({key}), measured_(measured) {
  if (!information.allFinite())
    throw std::invalid_argument("PartialPoseFactor on " + keyName(key) + ": non-finite information");
  const double scale = std::max(1.0, information.cwiseAbs().maxCoeff());
  if (!(information - information.transpose()).isZero(1e-9 * scale))
    throw std::invalid_argument("PartialPoseFactor on " + keyName(key) + ": information is not symmetric");
  W_ = strata::sqrtInformation(information);
  if (W_.rows() == 0)
    throw std::invalid_argument("PartialPoseFactor on " + keyName(key) +
                                ": the information constrains no direction");
}

namespace {
// e = [Log(R_zᵀR); R_zᵀ(t − t_z)] and, when asked, ∂e/∂δ.
Vector6 poseError(const SE3& Z, const SE3& X, Matrix6* J) {
  const SO3 Rzt = Z.rotation().inverse();
  Matrix3 Jr_inv;
  Vector6 e;
  e.head<3>() = (Rzt * X.rotation()).log(J ? &Jr_inv : nullptr);
  e.tail<3>() = Rzt.matrix() * (X.translation() - Z.translation());
  if (J) {
    J->setZero();
    J->topLeftCorner<3, 3>() = Jr_inv;
    J->bottomRightCorner<3, 3>() = (Rzt * X.rotation()).matrix();
  }
  return e;
}
}  // namespace

double PartialPoseFactor::linearize(const Values& values, LinearizedFactor& out) const {
  Matrix6 J;
  const Vector6 e = poseError(measured_, values.at<SE3>(keys_[0]), &J);
  out.b = W_ * e;
  out.A = W_ * J;
  return 0.5 * out.b.squaredNorm();
}

double PartialPoseFactor::error(const Values& values) const {
  return 0.5 * (W_ * poseError(measured_, values.at<SE3>(keys_[0]), nullptr)).squaredNorm();
}

void linearizeOnPose(const std::vector<FactorPtr>& factors, Key key, const SE3& pose, Matrix6& H,
                     Vector6& g) {
  Values at;
  at.insert(key, pose);
  H.setZero();
  g.setZero();
  LinearizedFactor lin;
  for (const FactorPtr& f : factors) {
    if (!f) throw std::invalid_argument("linearizeOnPose: null factor in the batch on " + keyName(key));
    if (f->keys().size() != 1 || f->keys()[0] != key)
      throw std::invalid_argument("linearizeOnPose: " + f->describe() + " is not a factor on " +
                                  keyName(key) + " alone");
    f->linearize(at, lin);
    H.noalias() += lin.A.transpose() * lin.A;
    g.noalias() += lin.A.transpose() * lin.b;
  }
}

std::shared_ptr<LinearizedPriorFactor> restrictLinearization(Key key, const SE3& pose, const Matrix6& H,
                                                             const Vector6& g,
                                                             const std::vector<Vector6>& withheld) {
  const SubspaceInformation sub = withholdDirections(H, g, withheld);
  // Symmetrised: R_wᵀR_w is symmetric only to rounding, and LinearizedPriorFactor checks it.
  const Matrix6 Hw = 0.5 * (sub.information + sub.information.transpose());
  const double scale = std::max(H.cwiseAbs().maxCoeff(), 1e-300);
  if (!(Hw.cwiseAbs().maxCoeff() > 1e-12 * scale)) return nullptr;
  Values at;
  at.insert(key, pose);
  return std::make_shared<LinearizedPriorFactor>(std::vector<Key>{key}, at, Hw, sub.gradient);
}

std::shared_ptr<LinearizedPriorFactor> restrictFactors(const std::vector<FactorPtr>& factors, Key key,
                                                       const SE3& pose,
                                                       const std::vector<Vector6>& withheld) {
  Matrix6 H;
  Vector6 g;
  linearizeOnPose(factors, key, pose, H, g);
  return restrictLinearization(key, pose, H, g, withheld);
}

}  // namespace strata
