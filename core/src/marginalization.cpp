#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>
#include <set>
#include <strata/core/errors.hpp>
#include <strata/core/marginalization.hpp>

namespace strata {

namespace {

/// Symmetric pseudo-inverse; eigenvalues below 1e-12·λmax are treated as zero.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const Eigen::VectorXd& l = eig.eigenvalues();
  const double threshold = std::max(1e-12 * std::max(0.0, l.maxCoeff()), 1e-300);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(l.size());
  for (int i = 0; i < l.size(); ++i)
    if (l(i) > threshold) inv(i) = 1.0 / l(i);
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

MarginalizationResult marginalize(const FactorGraph& graph, const Values& values,
                                  const std::vector<Key>& keys_to_marginalize) {
  const std::set<Key> removed(keys_to_marginalize.begin(), keys_to_marginalize.end());
  for (Key k : removed)
    if (!values.exists(k)) throw ValuesError("marginalize: no variable " + keyName(k) + " in the values");

  MarginalizationResult result;
  std::vector<const Factor*> involved;
  std::set<Key> touched, blanket;
  for (const auto& f : graph) {
    const bool hit =
        std::any_of(f->keys().begin(), f->keys().end(), [&](Key k) { return removed.count(k) > 0; });
    if (!hit) {
      result.graph.add(f);
      continue;
    }
    involved.push_back(f.get());
    for (Key k : f->keys()) {
      if (!values.exists(k))
        throw ValuesError("marginalize: factor " + f->describe() + " needs variable " + keyName(k) +
                          ", missing from the values");
      (removed.count(k) ? touched : blanket).insert(k);
    }
  }
  for (Key k : removed)
    if (!touched.count(k)) throw ValuesError("marginalize: no factor touches variable " + keyName(k));
  result.factors_removed = static_cast<int>(involved.size());
  result.blanket.assign(blanket.begin(), blanket.end());
  if (blanket.empty()) return result;

  // Dense layout [M | B], both in key order.
  std::map<Key, int> offset;
  int dim_m = 0, dim = 0;
  for (Key k : removed) offset[k] = dim, dim += values.dim(k);
  dim_m = dim;
  for (Key k : blanket) offset[k] = dim, dim += values.dim(k);

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
  LinearizedFactor lin;
  for (const Factor* f : involved) {
    f->linearize(values, lin);
    const auto& keys = f->keys();
    std::vector<int> col(keys.size()), d(keys.size());
    for (std::size_t i = 0, c = 0; i < keys.size(); c += d[i], ++i)
      col[i] = static_cast<int>(c), d[i] = values.dim(keys[i]);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const auto Ai = lin.A.middleCols(col[i], d[i]);
      g.segment(offset[keys[i]], d[i]) += Ai.transpose() * lin.b;
      for (std::size_t j = 0; j < keys.size(); ++j)
        H.block(offset[keys[i]], offset[keys[j]], d[i], d[j]) +=
            Ai.transpose() * lin.A.middleCols(col[j], d[j]);
    }
  }

  const int dim_b = dim - dim_m;
  const Eigen::MatrixXd Hmm_inv = pseudoInverse(H.topLeftCorner(dim_m, dim_m));
  const Eigen::MatrixXd Hbm = H.bottomLeftCorner(dim_b, dim_m);
  Eigen::MatrixXd Hb = H.bottomRightCorner(dim_b, dim_b) - Hbm * Hmm_inv * Hbm.transpose();
  Hb = (0.5 * (Hb + Hb.transpose())).eval();
  const Eigen::VectorXd gb = g.tail(dim_b) - Hbm * (Hmm_inv * g.head(dim_m));

  auto prior = std::make_shared<LinearizedPriorFactor>(result.blanket, values, Hb, gb);
  // Factors that carried no information to the blanket (all of rank zero there) leave no prior.
  if (prior->dim() > 0) {
    result.prior = std::move(prior);
    result.graph.add(result.prior);
  }
  return result;
}

}  // namespace strata
