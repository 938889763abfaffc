// Incremental smoothing (iSAM2: Kaess et al., "iSAM2: Incremental smoothing and mapping using the
// Bayes tree", IJRR 2012), with a trust-region step in each update.
//
// The smoother keeps the square-root information matrix of the linearised problem as a Bayes
// tree: each clique holds the Gaussian conditional p(F | S) of its frontal variables F given its
// separator S, as an upper-triangular R, a coupling block T and a right-hand side d,
//     R δ_F + T δ_S = d,
// and the marginal it passed to its parent when it was eliminated (the Schur complement on S).
// An update
//   1. relinearises only the variables whose applied delta from the linearisation point exceeds
//      a per-type threshold (fluid relinearisation), with the factors that touch them: in every
//      relinearize_skip-th update, and in any update once the delta is far past the threshold;
//   2. removes the cliques that hold a variable of a new, removed or relinearised factor, with
//      their ancestors up to the root, and re-eliminates just those variables: the factors that
//      lie entirely among them plus the cached marginals of the orphaned subtrees, in a
//      constrained minimum-degree ordering (SuiteSparse CAMD by default, or CCOLAMD) that puts the
//      variables of the new factors last and their neighbours just before them, so that the
//      next update touches little of the tree;
//   3. back-substitutes top-down and stops descending where the solution changed less than a
//      threshold (wildfire, partial back-substitution);
//   4. moves the estimate towards the new Gauss-Newton solution with Powell's dogleg (trust
//      region in the max norm), restricted to the variables whose delta changes: the step is accepted when
//      the actual error reduction of the factors it touches is a fair share of the reduction the linear model
//      predicts, otherwise the trust region shrinks (Rosen, Kaess, Leonard, "RISE: An
//      incremental trust-region method for robust online sparse least-squares estimation",
//      T-RO 2014, do the same on the whole gradient). The actual reduction is evaluated on the
//      factors of the variables that step by more than exact_error_step; for the rest, which
//      step by little, it is their model's. A part of the step that was cut is carried over to
//      later updates.
// So from a poor guess the estimate never jumps where the linearisation is not valid, and a
// numerically ill-conditioned but well-posed system is never reported as singular; a system
// that really is singular raises UnderconstrainedError naming the variable (and its part of the
// graph when that part has no prior), and leaves the smoother as it was.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <memory>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/values.hpp>

namespace strata {

namespace incremental {
struct State;
}

struct IncrementalSmootherParams {
  /// A variable is relinearised when some component of its applied delta (tangent, CONVENTIONS
  /// order) exceeds this in absolute value (GTSAM's relinearizeThreshold, same default). Lower:
  /// a linearisation closer to the estimate, for more relinearisations (each re-eliminates the
  /// variable's cliques up to the root).
  double relinearize_threshold = 0.1;
  /// Per-type thresholds by key symbol ('x' poses, 'v' velocities, 'b' biases, ...), overriding
  /// `relinearize_threshold` for the variables of that symbol.
  std::map<char, double> relinearize_threshold_by_symbol;
  /// Relinearise only in every this many updates (GTSAM's relinearizeSkip, whose default is 10);
  /// in between, the variables past their threshold wait (unless far past it: see
  /// relinearize_now_multiple), and their estimate is still θ ⊕ δ. Larger: fewer, larger sweeps,
  /// which share their paths to the root, for a linearisation that lags longer; 1 relinearises in
  /// every update, which on large graphs with loops re-eliminates much of the tree again and
  /// again. An update whose step the trust region refused relinearises in the next update
  /// whatever this says (within relinearize_max_mflop).
  int relinearize_skip = 20;
  /// In the updates that relinearize_skip passes over, a variable whose delta exceeds this
  /// multiple of its threshold is relinearised all the same: so far from its linearisation point
  /// the linear model no longer holds, and waiting lets Gauss-Newton overshoot, flip sign at each
  /// relinearisation and grow. Lower: fewer such oscillations, for relinearisations outside the
  /// sweeps. 0 waits for the sweep (GTSAM's behaviour).
  double relinearize_now_multiple = 10.0;
  /// Bounds the work of relinearising, so that no single update stalls: an update relinearises the
  /// waiting variables (in tree order, subtree by subtree) only while the dense Cholesky flops of
  /// the cliques to re-eliminate, taken on the cliques as they stand (nf³/3 + nf²·ns + nf·ns² for
  /// a clique of nf frontal and ns separator dimensions: factor, solve for the conditional, form
  /// the marginal), including those the new factors re-eliminate anyway, stay within this many
  /// millions. The rest of the sweep follows in the next updates, whatever relinearize_skip says,
  /// before any variable that passed its threshold since; at least one variable is relinearised
  /// per update. Lower: a smaller largest update, for sweeps spread over more updates (the
  /// linearisation lags, and an update that carries a part of a sweep still moves the estimate
  /// where the whole sweep would); it should stay well above what a sweep costs per update on
  /// average, or the sweeps fall behind. 0: no bound (GTSAM's behaviour), the better choice where
  /// a sweep relinearises most of the graph anyway (e.g. long 2D loops).
  double relinearize_max_mflop = 200.0;
  /// Fill-reducing order of the re-eliminated variables; either way the variables of the new
  /// factors are constrained last and their neighbours just before them.
  /// kConstrainedAmd (default): SuiteSparse CAMD, minimum degree on the pattern of the information
  /// matrix, which sees the cliques the orphaned subtrees' marginals form: usually less fill and
  /// fewer flops. kConstrainedColamd: SuiteSparse CCOLAMD on the factor/variable incidence
  /// (GTSAM's choice), which bounds the fill of AᵀA from A's rows.
  enum class Ordering { kConstrainedAmd, kConstrainedColamd };
  Ordering ordering = Ordering::kConstrainedAmd;
  /// Back-substitution skips a clique (and its subtree) whose separator's solution moved by less
  /// than this (max abs tangent component) since the clique was last solved, and a variable within
  /// this of its new solution keeps its estimate. Larger: less of the tree solved per update, for
  /// an estimate further from the Gauss-Newton solution; 0 solves and applies every change (exact).
  double wildfire_threshold = 1e-3;
  /// Dogleg trust region, in the max norm: the largest tangent component (rad, m) of the step of
  /// any variable in one update. It grows after steps the model predicts well, shrinks otherwise.
  /// false: plain Gauss-Newton steps, nothing evaluated (iSAM2's default), which can diverge from
  /// a poor guess.
  bool use_trust_region = true;
  double trust_region_initial = 1.0;
  double trust_region_max = 1e6;
  /// The dogleg's actual reduction evaluates the nonlinear error only of the factors on some
  /// variable whose step exceeds this (max abs tangent component); for the others it takes their
  /// linear model's change. The large steps, of a new variable from its guess or of a poor
  /// linearisation, which the trust region is there to catch, are still evaluated; where a loop
  /// closure moves the whole graph a little, most evaluations are skipped. Once a step of an
  /// update has been refused, its later tries evaluate every factor. For a factor whose
  /// variables step by ε at most, the model's change is off by a fraction of itself of the order
  /// of the distance from the linearisation point (up to relinearize_threshold + ε), so the gain
  /// ratio changes little. Larger: fewer evaluations, for a gain ratio that trusts the model on
  /// more of the step. 0 evaluates every factor the step touches (RISE's rule).
  double exact_error_step = 0.05;
  /// A step is accepted when actual / predicted reduction of the error exceeds this.
  double min_gain_ratio = 1e-3;
  /// Dogleg tries per update before the step is carried over in full to the next update.
  int max_trust_region_tries = 8;
  /// A pivot of the clique Cholesky below this fraction of its diagonal entry means the factors
  /// do not determine that direction: UnderconstrainedError.
  double rank_tolerance = 1e-12;
};

struct IncrementalUpdateResult {
  /// Indices of the new factors, for `factors_to_remove` in a later update.
  std::vector<std::size_t> new_factor_indices;
  int variables_relinearized = 0;
  int variables_reeliminated = 0;
  int cliques_reeliminated = 0;
  /// Floating-point work of the re-elimination, in millions (dense clique Cholesky: nf³/3 +
  /// nf²·ns + nf·ns² per clique of nf frontal and ns separator dimensions).
  double elimination_mflop = 0.0;
  /// The same count on the cliques this update replaced, as they stood (the measure
  /// relinearize_max_mflop bounds; the new variables are not in it).
  double work_estimate_mflop = 0.0;
  int factors_recomputed = 0;        ///< linearised in this update (new or relinearised)
  int variables_solved = 0;          ///< back-substituted (the rest kept their solution)
  int variables_moved = 0;           ///< whose estimate changed
  int trust_region_tries = 0;        ///< dogleg evaluations; 0 when nothing moved
  bool step_accepted = true;         ///< false: the step was carried over to the next update
  bool full_step = true;             ///< the whole Gauss-Newton step was taken (not cut by the region)
  double trust_region_radius = 0.0;  ///< after the update
  /// Error of the factors the step touched, before and after it (for those stepping by less than
  /// exact_error_step, as their linear model has it).
  double touched_error_before = 0.0, touched_error_after = 0.0;
  double time_s = 0.0;
  /// Where time_s went: relinearising and linearising factors, re-eliminating the top of the tree,
  /// back-substitution, and the (dogleg) step with its error evaluations.
  double time_linearize_s = 0.0, time_eliminate_s = 0.0, time_solve_s = 0.0, time_step_s = 0.0;
};

class IncrementalSmoother {
 public:
  explicit IncrementalSmoother(const IncrementalSmootherParams& params = {});
  ~IncrementalSmoother();
  IncrementalSmoother(IncrementalSmoother&&) noexcept;
  IncrementalSmoother& operator=(IncrementalSmoother&&) noexcept;

  /// Adds factors and variables (each new variable must be in `new_values` with its initial
  /// guess, and every factor's keys must be known after the update), removes the factors whose
  /// indices are listed, and updates the estimate. Throws ValuesError (a key missing or added
  /// twice), std::invalid_argument (an unknown or already removed factor index, a non-finite
  /// factor error or Jacobian) or UnderconstrainedError (a new variable without a factor, or a
  /// direction no factor determines); the smoother is unchanged then. (Should a factor's error()
  /// throw while the step is tried, the new factors stay in and the estimate stays θ ⊕ δ, with
  /// the step carried over.)
  IncrementalUpdateResult update(const FactorGraph& new_factors = {}, const Values& new_values = {},
                                 const std::vector<std::size_t>& factors_to_remove = {});

  /// θ_lin ⊕ δ for every variable. (Retracted on demand: the variables a step moved are brought
  /// up to date here, or one at a time by estimate<T>(k), which is the cheaper read per update.
  /// So these const reads write the smoother's cached values: do not call them concurrently from
  /// several threads; and a reference kept across update() holds old values for the variables
  /// the update moved until estimate() is called again.)
  const Values& estimate() const;
  template <class T>
  const T& estimate(Key k) const {
    return estimateWith(k).at<T>(k);
  }
  /// Whether the variable is in the smoother.
  bool contains(Key k) const;
  /// The applied delta δ of a variable from its linearisation point (tangent, CONVENTIONS
  /// order): estimate = θ_lin ⊕ δ. Throws ValuesError for an unknown key.
  Eigen::VectorXd delta(Key k) const;
  /// Linearisation points.
  const Values& linearizationPoint() const;
  /// Marginal covariance of a variable in its tangent space (at the linearisation point), from
  /// the Bayes tree: one solve along the path from its clique to the root. Throws ValuesError
  /// for an unknown key.
  Eigen::MatrixXd marginalCovariance(Key k) const;

  /// The factors currently in the problem (removed ones excluded) and their total error at the
  /// estimate.
  FactorGraph factors() const;
  double error() const;
  std::size_t numVariables() const;
  std::size_t numCliques() const;
  /// Largest clique (frontal + separator scalar dimension), for diagnostics.
  int maxCliqueDim() const;
  /// Scalar entries of the square-root factor as stored (Σ over cliques of R's upper triangle and
  /// T, dense within a clique): the Bayes tree's fill, what back-substitution reads.
  std::size_t factorNonzeros() const;

 private:
  /// The estimate, with k's value (if there) up to date.
  const Values& estimateWith(Key k) const;
  std::unique_ptr<incremental::State> s_;
};

}  // namespace strata
