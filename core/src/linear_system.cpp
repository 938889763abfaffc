#include <amd.h>
#include <cholmod.h>
#include <colamd.h>

#include <algorithm>
#include <numeric>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/core/linear_system.hpp>
#include <unordered_map>

// CHOLMOD parallelises large supernodes with OpenMP (four threads, hard-wired). Resolved weakly so
// that core does not depend on OpenMP: when libgomp is loaded (CHOLMOD brings it), these exist.
extern "C" {
int omp_get_max_active_levels(void) __attribute__((weak));
void omp_set_max_active_levels(int) __attribute__((weak));
}

namespace strata {

namespace {
/// Makes OpenMP parallel regions inactive (run by the calling thread) for its lifetime.
class SerialOpenMP {
 public:
  explicit SerialOpenMP(bool active)
      : active_(active && omp_get_max_active_levels && omp_set_max_active_levels) {
    if (active_) {
      saved_ = omp_get_max_active_levels();
      omp_set_max_active_levels(0);
    }
  }
  ~SerialOpenMP() {
    if (active_) omp_set_max_active_levels(saved_);
  }
  SerialOpenMP(const SerialOpenMP&) = delete;
  SerialOpenMP& operator=(const SerialOpenMP&) = delete;

 private:
  bool active_;
  int saved_ = 1;
};
}  // namespace

// CHOLMOD state: the common block, the assembled matrix (sharing our arrays would tie their
// lifetimes together; CHOLMOD owns a copy of the pattern and we write values straight into it)
// and the factor, whose symbolic part is computed once.
struct BlockLinearSystem::Cholmod {
  cholmod_common common;
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  Cholmod() { cholmod_start(&common); }
  ~Cholmod() {
    if (L) cholmod_free_factor(&L, &common);
    if (A) cholmod_free_sparse(&A, &common);
    cholmod_finish(&common);
  }
};

BlockLinearSystem::BlockLinearSystem(const FactorGraph& graph, const Values& values,
                                     const std::set<Key>& fixed, const LinearSolverParams& params)
    : params_(params) {
  // Unknowns: every key some factor touches, minus the fixed ones.
  std::unordered_map<Key, int> index;
  std::vector<Key> keys;
  for (const auto& f : graph)
    for (Key k : f->keys()) {
      if (!values.exists(k))
        throw ValuesError("factor " + f->describe() + " refers to variable " + keyName(k) +
                          ", which has no value");
      if (!fixed.count(k) && index.emplace(k, 0).second) keys.push_back(k);
    }
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < keys.size(); ++i) index[keys[i]] = static_cast<int>(i);
  // A variable in `values` that no factor touches is unconstrained: name it instead of solving a
  // singular system (GTSAM's "indeterminant linear system" names nothing useful).
  std::vector<Key> orphans;
  for (const auto& kv : values)
    if (!fixed.count(kv.first) && !index.count(kv.first)) orphans.push_back(kv.first);
  if (!orphans.empty()) {
    std::string names;
    for (std::size_t i = 0; i < orphans.size() && i < 20; ++i) names += (i ? ", " : "") + keyName(orphans[i]);
    if (orphans.size() > 20) names += ", … (" + std::to_string(orphans.size()) + " in all)";
    throw UnderconstrainedError("under-constrained system: no factor constrains " + names, orphans);
  }

  const int n = static_cast<int>(keys.size());
  std::vector<std::vector<int>> factor_vars(graph.size());
  factors_.resize(graph.size());
  anchored_var_.assign(n, 0);
  for (std::size_t fi = 0; fi < graph.size(); ++fi) {
    const Factor& f = *graph[fi];
    FactorEntry& e = factors_[fi];
    e.factor = &f;
    int col = 0, unknown = 0;
    for (Key k : f.keys()) {
      auto it = index.find(k);
      e.var.push_back(it == index.end() ? -1 : it->second);
      e.col_in_A.push_back(col);
      col += values.dim(k);
      if (it != index.end()) {
        factor_vars[fi].push_back(it->second);
        ++unknown;
      }
    }
    // Anchors fix the gauge: a unary factor, or any factor that also touches a fixed variable.
    if (unknown == 1 || unknown < static_cast<int>(f.keys().size()))
      for (int v : factor_vars[fi]) anchored_var_[v] = 1;
  }
  var_keys_ = keys;
  buildOrdering(graph, factor_vars);  // permutes var_keys_ and the indices in factors_
  var_dim_.resize(n);
  var_offset_.resize(n);
  for (int i = 0; i < n; ++i) {
    var_dim_[i] = values.dim(var_keys_[i]);
    var_offset_[i] = dim_;
    dim_ += var_dim_[i];
  }
  buildStructure();
  linearized_.resize(factors_.size());
  g_ = Eigen::VectorXd::Zero(dim_);
  h_diag_ = Eigen::VectorXd::Zero(dim_);

  const bool dense = params_.type == LinearSolverType::kDense ||
                     (params_.type == LinearSolverType::kAuto && dim_ <= params_.dense_max_dim);
  if (!dense) {
    cholmod_ = std::make_unique<Cholmod>();
    cholmod_common& c = cholmod_->common;
    // The ordering is ours (on the variable graph); CHOLMOD keeps it and only postorders.
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_NATURAL;
    c.postorder = 1;
    // kAuto lets CHOLMOD choose from the analysis (flops per nonzero of L): supernodal for graphs
    // with dense fill such as sphere2500, simplicial for sparse 2D grids such as w20000, where
    // thousands of tiny supernodes cost more than they save.
    c.supernodal = params_.type == LinearSolverType::kCholmodSimplicial   ? CHOLMOD_SIMPLICIAL
                   : params_.type == LinearSolverType::kCholmodSupernodal ? CHOLMOD_SUPERNODAL
                                                                          : CHOLMOD_AUTO;
    c.final_ll = 1;
    c.print = 0;
    c.error_handler = nullptr;
    c.quick_return_if_not_posdef = 1;
    const std::size_t nnz = values_.size();
    cholmod_->A = cholmod_allocate_sparse(dim_, dim_, nnz, 1, 1, 1, CHOLMOD_REAL, &c);
    if (!cholmod_->A) throw std::runtime_error("CHOLMOD: out of memory allocating the normal equations");
    std::copy(col_ptr_.begin(), col_ptr_.end(), static_cast<int*>(cholmod_->A->p));
    std::copy(row_idx_.begin(), row_idx_.end(), static_cast<int*>(cholmod_->A->i));
    cholmod_->L = cholmod_analyze(cholmod_->A, &c);
    if (!cholmod_->L) throw std::runtime_error("CHOLMOD: symbolic analysis failed");
  }
}

BlockLinearSystem::~BlockLinearSystem() = default;

void BlockLinearSystem::buildOrdering(const FactorGraph& graph, std::vector<std::vector<int>>& factor_vars) {
  const int n = static_cast<int>(var_keys_.size());
  std::vector<int> perm(n);  // perm[new] = old
  std::iota(perm.begin(), perm.end(), 0);
  if (n > 1 && params_.ordering != OrderingMethod::kNatural) {
    if (params_.ordering == OrderingMethod::kColamd) {
      // COLAMD on the incidence matrix: rows are factors, columns variables.
      std::vector<int> p(n + 1, 0), rows;
      std::vector<std::vector<int>> cols(n);
      for (std::size_t fi = 0; fi < factor_vars.size(); ++fi)
        for (int v : factor_vars[fi]) cols[v].push_back(static_cast<int>(fi));
      for (int j = 0; j < n; ++j) {
        rows.insert(rows.end(), cols[j].begin(), cols[j].end());
        p[j + 1] = static_cast<int>(rows.size());
      }
      const int nrow = static_cast<int>(factor_vars.size());
      const std::size_t alen = colamd_recommended(static_cast<int>(rows.size()), nrow, n);
      rows.resize(std::max(alen, rows.size()));
      int stats[COLAMD_STATS];
      if (!colamd(nrow, n, static_cast<int>(rows.size()), rows.data(), p.data(), nullptr, stats))
        throw std::runtime_error("COLAMD ordering failed");
      std::copy(p.begin(), p.begin() + n, perm.begin());
    } else {
      // Symmetric variable-adjacency pattern (no diagonal), for AMD and METIS.
      std::vector<std::vector<int>> adj(n);
      for (const auto& vars : factor_vars)
        for (int a : vars)
          for (int b : vars)
            if (a != b) adj[a].push_back(b);
      std::vector<int> p(n + 1, 0), idx;
      for (int j = 0; j < n; ++j) {
        std::sort(adj[j].begin(), adj[j].end());
        adj[j].erase(std::unique(adj[j].begin(), adj[j].end()), adj[j].end());
        idx.insert(idx.end(), adj[j].begin(), adj[j].end());
        p[j + 1] = static_cast<int>(idx.size());
      }
      if (idx.empty()) {
        // No factor couples two variables (unary factors only): the normal equations are block
        // diagonal, every order is fill-free, and AMD refuses an empty pattern. Key order.
      } else if (params_.ordering == OrderingMethod::kAmd) {
        if (amd_order(n, p.data(), idx.data(), perm.data(), nullptr, nullptr) < AMD_OK)
          throw std::runtime_error("AMD ordering failed");
      } else {
        cholmod_common c;
        cholmod_start(&c);
        cholmod_sparse* S = cholmod_allocate_sparse(n, n, idx.size(), 1, 1, 1, CHOLMOD_PATTERN, &c);
        std::copy(p.begin(), p.end(), static_cast<int*>(S->p));
        std::copy(idx.begin(), idx.end(), static_cast<int*>(S->i));
        std::vector<int> out(n);
        const int ok = cholmod_metis(S, nullptr, 0, 1, out.data(), &c);
        cholmod_free_sparse(&S, &c);
        cholmod_finish(&c);
        if (!ok) throw std::runtime_error("METIS ordering failed (CHOLMOD built without METIS?)");
        perm = out;
      }
    }
  }
  (void)graph;
  std::vector<int> inv(n);
  for (int i = 0; i < n; ++i) inv[perm[i]] = i;
  std::vector<Key> keys(n);
  std::vector<char> anchored(n);
  for (int i = 0; i < n; ++i) {
    keys[i] = var_keys_[perm[i]];
    anchored[i] = anchored_var_[perm[i]];
  }
  var_keys_ = keys;
  anchored_var_ = anchored;
  for (auto& e : factors_)
    for (int& v : e.var)
      if (v >= 0) v = inv[v];
  for (auto& vars : factor_vars)
    for (int& v : vars) v = inv[v];
}

void BlockLinearSystem::buildStructure() {
  const int n = numVariables();
  // Block pattern of the upper triangle: for block column j, the block rows i ≤ j.
  std::vector<std::vector<int>> col_blocks(n);
  var_factors_.assign(n, {});
  for (std::size_t fi = 0; fi < factors_.size(); ++fi) {
    const auto& vars = factors_[fi].var;
    for (int a : vars) {
      if (a < 0) continue;
      var_factors_[a].push_back(static_cast<int>(fi));
      for (int b : vars)
        if (b >= 0 && a <= b) col_blocks[b].push_back(a);
    }
  }
  for (int j = 0; j < n; ++j) {
    col_blocks[j].push_back(j);
    auto& v = col_blocks[j];
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  // Scalar CSC: every scalar column of block column j has the same rows (all rows of each block
  // i in col_blocks[j], the diagonal block stored dense: CHOLMOD reads only its upper half).
  col_ptr_.assign(dim_ + 1, 0);
  row_idx_.clear();
  std::vector<int> block_start(n);  // CSC index of column 0 of block column j
  std::vector<int> block_stride(n);
  std::vector<std::unordered_map<int, int>> row_offset(n);  // block row i → offset in column
  for (int j = 0; j < n; ++j) {
    int stride = 0;
    for (int i : col_blocks[j]) {
      row_offset[j][i] = stride;
      stride += var_dim_[i];
    }
    block_stride[j] = stride;
    block_start[j] = static_cast<int>(row_idx_.size());
    for (int c = 0; c < var_dim_[j]; ++c) {
      for (int i : col_blocks[j])
        for (int r = 0; r < var_dim_[i]; ++r) row_idx_.push_back(var_offset_[i] + r);
      col_ptr_[var_offset_[j] + c + 1] = static_cast<int>(row_idx_.size());
    }
  }
  values_.assign(row_idx_.size(), 0.0);
  diag_index_.resize(dim_);
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < var_dim_[j]; ++c)
      diag_index_[var_offset_[j] + c] = block_start[j] + c * block_stride[j] + row_offset[j].at(j) + c;
  // One slot per pair of unknowns of each factor, (row, col) with row ≤ col in solver order.
  slots_.clear();
  for (auto& e : factors_) {
    e.first_slot = static_cast<int>(slots_.size());
    for (std::size_t a = 0; a < e.var.size(); ++a) {
      if (e.var[a] < 0) continue;
      for (std::size_t b = 0; b < e.var.size(); ++b) {
        if (e.var[b] < 0) continue;
        const int va = e.var[a], vb = e.var[b];
        if (va > vb || (va == vb && a > b)) continue;
        BlockSlot s;
        s.row_var = va;
        s.col_var = vb;
        s.value_offset = block_start[vb] + row_offset[vb].at(va);
        s.stride = block_stride[vb];
        s.row_col_in_factor = e.col_in_A[a];
        s.col_col_in_factor = e.col_in_A[b];
        s.row_dim = var_dim_[va];
        s.col_dim = var_dim_[vb];
        slots_.push_back(s);
      }
    }
    e.num_slots = static_cast<int>(slots_.size()) - e.first_slot;
  }
}

int BlockLinearSystem::offset(Key k) const {
  auto it = std::find(var_keys_.begin(), var_keys_.end(), k);
  return it == var_keys_.end() ? -1 : var_offset_[it - var_keys_.begin()];
}

namespace {
using BlockMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

/// dst += A_aᵀ A_b for column blocks of one factor's Jacobian. Pose blocks (3 and 6 columns) are
/// unrolled at compile time: Eigen's general product costs more than the arithmetic at this size.
template <int R, int C>
void addProductFixed(double* dst, int stride, const Eigen::MatrixXd& A, int ca, int cb) {
  Eigen::Map<Eigen::Matrix<double, R, C>, 0, Eigen::OuterStride<>> blk(dst, R, C,
                                                                       Eigen::OuterStride<>(stride));
  blk.noalias() += A.middleCols<R>(ca).transpose().lazyProduct(A.middleCols<C>(cb));
}

void addProduct(double* dst, int stride, const Eigen::MatrixXd& A, int ca, int da, int cb, int db) {
  if (da == 6 && db == 6) return addProductFixed<6, 6>(dst, stride, A, ca, cb);
  if (da == 3 && db == 3) return addProductFixed<3, 3>(dst, stride, A, ca, cb);
  if (da == 6 && db == 3) return addProductFixed<6, 3>(dst, stride, A, ca, cb);
  if (da == 3 && db == 6) return addProductFixed<3, 6>(dst, stride, A, ca, cb);
  BlockMap blk(dst, da, db, Eigen::OuterStride<>(stride));
  blk.noalias() += A.middleCols(ca, da).transpose() * A.middleCols(cb, db);
}
}  // namespace

double BlockLinearSystem::linearize(const Values& values) {
  std::fill(values_.begin(), values_.end(), 0.0);
  g_.setZero();
  double error = 0.0;
  for (std::size_t fi = 0; fi < factors_.size(); ++fi) {
    const FactorEntry& e = factors_[fi];
    LinearizedFactor& lin = linearized_[fi];
    error += e.factor->linearize(values, lin);
    for (std::size_t a = 0; a < e.var.size(); ++a) {
      const int v = e.var[a];
      if (v < 0) continue;
      g_.segment(var_offset_[v], var_dim_[v]).noalias() +=
          lin.A.middleCols(e.col_in_A[a], var_dim_[v]).transpose() * lin.b;
    }
    for (int s = e.first_slot; s < e.first_slot + e.num_slots; ++s) {
      const BlockSlot& sl = slots_[s];
      double* dst = values_.data() + sl.value_offset;
      addProduct(dst, sl.stride, lin.A, sl.row_col_in_factor, sl.row_dim, sl.col_col_in_factor, sl.col_dim);
      if (sl.row_var == sl.col_var && sl.row_col_in_factor != sl.col_col_in_factor) {
        // The same variable twice in one factor: both cross terms land on the diagonal block.
        addProduct(dst, sl.stride, lin.A, sl.col_col_in_factor, sl.col_dim, sl.row_col_in_factor, sl.row_dim);
      }
    }
  }
  for (int i = 0; i < dim_; ++i) h_diag_(i) = values_[diag_index_[i]];
  return error;
}

bool BlockLinearSystem::factorize(const Eigen::VectorXd& damping) {
  const bool damp = damping.size() == dim_;
  for (int i = 0; i < dim_; ++i) values_[diag_index_[i]] = h_diag_(i) + (damp ? damping(i) : 0.0);
  failed_key_ = 0;
  auto keyOfColumn = [&](int col) {
    const int v = static_cast<int>(std::upper_bound(var_offset_.begin(), var_offset_.end(), col) -
                                   var_offset_.begin()) -
                  1;
    return var_keys_[std::max(v, 0)];
  };
  if (!cholmod_) {
    dense_.setZero(dim_, dim_);
    for (int j = 0; j < dim_; ++j)
      for (int p = col_ptr_[j]; p < col_ptr_[j + 1]; ++p)
        if (row_idx_[p] <= j) dense_(row_idx_[p], j) = values_[p];
    dense_llt_ = std::make_unique<Eigen::LLT<Eigen::MatrixXd>>(dense_.selfadjointView<Eigen::Upper>());
    if (dense_llt_->info() != Eigen::Success) {
      // Eigen does not say where; find the first failing leading minor by a column-wise scan.
      Eigen::MatrixXd Hf = dense_.selfadjointView<Eigen::Upper>();
      int bad = dim_ - 1;
      for (int k = 1; k <= dim_; ++k) {
        Eigen::LLT<Eigen::MatrixXd> part(Hf.topLeftCorner(k, k));
        if (part.info() != Eigen::Success ||
            part.matrixL()(k - 1, k - 1) < 1e-10 * std::sqrt(std::abs(Hf(k - 1, k - 1)) + 1e-300)) {
          bad = k - 1;
          break;
        }
      }
      failed_key_ = keyOfColumn(bad);
      return false;
    }
    return true;
  }
  std::copy(values_.begin(), values_.end(), static_cast<double*>(cholmod_->A->x));
  cholmod_common& c = cholmod_->common;
  const SerialOpenMP serial(!params_.cholmod_threads);
  cholmod_factorize(cholmod_->A, cholmod_->L, &c);
  if (c.status == CHOLMOD_NOT_POSDEF || cholmod_->L->minor < cholmod_->L->n) {
    const int k = static_cast<int>(cholmod_->L->minor);
    const int* perm = static_cast<const int*>(cholmod_->L->Perm);
    failed_key_ = keyOfColumn(perm ? perm[std::min<int>(k, dim_ - 1)] : k);
    return false;
  }
  if (c.status < CHOLMOD_OK)
    throw std::runtime_error("CHOLMOD factorization failed with status " + std::to_string(c.status));
  return true;
}

Eigen::VectorXd BlockLinearSystem::solve(const Eigen::VectorXd& b) const {
  if (!cholmod_) return dense_llt_->solve(b);
  cholmod_common& c = cholmod_->common;
  cholmod_dense B;
  B.nrow = dim_;
  B.ncol = 1;
  B.nzmax = dim_;
  B.d = dim_;
  B.x = const_cast<double*>(b.data());
  B.z = nullptr;
  B.xtype = CHOLMOD_REAL;
  B.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* X = cholmod_solve(CHOLMOD_A, cholmod_->L, &B, &c);
  Eigen::VectorXd x = Eigen::Map<Eigen::VectorXd>(static_cast<double*>(X->x), dim_);
  cholmod_free_dense(&X, &c);
  return x;
}

double BlockLinearSystem::jacobianNormSquared(const Eigen::VectorXd& v) const {
  double sum = 0.0;
  Eigen::VectorXd Jv;
  for (std::size_t fi = 0; fi < factors_.size(); ++fi) {
    const FactorEntry& e = factors_[fi];
    const LinearizedFactor& lin = linearized_[fi];
    Jv.setZero(lin.b.size());  // reallocates only when the residual size changes
    for (std::size_t a = 0; a < e.var.size(); ++a) {
      const int var = e.var[a];
      if (var < 0) continue;
      Jv.noalias() +=
          lin.A.middleCols(e.col_in_A[a], var_dim_[var]) * v.segment(var_offset_[var], var_dim_[var]);
    }
    sum += Jv.squaredNorm();
  }
  return sum;
}

void BlockLinearSystem::retract(Values& values, const Eigen::VectorXd& delta) const {
  for (int i = 0; i < numVariables(); ++i) values.retractInPlace(var_keys_[i], delta.data() + var_offset_[i]);
}

std::vector<Key> BlockLinearSystem::unanchoredComponent(Key key) const {
  const auto it = std::find(var_keys_.begin(), var_keys_.end(), key);
  if (it == var_keys_.end()) return {};
  const int start = static_cast<int>(it - var_keys_.begin());
  std::vector<char> seen(numVariables(), 0);
  std::vector<int> stack{start}, comp;
  seen[start] = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (anchored_var_[v]) return {};
    comp.push_back(v);
    for (int fi : var_factors_[v])
      for (int u : factors_[fi].var)
        if (u >= 0 && !seen[u]) {
          seen[u] = 1;
          stack.push_back(u);
        }
  }
  std::vector<Key> out;
  for (int v : comp) out.push_back(var_keys_[v]);
  std::sort(out.begin(), out.end());
  return out;
}

void BlockLinearSystem::throwUnderconstrained(const std::string& context) const {
  std::vector<Key> comp = unanchoredComponent(failed_key_);
  std::ostringstream s;
  s << "under-constrained system (" << context << "): the factors do not determine variable "
    << keyName(failed_key_);
  if (!comp.empty()) {
    s << "; it belongs to a part of the graph with no prior and no fixed variable (" << comp.size()
      << " variable" << (comp.size() > 1 ? "s" : "") << ": ";
    for (std::size_t i = 0; i < comp.size() && i < 20; ++i) s << (i ? ", " : "") << keyName(comp[i]);
    if (comp.size() > 20) s << ", …";
    s << "): add a prior or fix one of them";
  } else {
    comp = {failed_key_};
    s << " in every direction: add factors or a prior on it";
  }
  throw UnderconstrainedError(s.str(), comp);
}

std::string BlockLinearSystem::solverDescription() const {
  if (!cholmod_) return "dense Cholesky (Eigen)";
  return std::string("CHOLMOD ") + (cholmod_->L->is_super ? "supernodal" : "simplicial");
}

}  // namespace strata
