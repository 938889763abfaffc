#include <chrono>
#include <cmath>
#include <cstdio>
#include <strata/core/errors.hpp>
#include <strata/core/optimizer.hpp>

namespace strata {

std::string toString(OptimizerMethod m) {
  switch (m) {
    case OptimizerMethod::kGaussNewton:
      return "gauss_newton";
    case OptimizerMethod::kLevenbergMarquardt:
      return "levenberg_marquardt";
    case OptimizerMethod::kDogleg:
      return "dogleg";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;

/// Predicted error reduction of step δ in the quadratic model: −(gᵀδ + ½‖Jδ‖²).
double predictedReduction(const BlockLinearSystem& sys, const Eigen::VectorXd& delta) {
  return -(sys.gradient().dot(delta) + 0.5 * sys.jacobianNormSquared(delta));
}

struct Run {
  const FactorGraph& graph;
  const OptimizerParams& p;
  BlockLinearSystem sys;
  OptimizerResult res;
  double error = 0.0;
  Values next;  // trial point, reused across steps (assignment copies in place)

  /// next ← values ⊕ δ; returns the error there.
  double tryStep(const Eigen::VectorXd& delta) {
    next = res.values;
    sys.retract(next, delta);
    return graph.error(next);
  }
  /// Gain-ratio test of a trial step: accepted when the error fell by enough of the predicted drop.
  bool acceptable(double new_error, double predicted, double rho) const {
    return std::isfinite(new_error) && predicted > 0.0 && rho > p.min_gain_ratio;
  }
  /// Moves to the trial point and relinearises; returns true when a stopping rule is met.
  bool acceptStep(const Eigen::VectorXd& delta) {
    std::swap(res.values, next);
    ++res.iterations;
    const double old = error;
    error = sys.linearize(res.values);
    return converged(old, error, delta);
  }

  Run(const FactorGraph& g, const Values& init, const OptimizerParams& params)
      : graph(g), p(params), sys(g, init, params.fixed, params.linear_solver) {
    res.values = init;
    res.linear_solver = sys.solverDescription();
  }

  void log(int it, double err, double step, double extra, const char* extra_name) const {
    if (p.verbose)
      std::fprintf(stderr, "iter %3d  error %.10g  |step| %.3e  %s %.3e\n", it, err, step, extra_name, extra);
  }

  /// Shared stopping rules after an accepted step; returns true to stop.
  bool converged(double old_error, double new_error, const Eigen::VectorXd& delta) {
    if (new_error <= p.absolute_error_tol) return stop("absolute error below tolerance", true);
    if (old_error - new_error <= p.relative_error_tol * old_error)
      return stop("relative error decrease below tolerance", true);
    if (delta.lpNorm<Eigen::Infinity>() <= p.step_tol) return stop("step below tolerance", true);
    return false;
  }
  bool stop(const char* why, bool conv) {
    res.termination = why;
    res.converged = conv;
    return true;
  }
  bool gradientSmall() {
    if (sys.dim() == 0 || sys.gradient().lpNorm<Eigen::Infinity>() <= p.gradient_tol)
      return stop("gradient below tolerance", true);
    return false;
  }

  void gaussNewton() {
    for (int it = 0; it < p.max_iterations; ++it) {
      if (gradientSmall()) return;
      if (!sys.factorize()) sys.throwUnderconstrained("Gauss-Newton");
      const Eigen::VectorXd delta = sys.solve(-sys.gradient());
      ++res.linear_solves;
      const double new_error = tryStep(delta);
      log(it, new_error, delta.norm(), 0.0, "");
      if (!std::isfinite(new_error)) {
        stop("error became non-finite", false);
        return;
      }
      if (new_error > error) {
        stop("error increased: Gauss-Newton diverges from here (try Levenberg-Marquardt)", false);
        return;
      }
      if (acceptStep(delta)) return;
    }
    stop("maximum iterations reached", false);
  }

  void levenbergMarquardt() {
    double& lambda = res.final_lambda;
    double nu = 2.0;
    lambda = p.lambda_initial;
    Eigen::VectorXd D(sys.dim());
    for (int it = 0; it < p.max_iterations; ++it) {
      if (gradientSmall()) return;
      D = sys.hessianDiagonal().cwiseMax(p.min_diagonal).cwiseMin(p.max_diagonal);
      while (true) {
        if (!sys.factorize(lambda * D)) {
          // Not positive definite even with damping: raise λ (it always succeeds eventually).
          lambda *= nu;
          nu *= 2.0;
          if (lambda > p.lambda_max) sys.throwUnderconstrained("Levenberg-Marquardt");
          continue;
        }
        const Eigen::VectorXd delta = sys.solve(-sys.gradient());
        ++res.linear_solves;
        const double predicted = predictedReduction(sys, delta);
        const double new_error = tryStep(delta);
        const double rho = (error - new_error) / std::max(predicted, 1e-300);
        log(it, new_error, delta.norm(), lambda, "lambda");
        if (acceptable(new_error, predicted, rho)) {
          lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
          nu = 2.0;
          if (acceptStep(delta)) return;
          break;
        }
        if (delta.lpNorm<Eigen::Infinity>() <= p.step_tol) {
          stop("step below tolerance (no further decrease possible)", true);
          return;
        }
        lambda *= nu;
        nu *= 2.0;
        if (lambda > p.lambda_max) {
          stop("damping reached lambda_max without a decrease", true);
          return;
        }
      }
    }
    stop("maximum iterations reached", false);
  }

  void dogleg() {
    double radius = p.trust_region_initial;
    for (int it = 0; it < p.max_iterations; ++it) {
      if (gradientSmall()) return;
      if (!sys.factorize()) sys.throwUnderconstrained("Dogleg");
      const Eigen::VectorXd& g = sys.gradient();
      const Eigen::VectorXd gn = sys.solve(-g);
      ++res.linear_solves;
      // Cauchy point: minimiser of the model along −g, α = gᵀg / ‖Jg‖².
      const double alpha = g.squaredNorm() / std::max(sys.jacobianNormSquared(g), 1e-300);
      const Eigen::VectorXd sd = -alpha * g;
      while (true) {
        Eigen::VectorXd delta;
        if (gn.norm() <= radius) {
          delta = gn;
        } else if (sd.norm() >= radius) {
          delta = (radius / sd.norm()) * sd;
        } else {
          // sd + τ(gn − sd) with ‖·‖ = radius: positive root of a quadratic in τ.
          const Eigen::VectorXd d = gn - sd;
          const double a = d.squaredNorm(), b = 2.0 * sd.dot(d), c = sd.squaredNorm() - radius * radius;
          const double tau = (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
          delta = sd + tau * d;
        }
        const double predicted = predictedReduction(sys, delta);
        const double new_error = tryStep(delta);
        const double rho = (error - new_error) / std::max(predicted, 1e-300);
        log(it, new_error, delta.norm(), radius, "radius");
        if (rho > 0.75)
          radius = std::max(radius, 3.0 * delta.norm());
        else if (rho < 0.25)
          radius = 0.5 * delta.norm();
        if (acceptable(new_error, predicted, rho)) {
          if (acceptStep(delta)) return;
          break;
        }
        if (radius <= p.step_tol) {
          stop("trust region collapsed below step tolerance", true);
          return;
        }
      }
    }
    stop("maximum iterations reached", false);
  }
};

}  // namespace

OptimizerResult optimize(const FactorGraph& graph, const Values& initial, const OptimizerParams& params) {
  const auto t0 = Clock::now();
  Run run(graph, initial, params);
  run.error = run.sys.linearize(run.res.values);
  run.res.initial_error = run.error;
  if (!std::isfinite(run.error)) {
    for (const auto& f : graph)
      if (!std::isfinite(f->error(initial)))
        throw std::invalid_argument(
            "optimize: factor " + f->describe() +
            " has a non-finite error at the initial values (NaN/Inf in its variables or measurement)");
    throw std::invalid_argument("optimize: the initial error is not finite");
  }
  if (params.check_underconstrained && run.sys.dim() > 0 && !run.sys.factorize())
    run.sys.throwUnderconstrained("at the initial estimate");
  switch (params.method) {
    case OptimizerMethod::kGaussNewton:
      run.gaussNewton();
      break;
    case OptimizerMethod::kLevenbergMarquardt:
      run.levenbergMarquardt();
      break;
    case OptimizerMethod::kDogleg:
      run.dogleg();
      break;
  }
  run.res.final_error = run.error;
  run.res.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return std::move(run.res);
}

}  // namespace strata
