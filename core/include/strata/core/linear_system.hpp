// The Gauss-Newton normal equations H δ = −g of a factor graph, H = Σ AᵀA and g = Σ Aᵀb over the
// linearised factors, held as a block-sparse symmetric matrix and solved by sparse Cholesky
// (SuiteSparse CHOLMOD, supernodal) or, for small problems, dense Cholesky (Eigen).
//
// The block structure, the fill-reducing ordering (computed on the variable graph, so one ordering
// entry per variable, as GTSAM does) and CHOLMOD's symbolic analysis are done once in the
// constructor; every iteration only re-linearises, re-assembles values in place and refactorises.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/values.hpp>

namespace strata {

/// Fill-reducing ordering of the variables.
enum class OrderingMethod {
  kAmd,      ///< approximate minimum degree on the variable graph (default)
  kColamd,   ///< column AMD on the factor/variable incidence (GTSAM's default)
  kMetis,    ///< nested dissection (CHOLMOD's METIS)
  kNatural,  ///< key order
};

enum class LinearSolverType {
  kAuto,  ///< dense below `dense_max_dim` unknowns; above, CHOLMOD picks supernodal or simplicial
  kCholmodSupernodal,
  kCholmodSimplicial,
  kDense,
};

struct LinearSolverParams {
  LinearSolverType type = LinearSolverType::kAuto;
  OrderingMethod ordering = OrderingMethod::kAmd;
  /// kAuto uses dense Cholesky up to this many scalar unknowns.
  int dense_max_dim = 200;
  /// Let CHOLMOD run its OpenMP threads on large supernodes. Off by default: an estimator gets one
  /// core, and on a loaded machine the extra threads cost more than they give (sphere2500 here:
  /// 2.7 s serial vs 4.0 s threaded, with another job on the second core). When off, OpenMP
  /// regions are made inactive during each factorisation and the setting is restored after.
  bool cholmod_threads = false;
};

class BlockLinearSystem {
 public:
  /// Variables of `values` touched by `graph` and not in `fixed` become unknowns. Throws
  /// UnderconstrainedError when an unknown has no factor, ValuesError when a factor's key is
  /// missing from `values`.
  BlockLinearSystem(const FactorGraph& graph, const Values& values, const std::set<Key>& fixed = {},
                    const LinearSolverParams& params = {});
  ~BlockLinearSystem();
  BlockLinearSystem(const BlockLinearSystem&) = delete;
  BlockLinearSystem& operator=(const BlockLinearSystem&) = delete;

  int numVariables() const { return static_cast<int>(var_keys_.size()); }
  /// Number of scalar unknowns.
  int dim() const { return dim_; }
  /// Unknowns, in solver order.
  const std::vector<Key>& keys() const { return var_keys_; }
  /// Scalar offset of a key's block in solver-order vectors; −1 if it is not an unknown.
  int offset(Key k) const;

  /// Linearises every factor at `values`, assembles H and g; returns the graph error there.
  double linearize(const Values& values);
  const Eigen::VectorXd& gradient() const { return g_; }
  /// diag(H) of the last linearisation.
  const Eigen::VectorXd& hessianDiagonal() const { return h_diag_; }

  /// Factorises H + diag(damping) (damping empty: H alone). Returns false when the matrix is not
  /// positive definite; failedKey() then names the variable where the factorisation broke down.
  bool factorize(const Eigen::VectorXd& damping = {});
  Key failedKey() const { return failed_key_; }
  /// x = (H + D)⁻¹ b with the last factorisation.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// ‖J v‖² = vᵀHv, from the stored linearised factors.
  double jacobianNormSquared(const Eigen::VectorXd& v) const;

  /// values ⊕ δ for every unknown.
  void retract(Values& values, const Eigen::VectorXd& delta) const;

  /// The unknowns connected to `key` through factors that touch no fixed variable and no unary
  /// factor, when that part of the graph has no such anchor: a gauge freedom. Empty otherwise.
  std::vector<Key> unanchoredComponent(Key key) const;
  /// UnderconstrainedError naming failedKey() and, if it is unanchored, its component.
  [[noreturn]] void throwUnderconstrained(const std::string& context) const;

  bool usesCholmod() const { return cholmod_ != nullptr; }
  std::string solverDescription() const;

 private:
  struct BlockSlot {
    int value_offset;  // position of the block's (0, 0) entry in the CSC values
    int stride;        // entries per column in that block column
    int row_var, col_var;
    int row_col_in_factor, col_col_in_factor;  // column offsets inside the factor's A
    int row_dim, col_dim;
  };
  struct FactorEntry {
    const Factor* factor;
    std::vector<int> var;          // solver index per key (−1 for fixed keys)
    std::vector<int> col_in_A;     // column offset of each key inside A
    int first_slot, num_slots;
  };
  struct Cholmod;

  void buildOrdering(const FactorGraph& graph, std::vector<std::vector<int>>& factor_vars);
  void buildStructure();

  LinearSolverParams params_;
  std::vector<Key> var_keys_;  // solver order
  std::vector<int> var_dim_, var_offset_;
  int dim_ = 0;
  std::vector<FactorEntry> factors_;
  std::vector<LinearizedFactor> linearized_;
  std::vector<BlockSlot> slots_;
  std::vector<int> col_ptr_, row_idx_;
  std::vector<double> values_;
  std::vector<int> diag_index_;
  Eigen::VectorXd g_, h_diag_;
  std::vector<char> anchored_var_;  // touched by a unary factor or a factor on a fixed key
  std::vector<std::vector<int>> var_factors_;
  Key failed_key_ = 0;
  std::unique_ptr<Cholmod> cholmod_;
  Eigen::MatrixXd dense_;            // dense path
  std::unique_ptr<Eigen::LLT<Eigen::MatrixXd>> dense_llt_;
};

}  // namespace strata
