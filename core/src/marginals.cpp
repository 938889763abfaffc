#include <Eigen/Cholesky>
#include <strata/core/errors.hpp>
#include <strata/core/marginals.hpp>

namespace strata {

Marginals::Marginals(const FactorGraph& graph, const Values& values, const std::set<Key>& fixed,
                     const LinearSolverParams& params)
    : sys_(std::make_unique<BlockLinearSystem>(graph, values, fixed, params)), values_(&values) {
  sys_->linearize(values);
  if (!sys_->factorize()) sys_->throwUnderconstrained("marginal covariance");
}

Marginals::~Marginals() = default;

Eigen::MatrixXd Marginals::covariance(Key key) const { return jointCovariance({key}); }

Eigen::MatrixXd Marginals::jointCovariance(const std::vector<Key>& keys) const {
  std::vector<int> offsets, dims;
  int total = 0;
  for (Key k : keys) {
    const int off = sys_->offset(k);
    if (off < 0)
      throw ValuesError("Marginals: " + keyName(k) + " is not an unknown of this graph (fixed or absent)");
    offsets.push_back(off);
    dims.push_back(values_->dim(k));
    total += dims.back();
  }
  // Columns of H⁻¹ for the requested directions: H x = e_i.
  Eigen::MatrixXd cov(total, total);
  int col = 0;
  for (std::size_t a = 0; a < keys.size(); ++a)
    for (int i = 0; i < dims[a]; ++i, ++col) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(sys_->dim());
      e(offsets[a] + i) = 1.0;
      const Eigen::VectorXd x = sys_->solve(e);
      int row = 0;
      for (std::size_t b = 0; b < keys.size(); ++b) {
        cov.block(row, col, dims[b], 1) = x.segment(offsets[b], dims[b]);
        row += dims[b];
      }
    }
  return 0.5 * (cov + cov.transpose());  // symmetric to rounding
}

Eigen::MatrixXd Marginals::information(const std::vector<Key>& keys) const {
  const Eigen::MatrixXd cov = jointCovariance(keys);
  return cov.llt().solve(Eigen::MatrixXd::Identity(cov.rows(), cov.cols()));
}

}  // namespace strata
