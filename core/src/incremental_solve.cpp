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
    const double* m = c.storage.data;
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
      const double* m = child.storage.data;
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

}  // namespace

void takeStep(State& s, const std::vector<int>& candidates, IncrementalUpdateResult& result) {
  const IncrementalSmootherParams& P = s.params;
  result.trust_region_radius = s.radius;
  // A variable within the wildfire threshold of its Gauss-Newton solution stays where it is (the
  // same approximation as the partial back-substitution; with threshold 0 every change moves).
  std::vector<int> moving;
  for (int v : candidates) {
    if ((s.deltaGnOf(v) - s.deltaOf(v)).cwiseAbs().maxCoeff() > P.wildfire_threshold)
      moving.push_back(v);
    else
      s.lagging[v] = 0;
  }
  // In index order, the order of the variables' data in memory (see `touched` below).
  std::sort(moving.begin(), moving.end());
  if (moving.empty()) {
    dropCaughtUp(s);
    return;
  }
  // Local layout of the moving variables.
  const int st = s.nextStamp();
  int n = 0;
  for (int v : moving) {
    s.stamp[v] = st;
    s.local[v] = n;
    n += s.vars[v].dim;
  }
  Eigen::VectorXd p(n), delta0(n);
  for (int v : moving) {
    delta0.segment(s.local[v], s.vars[v].dim) = s.deltaOf(v);
    p.segment(s.local[v], s.vars[v].dim) = s.deltaGnOf(v) - s.deltaOf(v);
  }
  auto flagIfPastThreshold = [&](int v) {
    if (!s.relinearize[v] && s.deltaOf(v).cwiseAbs().maxCoeff() > s.vars[v].relinearize_threshold) {
      s.relinearize[v] = 1;
      s.relinearize_list.push_back(v);
    }
  };
  if (!P.use_trust_region) {
    // Plain Gauss-Newton (iSAM2's default): take the step, evaluate nothing.
    for (int v : moving) {
      s.deltaOf(v) = s.deltaGnOf(v);
      s.markEstimateStale(v);
      s.lagging[v] = 0;
      flagIfPastThreshold(v);
    }
    result.variables_moved = static_cast<int>(moving.size());
    dropCaughtUp(s);
    return;
  }
  // The factors the step touches; the linear model of each, ½‖A δ + b‖², at the current delta.
  std::vector<int> touched;
  const int fst = s.nextFactorStamp();
  // The loops over the moving variables and the touched factors are bound by the latency of
  // reaching each one's heap data (factor lists, A, b): it is prefetched a few iterations ahead.
  constexpr std::size_t kAhead = 4;
  for (std::size_t i = 0; i < moving.size(); ++i) {
    if (i + kAhead < moving.size()) __builtin_prefetch(s.vars[moving[i + kAhead]].factors.data());
    const int v = moving[i];
    for (int fi : s.vars[v].factors)
      if (s.factor_stamp[fi] != fst && s.factors[fi].active) {
        s.factor_stamp[fi] = fst;
        touched.push_back(fi);
      }
  }
  // In factor order, which is roughly the order of their data in memory: the loops below are
  // bound by the latency of loading it, and scattered loads cost ~5 % more.
  std::sort(touched.begin(), touched.end());
  // Per factor: the linear residual r = A δ + b at the current delta and Jp = A p (p is zero
  // outside the moving variables). The Gauss-Newton step's model reduction needs only these:
  // gᵀp = Σ rᵀ Jp with g = Σ Aᵀ r the model gradient. g itself, and Jg, are needed only when the
  // step is cut by the trust region. (The products are tiny: coefficient-wise, not GEMV.)
  std::vector<int> row_offset(touched.size() + 1, 0);
  for (std::size_t t = 0; t < touched.size(); ++t)
    row_offset[t + 1] = row_offset[t] + static_cast<int>(s.factors[touched[t]].lin.b.size());
  Eigen::VectorXd r_all(row_offset.back()), jp_all(row_offset.back());
  // Per factor, the terms of its model's change along s = β₁ p + β₂ g (used where the step is
  // too small to evaluate: see exact_error_step).
  const std::size_t nt = touched.size();
  std::vector<double> f_rjp(nt), f_jpjp(nt), f_rjg(nt, 0.0), f_jgjg(nt, 0.0), f_jpjg(nt, 0.0);
  double error_before = 0.0, gp = 0.0, pJJp = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    if (t + kAhead < nt) {
      const FactorSlot& g = s.factors[touched[t + kAhead]];
      __builtin_prefetch(g.vars.data());
      __builtin_prefetch(g.lin.b.data());
      const double* a = g.lin.A.data();
      const std::size_t size = static_cast<std::size_t>(g.lin.A.size());
      for (std::size_t k = 0; k < size; k += 8) __builtin_prefetch(a + k);  // 64-byte lines
    }
    const FactorSlot& f = s.factors[touched[t]];
    const int rows = static_cast<int>(f.lin.b.size());
    auto r = r_all.segment(row_offset[t], rows);
    auto jp = jp_all.segment(row_offset[t], rows);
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
        if (s.stamp[v] == st) {
          const double* pv = p.data() + s.local[v];
          for (int k = 0; k < 6; ++k) jp6 += a.col(k) * pv[k];
        }
      } else {
        r.noalias() += f.lin.A.middleCols(col, d).lazyProduct(s.deltaOf(v));
        if (s.stamp[v] == st)
          jp.noalias() += f.lin.A.middleCols(col, d).lazyProduct(p.segment(s.local[v], d));
      }
      col += d;
    }
    f_rjp[t] = r.dot(jp);
    f_jpjp[t] = jp.squaredNorm();
    gp += f_rjp[t];
    pJJp += f_jpjp[t];
    error_before += f.error;
  }
  Eigen::VectorXd grad;
  double gg = 0.0, gJJg = 0.0, pJJg = 0.0;
  auto computeGradient = [&] {
    if (grad.size() == n) return;
    grad.setZero(n);
    for (std::size_t t = 0; t < touched.size(); ++t) {
      const FactorSlot& f = s.factors[touched[t]];
      const auto r = r_all.segment(row_offset[t], f.lin.b.size());
      int col = 0;
      for (int v : f.vars) {
        const int d = s.vars[v].dim;
        if (s.stamp[v] == st)
          grad.segment(s.local[v], d).noalias() += f.lin.A.middleCols(col, d).transpose().lazyProduct(r);
        col += d;
      }
    }
    Eigen::VectorXd jg;
    for (std::size_t t = 0; t < nt; ++t) {
      const FactorSlot& f = s.factors[touched[t]];
      jg.setZero(f.lin.b.size());
      int col = 0;
      for (int v : f.vars) {
        const int d = s.vars[v].dim;
        if (s.stamp[v] == st)
          jg.noalias() += f.lin.A.middleCols(col, d).lazyProduct(grad.segment(s.local[v], d));
        col += d;
      }
      f_rjg[t] = r_all.segment(row_offset[t], jg.size()).dot(jg);
      f_jgjg[t] = jg.squaredNorm();
      f_jpjg[t] = jp_all.segment(row_offset[t], jg.size()).dot(jg);
      gJJg += f_jgjg[t];
      pJJg += f_jpjg[t];
    }
    gg = grad.squaredNorm();
  };
  result.touched_error_before = error_before;

  // Powell's dogleg (Nocedal & Wright §4.1) on s = β₁ p + β₂ g, with the trust region in the
  // max norm (the largest tangent component of any variable's step: what decides whether a
  // linearisation is still valid, and unlike the Euclidean norm it does not grow with the number
  // of variables that move): the Gauss-Newton step when it lies in the region, else the Cauchy
  // point −(gᵀg / gᵀJᵀJg) g cut to the region, else the point where the segment Cauchy →
  // Gauss-Newton leaves it. Model reduction of a step s: −gᵀs − ½‖Js‖².
  // Each update is a new problem (new factors, new linearisation points): the region restarts no
  // smaller than its initial size, so one bad update does not cut the steps of all later ones.
  s.radius = std::max(s.radius, P.trust_region_initial);
  const double p_max = p.cwiseAbs().maxCoeff();
  double alpha = 0.0, g_max = 0.0;
  // With a partial back-substitution p only approximates the model's minimiser; when it is not
  // even a descent direction of the model, the step is along the gradient alone.
  const bool p_descends = -gp - 0.5 * pJJp > 0.0;
  // Per factor: its error at the trial point when evaluated, else its model's reduction.
  std::vector<double> trial_error(nt), var_step(n);
  std::vector<char> exact(nt);
  Eigen::VectorXd step(n), trial(n);
  // Per moving variable (by local offset): the try whose trial point its estimate holds, or −1
  // (then it is θ ⊕ δ0, or marked stale). Only the variables of evaluated factors are retracted
  // to a trial point; the others are marked stale when the step is taken.
  std::vector<int> at_trial(n, -1);
  auto leaveTrial = [&] {
    for (int v : moving)
      if (at_trial[s.local[v]] >= 0) s.markEstimateStale(v);
  };
  // A factor that throws while a trial point is evaluated must not leave the estimate there: it
  // goes back to θ ⊕ δ, and the step is carried over.
  try {
    for (int attempt = 0;; ++attempt) {
      double b1 = 1.0, b2 = 0.0;
      if (p_max > s.radius || !p_descends) {
        computeGradient();
        alpha = gJJg > 0.0 ? gg / gJJg : 0.0;
        g_max = grad.size() > 0 ? grad.cwiseAbs().maxCoeff() : 0.0;
      }
      if ((p_max > s.radius || !p_descends) && g_max > 0.0) {
        if (!(alpha > 0.0) || alpha * g_max >= s.radius || !p_descends) {
          // The Cauchy point cut to the region; none when the model has no curvature along g
          // (a gradient of round-off at the solution).
          b1 = 0.0;
          b2 = -std::min(s.radius / g_max, std::max(alpha, 0.0));
        } else {
          // Largest τ ∈ [0, 1] with |c_i + τ u_i| ≤ radius for every component, c = −α g the
          // Cauchy point (inside the region) and u = p − c.
          double tau = 1.0;
          for (int i = 0; i < n; ++i) {
            const double c = -alpha * grad(i), u = p(i) - c;
            if (u > 0.0)
              tau = std::min(tau, (s.radius - c) / u);
            else if (u < 0.0)
              tau = std::min(tau, (-s.radius - c) / u);
          }
          tau = std::clamp(tau, 0.0, 1.0);
          b1 = tau;
          b2 = -(1.0 - tau) * alpha;
        }
      }
      const double predicted =
          -(b1 * gp + b2 * gg) - 0.5 * (b1 * b1 * pJJp + 2.0 * b1 * b2 * pJJg + b2 * b2 * gJJg);
      step = b1 * p;
      if (b2 != 0.0) step += b2 * grad;
      const double step_norm = step.cwiseAbs().maxCoeff();
      trial = delta0 + step;
      // Which factors are evaluated: those on a variable whose step exceeds exact_error_step
      // (all of them at 0), and all of them once a step of this update has been refused: the
      // shorter steps that follow may all fall below exact_error_step, and would otherwise be
      // taken at the word of the model the cost has just refuted. A stale one among them is first
      // brought up to date at δ0.
      for (int v : moving)
        var_step[s.local[v]] = step.segment(s.local[v], s.vars[v].dim).cwiseAbs().maxCoeff();
      for (std::size_t t = 0; t < nt; ++t) {
        const FactorSlot& f = s.factors[touched[t]];
        bool e = P.exact_error_step <= 0.0 || attempt > 0;
        for (std::size_t k = 0; k < f.vars.size() && !e; ++k)
          e = s.stamp[f.vars[k]] == st && var_step[s.local[f.vars[k]]] > P.exact_error_step;
        exact[t] = e;
      }
      for (std::size_t t = 0; t < nt; ++t) {
        FactorSlot& f = s.factors[touched[t]];
        if (!exact[t] || !f.error_stale) continue;
        for (int v : f.vars) {
          if (s.stamp[v] == st && at_trial[s.local[v]] >= 0) {  // back from an earlier trial
            s.refreshEstimate(v, delta0.data() + s.local[v]);
            at_trial[s.local[v]] = -1;
            s.markEstimateFresh(v);
          } else {
            s.freshenEstimate(v);
          }
        }
        const double fresh = f.factor->error(s.estimate);
        error_before += fresh - f.error;
        f.error = fresh;
        f.error_stale = false;
      }
      for (std::size_t t = 0; t < nt; ++t) {
        if (!exact[t]) continue;
        for (int v : s.factors[touched[t]].vars) {
          if (s.stamp[v] != st) {
            s.freshenEstimate(v);
          } else if (at_trial[s.local[v]] != attempt) {
            s.refreshEstimate(v, trial.data() + s.local[v]);
            at_trial[s.local[v]] = attempt;
          }
        }
      }
      double actual = 0.0;
      for (std::size_t t = 0; t < nt; ++t) {
        if (exact[t]) {
          trial_error[t] = s.factors[touched[t]].factor->error(s.estimate);
          actual += s.factors[touched[t]].error - trial_error[t];
        } else {
          // The model's change −(β₁ rᵀJp + β₂ rᵀJg) − ½‖β₁ Jp + β₂ Jg‖², r = A δ0 + b.
          trial_error[t] = -(b1 * f_rjp[t] + b2 * f_rjg[t]) -
                           0.5 * (b1 * b1 * f_jpjp[t] + 2.0 * b1 * b2 * f_jpjg[t] + b2 * b2 * f_jgjg[t]);
          actual += trial_error[t];
        }
      }
      const double error_after = error_before - actual;
      ++result.trust_region_tries;
      const bool finite = std::isfinite(error_after);
      // Gain ratio ρ = actual / predicted reduction. Below `noise` both reductions are round-off
      // (the step starts at the solution already): it is kept when it does not make things
      // measurably worse, and says nothing about the model.
      const double noise = 1e-12 * (1.0 + error_before);
      const double rho = predicted > noise ? actual / predicted : (actual >= -noise ? 1.0 : -1.0);
      const bool accept = finite && rho > P.min_gain_ratio;
      if (!accept || (predicted > noise && rho < 0.25))
        s.radius = 0.5 * std::min(s.radius, step_norm > 0.0 ? step_norm : s.radius);
      else if (predicted > noise && rho > 0.75)
        s.radius = std::min(std::max(s.radius, 3.0 * step_norm), P.trust_region_max);
      if (accept) {
        const bool full = b1 == 1.0 && b2 == 0.0;
        for (int v : moving) {
          s.deltaOf(v) += step.segment(s.local[v], s.vars[v].dim);
          if (at_trial[s.local[v]] == attempt)
            s.markEstimateFresh(v);  // it holds θ ⊕ (δ0 + step), the new θ ⊕ δ
          else
            s.markEstimateStale(v);
          // Behind the Gauss-Newton solution by more than back-substitution's own tolerance: the
          // rest of the step is carried over to the next update.
          // (When p did not descend, the current delta is the better solution of the model.)
          const bool lag = !full && p_descends &&
                           (s.deltaGnOf(v) - s.deltaOf(v)).cwiseAbs().maxCoeff() > P.wildfire_threshold;
          if (lag && !s.lagging[v]) s.lagging_list.push_back(v);
          s.lagging[v] = lag;
          flagIfPastThreshold(v);
        }
        for (std::size_t t = 0; t < nt; ++t) {
          FactorSlot& f = s.factors[touched[t]];
          if (exact[t]) {
            f.error = trial_error[t];
            f.error_stale = false;
          } else {
            f.error -= trial_error[t];
            f.error_stale = true;
          }
        }
        result.touched_error_before = error_before;  // with the stale errors brought up to date
        result.touched_error_after = error_after;
        result.variables_moved = static_cast<int>(moving.size());
        result.step_accepted = true;
        result.full_step = full;
        break;
      }
      if (attempt + 1 >= P.max_trust_region_tries) {
        // Keep the estimate; the whole step is carried over to the next update. The linear model
        // kept disagreeing with the cost: the linearisation points are stale, so the next update
        // relinearises these variables whatever their delta and relinearize_skip (it begins a
        // sweep; under relinearize_max_reeliminated, behind what is left of the last one).
        leaveTrial();
        for (int v : moving) {
          if (!s.lagging[v]) s.lagging_list.push_back(v);
          s.lagging[v] = 1;
          if (!s.relinearize[v] && s.deltaOf(v).cwiseAbs().maxCoeff() > 0.0) {
            s.relinearize[v] = 1;
            s.relinearize_list.push_back(v);
          }
        }
        s.force_relinearize = true;
        result.touched_error_before = error_before;
        result.touched_error_after = error_before;
        result.step_accepted = false;
        result.full_step = false;
        break;
      }
    }
  } catch (...) {
    leaveTrial();
    for (int v : moving) {
      if (!s.lagging[v]) s.lagging_list.push_back(v);
      s.lagging[v] = 1;
    }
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
