// Solving with the Bayes tree: partial (wildfire) back-substitution, the dogleg step that moves
// the estimate towards the Gauss-Newton solution, marginal covariances, and the error for a
// singular system.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include <strata/core/errors.hpp>

#include "incremental_state.hpp"

namespace strata::incremental {

std::vector<int> backSubstitute(State& s, const std::vector<char>& is_new_clique, int& variables_solved) {
  const double thr = s.params.wildfire_threshold;
  std::vector<int> moved;
  std::vector<int> stack(s.roots.begin(), s.roots.end());
  std::vector<double> buffer;  // δ_S and then δ_F of one clique, without an allocation per clique
  while (!stack.empty()) {
    const int ci = stack.back();
    stack.pop_back();
    Clique& c = s.cliques[ci];
    const int ns = c.separator_dim, nf = c.frontal_dim;
    if (buffer.size() < static_cast<std::size_t>(ns + nf))
      buffer.resize(2 * static_cast<std::size_t>(ns + nf));
    double* xs = buffer.data();
    double* x = buffer.data() + ns;
    // Solve a clique when it is new or when its separator's solution moved by more than the
    // threshold since the clique was last solved (not since the last update: small changes would
    // otherwise add up unseen over many updates). The check runs along the gather, and stops
    // at the first component past the threshold (or not finite).
    bool solve = is_new_clique[ci] != 0 || c.solved_separator.size() != ns;
    const double* last = c.solved_separator.data();
    int off = 0;
    for (int v : c.separator) {
      const Variable& var = s.vars[v];
      const double* g = s.delta_gn.data() + var.offset;
      for (int k = 0; k < var.dim; ++k) {
        xs[off + k] = g[k];
        solve = solve || !(std::abs(g[k] - last[off + k]) <= thr);
      }
      off += var.dim;
    }
    if (!solve) continue;
    c.solved_separator = Eigen::Map<const Eigen::VectorXd>(xs, ns);
    // R x = d − T xs with R = Lᵀ; Tᵀ is stored, so T xs is a dot product per frontal row.
    const int n = c.dim();
    const double* m = c.storage.get();
    Eigen::Map<Eigen::VectorXd> xf(x, nf);
    xf = c.d();
    if (nf == 6) {  // one pose: fixed-size products and solve
      using Frontal6 = Eigen::Map<const Eigen::Matrix<double, 6, 6>, 0, Eigen::OuterStride<>>;
      using Tt6 = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 6>, 0, Eigen::OuterStride<>>;
      Eigen::Map<Eigen::Matrix<double, 6, 1>> x6(x);
      if (ns > 0)
        x6.noalias() -= Tt6(m + 6, ns, 6, Eigen::OuterStride<>(n))
                            .transpose()
                            .lazyProduct(Eigen::Map<const Eigen::VectorXd>(xs, ns));
      Frontal6(m, 6, 6, Eigen::OuterStride<>(n)).transpose().triangularView<Eigen::Upper>().solveInPlace(x6);
    } else {
      if (ns > 0) xf.noalias() -= c.Tt().transpose() * Eigen::Map<const Eigen::VectorXd>(xs, ns);
      c.L().transpose().triangularView<Eigen::Upper>().solveInPlace(xf);
    }
    off = 0;
    for (int v : c.frontals) {
      const Variable& var = s.vars[v];
      double* old = s.delta_gn.data() + var.offset;
      bool changed = false;
      for (int k = 0; k < var.dim; ++k) {
        changed = changed || x[off + k] != old[k];
        old[k] = x[off + k];
      }
      if (changed) moved.push_back(v);
      off += var.dim;
    }
    variables_solved += static_cast<int>(c.frontals.size());
    for (int ch : c.children) {
      // Start loading what the child's check and solve read first (its separator's last
      // solution, the first line of each column of Tᵀ, d): this loop is bound by the latency of
      // reaching each clique's data.
      const Clique& child = s.cliques[ch];
      __builtin_prefetch(child.solved_separator.data());
      const double* m = child.storage.get();
      const int n = child.dim();
      for (int k = 0; k < std::min(child.frontal_dim, 6); ++k)
        __builtin_prefetch(m + child.frontal_dim + static_cast<std::size_t>(k) * n);
      __builtin_prefetch(m + static_cast<std::size_t>(n) * n);
      stack.push_back(ch);
    }
  }
  return moved;
}

namespace {

/// Drops the variables that caught up with their Gauss-Newton solution from the lagging list.
void dropCaughtUp(State& s) {
  std::vector<int>& lag = s.lagging_list;
  lag.erase(std::remove_if(lag.begin(), lag.end(), [&](int v) { return !s.lagging[v]; }), lag.end());
}

/// Flags v for relinearisation once its delta passed its threshold.
void flagIfPastThreshold(State& s, int v) {
  if (!s.relinearize[v] && s.deltaOf(v).cwiseAbs().maxCoeff() > s.vars[v].relinearize_threshold) {
    s.relinearize[v] = 1;
    s.relinearize_list.push_back(v);
  }
}

/// The variables that move in this step: the candidates further than the wildfire threshold from
/// their Gauss-Newton solution (the same approximation as the partial back-substitution; with
/// threshold 0 every change moves); the others stop lagging. In index order, the order of the
/// variables' data in memory.
std::vector<int> selectMoving(State& s, const std::vector<int>& candidates) {
  std::vector<int> moving;
  for (int v : candidates) {
    if ((s.deltaGnOf(v) - s.deltaOf(v)).cwiseAbs().maxCoeff() > s.params.wildfire_threshold)
      moving.push_back(v);
    else
      s.lagging[v] = 0;
  }
  std::sort(moving.begin(), moving.end());
  return moving;
}

/// The step's unknowns: the moving variables, stamped `st` with their offsets in s.local, their
/// delta δ0 before the step and the Gauss-Newton step p = δ_GN − δ0.
struct StepProblem {
  std::vector<int> moving;
  int st = 0, n = 0;
  Eigen::VectorXd delta0, p;
};

StepProblem stepProblem(State& s, std::vector<int> moving) {
  StepProblem sp;
  sp.moving = std::move(moving);
  sp.st = s.nextStamp();
  for (int v : sp.moving) {
    s.stamp[v] = sp.st;
    s.local[v] = sp.n;
    sp.n += s.vars[v].dim;
  }
  sp.delta0.resize(sp.n);
  sp.p.resize(sp.n);
  for (int v : sp.moving) {
    sp.delta0.segment(s.local[v], s.vars[v].dim) = s.deltaOf(v);
    sp.p.segment(s.local[v], s.vars[v].dim) = s.deltaGnOf(v) - s.deltaOf(v);
  }
  return sp;
}

/// The linear model ½‖A δ + b‖² of each factor the step touches, at δ0 along p and (when the step
/// is cut) the model gradient g = Σ Aᵀ r: per factor the terms of its model's change along
/// s = β₁ p + β₂ g, and their sums. Only what the Gauss-Newton step needs is computed up front:
/// gᵀp = Σ rᵀ Jp; g itself, and Jg, only when the trust region cuts the step.
struct StepModel {
  std::vector<int> touched;  // factor indices, in order (roughly that of their data in memory)
  std::vector<int> row_offset;
  Eigen::VectorXd r_all, jp_all;  // per factor: r = A δ0 + b, Jp = A p
  std::vector<double> rjp, jpjp, rjg, jgjg, jpjg;
  double error_before = 0.0;  // Σ of the factors' cached errors
  double gp = 0.0, pJJp = 0.0;
  Eigen::VectorXd grad;  // empty until gradient()
  double gg = 0.0, gJJg = 0.0, pJJg = 0.0;

  /// The model's reduction −gᵀs − ½‖Js‖² of the step s = β₁ p + β₂ g.
  double predicted(double b1, double b2) const {
    return -(b1 * gp + b2 * gg) - 0.5 * (b1 * b1 * pJJp + 2.0 * b1 * b2 * pJJg + b2 * b2 * gJJg);
  }
  /// The same for factor t alone: −(β₁ rᵀJp + β₂ rᵀJg) − ½‖β₁ Jp + β₂ Jg‖².
  double predicted(std::size_t t, double b1, double b2) const {
    return -(b1 * rjp[t] + b2 * rjg[t]) -
           0.5 * (b1 * b1 * jpjp[t] + 2.0 * b1 * b2 * jpjg[t] + b2 * b2 * jgjg[t]);
  }
};

// The loops over the moving variables and the touched factors are bound by the latency of
// reaching each one's heap data (factor lists, A, b): it is prefetched this many iterations ahead.
constexpr std::size_t kAhead = 4;

/// The active factors on the moving variables, each once, in factor order.
std::vector<int> touchedFactors(State& s, const StepProblem& sp) {
  std::vector<int> touched;
  const int fst = s.nextFactorStamp();
  for (std::size_t i = 0; i < sp.moving.size(); ++i) {
    if (i + kAhead < sp.moving.size()) __builtin_prefetch(s.vars[sp.moving[i + kAhead]].factors.data());
    for (int fi : s.vars[sp.moving[i]].factors)
      if (s.factor_stamp[fi] != fst && s.factors[fi].active) {
        s.factor_stamp[fi] = fst;
        touched.push_back(fi);
      }
  }
  std::sort(touched.begin(), touched.end());
  return touched;
}

StepModel linearModel(State& s, const StepProblem& sp) {
  StepModel m;
  m.touched = touchedFactors(s, sp);
  const std::size_t nt = m.touched.size();
  m.row_offset.assign(nt + 1, 0);
  for (std::size_t t = 0; t < nt; ++t)
    m.row_offset[t + 1] = m.row_offset[t] + static_cast<int>(s.factors[m.touched[t]].lin.b.size());
  m.r_all.resize(m.row_offset.back());
  m.jp_all.resize(m.row_offset.back());
  m.rjp.resize(nt);
  m.jpjp.resize(nt);
  m.rjg.assign(nt, 0.0);
  m.jgjg.assign(nt, 0.0);
  m.jpjg.assign(nt, 0.0);
  for (std::size_t t = 0; t < nt; ++t) {
    if (t + kAhead < nt) {
      const FactorSlot& g = s.factors[m.touched[t + kAhead]];
      __builtin_prefetch(g.vars.data());
      __builtin_prefetch(g.lin.b.data());
      const double* a = g.lin.A.data();
      const std::size_t size = static_cast<std::size_t>(g.lin.A.size());
      for (std::size_t k = 0; k < size; k += 8) __builtin_prefetch(a + k);  // 64-byte lines
    }
    const FactorSlot& f = s.factors[m.touched[t]];
    const int rows = static_cast<int>(f.lin.b.size());
    auto r = m.r_all.segment(m.row_offset[t], rows);
    auto jp = m.jp_all.segment(m.row_offset[t], rows);
    r = f.lin.b;
    jp.setZero();
    int col = 0;
    for (int v : f.vars) {
      const int d = s.vars[v].dim;
      if (rows == 6 && d == 6) {  // poses under 6-dim residuals: fixed-size products
        using Block6 = Eigen::Map<const Eigen::Matrix<double, 6, 6>>;
        // Column by column, which the compiler inlines (a 6×6 product is a call per use).
        const Block6 a(f.lin.A.data() + static_cast<std::size_t>(col) * 6);
        Eigen::Map<Eigen::Matrix<double, 6, 1>> r6(r.data()), jp6(jp.data());
        const double* dv = s.deltaOf(v).data();
        for (int k = 0; k < 6; ++k) r6 += a.col(k) * dv[k];
        if (s.stamp[v] == sp.st) {
          const double* pv = sp.p.data() + s.local[v];
          for (int k = 0; k < 6; ++k) jp6 += a.col(k) * pv[k];
        }
      } else {
        r.noalias() += f.lin.A.middleCols(col, d).lazyProduct(s.deltaOf(v));
        if (s.stamp[v] == sp.st)
          jp.noalias() += f.lin.A.middleCols(col, d).lazyProduct(sp.p.segment(s.local[v], d));
      }
      col += d;
    }
    m.rjp[t] = r.dot(jp);
    m.jpjp[t] = jp.squaredNorm();
    m.gp += m.rjp[t];
    m.pJJp += m.jpjp[t];
    m.error_before += f.error;
  }
  return m;
}

/// The model gradient g = Σ Aᵀ r on the moving variables and its terms (gᵀg, ‖Jg‖², pᵀJᵀJg, per
/// factor rᵀJg, ‖Jg‖², Jpᵀ Jg); once.
void gradientTerms(const State& s, const StepProblem& sp, StepModel& m) {
  if (m.grad.size() == sp.n) return;
  m.grad.setZero(sp.n);
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    const FactorSlot& f = s.factors[m.touched[t]];
    const auto r = m.r_all.segment(m.row_offset[t], f.lin.b.size());
    int col = 0;
    for (int v : f.vars) {
      const int d = s.vars[v].dim;
      if (s.stamp[v] == sp.st)
        m.grad.segment(s.local[v], d).noalias() += f.lin.A.middleCols(col, d).transpose().lazyProduct(r);
      col += d;
    }
  }
  Eigen::VectorXd jg;
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    const FactorSlot& f = s.factors[m.touched[t]];
    jg.setZero(f.lin.b.size());
    int col = 0;
    for (int v : f.vars) {
      const int d = s.vars[v].dim;
      if (s.stamp[v] == sp.st)
        jg.noalias() += f.lin.A.middleCols(col, d).lazyProduct(m.grad.segment(s.local[v], d));
      col += d;
    }
    m.rjg[t] = m.r_all.segment(m.row_offset[t], jg.size()).dot(jg);
    m.jgjg[t] = jg.squaredNorm();
    m.jpjg[t] = m.jp_all.segment(m.row_offset[t], jg.size()).dot(jg);
    m.gJJg += m.jgjg[t];
    m.pJJg += m.jpjg[t];
  }
  m.gg = m.grad.squaredNorm();
}

/// Powell's dogleg (Nocedal & Wright §4.1) on s = β₁ p + β₂ g, with the trust region in the max
/// norm (the largest tangent component of any variable's step: what decides whether a
/// linearisation is still valid, and unlike the Euclidean norm it does not grow with the number
/// of variables that move): the Gauss-Newton step when it lies in the region, else the Cauchy
/// point −(gᵀg / gᵀJᵀJg) g cut to the region, else the point where the segment Cauchy →
/// Gauss-Newton leaves it. With a partial back-substitution p only approximates the model's
/// minimiser; when it is not even a descent direction of the model (`p_descends` false), the step
/// is along the gradient alone. Returns (β₁, β₂).
std::pair<double, double> doglegCoefficients(const State& s, const StepProblem& sp, StepModel& m,
                                             double p_max, bool p_descends) {
  if (p_max <= s.radius && p_descends) return {1.0, 0.0};
  gradientTerms(s, sp, m);
  const double alpha = m.gJJg > 0.0 ? m.gg / m.gJJg : 0.0;
  const double g_max = m.grad.size() > 0 ? m.grad.cwiseAbs().maxCoeff() : 0.0;
  if (!(g_max > 0.0)) return {1.0, 0.0};
  if (!(alpha > 0.0) || alpha * g_max >= s.radius || !p_descends) {
    // The Cauchy point cut to the region; none when the model has no curvature along g (a
    // gradient of round-off at the solution).
    return {0.0, -std::min(s.radius / g_max, std::max(alpha, 0.0))};
  }
  // Largest τ ∈ [0, 1] with |c_i + τ u_i| ≤ radius for every component, c = −α g the Cauchy
  // point (inside the region) and u = p − c.
  double tau = 1.0;
  for (int i = 0; i < sp.n; ++i) {
    const double c = -alpha * m.grad(i), u = sp.p(i) - c;
    if (u > 0.0)
      tau = std::min(tau, (s.radius - c) / u);
    else if (u < 0.0)
      tau = std::min(tau, (-s.radius - c) / u);
  }
  tau = std::clamp(tau, 0.0, 1.0);
  return {tau, -(1.0 - tau) * alpha};
}

/// The trial points of one update's dogleg and what the estimate holds. Per moving variable (by
/// local offset): the try whose trial point its estimate holds, or −1 (then it is θ ⊕ δ0, or
/// marked stale). Only the variables of evaluated factors are retracted to a trial point; the
/// others are marked stale when the step is taken.
struct Trials {
  std::vector<int> at_trial;
  std::vector<char> exact;          // per touched factor: evaluated in this try
  std::vector<double> trial_error;  // per touched factor: its error at the trial point, or its
                                    // model's reduction when not evaluated
  std::vector<double> var_step;     // per moving scalar: |step| of its variable (max norm)
};

/// Which factors a try evaluates: those on a variable whose step exceeds exact_error_step (all
/// of them at 0), and all of them once a step of this update has been refused: the shorter steps
/// that follow may all fall below exact_error_step, and would otherwise be taken at the word of
/// the model the cost has just refuted.
void chooseEvaluated(const State& s, const StepProblem& sp, const StepModel& m, const Eigen::VectorXd& step,
                     int attempt, Trials& tr) {
  for (int v : sp.moving)
    tr.var_step[s.local[v]] = step.segment(s.local[v], s.vars[v].dim).cwiseAbs().maxCoeff();
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    const FactorSlot& f = s.factors[m.touched[t]];
    bool e = s.params.exact_error_step <= 0.0 || attempt > 0;
    for (std::size_t k = 0; k < f.vars.size() && !e; ++k)
      e = s.stamp[f.vars[k]] == sp.st && tr.var_step[s.local[f.vars[k]]] > s.params.exact_error_step;
    tr.exact[t] = e;
  }
}

/// A factor to be evaluated whose cached error was moved by its model (error_stale) is evaluated
/// afresh at δ0 first, its variables brought back there; `m.error_before` follows.
void refreshStaleErrors(State& s, const StepProblem& sp, StepModel& m, Trials& tr) {
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    FactorSlot& f = s.factors[m.touched[t]];
    if (!tr.exact[t] || !f.error_stale) continue;
    for (int v : f.vars) {
      if (s.stamp[v] == sp.st && tr.at_trial[s.local[v]] >= 0) {  // back from an earlier trial
        s.refreshEstimate(v, sp.delta0.data() + s.local[v]);
        tr.at_trial[s.local[v]] = -1;
        s.markEstimateFresh(v);
      } else {
        s.freshenEstimate(v);
      }
    }
    const double fresh = f.factor->error(s.estimate);
    m.error_before += fresh - f.error;
    f.error = fresh;
    f.error_stale = false;
  }
}

/// The actual reduction of the error at δ0 + step: the evaluated factors' change (their
/// variables retracted to the trial point), the others' model change.
double actualReduction(State& s, const StepProblem& sp, const StepModel& m, const Eigen::VectorXd& trial,
                       double b1, double b2, int attempt, Trials& tr) {
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    if (!tr.exact[t]) continue;
    for (int v : s.factors[m.touched[t]].vars) {
      if (s.stamp[v] != sp.st) {
        s.freshenEstimate(v);
      } else if (tr.at_trial[s.local[v]] != attempt) {
        s.refreshEstimate(v, trial.data() + s.local[v]);
        tr.at_trial[s.local[v]] = attempt;
      }
    }
  }
  double actual = 0.0;
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    if (tr.exact[t]) {
      tr.trial_error[t] = s.factors[m.touched[t]].factor->error(s.estimate);
      actual += s.factors[m.touched[t]].error - tr.trial_error[t];
    } else {
      tr.trial_error[t] = m.predicted(t, b1, b2);
      actual += tr.trial_error[t];
    }
  }
  return actual;
}

/// The accepted step: δ ← δ0 + step, the estimates it holds marked fresh (the others stale), the
/// rest of a cut Gauss-Newton step carried over (lagging), and the cached errors moved.
void acceptStep(State& s, const StepProblem& sp, const StepModel& m, const Eigen::VectorXd& step, bool full,
                bool p_descends, int attempt, const Trials& tr) {
  for (int v : sp.moving) {
    s.deltaOf(v) += step.segment(s.local[v], s.vars[v].dim);
    if (tr.at_trial[s.local[v]] == attempt)
      s.markEstimateFresh(v);  // it holds θ ⊕ (δ0 + step), the new θ ⊕ δ
    else
      s.markEstimateStale(v);
    // Behind the Gauss-Newton solution by more than back-substitution's own tolerance: the rest
    // of the step is carried over to the next update. (When p did not descend, the current delta
    // is the better solution of the model.)
    const bool lag = !full && p_descends &&
                     (s.deltaGnOf(v) - s.deltaOf(v)).cwiseAbs().maxCoeff() > s.params.wildfire_threshold;
    if (lag && !s.lagging[v]) s.lagging_list.push_back(v);
    s.lagging[v] = lag;
    flagIfPastThreshold(s, v);
  }
  for (std::size_t t = 0; t < m.touched.size(); ++t) {
    FactorSlot& f = s.factors[m.touched[t]];
    if (tr.exact[t]) {
      f.error = tr.trial_error[t];
      f.error_stale = false;
    } else {
      f.error -= tr.trial_error[t];
      f.error_stale = true;
    }
  }
}

/// The estimate goes back to θ ⊕ δ0 (marked stale where a trial point was retracted) and the
/// whole step is carried over (lagging).
void carryOver(State& s, const StepProblem& sp, const Trials& tr) {
  for (int v : sp.moving) {
    if (tr.at_trial[s.local[v]] >= 0) s.markEstimateStale(v);
    if (!s.lagging[v]) s.lagging_list.push_back(v);
    s.lagging[v] = 1;
  }
}

/// Plain Gauss-Newton (iSAM2's default): take the step, evaluate nothing.
void gaussNewtonStep(State& s, const std::vector<int>& moving) {
  for (int v : moving) {
    s.deltaOf(v) = s.deltaGnOf(v);
    s.markEstimateStale(v);
    s.lagging[v] = 0;
    flagIfPastThreshold(s, v);
  }
}

/// The trust region after a try (Nocedal & Wright Alg. 4.1, in the max norm): halved, to no more
/// than half the step, when the step was refused or the model predicted it poorly (ρ < ¼); grown
/// to at least three times the step when it predicted it well (ρ > ¾). A gain ratio of round-off
/// (`informative` false) says nothing about the model and leaves an accepted step's region.
void updateRadius(State& s, bool accept, bool informative, double rho, double step_norm) {
  if (!accept || (informative && rho < 0.25))
    s.radius = 0.5 * std::min(s.radius, step_norm > 0.0 ? step_norm : s.radius);
  else if (informative && rho > 0.75)
    s.radius = std::min(std::max(s.radius, 3.0 * step_norm), s.params.trust_region_max);
}

/// The tries ran out: the linear model kept disagreeing with the cost, so the linearisation
/// points are stale. The step is carried over, and the next update relinearises these variables
/// whatever their delta and relinearize_skip (it begins a sweep, behind what is left of the last).
void refuseStep(State& s, const StepProblem& sp, const Trials& tr) {
  carryOver(s, sp, tr);
  for (int v : sp.moving)
    if (!s.relinearize[v] && s.deltaOf(v).cwiseAbs().maxCoeff() > 0.0) {
      s.relinearize[v] = 1;
      s.relinearize_list.push_back(v);
    }
  s.force_relinearize = true;
}

}  // namespace

void takeStep(State& s, const std::vector<int>& candidates, IncrementalUpdateResult& result) {
  const IncrementalSmootherParams& P = s.params;
  result.trust_region_radius = s.radius;
  // 1. The unknowns.
  std::vector<int> moving = selectMoving(s, candidates);
  if (moving.empty()) {
    dropCaughtUp(s);
    return;
  }
  if (!P.use_trust_region) {
    gaussNewtonStep(s, moving);
    result.variables_moved = static_cast<int>(moving.size());
    dropCaughtUp(s);
    return;
  }
  const StepProblem sp = stepProblem(s, std::move(moving));
  // 2. The linear model of the factors the step touches.
  StepModel m = linearModel(s, sp);
  result.touched_error_before = m.error_before;
  // 3. Dogleg tries (RISE, Rosen et al. T-RO 2014): each update is a new problem (new factors, new
  // linearisation points), so the region restarts no smaller than its initial size, and one bad
  // update does not cut the steps of all later ones.
  s.radius = std::max(s.radius, P.trust_region_initial);
  const double p_max = sp.p.cwiseAbs().maxCoeff();
  const bool p_descends = -m.gp - 0.5 * m.pJJp > 0.0;
  const std::size_t nt = m.touched.size();
  Trials tr{std::vector<int>(sp.n, -1), std::vector<char>(nt), std::vector<double>(nt),
            std::vector<double>(sp.n)};
  Eigen::VectorXd step(sp.n), trial(sp.n);
  // A factor that throws while a trial point is evaluated must not leave the estimate there: it
  // goes back to θ ⊕ δ0, and the step is carried over.
  try {
    for (int attempt = 0;; ++attempt) {
      const auto [b1, b2] = doglegCoefficients(s, sp, m, p_max, p_descends);
      const double predicted = m.predicted(b1, b2);
      step = b1 * sp.p;
      if (b2 != 0.0) step += b2 * m.grad;
      const double step_norm = step.cwiseAbs().maxCoeff();
      trial = sp.delta0 + step;
      chooseEvaluated(s, sp, m, step, attempt, tr);
      refreshStaleErrors(s, sp, m, tr);
      const double actual = actualReduction(s, sp, m, trial, b1, b2, attempt, tr);
      const double error_after = m.error_before - actual;
      ++result.trust_region_tries;
      // Gain ratio ρ = actual / predicted reduction. Below `noise` both reductions are round-off
      // (the step starts at the solution already): it is kept when it does not make things
      // measurably worse, and says nothing about the model.
      const double noise = 1e-12 * (1.0 + m.error_before);
      const double rho = predicted > noise ? actual / predicted : (actual >= -noise ? 1.0 : -1.0);
      const bool accept = std::isfinite(error_after) && rho > P.min_gain_ratio;
      updateRadius(s, accept, predicted > noise, rho, step_norm);
      result.touched_error_before = m.error_before;  // with the stale errors brought up to date
      if (accept) {
        const bool full = b1 == 1.0 && b2 == 0.0;
        acceptStep(s, sp, m, step, full, p_descends, attempt, tr);
        result.touched_error_after = error_after;
        result.variables_moved = static_cast<int>(sp.moving.size());
        result.full_step = full;
        break;
      }
      if (attempt + 1 >= P.max_trust_region_tries) {
        // 4. Refused: carried over, and relinearised in the next update.
        refuseStep(s, sp, tr);
        result.touched_error_after = m.error_before;
        result.step_accepted = false;
        result.full_step = false;
        break;
      }
    }
  } catch (...) {
    carryOver(s, sp, tr);
    throw;
  }
  result.trust_region_radius = s.radius;
  dropCaughtUp(s);
}

Eigen::MatrixXd marginalCovariance(const State& s, int v) {
  // Σ = (RᵀR)⁻¹ restricted to v: solve Rᵀ z = e_v, then R x = z. z is non-zero only on the path
  // from v's clique to the root (Rᵀ is lower triangular in elimination order and only ancestors
  // are eliminated after v), and x_v needs x only on the same path (a clique's solution depends
  // on its separator, which lies in its ancestors).
  std::vector<int> path;
  for (int c = s.vars[v].clique; c >= 0; c = s.cliques[c].parent) path.push_back(c);
  std::unordered_map<int, int> offset;
  int n = 0;
  for (int c : path)
    for (int u : s.cliques[c].frontals) offset[u] = n, n += s.vars[u].dim;
  const int dv = s.vars[v].dim;
  Eigen::MatrixXd acc = Eigen::MatrixXd::Zero(n, dv);
  acc.block(offset.at(v), 0, dv, dv).setIdentity();
  auto gather = [&](const std::vector<int>& vars, const Eigen::MatrixXd& from, int dim) {
    Eigen::MatrixXd out(dim, dv);
    int o = 0;
    for (int u : vars)
      out.middleRows(o, s.vars[u].dim) = from.middleRows(offset.at(u), s.vars[u].dim), o += s.vars[u].dim;
    return out;
  };
  for (int c : path) {  // bottom-up: z_F = R⁻ᵀ (e_F − Σ Tᵀ z of the cliques below)
    const Clique& q = s.cliques[c];
    Eigen::MatrixXd zf = gather(q.frontals, acc, q.frontal_dim);
    q.L().triangularView<Eigen::Lower>().solveInPlace(zf);
    int o = 0;
    for (int u : q.frontals)
      acc.middleRows(offset.at(u), s.vars[u].dim) = zf.middleRows(o, s.vars[u].dim), o += s.vars[u].dim;
    if (q.separator_dim > 0) {
      const Eigen::MatrixXd ts = q.Tt() * zf;
      o = 0;
      for (int u : q.separator)
        acc.middleRows(offset.at(u), s.vars[u].dim) -= ts.middleRows(o, s.vars[u].dim), o += s.vars[u].dim;
    }
  }
  // acc now holds z on the frontal rows of the path; top-down: x_F = R⁻¹ (z_F − T x_S).
  Eigen::MatrixXd x = acc;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const Clique& q = s.cliques[*it];
    Eigen::MatrixXd xf = gather(q.frontals, acc, q.frontal_dim);
    if (q.separator_dim > 0) xf.noalias() -= q.Tt().transpose() * gather(q.separator, x, q.separator_dim);
    q.L().transpose().triangularView<Eigen::Upper>().solveInPlace(xf);
    int o = 0;
    for (int u : q.frontals)
      x.middleRows(offset.at(u), s.vars[u].dim) = xf.middleRows(o, s.vars[u].dim), o += s.vars[u].dim;
  }
  Eigen::MatrixXd cov = x.middleRows(offset.at(v), dv);
  return 0.5 * (cov + cov.transpose());
}

void throwUnderconstrained(const State& s, int v, int direction) {
  // The variables connected to v through factors, if none of them has a unary factor (a prior):
  // a gauge freedom of that part of the graph.
  std::vector<char> seen(s.vars.size(), 0);
  std::vector<int> stack{v}, comp;
  seen[v] = 1;
  bool anchored = false;
  while (!stack.empty() && !anchored) {
    const int u = stack.back();
    stack.pop_back();
    comp.push_back(u);
    for (int fi : s.vars[u].factors) {
      const FactorSlot& f = s.factors[fi];
      if (!f.active) continue;
      if (f.vars.size() == 1) anchored = true;
      for (int w : f.vars)
        if (!seen[w]) seen[w] = 1, stack.push_back(w);
    }
  }
  std::ostringstream m;
  m << "IncrementalSmoother: under-constrained system: the factors do not determine variable "
    << keyName(s.vars[v].key) << " (tangent direction " << direction << " of " << s.vars[v].dim << ")";
  std::vector<Key> keys;
  if (!anchored) {
    for (int u : comp) keys.push_back(s.vars[u].key);
    std::sort(keys.begin(), keys.end());
    m << "; it belongs to a part of the graph with no prior (" << keys.size() << " variable"
      << (keys.size() > 1 ? "s" : "") << ": ";
    for (std::size_t i = 0; i < keys.size() && i < 20; ++i) m << (i ? ", " : "") << keyName(keys[i]);
    if (keys.size() > 20) m << ", …";
    m << "): add a prior on one of them";
  } else {
    keys = {s.vars[v].key};
    m << ": add factors or a prior on it";
  }
  throw UnderconstrainedError(m.str(), keys);
}

}  // namespace strata::incremental
