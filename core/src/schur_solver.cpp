#include <cholmod.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <strata/core/errors.hpp>
#include <strata/core/schur_solver.hpp>
#include <type_traits>
#include <unordered_map>

namespace strata {

std::function<bool(Key)> eliminateSymbols(const std::string& symbols) {
  return [symbols](Key k) {
    const char c = keySymbol(k);
    for (char s : symbols)
      if (c == s || c == s - 'a' + 'A') return true;
    return false;
  };
}

namespace {

using Clock = std::chrono::steady_clock;
using Mat = Eigen::MatrixXd;
using MapMat = Eigen::Map<Mat, 0, Eigen::OuterStride<>>;

struct CamEntry {
  int var;    // reduced variable
  int col;    // column offset in the factor's A
  int w_off;  // offset of W = A_cᵀ A_l in the W buffer (−1 without landmark)
};
struct FactorEntry {
  const Factor* factor;
  int lm = -1, lm_col = 0;
  int cam_begin = 0, cam_end = 0;
  int pair_begin = 0;  // into factor_pairs: slots of (a ≤ b) camera pairs
};
struct Landmark {
  Key key;
  int dim;
  int offset;                // in the full tangent vector
  int h_off;                 // V block and its inverse in the landmark buffers
  std::vector<int> entries;  // camera entries observing it
  int pair_begin = 0;        // into lm_pairs
};
struct Slot {
  int base, stride;  // value index of the block's (0, 0), entries per column
};
struct PairRef {
  int slot;
  bool transposed;  // the pair's first variable is the block's column
};

class SchurSystem {
 public:
  SchurSystem(const FactorGraph& graph, const Values& values, const OptimizerParams& p,
              const std::function<bool(Key)>& eliminate) {
    // Variables: reduced (cameras) in key order first, then eliminated ones.
    std::map<Key, int> cam_index, lm_index;
    std::unordered_map<Key, int> dim_of;
    dim_of.reserve(values.size());
    for (const auto& [k, v] : values) dim_of.emplace(k, v->dim());
    for (const auto& f : graph) {
      for (Key k : f->keys()) {
        if (!dim_of.count(k))
          throw ValuesError("optimizeSchur: " + f->describe() + " needs variable " + keyName(k) +
                            ", which is missing");
        if (p.fixed.count(k)) continue;
        (eliminate(k) ? lm_index : cam_index).emplace(k, 0);
      }
    }
    for (auto& [k, i] : cam_index) {
      i = static_cast<int>(cam_keys_.size());
      cam_keys_.push_back(k);
      cam_dim_.push_back(dim_of.at(k));
      cam_off_.push_back(cdim_);
      cdim_ += dim_of.at(k);
    }
    // Variable kind and index: ≥ 0 reduced, < 0 eliminated as −1 − index.
    std::unordered_map<Key, int> var_of;
    var_of.reserve(cam_index.size() + lm_index.size());
    for (const auto& [k, i] : cam_index) var_of.emplace(k, i);
    int off = cdim_, hoff = 0;
    for (auto& [k, i] : lm_index) {
      i = static_cast<int>(lms_.size());
      var_of.emplace(k, -1 - i);
      const int d = dim_of.at(k);
      lms_.push_back({k, d, off, hoff, {}, 0});
      off += d;
      hoff += d * d;
    }
    dim_ = off;
    V_.assign(hoff, 0.0);
    Vinv_.assign(hoff, 0.0);

    // Factors, their camera entries and the S block pattern.
    std::map<std::pair<int, int>, int> slot_of;  // (row var ≤ col var) → slot
    std::unordered_map<long long, char> seen;    // fast pre-filter of repeated pairs
    const long long ncams = static_cast<long long>(cam_keys_.size());
    auto slotFor = [&](int a, int b) {
      const auto [lo, hi] = std::minmax(a, b);
      if (seen.emplace(lo * ncams + hi, 0).second) slot_of.emplace(std::make_pair(lo, hi), 0);
    };
    int wsize = 0;
    for (const auto& f : graph) {
      FactorEntry fe;
      fe.factor = f.get();
      fe.cam_begin = static_cast<int>(cams_.size());
      int col = 0;
      for (Key k : f->keys()) {
        const int d = dim_of.at(k);
        if (auto it = var_of.find(k); it != var_of.end()) {
          if (it->second < 0) {
            if (fe.lm >= 0)
              throw std::invalid_argument("optimizeSchur: " + f->describe() +
                                          " touches two eliminated variables (" + keyName(lms_[fe.lm].key) +
                                          ", " + keyName(k) + ")");
            fe.lm = -1 - it->second;
            fe.lm_col = col;
          } else {
            cams_.push_back({it->second, col, -1});
          }
        }
        col += d;
      }
      fe.cam_end = static_cast<int>(cams_.size());
      if (fe.lm >= 0) {
        for (int e = fe.cam_begin; e < fe.cam_end; ++e) {
          cams_[e].w_off = wsize;
          wsize += cam_dim_[cams_[e].var] * lms_[fe.lm].dim;
          lms_[fe.lm].entries.push_back(e);
        }
      }
      for (int a = fe.cam_begin; a < fe.cam_end; ++a)
        for (int b = a; b < fe.cam_end; ++b) slotFor(cams_[a].var, cams_[b].var);
      factors_.push_back(fe);
    }
    W_.assign(wsize, 0.0);
    for (const auto& l : lms_)
      for (std::size_t a = 0; a < l.entries.size(); ++a)
        for (std::size_t b = a; b < l.entries.size(); ++b)
          slotFor(cams_[l.entries[a]].var, cams_[l.entries[b]].var);
    for (int v = 0; v < static_cast<int>(cam_keys_.size()); ++v) slotFor(v, v);

    // CSC (upper triangle; diagonal blocks stored whole, CHOLMOD reads only their upper part).
    const int nc = static_cast<int>(cam_keys_.size());
    std::vector<std::vector<int>> rows_of_col(nc);
    for (const auto& [rc, s] : slot_of) rows_of_col[rc.second].push_back(rc.first);
    col_ptr_.assign(cdim_ + 1, 0);
    std::vector<std::vector<int>> row_start(nc);
    for (int c = 0; c < nc; ++c) {
      int stride = 0;
      for (int r : rows_of_col[c]) {
        row_start[c].push_back(stride);
        stride += cam_dim_[r];
      }
      for (int j = 0; j < cam_dim_[c]; ++j)
        col_ptr_[cam_off_[c] + j + 1] = col_ptr_[cam_off_[c] + j] + stride;
      for (int j = 0; j < cam_dim_[c]; ++j)
        for (int r : rows_of_col[c])
          for (int i = 0; i < cam_dim_[r]; ++i) row_idx_.push_back(cam_off_[r] + i);
    }
    for (auto& [rc, s] : slot_of) {
      const auto& rows = rows_of_col[rc.second];
      const int pos = static_cast<int>(std::lower_bound(rows.begin(), rows.end(), rc.first) - rows.begin());
      const int c0 = cam_off_[rc.second];
      s = static_cast<int>(slots_.size());
      slots_.push_back({col_ptr_[c0] + row_start[rc.second][pos], col_ptr_[c0 + 1] - col_ptr_[c0]});
    }
    std::unordered_map<long long, int> slot_index;
    slot_index.reserve(slot_of.size());
    for (const auto& [rc, s] : slot_of) slot_index.emplace(rc.first * ncams + rc.second, s);
    auto ref = [&](int a, int b) {
      const auto [lo, hi] = std::minmax(a, b);
      return PairRef{slot_index.at(lo * ncams + hi), a > b};
    };
    for (auto& fe : factors_) {
      fe.pair_begin = static_cast<int>(factor_pairs_.size());
      for (int a = fe.cam_begin; a < fe.cam_end; ++a)
        for (int b = a; b < fe.cam_end; ++b) factor_pairs_.push_back(ref(cams_[a].var, cams_[b].var));
    }
    for (auto& l : lms_) {
      l.pair_begin = static_cast<int>(lm_pairs_.size());
      for (std::size_t a = 0; a < l.entries.size(); ++a)
        for (std::size_t b = a; b < l.entries.size(); ++b)
          lm_pairs_.push_back(ref(cams_[l.entries[a]].var, cams_[l.entries[b]].var));
    }
    diag_idx_.resize(cdim_);
    for (int v = 0; v < nc; ++v) {
      const Slot& s = slots_[slot_of.at({v, v})];
      for (int j = 0; j < cam_dim_[v]; ++j) diag_idx_[cam_off_[v] + j] = s.base + j * s.stride + j;
    }
    U_.assign(row_idx_.size(), 0.0);
    S_.assign(row_idx_.size(), 0.0);
    g_.setZero(dim_);
    hdiag_.setZero(dim_);

    for (const auto& f : graph) uniform_dr_ = (uniform_dr_ == 0 || uniform_dr_ == f->dim()) ? f->dim() : -1;
    for (int d : cam_dim_) uniform_dc_ = (uniform_dc_ == 0 || uniform_dc_ == d) ? d : -1;
    for (const auto& l : lms_) uniform_dl_ = (uniform_dl_ == 0 || uniform_dl_ == l.dim) ? l.dim : -1;
    dense_ = cdim_ <= p.linear_solver.dense_max_dim || p.linear_solver.type == LinearSolverType::kDense;
    if (!dense_ && cdim_ > 0) {
      cholmod_start(&cc_);
      started_ = true;
      cc_.nmethods = 1;
      cc_.method[0].ordering = CHOLMOD_AMD;
      cc_.postorder = 1;
      cc_.supernodal = p.linear_solver.type == LinearSolverType::kCholmodSimplicial ? CHOLMOD_SIMPLICIAL
                                                                                    : CHOLMOD_SUPERNODAL;
      cc_.final_ll = 1;
      cc_.print = 0;
      cc_.error_handler = nullptr;
      cc_.quick_return_if_not_posdef = 1;
      A_ = cholmod_allocate_sparse(cdim_, cdim_, row_idx_.size(), 1, 1, 1, CHOLMOD_REAL, &cc_);
      if (!A_) throw std::runtime_error("optimizeSchur: CHOLMOD out of memory allocating the reduced system");
      std::copy(col_ptr_.begin(), col_ptr_.end(), static_cast<int*>(A_->p));
      std::copy(row_idx_.begin(), row_idx_.end(), static_cast<int*>(A_->i));
      L_ = cholmod_analyze(A_, &cc_);
      if (!L_) throw std::runtime_error("optimizeSchur: CHOLMOD symbolic analysis failed");
    }
  }
  ~SchurSystem() {
    if (started_) {
      if (L_) cholmod_free_factor(&L_, &cc_);
      if (A_) cholmod_free_sparse(&A_, &cc_);
      cholmod_finish(&cc_);
    }
  }
  SchurSystem(const SchurSystem&) = delete;
  SchurSystem& operator=(const SchurSystem&) = delete;

  int dim() const { return dim_; }
  const Eigen::VectorXd& gradient() const { return g_; }
  const Eigen::VectorXd& hessianDiagonal() const { return hdiag_; }
  std::string description() const {
    return "schur(" + std::to_string(cam_keys_.size()) + " reduced variables, " +
           std::to_string(lms_.size()) + " eliminated; S " + std::to_string(cdim_) + "x" +
           std::to_string(cdim_) + ", " +
           (dense_ ? std::string("dense Cholesky") : std::string("CHOLMOD supernodal, AMD")) + ")";
  }

  double linearize(const Values& values) {
    if (uniform_dr_ == 2 && uniform_dc_ == 9 && uniform_dl_ == 3) return linearizeT<9, 3, 2>(values);
    if (uniform_dr_ == 2 && uniform_dc_ == 6 && uniform_dl_ == 3) return linearizeT<6, 3, 2>(values);
    return dispatch<double>(
        [&](auto dc, auto dl) { return linearizeT<decltype(dc)::value, decltype(dl)::value>(values); });
  }

  /// DR: the residual dimension of every factor when they all share it (reprojections: 2).
  template <int DC, int DL, int DR = Eigen::Dynamic>
  double linearizeT(const Values& values) {
    using MC = Eigen::Matrix<double, DC, DC>;
    std::fill(U_.begin(), U_.end(), 0.0);
    std::fill(V_.begin(), V_.end(), 0.0);
    g_.setZero();
    double cost = 0.0;
    for (std::size_t fi = 0; fi < factors_.size(); ++fi) {
      const FactorEntry& fe = factors_[fi];
      // One scratch linearisation: everything the solve needs is accumulated into U, V, W and g.
      LinearizedFactor& lin = scratch_;
      cost += fe.factor->linearize(values, lin);
      const Mat& A = lin.A;
      const Eigen::Index rows = A.rows();
      if (fe.lm >= 0) {
        const Landmark& l = lms_[fe.lm];
        const auto Al = A.template block<DR, DL>(0, fe.lm_col, rows, l.dim);
        Eigen::Map<Eigen::Matrix<double, DL, DL>>(&V_[l.h_off], l.dim, l.dim).noalias() +=
            Al.transpose().lazyProduct(Al);
        g_.segment(l.offset, l.dim).noalias() += Al.transpose().lazyProduct(lin.b.template head<DR>(rows));
      }
      int pair = fe.pair_begin;
      for (int a = fe.cam_begin; a < fe.cam_end; ++a) {
        const CamEntry& ea = cams_[a];
        const int da = cam_dim_[ea.var];
        const auto Aa = A.template block<DR, DC>(0, ea.col, rows, da);
        g_.segment(cam_off_[ea.var], da).noalias() +=
            Aa.transpose().lazyProduct(lin.b.template head<DR>(rows));
        if (fe.lm >= 0) {
          const int dl = lms_[fe.lm].dim;
          Eigen::Map<Eigen::Matrix<double, DC, DL>>(&W_[ea.w_off], da, dl).noalias() =
              Aa.transpose().lazyProduct(A.template block<DR, DL>(0, fe.lm_col, rows, dl));
        }
        for (int b = a; b < fe.cam_end; ++b, ++pair) {
          const CamEntry& eb = cams_[b];
          const int db = cam_dim_[eb.var];
          const auto Ab = A.template block<DR, DC>(0, eb.col, rows, db);
          const PairRef& pr = factor_pairs_[pair];
          const Slot& s = slots_[pr.slot];
          using MapC = Eigen::Map<MC, 0, Eigen::OuterStride<>>;
          if (!pr.transposed) {
            MapC(&U_[s.base], da, db, Eigen::OuterStride<>(s.stride)).noalias() +=
                Aa.transpose().lazyProduct(Ab);
          } else {
            MapC(&U_[s.base], db, da, Eigen::OuterStride<>(s.stride)).noalias() +=
                Ab.transpose().lazyProduct(Aa);
          }
          // A pair of entries on the same variable adds to the diagonal block twice, in both triangles.
          if (ea.var == eb.var && a != b)
            MapC(&U_[s.base], da, da, Eigen::OuterStride<>(s.stride)).noalias() +=
                Ab.transpose().lazyProduct(Aa);
        }
      }
    }
    for (int i = 0; i < cdim_; ++i) hdiag_(i) = U_[diag_idx_[i]];
    for (const auto& l : lms_)
      for (int i = 0; i < l.dim; ++i) hdiag_(l.offset + i) = V_[l.h_off + i * l.dim + i];
    return cost;
  }

  /// δ of (H + diag(damping)) δ = −g by elimination; false when a block is not positive definite.
  bool solve(const Eigen::VectorXd& damping, Eigen::VectorXd& delta, Key& failed) {
    return dispatch<bool>([&](auto dc, auto dl) {
      return solveT<decltype(dc)::value, decltype(dl)::value>(damping, delta, failed);
    });
  }

  template <int DC, int DL>
  bool solveT(const Eigen::VectorXd& damping, Eigen::VectorXd& delta, Key& failed) {
    using ML = Eigen::Matrix<double, DL, DL>;
    using MW = Eigen::Matrix<double, DC, DL>;
    using MC = Eigen::Matrix<double, DC, DC>;
    using VL = Eigen::Matrix<double, DL, 1>;
    using MapC = Eigen::Map<MC, 0, Eigen::OuterStride<>>;
    S_ = U_;
    for (int i = 0; i < cdim_; ++i) S_[diag_idx_[i]] += damping(i);
    rhs_ = -g_.head(cdim_);
    Eigen::VectorXd& rhs = rhs_;
    std::vector<MW>& ys = ysT<MW>();
    for (const auto& l : lms_) {
      ML Vd = Eigen::Map<const ML>(&V_[l.h_off], l.dim, l.dim);
      Vd.diagonal() += damping.segment(l.offset, l.dim);
      Eigen::LLT<ML> llt(Vd);
      if (llt.info() != Eigen::Success) {
        failed = l.key;
        return false;
      }
      Eigen::Map<ML> Vinv(&Vinv_[l.h_off], l.dim, l.dim);
      Vinv = llt.solve(ML::Identity(l.dim, l.dim));
      const VL gl = g_.segment(l.offset, l.dim);
      const int k = static_cast<int>(l.entries.size());
      if (static_cast<int>(ys.size()) < k) ys.resize(k);
      for (int a = 0; a < k; ++a) {
        const CamEntry& e = cams_[l.entries[a]];
        const int da = cam_dim_[e.var];
        ys[a].noalias() = Eigen::Map<const MW>(&W_[e.w_off], da, l.dim).lazyProduct(Vinv);
        rhs.segment(cam_off_[e.var], da).noalias() += ys[a].lazyProduct(gl);
      }
      int pair = l.pair_begin;
      for (int a = 0; a < k; ++a) {
        const CamEntry& ea = cams_[l.entries[a]];
        const int da = cam_dim_[ea.var];
        for (int b = a; b < k; ++b, ++pair) {
          const CamEntry& eb = cams_[l.entries[b]];
          const int db = cam_dim_[eb.var];
          const Eigen::Map<const MW> Wb(&W_[eb.w_off], db, l.dim);
          const PairRef& pr = lm_pairs_[pair];
          const Slot& s = slots_[pr.slot];
          if (!pr.transposed) {
            MapC(&S_[s.base], da, db, Eigen::OuterStride<>(s.stride)).noalias() -=
                ys[a].lazyProduct(Wb.transpose());
          } else {
            MapC(&S_[s.base], db, da, Eigen::OuterStride<>(s.stride)).noalias() -=
                Wb.lazyProduct(ys[a].transpose());
          }
          if (ea.var == eb.var && a != b)
            MapC(&S_[s.base], da, da, Eigen::OuterStride<>(s.stride)).noalias() -=
                Wb.lazyProduct(ys[a].transpose());
        }
      }
    }
    delta.resize(dim_);
    if (cdim_ > 0) {
      if (!factorAndSolve(rhs, delta, failed)) return false;
    }
    for (const auto& l : lms_) {
      VL r = -g_.segment(l.offset, l.dim);
      for (int e : l.entries) {
        const CamEntry& ce = cams_[e];
        const int d = cam_dim_[ce.var];
        r.noalias() -= Eigen::Map<const MW>(&W_[ce.w_off], d, l.dim)
                           .transpose()
                           .lazyProduct(delta.segment(cam_off_[ce.var], d));
      }
      delta.segment(l.offset, l.dim).noalias() =
          Eigen::Map<const ML>(&Vinv_[l.h_off], l.dim, l.dim).lazyProduct(r);
    }
    return true;
  }

  void retract(Values& values, const Eigen::VectorXd& delta, double sign) {
    step_buffer_ = sign * delta;
    const Eigen::VectorXd& d = step_buffer_;
    for (std::size_t v = 0; v < cam_keys_.size(); ++v)
      values.retractInPlace(cam_keys_[v], d.data() + cam_off_[v]);
    for (const auto& l : lms_) values.retractInPlace(l.key, d.data() + l.offset);
  }
  Key keyOfReducedColumn(int col) const {
    const int v =
        static_cast<int>(std::upper_bound(cam_off_.begin(), cam_off_.end(), col) - cam_off_.begin()) - 1;
    return cam_keys_[std::max(v, 0)];
  }

  /// Calls f(integral_constant<DC>, integral_constant<DL>) with fixed block sizes when every
  /// reduced variable has the same dimension and so has every eliminated one (BA: 9 and 3, VIO
  /// poses and inverse depths: 6 and 1), so that the small block products are unrolled; dynamic
  /// sizes otherwise.
  template <class R, class F>
  R dispatch(F&& f) {
    using D = std::integral_constant<int, Eigen::Dynamic>;
    if (uniform_dc_ == 9 && uniform_dl_ == 3)
      return f(std::integral_constant<int, 9>{}, std::integral_constant<int, 3>{});
    if (uniform_dc_ == 6 && uniform_dl_ == 3)
      return f(std::integral_constant<int, 6>{}, std::integral_constant<int, 3>{});
    if (uniform_dc_ == 6 && uniform_dl_ == 1)
      return f(std::integral_constant<int, 6>{}, std::integral_constant<int, 1>{});
    return f(D{}, D{});
  }
  template <class MW>
  std::vector<MW>& ysT() {
    if constexpr (std::is_same_v<MW, Eigen::Matrix<double, 9, 3>>)
      return ys93_;
    else if constexpr (std::is_same_v<MW, Eigen::Matrix<double, 6, 3>>)
      return ys63_;
    else if constexpr (std::is_same_v<MW, Eigen::Matrix<double, 6, 1>>)
      return ys61_;
    else
      return ys_;
  }

 private:
  bool factorAndSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd& delta, Key& failed) {
    if (dense_) {
      dense_S_.setZero(cdim_, cdim_);
      for (int j = 0; j < cdim_; ++j)
        for (int q = col_ptr_[j]; q < col_ptr_[j + 1]; ++q)
          if (row_idx_[q] <= j) dense_S_(row_idx_[q], j) = S_[q];
      Eigen::LLT<Mat, Eigen::Upper> llt(dense_S_);
      if (llt.info() != Eigen::Success) {
        failed = cam_keys_.front();
        return false;
      }
      delta.head(cdim_) = llt.solve(rhs);
      return true;
    }
    std::copy(S_.begin(), S_.end(), static_cast<double*>(A_->x));
    cholmod_factorize(A_, L_, &cc_);
    if (cc_.status == CHOLMOD_NOT_POSDEF || L_->minor < L_->n) {
      const int k = static_cast<int>(L_->minor);
      const int* perm = static_cast<const int*>(L_->Perm);
      failed = keyOfReducedColumn(perm ? perm[std::min(k, cdim_ - 1)] : k);
      return false;
    }
    if (cc_.status < CHOLMOD_OK)
      throw std::runtime_error("optimizeSchur: CHOLMOD factorization failed, status " +
                               std::to_string(cc_.status));
    cholmod_dense B;
    B.nrow = cdim_;
    B.ncol = 1;
    B.nzmax = cdim_;
    B.d = cdim_;
    B.x = const_cast<double*>(rhs.data());
    B.z = nullptr;
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, L_, &B, &cc_);
    if (!X) throw std::runtime_error("optimizeSchur: CHOLMOD solve failed");
    delta.head(cdim_) = Eigen::Map<Eigen::VectorXd>(static_cast<double*>(X->x), cdim_);
    cholmod_free_dense(&X, &cc_);
    return true;
  }

  std::vector<Key> cam_keys_;
  std::vector<int> cam_dim_, cam_off_;
  int cdim_ = 0, dim_ = 0;
  std::vector<Landmark> lms_;
  std::vector<FactorEntry> factors_;
  std::vector<CamEntry> cams_;
  std::vector<PairRef> factor_pairs_, lm_pairs_;
  std::vector<Slot> slots_;
  std::vector<int> col_ptr_, row_idx_, diag_idx_;
  std::vector<double> U_, S_, V_, Vinv_, W_;
  LinearizedFactor scratch_;
  std::vector<Mat> ys_;
  std::vector<Eigen::Matrix<double, 9, 3>> ys93_;
  std::vector<Eigen::Matrix<double, 6, 3>> ys63_;
  std::vector<Eigen::Matrix<double, 6, 1>> ys61_;
  int uniform_dc_ = 0, uniform_dl_ = 0, uniform_dr_ = 0;
  Eigen::VectorXd g_, hdiag_, rhs_, step_buffer_;
  bool dense_ = true, started_ = false;
  Mat dense_S_;
  cholmod_common cc_{};
  cholmod_sparse* A_ = nullptr;
  cholmod_factor* L_ = nullptr;
};

}  // namespace

OptimizerResult optimizeSchur(const FactorGraph& graph, const Values& initial, const OptimizerParams& p,
                              const std::function<bool(Key)>& eliminate) {
  const auto t0 = Clock::now();
  SchurSystem sys(graph, initial, p, eliminate);
  OptimizerResult res;
  res.values = initial;
  res.linear_solver = sys.description();
  double error = sys.linearize(res.values);
  res.initial_error = error;
  if (!std::isfinite(error))
    throw std::runtime_error("optimizeSchur: the initial error is not finite (NaN/Inf in a residual)");
  auto finish = [&](const char* why, bool conv) {
    res.termination = why;
    res.converged = conv;
    res.final_error = error;
    res.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return res;
  };
  double lambda = p.lambda_initial, nu = 2.0;
  Eigen::VectorXd delta, D;
  for (int it = 0; it < p.max_iterations; ++it) {
    if (sys.dim() == 0 || sys.gradient().lpNorm<Eigen::Infinity>() <= p.gradient_tol)
      return finish("gradient below tolerance", true);
    D = sys.hessianDiagonal().cwiseMax(p.min_diagonal).cwiseMin(p.max_diagonal);
    while (true) {
      Key failed = 0;
      if (!sys.solve(lambda * D, delta, failed)) {
        lambda *= nu;
        nu *= 2.0;
        if (lambda > p.lambda_max)
          throw UnderconstrainedError(
              "optimizeSchur: the system stays singular at " + keyName(failed) + " even with maximal damping",
              {failed});
        continue;
      }
      ++res.linear_solves;
      // (H + λD)δ = −g ⇒ ½δᵀHδ = ½(−gᵀδ − λδᵀDδ): the model decrease −gᵀδ − ½δᵀHδ without a
      // pass over the Jacobians (Madsen, Nielsen & Tingleff, "Methods for Non-Linear Least
      // Squares Problems", 2004, eq. 3.14).
      const double gd = sys.gradient().dot(delta);
      const double predicted = 0.5 * (-gd + lambda * delta.dot(D.cwiseProduct(delta)));
      sys.retract(res.values, delta, 1.0);
      const double new_error = graph.error(res.values);
      const double rho = (error - new_error) / std::max(predicted, 1e-300);
      if (p.verbose)
        std::fprintf(stderr, "iter %3d  error %.10g  |step| %.3e  lambda %.3e\n", it, new_error, delta.norm(),
                     lambda);
      if (std::isfinite(new_error) && predicted > 0.0 && rho > p.min_gain_ratio) {
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        nu = 2.0;
        ++res.iterations;
        const double old = error;
        error = sys.linearize(res.values);
        if (error <= p.absolute_error_tol) return finish("absolute error below tolerance", true);
        if (old - error <= p.relative_error_tol * old)
          return finish("relative error decrease below tolerance", true);
        if (delta.lpNorm<Eigen::Infinity>() <= p.step_tol) return finish("step below tolerance", true);
        break;
      }
      sys.retract(res.values, delta, -1.0);
      if (delta.lpNorm<Eigen::Infinity>() <= p.step_tol)
        return finish("step below tolerance (no further decrease possible)", true);
      lambda *= nu;
      nu *= 2.0;
      if (lambda > p.lambda_max) return finish("damping reached lambda_max without a decrease", true);
    }
  }
  return finish("maximum iterations reached", false);
}

}  // namespace strata
