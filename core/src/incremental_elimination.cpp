// Partial re-elimination of the Bayes tree (iSAM2, Kaess et al. IJRR 2012, Alg. 4-5): ordering of
// the affected variables by constrained AMD (CAMD, the default; or CCOLAMD), symbolic elimination into
// cliques (fundamental supernodes of the elimination tree), then dense Cholesky per clique in information
// form.
#include <camd.h>
#include <ccolamd.h>
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "incremental_state.hpp"

namespace strata::incremental {

namespace {
namespace lapack {

// Fortran BLAS/LAPACK (OpenBLAS on Debian through the alternatives, as CHOLMOD uses). The
// trailing lengths are gfortran's hidden character-argument lengths.
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info, std::size_t);
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
            const int* n, const double* alpha, const double* a, const int* lda, double* b, const int* ldb,
            std::size_t, std::size_t, std::size_t, std::size_t);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc, std::size_t,
            std::size_t);
}

/// Lower Cholesky of the n×n matrix at a (leading dimension lda) in place; LAPACK's info.
int potrfLower(int n, double* a, int lda) {
  int info = 0;
  dpotrf_("L", &n, a, &lda, &info, 1);
  return info;
}
/// B ← B L⁻ᵀ, B m×n, L n×n lower triangular.
void trsmRightLowerTrans(int m, int n, const double* l, int ldl, double* b, int ldb) {
  const double one = 1.0;
  dtrsm_("R", "L", "T", "N", &m, &n, &one, l, &ldl, b, &ldb, 1, 1, 1, 1);
}
/// C ← C − A Aᵀ on C's lower triangle, A n×k.
void syrkLowerMinus(int n, int k, const double* a, int lda, double* c, int ldc) {
  const double minus_one = -1.0, one = 1.0;
  dsyrk_("L", "N", &n, &k, &minus_one, a, &lda, &one, c, &ldc, 1, 1);
}

}  // namespace lapack

/// Cholesky of the leading nf×nf block of the column-major matrix at h (leading dimension ld) in
/// place, lower triangle. Returns −1, or the first direction whose pivot L_ii² falls to
/// `tol`·H_ii or below (`diag`: H's diagonal before), or is not positive: the factors do not
/// determine it.
int choleskyInPlace(double* h, int nf, int ld, const Eigen::VectorXd& diag, double tol) {
  const int info = lapack::potrfLower(nf, h, ld);
  if (info < 0)
    throw std::logic_error("IncrementalSmoother: dpotrf rejected argument " + std::to_string(-info));
  const int factored = info == 0 ? nf : info - 1;  // columns before the failing pivot are final
  for (int i = 0; i < factored; ++i) {
    const double l = h[i + static_cast<std::size_t>(i) * ld];
    if (!(l * l > tol * diag(i)) || !std::isfinite(l)) return i;
  }
  return info == 0 ? -1 : info - 1;
}

/// A run of separator variables contiguous both in a clique's H and in a child's marginal.
struct Run {
  int h, m, len;  // offset in H, offset in the child's marginal, size
};

/// One row of the elimination problem: a factor lying among the affected variables, or the cached
/// marginal of an orphaned subtree (on its separator).
struct Row {
  int factor = -1;  // factor index, or −1 for an orphan
  int orphan = -1;  // clique index of the orphan
  std::vector<int> locals;
};

/// The ordering's constraint sets 0 < 1 < … for the groups present (0, 1 or 2; all of group 0
/// first, then 1, then 2), renumbered from 0 as CAMD and CCOLAMD want them.
std::vector<int> constraintSets(const std::vector<char>& group) {
  int present[3] = {0, 0, 0};
  for (char g : group) present[static_cast<int>(g)] = 1;
  int rank[3], next = 0;
  for (int g = 0; g < 3; ++g) rank[g] = present[g] ? next++ : 0;
  std::vector<int> sets(group.size());
  for (std::size_t j = 0; j < group.size(); ++j) sets[j] = rank[static_cast<int>(group[j])];
  return sets;
}

/// Elimination order (local indices) by CCOLAMD on the row/variable incidence (the column
/// ordering of A for AᵀA, as GTSAM's iSAM2), in the constraint groups `group`.
std::vector<int> constrainedColamd(int m, const std::vector<Row>& rows, const std::vector<char>& group) {
  std::vector<int> order(m);
  std::vector<int> count(m + 1, 0);
  int nnz = 0;
  for (const Row& r : rows) {
    for (int j : r.locals) ++count[j + 1];
    nnz += static_cast<int>(r.locals.size());
  }
  const int n_row = static_cast<int>(rows.size());
  const std::size_t alen = ccolamd_recommended(nnz, n_row, m);
  if (alen == 0) throw std::runtime_error("IncrementalSmoother: CCOLAMD refused the problem size");
  std::vector<int> A(alen), p(m + 1, 0), fill(m, 0);
  for (int j = 0; j < m; ++j) p[j + 1] = p[j] + count[j + 1];
  for (int r = 0; r < n_row; ++r)
    for (int j : rows[r].locals) A[p[j] + fill[j]++] = r;
  std::vector<int> cmember = constraintSets(group);
  int stats[CCOLAMD_STATS];
  if (!ccolamd(n_row, m, static_cast<int>(alen), A.data(), p.data(), nullptr, stats, cmember.data()))
    throw std::runtime_error("IncrementalSmoother: CCOLAMD failed (status " +
                             std::to_string(stats[CCOLAMD_STATUS]) + ")");
  std::copy(p.begin(), p.begin() + m, order.begin());
  return order;
}

/// Elimination order (local indices) by CAMD (constrained approximate minimum degree) on the
/// pattern of H: two variables are adjacent when a row (a factor, or an orphan's separator) holds
/// both. Minimum degree on H sees the cliques the orphans' marginals form exactly, where COLAMD
/// bounds the fill of AᵀA from A's rows.
std::vector<int> constrainedAmd(int m, const std::vector<Row>& rows, const std::vector<char>& group) {
  // The rows of each variable, then its neighbours through them, each once.
  std::vector<int> row_start(m + 1, 0);
  for (const Row& r : rows)
    for (int j : r.locals) ++row_start[j + 1];
  for (int j = 0; j < m; ++j) row_start[j + 1] += row_start[j];
  std::vector<int> row_of(row_start[m]), fill(row_start.begin(), row_start.end() - 1);
  for (int r = 0; r < static_cast<int>(rows.size()); ++r)
    for (int j : rows[r].locals) row_of[fill[j]++] = r;
  std::vector<int> Ap(m + 1, 0), Ai, mark(m, -1);
  for (int j = 0; j < m; ++j) {
    mark[j] = j;  // no diagonal entry (CAMD ignores it anyway)
    for (int k = row_start[j]; k < row_start[j + 1]; ++k)
      for (int u : rows[row_of[k]].locals)
        if (mark[u] != j) {
          mark[u] = j;
          Ai.push_back(u);
        }
    Ap[j + 1] = static_cast<int>(Ai.size());
  }
  if (Ai.empty()) Ai.push_back(0);  // a valid pointer for a graph without edges
  const std::vector<int> sets = constraintSets(group);
  std::vector<int> order(m);
  double control[CAMD_CONTROL], info[CAMD_INFO];
  camd_defaults(control);
  const int status = camd_order(m, Ap.data(), Ai.data(), order.data(), control, info, sets.data());
  if (status != CAMD_OK && status != CAMD_OK_BUT_JUMBLED)
    throw std::runtime_error("IncrementalSmoother: CAMD failed (status " + std::to_string(status) + ")");
  return order;
}

/// Elimination order (local indices) of the affected variables, in the constraint groups given
/// by `group`.
std::vector<int> constrainedOrder(int m, const std::vector<Row>& rows, const std::vector<char>& group,
                                  IncrementalSmootherParams::Ordering ordering) {
  if (m <= 2 || rows.empty()) {
    std::vector<int> order(m);
    for (int i = 0; i < m; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return group[a] < group[b]; });
    return order;
  }
  return ordering == IncrementalSmootherParams::Ordering::kConstrainedColamd
             ? constrainedColamd(m, rows, group)
             : constrainedAmd(m, rows, group);
}

/// Row index i of the frontal block of a clique → the variable and its direction.
std::pair<int, int> frontalAt(const State& s, const Clique& c, int i) {
  for (int v : c.frontals) {
    if (i < s.vars[v].dim) return {v, i};
    i -= s.vars[v].dim;
  }
  return {c.frontals.back(), 0};
}

/// Ordering constraints (iSAM2 §5): the variables of the new factors last (group 2), and their
/// neighbours through a factor just before them (group 1). The next update's factors most likely
/// touch those too (the next odometry edge, a loop closure to the pose after the last one
/// closed), and then only a short path from the root is re-eliminated; without group 1 such a
/// neighbour sinks deep into the tree. The affected variables carry stamp `st` and their local
/// index.
std::vector<char> orderingGroups(const State& s, const std::vector<int>& affected,
                                 const std::vector<char>& observed, int st) {
  const int m = static_cast<int>(affected.size());
  std::vector<char> group(m, 0);
  for (int i = 0; i < m; ++i)
    if (observed[i]) group[i] = 2;
  for (int i = 0; i < m; ++i) {
    if (!observed[i]) continue;
    for (int fi : s.vars[affected[i]].factors) {
      if (!s.factors[fi].active) continue;
      for (int u : s.factors[fi].vars)
        if (s.stamp[u] == st && group[s.local[u]] == 0) group[s.local[u]] = 1;
    }
  }
  return group;
}

/// The rows of the elimination problem: the active factors all of whose variables are affected
/// (a factor with a variable outside is summarised by the marginal of the orphan that eliminated
/// it), then the orphans' marginals.
std::vector<Row> collectRows(State& s, const std::vector<int>& affected, const std::vector<int>& orphans,
                             int st) {
  std::vector<Row> rows;
  const int fst = s.nextFactorStamp();
  for (int v : affected)
    for (int fi : s.vars[v].factors) {
      if (s.factor_stamp[fi] == fst) continue;
      s.factor_stamp[fi] = fst;
      const FactorSlot& f = s.factors[fi];
      if (!f.active) continue;
      bool inside = true;
      for (int u : f.vars) inside = inside && s.stamp[u] == st;
      if (!inside) continue;
      Row r;
      r.factor = fi;
      for (int u : f.vars) r.locals.push_back(s.local[u]);
      rows.push_back(std::move(r));
    }
  for (int o : orphans) {
    Row r;
    r.orphan = o;
    for (int u : s.cliques[o].separator) {
      if (s.stamp[u] != st)
        throw std::logic_error("IncrementalSmoother: orphan separator outside the affected set (" +
                               keyName(s.vars[u].key) + ")");
      r.locals.push_back(s.local[u]);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

/// The symbolic factorisation of the affected variables in elimination order (positions 0 … m−1).
struct Symbolic {
  std::vector<std::vector<int>> rows_at;  // per position: the rows whose first variable it is
  // Per position k: the positions after k that its conditional depends on (the row structure of R).
  std::vector<std::vector<int>> structure;
  std::vector<std::vector<int>> clique_frontals;  // per clique: its positions
  std::vector<int> clique_parent;                 // per clique: its parent clique, or −1
  std::vector<int> clique_at;                     // per position: its clique
};

/// Symbolic elimination: struct(k) = ∪ rows(k) ∪ ∪_children struct(c) \ {k}, over the elimination
/// tree, and the cliques as fundamental supernodes: k joins the clique of its child c when
/// struct(c) = {k} ∪ struct(k), i.e. nothing new enters (GTSAM's merge rule for the Bayes tree).
Symbolic symbolicElimination(const std::vector<Row>& rows, const std::vector<int>& pos) {
  const int m = static_cast<int>(pos.size());
  Symbolic sym;
  sym.rows_at.resize(m);
  sym.structure.resize(m);
  sym.clique_at.assign(m, -1);
  std::vector<std::vector<int>> children_at(m);
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    int first = m;
    for (int j : rows[r].locals) first = std::min(first, pos[j]);
    if (first < m) sym.rows_at[first].push_back(r);
  }
  for (int k = 0; k < m; ++k) {
    std::vector<int>& sk = sym.structure[k];
    for (int r : sym.rows_at[k])
      for (int j : rows[r].locals)
        if (pos[j] > k) sk.push_back(pos[j]);
    for (int c : children_at[k])
      for (int q : sym.structure[c])
        if (q > k) sk.push_back(q);
    std::sort(sk.begin(), sk.end());
    sk.erase(std::unique(sk.begin(), sk.end()), sk.end());
    if (!sk.empty()) children_at[sk.front()].push_back(k);

    int merge = -1;
    for (int c : children_at[k])
      if (sym.structure[c].size() == sk.size() + 1) {
        merge = c;
        break;
      }
    if (merge >= 0) {
      sym.clique_at[k] = sym.clique_at[merge];
      sym.clique_frontals[sym.clique_at[k]].push_back(k);
    } else {
      sym.clique_at[k] = static_cast<int>(sym.clique_frontals.size());
      sym.clique_frontals.push_back({k});
      sym.clique_parent.push_back(-1);
    }
    for (int c : children_at[k])
      if (c != merge) sym.clique_parent[sym.clique_at[c]] = sym.clique_at[k];
  }
  return sym;
}

/// Allocates the new cliques (journaled first, so that a later throw frees them) with their
/// frontals, separators, new parents and children, the orphans among the children.
EliminationResult allocateCliques(State& s, const std::vector<int>& affected, const std::vector<int>& order,
                                  const std::vector<int>& pos, const Symbolic& sym,
                                  const std::vector<int>& orphans, Journal& journal) {
  const int m = static_cast<int>(affected.size());
  const int nc = static_cast<int>(sym.clique_frontals.size());
  EliminationResult out;
  out.new_cliques.resize(nc);
  for (int q = 0; q < nc; ++q) {
    out.new_cliques[q] = s.allocateClique();
    journal.new_cliques.push_back(out.new_cliques[q]);
  }
  out.clique_of.resize(m);
  for (int i = 0; i < m; ++i) out.clique_of[i] = out.new_cliques[sym.clique_at[pos[i]]];
  for (int q = 0; q < nc; ++q) {
    Clique& c = s.cliques[out.new_cliques[q]];
    for (int k : sym.clique_frontals[q]) {
      c.frontals.push_back(affected[order[k]]);
      c.frontal_dim += s.vars[affected[order[k]]].dim;
    }
    for (int k : sym.structure[sym.clique_frontals[q].back()]) {
      c.separator.push_back(affected[order[k]]);
      c.separator_dim += s.vars[affected[order[k]]].dim;
    }
    c.parent = sym.clique_parent[q] >= 0 ? out.new_cliques[sym.clique_parent[q]] : -1;
    if (c.parent >= 0) s.cliques[c.parent].children.push_back(out.new_cliques[q]);
  }
  // An orphan hangs below the clique of its separator's first eliminated variable.
  out.orphan_parent.resize(orphans.size());
  for (std::size_t i = 0; i < orphans.size(); ++i) {
    int first = m;
    for (int u : s.cliques[orphans[i]].separator) first = std::min(first, pos[s.local[u]]);
    const int q = sym.clique_at[first];
    out.orphan_parent[i] = out.new_cliques[q];
    s.cliques[out.new_cliques[q]].children.push_back(orphans[i]);
  }
  return out;
}

/// H += AᵀA, y −= Aᵀb for one factor (cost ½‖Aδ + b‖², normal equations H δ = y), into H's lower
/// triangle at the clique offsets `scalar` of its variables (by local index).
void addFactor(const State& s, const FactorSlot& f, const std::vector<int>& scalar,
               Eigen::Map<Eigen::MatrixXd>& H, Eigen::Map<Eigen::VectorXd>& y) {
  using Block6 = Eigen::Map<const Eigen::Matrix<double, 6, 6>>;
  const Eigen::MatrixXd& A = f.lin.A;
  int ca = 0;
  for (std::size_t a = 0; a < f.vars.size(); ++a) {
    const int da = s.vars[f.vars[a]].dim, oa = scalar[s.local[f.vars[a]]];
    int cb = 0;
    for (std::size_t b = 0; b < f.vars.size(); ++b) {
      const int db = s.vars[f.vars[b]].dim, ob = scalar[s.local[f.vars[b]]];
      const bool pose_block = da == 6 && db == 6 && A.rows() == 6;  // poses, 6-dim residuals
      if (ob > oa) {
      } else if (ob == oa) {  // a diagonal block: its lower triangle only (the storage above
                              // the diagonal is never initialised, so it is never read)
        if (pose_block) {     // a fixed-size product (rankUpdate's blocked kernel is slow at 6×6)
          const Block6 a6(A.data() + static_cast<std::size_t>(ca) * 6);
          const Eigen::Matrix<double, 6, 6> aa = a6.transpose().lazyProduct(a6);
          H.block<6, 6>(oa, oa).triangularView<Eigen::Lower>() += aa;
        } else {
          H.block(oa, oa, da, da)
              .selfadjointView<Eigen::Lower>()
              .rankUpdate(A.middleCols(ca, da).transpose());
        }
      } else if (pose_block) {
        H.block<6, 6>(oa, ob).noalias() += Block6(A.data() + static_cast<std::size_t>(ca) * 6).transpose() *
                                           Block6(A.data() + static_cast<std::size_t>(cb) * 6);
      } else {
        H.block(oa, ob, da, db).noalias() += A.middleCols(ca, da).transpose() * A.middleCols(cb, db);
      }
      cb += db;
    }
    if (da == 6 && A.rows() == 6)
      y.segment<6>(oa).noalias() -= Block6(A.data() + static_cast<std::size_t>(ca) * 6).transpose() *
                                    Eigen::Map<const Eigen::Matrix<double, 6, 1>>(f.lin.b.data());
    else
      y.segment(oa, da).noalias() -= A.middleCols(ca, da).transpose().lazyProduct(f.lin.b);
    ca += da;
  }
}

/// H += H_msg, y += y_msg of a child (new, already eliminated, or an orphan) on its separator.
/// Both hold only their lower triangles, and an orphan's separator may come in another order, so
/// the separator is cut into runs contiguous in both layouts (usually a few long ones) and each
/// pair of runs is added as one block, from the child's lower triangle.
void addChildMarginal(const State& s, const Clique& child, const std::vector<int>& scalar,
                      Eigen::Map<Eigen::MatrixXd>& H, Eigen::Map<Eigen::VectorXd>& y,
                      std::vector<Run>& runs) {
  runs.clear();
  int m = 0;
  for (int v : child.separator) {
    const int h = scalar[s.local[v]], d = s.vars[v].dim;
    if (!runs.empty() && runs.back().h + runs.back().len == h && runs.back().m + runs.back().len == m)
      runs.back().len += d;
    else
      runs.push_back({h, m, d});
    m += d;
  }
  for (const Run& a : runs) {
    y.segment(a.h, a.len) += child.msgY().segment(a.m, a.len);
    for (const Run& b : runs) {
      if (&a == &b) {  // the diagonal block: lower triangles correspond
        H.block(a.h, a.h, a.len, a.len).triangularView<Eigen::Lower>() +=
            child.msgH().block(a.m, a.m, a.len, a.len);
      } else if (b.h < a.h) {  // a block of H's lower triangle
        if (b.m < a.m)
          H.block(a.h, b.h, a.len, b.len) += child.msgH().block(a.m, b.m, a.len, b.len);
        else
          H.block(a.h, b.h, a.len, b.len) += child.msgH().block(b.m, a.m, b.len, a.len).transpose();
      }
    }
  }
}

/// Eliminates the frontal variables of a clique whose H and y are assembled in its storage:
/// H_FF = L Lᵀ; conditional R = Lᵀ, T = L⁻¹ H_FS, d = L⁻¹ y_F; marginal on S: H_SS − Tᵀ T,
/// y_S − Tᵀ d (the Schur complement of H_FF). In place in H's lower triangle, by LAPACK/BLAS
/// (dpotrf, dtrsm, dsyrk): the cliques near the root are a few hundred scalars wide, where an
/// optimised BLAS is several times faster than portable code. Throws UnderconstrainedError for a
/// direction the factors do not determine.
void factorClique(const State& s, Clique& c) {
  const int nf = c.frontal_dim, ns = c.separator_dim, n = nf + ns;
  Eigen::Map<Eigen::MatrixXd> H = c.matrix();
  Eigen::Map<Eigen::VectorXd> y = c.vector();
  const Eigen::VectorXd diag = H.diagonal().head(nf);
  const int bad = choleskyInPlace(H.data(), nf, n, diag, s.params.rank_tolerance);
  if (bad >= 0) {
    const auto [v, dir] = frontalAt(s, c, bad);
    throwUnderconstrained(s, v, dir);
  }
  if (ns > 0) {
    // H_SF ← H_SF L⁻ᵀ = Tᵀ, then H_SS ← H_SS − Tᵀ T (lower triangle).
    lapack::trsmRightLowerTrans(ns, nf, H.data(), n, H.data() + nf, n);
    lapack::syrkLowerMinus(ns, nf, H.data() + nf, n, H.data() + nf + static_cast<std::size_t>(nf) * n, n);
  }
  // d = L⁻¹ y_F, y_msg = y_S − Tᵀ d, in place.
  auto d = y.head(nf);
  H.topLeftCorner(nf, nf).triangularView<Eigen::Lower>().solveInPlace(d);
  if (ns > 0) y.tail(ns).noalias() -= H.bottomLeftCorner(ns, nf) * d;
}

}  // namespace

EliminationResult eliminate(State& s, const std::vector<int>& affected, const std::vector<int>& orphans,
                            const std::vector<char>& observed, Journal& journal) {
  const int m = static_cast<int>(affected.size());
  const int st = s.nextStamp();
  for (int i = 0; i < m; ++i) {
    s.stamp[affected[i]] = st;
    s.local[affected[i]] = i;
  }
  // 1. Ordering of the affected variables, constrained.
  const std::vector<Row> rows = collectRows(s, affected, orphans, st);
  const std::vector<int> order =
      constrainedOrder(m, rows, orderingGroups(s, affected, observed, st), s.params.ordering);
  std::vector<int> pos(m);
  for (int k = 0; k < m; ++k) pos[order[k]] = k;
  // 2. Symbolic elimination into cliques, allocated in the state.
  const Symbolic sym = symbolicElimination(rows, pos);
  EliminationResult out = allocateCliques(s, affected, order, pos, sym, orphans, journal);
  // 3. Numeric elimination, children before parents (a parent's last frontal comes after its
  // child's): each clique's H and y are assembled from its factors and its children's marginals,
  // and factored, in the clique's own storage (see Clique).
  const int nc = static_cast<int>(sym.clique_frontals.size());
  std::vector<int> by_last(nc);
  for (int q = 0; q < nc; ++q) by_last[q] = q;
  std::sort(by_last.begin(), by_last.end(),
            [&](int a, int b) { return sym.clique_frontals[a].back() < sym.clique_frontals[b].back(); });
  std::vector<int> scalar(m, -1);  // offset of an affected variable inside the current clique
  std::vector<Run> runs;
  for (int q : by_last) {
    Clique& c = s.cliques[out.new_cliques[q]];
    const int n = c.dim();
    int off = 0;
    for (int v : c.frontals) scalar[s.local[v]] = off, off += s.vars[v].dim;
    for (int v : c.separator) scalar[s.local[v]] = off, off += s.vars[v].dim;
    c.storage.reset(new double[static_cast<std::size_t>(n) * n + n]);
    Eigen::Map<Eigen::MatrixXd> H = c.matrix();
    Eigen::Map<Eigen::VectorXd> y = c.vector();
    H.triangularView<Eigen::Lower>().setZero();
    y.setZero();
    for (int k : sym.clique_frontals[q])
      for (int r : sym.rows_at[k])
        if (rows[r].factor >= 0) addFactor(s, s.factors[rows[r].factor], scalar, H, y);
    for (int ch : c.children) addChildMarginal(s, s.cliques[ch], scalar, H, y, runs);
    factorClique(s, c);
  }
  return out;
}

}  // namespace strata::incremental
