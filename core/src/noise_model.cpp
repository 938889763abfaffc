#include <cmath>
#include <strata/core/noise_model.hpp>

namespace strata {

namespace {
void requireSquareSpd(const Eigen::MatrixXd& m, const char* what) {
  if (m.rows() == 0 || m.rows() != m.cols())
    throw std::invalid_argument(std::string("NoiseModel::") + what + ": matrix must be square and non-empty");
  if (!m.allFinite())
    throw std::invalid_argument(std::string("NoiseModel::") + what + ": matrix has NaN/Inf");
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + m.cwiseAbs().maxCoeff()))
    throw std::invalid_argument(std::string("NoiseModel::") + what + ": matrix is not symmetric");
}
}  // namespace

NoiseModel NoiseModel::isotropic(int dim, double sigma) {
  if (dim <= 0) throw std::invalid_argument("NoiseModel::isotropic: dimension must be positive");
  if (!(sigma > 0.0 && std::isfinite(sigma)))
    throw std::invalid_argument("NoiseModel::isotropic: sigma must be positive and finite, got " +
                                std::to_string(sigma));
  NoiseModel m;
  m.kind_ = Kind::kIsotropic;
  m.dim_ = dim;
  m.inv_sigmas_ = Eigen::VectorXd::Constant(1, 1.0 / sigma);
  return m;
}

NoiseModel NoiseModel::diagonal(const Eigen::VectorXd& sigmas) {
  if (sigmas.size() == 0) throw std::invalid_argument("NoiseModel::diagonal: no sigmas");
  for (int i = 0; i < sigmas.size(); ++i)
    if (!(sigmas(i) > 0.0 && std::isfinite(sigmas(i))))
      throw std::invalid_argument("NoiseModel::diagonal: sigma " + std::to_string(i) +
                                  " must be positive and finite");
  NoiseModel m;
  m.kind_ = Kind::kDiagonal;
  m.dim_ = static_cast<int>(sigmas.size());
  m.inv_sigmas_ = sigmas.cwiseInverse();
  return m;
}

NoiseModel NoiseModel::information(const Eigen::MatrixXd& info) {
  requireSquareSpd(info, "information");
  // Upper Cholesky factor U with UᵀU = Ω, so ‖U r‖² = rᵀΩr.
  Eigen::LLT<Eigen::MatrixXd> llt(info);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("NoiseModel::information: matrix is not positive definite");
  NoiseModel m;
  m.kind_ = Kind::kFull;
  m.dim_ = static_cast<int>(info.rows());
  m.sqrt_info_ = llt.matrixU();
  return m;
}

NoiseModel NoiseModel::covariance(const Eigen::MatrixXd& cov) {
  requireSquareSpd(cov, "covariance");
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("NoiseModel::covariance: matrix is not positive definite");
  const Eigen::MatrixXd info = llt.solve(Eigen::MatrixXd::Identity(cov.rows(), cov.cols()));
  return information(0.5 * (info + info.transpose()));
}

Eigen::MatrixXd NoiseModel::sqrtInformation() const {
  switch (kind_) {
    case Kind::kIsotropic:
      return Eigen::MatrixXd::Identity(dim_, dim_) * inv_sigmas_(0);
    case Kind::kDiagonal:
      return inv_sigmas_.asDiagonal();
    case Kind::kFull:
      return sqrt_info_;
  }
  return {};
}

}  // namespace strata
