#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <strata/core/linearized_prior_factor.hpp>
#include <strata/core/se2.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/so3.hpp>

namespace strata {

namespace {

// Right Jacobian of SE(2) with tangent [v; ω]: Jr(ξ) = Σₖ (−ad_ξ)ᵏ/(k+1)!, ad_ξ = [[ωJ, −Jv], [0, 0]]
// with J the 90° rotation (the bracket [ξ₁, ξ₂] = (ω₁Jv₂ − ω₂Jv₁, 0)). The series is used as is:
// the chart value has |ω| ≤ π, so 30 terms reach machine precision.
Eigen::Matrix3d se2RightJacobian(const Eigen::Vector3d& xi) {
  Eigen::Matrix3d ad;
  ad << 0.0, -xi.z(), xi.y(), xi.z(), 0.0, -xi.x(), 0.0, 0.0, 0.0;
  Eigen::Matrix3d term = Eigen::Matrix3d::Identity(), sum = Eigen::Matrix3d::Identity();
  for (int k = 1; k < 30; ++k) {
    term = (-ad * term / static_cast<double>(k + 1)).eval();
    sum += term;
  }
  return sum;
}

}  // namespace

LinearizedPriorFactor::LinearizedPriorFactor(std::vector<Key> keys, const Values& linearization_point,
                                             const Eigen::MatrixXd& H, const Eigen::VectorXd& g)
    : Factor(std::move(keys)) {
  if (keys_.empty()) throw std::invalid_argument("LinearizedPriorFactor: no keys");
  // Values has no type-erased single-variable copy: copy all, then erase from the back so each
  // erase only shifts the few kept variables after it.
  xbar_ = linearization_point;
  const std::vector<Key> all = xbar_.keys();
  for (auto it = all.rbegin(); it != all.rend(); ++it)
    if (std::find(keys_.begin(), keys_.end(), *it) == keys_.end()) xbar_.erase(*it);
  for (Key k : keys_) {
    if (!xbar_.exists(k))
      throw ValuesError("LinearizedPriorFactor: linearisation point has no variable " + keyName(k));
    const std::string type = xbar_.typeNameOf(k);
    const int d = xbar_.dim(k);
    Chart c;
    if (type == typeName<SO3>())
      c = Chart::kSO3;
    else if (type == typeName<SE3>())
      c = Chart::kSE3;
    else if (type == typeName<SE2>())
      c = Chart::kSE2;
    else if (type == "double" || type == "Vector" + std::to_string(d))
      c = Chart::kVector;
    else
      throw std::invalid_argument(
          "LinearizedPriorFactor: variable " + keyName(k) + " has type " + type +
          ", whose chart Jacobian is unknown (supported: vectors, double, SO3, SE3, SE2)");
    chart_.push_back(c);
    offset_.push_back(total_dim_);
    total_dim_ += d;
  }
  if (H.rows() != total_dim_ || H.cols() != total_dim_ || g.size() != total_dim_)
    throw std::invalid_argument("LinearizedPriorFactor: H is " + std::to_string(H.rows()) + "x" +
                                std::to_string(H.cols()) + " and g has " + std::to_string(g.size()) +
                                " entries, but the variables have dimension " + std::to_string(total_dim_));
  if (!H.allFinite() || !g.allFinite())
    throw std::invalid_argument("LinearizedPriorFactor: non-finite H or g");
  const double scale = std::max(1.0, H.cwiseAbs().maxCoeff());
  if (!(H - H.transpose()).isZero(1e-9 * scale))
    throw std::invalid_argument("LinearizedPriorFactor: H is not symmetric");

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (H + H.transpose()));
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double lambda_max = std::max(0.0, lambda.maxCoeff());
  // Directions below this carry no information in double precision (as in a rank-revealing QR).
  const double threshold = std::max(1e-12 * lambda_max, 1e-300);
  std::vector<int> kept;
  for (int i = 0; i < lambda.size(); ++i)
    if (lambda(i) > threshold) kept.push_back(i);
  R_.resize(static_cast<Eigen::Index>(kept.size()), total_dim_);
  r0_.resize(static_cast<Eigen::Index>(kept.size()));
  for (std::size_t j = 0; j < kept.size(); ++j) {
    const double s = std::sqrt(lambda(kept[j]));
    const auto v = eig.eigenvectors().col(kept[j]);
    R_.row(static_cast<Eigen::Index>(j)) = s * v.transpose();
    r0_(static_cast<Eigen::Index>(j)) = v.dot(g) / s;
  }
}

Eigen::VectorXd LinearizedPriorFactor::delta(const Values& values) const {
  Eigen::VectorXd d(total_dim_);
  for (std::size_t i = 0; i < keys_.size(); ++i) xbar_.local(keys_[i], values, d.data() + offset_[i]);
  return d;
}

double LinearizedPriorFactor::linearize(const Values& values, LinearizedFactor& out) const {
  const Eigen::VectorXd d = delta(values);
  out.b = R_ * d + r0_;
  out.A.resize(R_.rows(), total_dim_);
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const int o = offset_[i];
    switch (chart_[i]) {
      case Chart::kVector:
        out.A.middleCols(o, values.dim(keys_[i])) = R_.middleCols(o, values.dim(keys_[i]));
        break;
      case Chart::kSO3:
        out.A.middleCols<3>(o) = R_.middleCols<3>(o) * SO3::rightJacobianInverse(d.segment<3>(o));
        break;
      case Chart::kSE3:
        out.A.middleCols<6>(o) = R_.middleCols<6>(o) * SE3::rightJacobianInverse(d.segment<6>(o));
        break;
      case Chart::kSE2:
        out.A.middleCols<3>(o) = R_.middleCols<3>(o) * se2RightJacobian(d.segment<3>(o)).inverse();
        break;
    }
  }
  return 0.5 * out.b.squaredNorm();
}

double LinearizedPriorFactor::error(const Values& values) const {
  return 0.5 * (R_ * delta(values) + r0_).squaredNorm();
}

}  // namespace strata
