// Batch nonlinear least squares on a factor graph: Gauss-Newton, Levenberg-Marquardt and Powell's
// Dogleg, all on the same BlockLinearSystem (sparse Cholesky, symbolic analysis once).
#pragma once

#include <set>
#include <string>

#include <strata/core/factor_graph.hpp>
#include <strata/core/linear_system.hpp>
#include <strata/core/values.hpp>

namespace strata {

enum class OptimizerMethod { kGaussNewton, kLevenbergMarquardt, kDogleg };

struct OptimizerParams {
  OptimizerMethod method = OptimizerMethod::kLevenbergMarquardt;
  int max_iterations = 100;
  /// Stop when an accepted step lowers the error by less than this fraction of it (GTSAM's
  /// relativeErrorTol default; Ceres' function_tolerance, whose default is 1e-6).
  double relative_error_tol = 1e-5;
  /// Stop when the error itself falls below this.
  double absolute_error_tol = 1e-10;
  /// Stop when an accepted tangent step has ‖δ‖∞ below this.
  double step_tol = 1e-9;
  /// Stop when ‖g‖∞ (gradient of the error) falls below this.
  double gradient_tol = 1e-10;

  // Levenberg-Marquardt: solve (H + λ·D) δ = −g, D = diag(H) clamped to [min_diagonal,
  // max_diagonal] (Marquardt's scaling, as in Ceres). λ follows Nielsen's rule: after an accepted
  // step λ ← λ·max(1/3, 1 − (2ρ − 1)³), after a rejected one λ ← λ·ν, ν ← 2ν.
  double lambda_initial = 1e-4;
  double lambda_max = 1e16;
  double min_diagonal = 1e-6;
  double max_diagonal = 1e32;
  /// A step is accepted when actual / predicted error reduction exceeds this.
  double min_gain_ratio = 1e-3;

  // Dogleg: trust-region radius in the tangent space.
  double trust_region_initial = 1.0;

  /// Variables held at their initial value (the gauge of a pose graph, known landmarks).
  std::set<Key> fixed;
  LinearSolverParams linear_solver;
  /// Before iterating, factorise the undamped H once and report the variables it leaves
  /// undetermined (UnderconstrainedError); LM's damping would otherwise hide them.
  bool check_underconstrained = true;
  /// Progress line per iteration on stderr.
  bool verbose = false;
};

struct OptimizerResult {
  Values values;
  double initial_error = 0.0;
  double final_error = 0.0;
  int iterations = 0;  ///< linearisations that produced an accepted step
  int linear_solves = 0;
  bool converged = false;
  std::string termination;  ///< which criterion stopped the run
  double time_s = 0.0;
  std::string linear_solver;
  /// Levenberg-Marquardt's damping λ when it stopped (0 for the other methods and for the Schur
  /// solver's LM, which does not report it): a warm start for
  /// a next run on a nearby problem (FixedLagSmootherParams::warm_start_damping).
  double final_lambda = 0.0;
};

/// Minimises Σ ½ρ(‖r_f‖²) from `initial`. Throws UnderconstrainedError naming the variables when
/// the problem is singular, ValuesError on missing variables.
OptimizerResult optimize(const FactorGraph& graph, const Values& initial, const OptimizerParams& params = {});

std::string toString(OptimizerMethod m);

}  // namespace strata
