// Marginal covariances of selected variables at a linearisation point: blocks of H⁻¹, H = JᵀJ of
// the whitened graph (the Laplace approximation GTSAM's Marginals computes), from one sparse
// Cholesky factorisation and one solve per requested tangent direction.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <set>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/linear_system.hpp>
#include <strata/core/values.hpp>

namespace strata {

class Marginals {
 public:
  /// Linearises `graph` at `values` (variables in `fixed` are held constant, i.e. conditioned on)
  /// and factorises H. Throws UnderconstrainedError naming the variables when H is singular.
  Marginals(const FactorGraph& graph, const Values& values, const std::set<Key>& fixed = {},
            const LinearSolverParams& params = {});
  ~Marginals();

  /// Covariance of one variable in its tangent space (dim × dim; [ω; ρ] for SE3).
  Eigen::MatrixXd covariance(Key key) const;
  /// Joint covariance of several variables, blocks in the order given.
  Eigen::MatrixXd jointCovariance(const std::vector<Key>& keys) const;
  /// Information of the joint marginal of `keys`: the inverse of jointCovariance(keys).
  Eigen::MatrixXd information(const std::vector<Key>& keys) const;

 private:
  std::unique_ptr<BlockLinearSystem> sys_;
  const Values* values_;
};

}  // namespace strata
