// Internal state of IncrementalSmoother: variables, factors with their cached linearisation, and
// the Bayes tree. Shared by incremental_smoother.cpp (the update), incremental_elimination.cpp
// (ordering, symbolic and numeric elimination) and incremental_solve.cpp (back-substitution,
// dogleg step, marginal covariances).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include <strata/core/incremental_smoother.hpp>

namespace strata {

namespace incremental {

struct Variable {
  Key key = 0;
  int dim = 0;
  int offset = 0;   // into the flat delta vectors
  int clique = -1;  // the clique holding it as a frontal variable (−1: not eliminated yet)
  double relinearize_threshold = 0.1;
  std::vector<int> factors;               // active factors touching it
  detail::ValueBase* theta = nullptr;     // linearisation point, in State::theta
  detail::ValueBase* estimate = nullptr;  // θ ⊕ δ, in State::estimate
};

struct FactorSlot {
  FactorPtr factor;
  std::vector<int> vars;  // variable index per key
  LinearizedFactor lin;   // at the linearisation points θ of its variables: cost ½‖A δ + b‖²
  double error = 0.0;     // nonlinear cost at the current estimate (see error_stale)
  // `error` was last moved by the linear model's change (a dogleg step too small to evaluate):
  // it is evaluated afresh before a step it takes part in is evaluated exactly.
  bool error_stale = false;
  bool active = true;
};

/// A clique: the conditional R δ_F + T δ_S = d of its frontal variables F given its separator S
/// (R upper triangular), and the marginal (H_msg, y_msg) on S it sent to its parent:
/// the information form ½ δ_Sᵀ H_msg δ_S − y_msgᵀ δ_S.
/// All of it stays where elimination left it, in one column-major n×n matrix (n = |F| + |S|)
/// followed by an n-vector, with no copy out:
///     [ L        ·     ]   [ d     ]      L = Rᵀ (lower), L Lᵀ = H_FF;
///     [ Tᵀ   H_msg     ]   [ y_msg ]      H_msg in its lower triangle;
/// above the diagonal the storage is uninitialised, and is never read. (Allocated without
/// zeroing: elimination zeroes the lower triangle it assembles into, and the upper half of a wide
/// clique would otherwise be written for nothing.)
struct Clique {
  std::vector<int> frontals, separator;  // variable indices, in elimination order
  int frontal_dim = 0, separator_dim = 0;
  int parent = -1;
  std::vector<int> children;
  std::unique_ptr<double[]> storage;
  Eigen::VectorXd solved_separator;  // δ_S (Gauss-Newton) when the clique was last solved
  bool alive = false;

  int dim() const { return frontal_dim + separator_dim; }
  Eigen::Map<Eigen::MatrixXd> matrix() { return {storage.get(), dim(), dim()}; }
  Eigen::Map<const Eigen::MatrixXd> matrix() const { return {storage.get(), dim(), dim()}; }
  Eigen::Map<Eigen::VectorXd> vector() {
    return {storage.get() + static_cast<std::size_t>(dim()) * dim(), dim()};
  }
  Eigen::Map<const Eigen::VectorXd> vector() const {
    return {storage.get() + static_cast<std::size_t>(dim()) * dim(), dim()};
  }
  /// L = Rᵀ (use its lower triangle), Tᵀ (|S| × |F|), d, H_msg (lower triangle), y_msg.
  auto L() const { return matrix().topLeftCorner(frontal_dim, frontal_dim); }
  auto Tt() const { return matrix().bottomLeftCorner(separator_dim, frontal_dim); }
  auto d() const { return vector().head(frontal_dim); }
  auto msgH() const { return matrix().bottomRightCorner(separator_dim, separator_dim); }
  auto msgY() const { return vector().tail(separator_dim); }
};

/// What an update changed before its numeric elimination, so that a failure can be undone.
struct Journal {
  std::size_t num_vars = 0, num_factors = 0;
  std::vector<std::pair<int, std::unique_ptr<detail::ValueBase>>> theta;  // relinearised: old θ
  std::vector<std::pair<int, LinearizedFactor>> lin;                      // relinearised: old lin
  std::vector<std::pair<int, Eigen::VectorXd>> delta, delta_gn;           // relinearised
  std::vector<int> deactivated;                                           // removed factors
  std::vector<int> new_cliques;
  long updates = 0;
  bool force_relinearize = false;
  std::vector<int> relinearize_list, sweep_list;  // before the update
};

struct State {
  IncrementalSmootherParams params;
  std::vector<Variable> vars;
  std::unordered_map<Key, int> index;
  std::vector<FactorSlot> factors;
  std::vector<Clique> cliques;
  std::vector<int> free_cliques;
  std::vector<int> roots;
  Values theta, estimate;
  // Applied delta (estimate = θ ⊕ delta) and the Gauss-Newton solution of the Bayes tree.
  std::vector<double> delta, delta_gn;
  std::vector<char> lagging;  // delta ≠ delta_gn after a cut dogleg step
  std::vector<int> lagging_list;
  std::vector<char> relinearize;  // delta exceeded its threshold: relinearise in the next update
  std::vector<int> relinearize_list;
  // The rest of a relinearisation sweep that relinearize_max_mflop cut short: relinearised
  // in the next updates, before the variables that passed their threshold since the sweep began
  // (those wait in relinearize_list for the next sweep). relinearize[v] is set for both lists.
  std::vector<int> sweep_list;
  double radius = 1.0;             // trust region (max norm), from params.trust_region_initial
  long updates = 0;                // update() calls that got past validation
  bool force_relinearize = false;  // a step was refused: relinearise in the next update

  // Scratch, sized to the variables (stamps avoid clearing between uses).
  std::vector<int> stamp, local;
  int stamp_value = 0;
  std::vector<int> factor_stamp;
  int factor_stamp_value = 0;
  int nextFactorStamp() {
    if (factor_stamp.size() < factors.size()) factor_stamp.resize(factors.size(), 0);
    return ++factor_stamp_value;
  }
  int nextStamp() {
    if (stamp.size() < vars.size()) {
      stamp.resize(vars.size(), 0);
      local.resize(vars.size(), -1);
    }
    return ++stamp_value;
  }

  int allocateClique() {
    int c;
    if (!free_cliques.empty()) {
      c = free_cliques.back();
      free_cliques.pop_back();
      cliques[c] = Clique{};
    } else {
      c = static_cast<int>(cliques.size());
      cliques.emplace_back();
    }
    cliques[c].alive = true;
    return c;
  }
  void freeClique(int c) {
    cliques[c] = Clique{};
    free_cliques.push_back(c);
  }

  Eigen::Map<Eigen::VectorXd> deltaOf(int v) { return {delta.data() + vars[v].offset, vars[v].dim}; }
  Eigen::Map<Eigen::VectorXd> deltaGnOf(int v) { return {delta_gn.data() + vars[v].offset, vars[v].dim}; }
  /// estimate_v ← θ_v ⊕ d.
  void refreshEstimate(int v, const double* d) {
    vars[v].estimate->assign(*vars[v].theta);
    vars[v].estimate->retractInPlace(d);
  }

  // The estimate θ ⊕ δ is brought up to date lazily. A variable that the dogleg moved without
  // evaluating a factor on it is marked stale and is retracted when it is next read (estimate(),
  // a factor's error, a relinearisation): after a loop closure most of the graph may move by too
  // little for an evaluation, and little of it is read before the next update moves it again. Invariant: a
  // variable is marked, or its estimate is θ ⊕ δ. (A whole read scans the marks: a byte per variable, nothing
  // beside the retractions it does.)
  std::vector<char> estimate_stale;
  void markEstimateStale(int v) {
    if (estimate_stale.size() < vars.size()) estimate_stale.resize(vars.size(), 0);
    estimate_stale[v] = 1;
  }
  bool estimateStale(int v) const {
    return static_cast<std::size_t>(v) < estimate_stale.size() && estimate_stale[v];
  }
  void markEstimateFresh(int v) {
    if (estimateStale(v)) estimate_stale[v] = 0;
  }
  void freshenEstimate(int v) {
    if (!estimateStale(v)) return;
    refreshEstimate(v, delta.data() + vars[v].offset);
    estimate_stale[v] = 0;
  }
  void freshenAllEstimates() {
    for (std::size_t v = 0; v < estimate_stale.size(); ++v) freshenEstimate(static_cast<int>(v));
  }
};

/// Steps of an update, in the order IncrementalSmoother::update runs them.

/// Re-eliminates `affected` (variable indices) from the factors lying entirely among them and the
/// marginals of the `orphans`, in a constrained CAMD (or CCOLAMD: params.ordering) order with the
/// `observed` variables (those of the new factors) last and their neighbours just before them.
/// The new cliques are allocated in the state (their ids in journal.new_cliques) and hold the
/// orphans as children, but nothing else of the tree changes: commitElimination links them in.
/// Throws UnderconstrainedError (after which the caller rolls back).
struct EliminationResult {
  std::vector<int> new_cliques;
  std::vector<int> clique_of;  // per affected variable (same order as `affected`)
  std::vector<int> orphan_parent;
};
EliminationResult eliminate(State& s, const std::vector<int>& affected, const std::vector<int>& orphans,
                            const std::vector<char>& observed, Journal& journal);

/// Top-down back-substitution from the roots into delta_gn, solving every new clique and descending
/// into older ones only where the separator's solution moved by more than the wildfire threshold.
/// Returns the variables whose delta_gn changed; counts solved variables.
std::vector<int> backSubstitute(State& s, const std::vector<char>& is_new_clique, int& variables_solved);

/// Moves delta (and the estimate) towards delta_gn on `moving`, with the dogleg trust region.
void takeStep(State& s, const std::vector<int>& moving, IncrementalUpdateResult& result);

/// Throws std::logic_error naming the first broken invariant of the state between updates: the
/// tree (parents and children agree, the roots are the parentless live cliques, each separator
/// lies in the parent's variables), every variable a frontal of exactly one live clique, the
/// dimensions and offsets, the factor lists, the relinearisation and lagging marks against their
/// lists, and every estimate not marked stale equal to θ ⊕ δ. IncrementalSmoother::update runs it
/// after each update in builds without NDEBUG.
void checkInvariants(const State& s);

/// Σ_v from the Bayes tree (see IncrementalSmoother::marginalCovariance).
Eigen::MatrixXd marginalCovariance(const State& s, int v);

/// UnderconstrainedError for variable v, naming its unanchored component if it has one.
[[noreturn]] void throwUnderconstrained(const State& s, int v, int direction);

}  // namespace incremental
}  // namespace strata
