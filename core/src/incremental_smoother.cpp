// IncrementalSmoother::update, in the phases of iSAM2 (Kaess et al. IJRR 2012, Alg. 1), each a
// function below: validate the request; open the journal; add the variables; choose and apply the
// fluid relinearisation (within relinearize_max_mflop); add and remove factors; find the top of
// the Bayes tree they touch and re-eliminate it (incremental_elimination.cpp); commit, or roll
// back from the journal; back-substitute and step (incremental_solve.cpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <strata/core/errors.hpp>
#include <strata/core/incremental_smoother.hpp>

#include "incremental_state.hpp"

namespace strata {

using incremental::Clique;
using incremental::FactorSlot;
using incremental::Journal;
using incremental::State;
using incremental::Variable;

namespace {

bool allFinite(const LinearizedFactor& l) { return l.A.allFinite() && l.b.allFinite(); }

/// Linearises factor fi at θ; throws std::invalid_argument naming it when the result is not finite.
void linearizeFactor(State& s, int fi) {
  FactorSlot& f = s.factors[fi];
  f.factor->linearize(s.theta, f.lin);
  int cols = 0;
  for (int v : f.vars) cols += s.vars[v].dim;
  if (f.lin.A.rows() != f.lin.b.size() || f.lin.A.cols() != cols)
    throw std::invalid_argument("IncrementalSmoother: factor " + f.factor->describe() + " linearised to a " +
                                std::to_string(f.lin.A.rows()) + "×" + std::to_string(f.lin.A.cols()) +
                                " Jacobian with " + std::to_string(f.lin.b.size()) +
                                " residuals; its variables have " + std::to_string(cols) +
                                " tangent dimensions");
  if (!allFinite(f.lin))
    throw std::invalid_argument("IncrementalSmoother: factor " + f.factor->describe() +
                                " has a non-finite residual or Jacobian at its linearisation point");
}

void rollback(State& s, Journal& j) {
  for (int c : j.new_cliques) s.freeClique(c);
  for (int fi : j.deactivated) s.factors[fi].active = true;
  for (std::size_t fi = s.factors.size(); fi-- > j.num_factors;)
    for (int v : s.factors[fi].vars) s.vars[v].factors.pop_back();
  s.factors.resize(j.num_factors);
  for (auto& [fi, lin] : j.lin) s.factors[fi].lin = std::move(lin);
  s.updates = j.updates;
  s.force_relinearize = j.force_relinearize;
  s.relinearize_list = std::move(j.relinearize_list);
  s.sweep_list = std::move(j.sweep_list);
  for (int v : s.relinearize_list) s.relinearize[v] = 1;
  for (int v : s.sweep_list) s.relinearize[v] = 1;
  for (auto& [v, old] : j.theta) s.vars[v].theta->assign(*old);
  for (auto& [v, d] : j.delta) s.deltaOf(v) = d;
  for (auto& [v, d] : j.delta_gn) s.deltaGnOf(v) = d;
  for (std::size_t v = j.num_vars; v < s.vars.size(); ++v) {
    s.theta.erase(s.vars[v].key);
    s.estimate.erase(s.vars[v].key);
    s.index.erase(s.vars[v].key);
  }
  if (j.num_vars < s.vars.size()) {
    const std::size_t dims = static_cast<std::size_t>(s.vars[j.num_vars].offset);
    s.delta.resize(dims);
    s.delta_gn.resize(dims);
    s.vars.resize(j.num_vars);
    s.lagging.resize(j.num_vars);
    s.relinearize.resize(j.num_vars);
    // (Only takeStep marks estimates stale, after the point of no return: never a new variable.)
    if (s.estimate_stale.size() > j.num_vars) s.estimate_stale.resize(j.num_vars);
  }
}

/// Millions of floating-point operations to eliminate a clique of nf frontal and ns separator
/// dimensions (Golub & Van Loan §4.2): Cholesky of H_FF (nf³/3), T = L⁻¹ H_FS (nf²·ns) and the
/// marginal's update Tᵀ T (nf·ns², the symmetric half).
double eliminationMflop(int nf, int ns) {
  const double f = nf, n = ns;
  return (f * f * f / 3.0 + f * f * n + f * n * n) * 1e-6;
}
double eliminationMflop(const Clique& c) { return eliminationMflop(c.frontal_dim, c.separator_dim); }

/// Clique indices in post-order (children before parents, each subtree contiguous).
std::vector<int> postOrder(const State& s) {
  std::vector<int> rank(s.cliques.size(), 0);
  std::vector<std::pair<int, std::size_t>> path;  // (clique, next child to visit)
  int next = 0;
  for (int root : s.roots) {
    path.emplace_back(root, 0);
    while (!path.empty()) {
      const int c = path.back().first;
      const std::size_t i = path.back().second++;
      if (i < s.cliques[c].children.size()) {
        path.emplace_back(s.cliques[c].children[i], 0);
      } else {
        rank[c] = next++;
        path.pop_back();
      }
    }
  }
  return rank;
}

/// Which of `candidates` (in priority order) to relinearise now: each in turn is taken if the
/// cliques to re-eliminate (the paths to the root from the taken candidates' factors' variables
/// and from `touched_anyway`) then still cost at most `max_mflop` to eliminate (0: no bound); the
/// first candidate always. A candidate that does not fit may be followed by one that does (its
/// path joins the marked part sooner); after 32 that do not, the rest wait without being walked.
std::vector<char> withinBudget(const State& s, const std::vector<int>& candidates,
                               const std::vector<int>& touched_anyway, double max_mflop) {
  std::vector<char> take(candidates.size(), max_mflop <= 0.0);
  if (max_mflop <= 0.0 || candidates.empty()) return take;
  std::vector<char> mark(s.cliques.size(), 0);
  std::vector<int> path;
  double work = 0.0;
  auto walk = [&](int v) {
    for (int c = s.vars[v].clique; c >= 0 && !mark[c]; c = s.cliques[c].parent) {
      mark[c] = 1;
      path.push_back(c);
      work += eliminationMflop(s.cliques[c]);
    }
  };
  for (int v : touched_anyway) walk(v);
  int refused = 0;
  for (std::size_t i = 0; i < candidates.size() && refused < 32; ++i) {
    path.clear();
    const double work_before = work;
    for (int fi : s.vars[candidates[i]].factors)
      for (int u : s.factors[fi].vars) walk(u);
    if (i == 0 || work <= max_mflop) {
      take[i] = 1;
    } else {
      for (int c : path) mark[c] = 0;
      work = work_before;
      ++refused;
    }
  }
  return take;
}

/// What update() was asked, checked before anything changes.
struct Request {
  std::set<Key> observed;         // the keys of the new factors
  std::set<std::size_t> removal;  // factor indices to remove
};

/// Throws ValuesError, std::invalid_argument or UnderconstrainedError for a request that cannot
/// be applied (see IncrementalSmoother::update), before the smoother changes.
Request validate(const State& s, const FactorGraph& new_factors, const Values& new_values,
                 const std::vector<std::size_t>& factors_to_remove) {
  Request req;
  for (const auto& kv : new_values)
    if (s.index.count(kv.first))
      throw ValuesError("IncrementalSmoother::update: variable " + keyName(kv.first) + " exists already");
  for (const auto& f : new_factors) {
    if (!f) throw std::invalid_argument("IncrementalSmoother::update: null factor");
    for (Key k : f->keys()) {
      if (!s.index.count(k) && !new_values.exists(k))
        throw ValuesError("IncrementalSmoother::update: factor " + f->describe() + " needs variable " +
                          keyName(k) + ", which is neither in the smoother nor in the new values");
      req.observed.insert(k);
    }
  }
  for (const auto& kv : new_values)
    if (!req.observed.count(kv.first))
      throw UnderconstrainedError("IncrementalSmoother::update: new variable " + keyName(kv.first) +
                                      " has no factor in this update: add the factors that constrain it",
                                  {kv.first});
  req.removal.insert(factors_to_remove.begin(), factors_to_remove.end());
  for (std::size_t i : req.removal)
    if (i >= s.factors.size() || !s.factors[i].active)
      throw std::invalid_argument("IncrementalSmoother::update: factor index " + std::to_string(i) +
                                  " is not an active factor of the smoother");
  return req;
}

/// The journal of an update, opened before its first change: what rollback() restores.
Journal openJournal(const State& s) {
  Journal j;
  j.num_vars = s.vars.size();
  j.num_factors = s.factors.size();
  j.updates = s.updates;
  j.force_relinearize = s.force_relinearize;
  j.relinearize_list = s.relinearize_list;
  j.sweep_list = s.sweep_list;
  return j;
}

/// New variables: linearisation point and estimate at the initial guess, delta 0.
void addVariables(State& s, const Values& new_values) {
  s.theta.insert(new_values);
  s.estimate.insert(new_values);
  for (const auto& kv : new_values) {
    Variable var;
    var.key = kv.first;
    var.dim = kv.second->dim();
    var.offset = static_cast<int>(s.delta.size());
    const auto thr = s.params.relinearize_threshold_by_symbol.find(keySymbol(kv.first));
    var.relinearize_threshold =
        thr != s.params.relinearize_threshold_by_symbol.end() ? thr->second : s.params.relinearize_threshold;
    var.theta = &s.theta.variable(kv.first);
    var.estimate = &s.estimate.variable(kv.first);
    s.index[kv.first] = static_cast<int>(s.vars.size());
    s.vars.push_back(std::move(var));
    s.delta.resize(s.delta.size() + kv.second->dim(), 0.0);
    s.delta_gn.resize(s.delta.size(), 0.0);
    s.lagging.push_back(0);
    s.relinearize.push_back(0);
  }
}

/// Fluid relinearisation, the choice: which of the waiting variables to relinearise in this
/// update. A sweep (every relinearize_skip-th update, or after a refused step) takes every
/// waiting variable, behind what is left of the last sweep; outside it only the variables far
/// past their threshold go (relinearize_now_multiple). relinearize_max_mflop may cut the list:
/// the rest stays in the sweep (or waits), in the state's lists.
std::vector<int> chooseRelinearized(State& s, const FactorGraph& new_factors, const Request& req) {
  const std::size_t sorted_sweep = s.sweep_list.size();  // what is left of the last sweep: in tree order
  if (++s.updates % s.params.relinearize_skip == 0 || s.force_relinearize) {
    // First in, first out, so that no part of the tree waits for ever.
    s.sweep_list.insert(s.sweep_list.end(), s.relinearize_list.begin(), s.relinearize_list.end());
    s.relinearize_list.clear();
  }
  s.force_relinearize = false;
  // Far from its linearisation point a variable's Jacobian no longer models it, and Gauss-Newton
  // steps from it can overshoot, flip at each relinearisation and grow: it goes at once.
  std::vector<int> urgent, rest;
  for (int v : s.relinearize_list) {
    const double limit = s.params.relinearize_now_multiple * s.vars[v].relinearize_threshold;
    (limit > 0.0 && s.deltaOf(v).cwiseAbs().maxCoeff() > limit ? urgent : rest).push_back(v);
  }
  if (s.sweep_list.empty() && urgent.empty()) return {};
  // The sweep first, so that it always advances (by one variable at least), then the urgent ones.
  std::vector<int> candidates = s.sweep_list;
  const std::size_t num_sweep = candidates.size();
  candidates.insert(candidates.end(), urgent.begin(), urgent.end());
  std::vector<int> anyway;  // re-eliminated whatever is relinearised
  if (s.params.relinearize_max_mflop > 0.0) {
    for (const auto& f : new_factors)
      for (Key k : f->keys())
        if (const auto it = s.index.find(k); it != s.index.end()) anyway.push_back(it->second);
    for (std::size_t fi : req.removal)
      for (int v : s.factors[fi].vars) anyway.push_back(v);
  }
  std::vector<char> take = withinBudget(s, candidates, anyway, s.params.relinearize_max_mflop);
  if (std::find(take.begin(), take.end(), 0) != take.end()) {
    // The bound cuts this update short: the candidates go subtree by subtree (what joined the
    // sweep at its start, and the urgent ones), so that the variables relinearised together
    // share their paths to the root. (Only then: the post-order visits the whole tree.)
    const std::vector<int> rank = postOrder(s);
    const auto at = [&](int v) { return s.vars[v].clique >= 0 ? rank[s.vars[v].clique] : -1; };
    const auto byTree = [&](int a, int b) { return at(a) < at(b); };
    const auto begin = candidates.begin();
    std::stable_sort(begin + static_cast<std::ptrdiff_t>(sorted_sweep),
                     begin + static_cast<std::ptrdiff_t>(num_sweep), byTree);
    std::stable_sort(begin + static_cast<std::ptrdiff_t>(num_sweep), candidates.end(), byTree);
    take = withinBudget(s, candidates, anyway, s.params.relinearize_max_mflop);
  }
  std::vector<int> relin;
  s.relinearize_list = std::move(rest);
  s.sweep_list.clear();
  for (std::size_t i = 0; i < candidates.size(); ++i)
    (take[i] ? relin : i < num_sweep ? s.sweep_list : s.relinearize_list).push_back(candidates[i]);
  return relin;
}

/// Fluid relinearisation, the change: θ_v ← θ_v ⊕ δ_v, δ_v ← 0 for `relin`, and every factor
/// touching them linearised again (but those leaving). Appends their variables to `touched`.
void relinearize(State& s, const std::vector<int>& relin, const Request& req, Journal& j,
                 std::vector<int>& touched) {
  for (int v : relin) {
    s.relinearize[v] = 0;
    j.theta.emplace_back(v, s.vars[v].theta->clone());
    j.delta.emplace_back(v, s.deltaOf(v));
    j.delta_gn.emplace_back(v, s.deltaGnOf(v));
    s.freshenEstimate(v);
    s.vars[v].theta->assign(*s.vars[v].estimate);
    s.deltaOf(v).setZero();
    s.deltaGnOf(v).setZero();
  }
  const int fst = s.nextFactorStamp();
  for (int v : relin)
    for (int fi : s.vars[v].factors) {
      if (s.factor_stamp[fi] == fst) continue;
      s.factor_stamp[fi] = fst;
      for (int u : s.factors[fi].vars) touched.push_back(u);
      if (req.removal.count(static_cast<std::size_t>(fi))) continue;  // leaving (it may be the bad one)
      j.lin.emplace_back(fi, std::move(s.factors[fi].lin));
      s.factors[fi].lin = LinearizedFactor{};
      linearizeFactor(s, fi);
    }
}

/// The new factors, linearised at θ with their error at the estimate; returns their indices.
/// Appends their variables to `touched`.
std::vector<std::size_t> addFactors(State& s, const FactorGraph& new_factors, std::vector<int>& touched) {
  std::vector<std::size_t> indices;
  for (const auto& f : new_factors) {
    FactorSlot slot;
    slot.factor = f;
    for (Key k : f->keys()) slot.vars.push_back(s.index.at(k));
    const int fi = static_cast<int>(s.factors.size());
    s.factors.push_back(std::move(slot));
    for (int v : s.factors[fi].vars) s.vars[v].factors.push_back(fi);
    linearizeFactor(s, fi);
    for (int v : s.factors[fi].vars) s.freshenEstimate(v);
    s.factors[fi].error = f->error(s.estimate);
    if (!std::isfinite(s.factors[fi].error))
      throw std::invalid_argument("IncrementalSmoother: factor " + f->describe() +
                                  " has a non-finite error at the initial guess");
    for (int v : s.factors[fi].vars) touched.push_back(v);
    indices.push_back(static_cast<std::size_t>(fi));
  }
  return indices;
}

/// The removed factors leave the problem (their slots stay, inactive; commit() unlinks them).
void deactivateFactors(State& s, const Request& req, Journal& j, std::vector<int>& touched) {
  for (std::size_t fi : req.removal) {
    s.factors[fi].active = false;
    j.deactivated.push_back(static_cast<int>(fi));
    for (int v : s.factors[fi].vars) touched.push_back(v);
  }
}

/// The top of the Bayes tree that an update replaces (iSAM2 Alg. 4): the cliques holding a
/// touched variable with all their ancestors, their frontal variables plus the new ones (to
/// re-eliminate), and the subtrees hanging below (orphans), which keep their conditionals and
/// enter through their cached marginals.
struct Replaced {
  std::vector<int> cliques, affected, orphans;
  std::vector<char> constrained;  // per affected variable: in a new factor (ordered last)
  double mflop = 0.0;             // eliminationMflop of the replaced cliques
};

Replaced replacedTop(const State& s, const std::vector<int>& touched, const std::set<Key>& observed,
                     std::size_t first_new_variable) {
  Replaced r;
  std::vector<char> removed(s.cliques.size(), 0);
  for (int v : touched)
    for (int c = s.vars[v].clique; c >= 0 && !removed[c]; c = s.cliques[c].parent) {
      removed[c] = 1;
      r.cliques.push_back(c);
    }
  for (int c : r.cliques) {
    for (int v : s.cliques[c].frontals) r.affected.push_back(v);
    r.mflop += eliminationMflop(s.cliques[c]);
  }
  for (std::size_t v = first_new_variable; v < s.vars.size(); ++v) r.affected.push_back(static_cast<int>(v));
  for (int c : r.cliques)
    for (int ch : s.cliques[c].children)
      if (!removed[ch]) r.orphans.push_back(ch);
  r.constrained.resize(r.affected.size());
  for (std::size_t i = 0; i < r.affected.size(); ++i)
    r.constrained[i] = observed.count(s.vars[r.affected[i]].key) > 0;
  return r;
}

/// The point of no return: the new cliques replace the removed top of the tree, and the removed
/// factors are unlinked from their variables.
void commit(State& s, const Replaced& top, const incremental::EliminationResult& er, const Journal& j) {
  for (int c : top.cliques) s.freeClique(c);
  for (std::size_t i = 0; i < top.affected.size(); ++i) s.vars[top.affected[i]].clique = er.clique_of[i];
  for (std::size_t i = 0; i < top.orphans.size(); ++i) s.cliques[top.orphans[i]].parent = er.orphan_parent[i];
  s.roots.erase(std::remove_if(s.roots.begin(), s.roots.end(), [&](int c) { return !s.cliques[c].alive; }),
                s.roots.end());
  for (int c : er.new_cliques)
    if (s.cliques[c].parent < 0) s.roots.push_back(c);
  for (int fi : j.deactivated) {
    FactorSlot& f = s.factors[fi];
    for (int v : f.vars) {
      auto& list = s.vars[v].factors;
      list.erase(std::remove(list.begin(), list.end(), fi), list.end());
    }
    f.lin = LinearizedFactor{};
  }
}

/// The variables the step may move: those whose Gauss-Newton solution changed, those still
/// behind it from an earlier cut step, and the new ones.
std::vector<int> stepCandidates(State& s, std::vector<int> changed, std::size_t first_new_variable) {
  const int st = s.nextStamp();
  for (int v : changed) s.stamp[v] = st;
  for (int v : s.lagging_list)
    if (s.stamp[v] != st) s.stamp[v] = st, changed.push_back(v);
  for (std::size_t v = first_new_variable; v < s.vars.size(); ++v)
    if (s.stamp[v] != st) s.stamp[v] = st, changed.push_back(static_cast<int>(v));
  return changed;
}

}  // namespace

IncrementalSmoother::IncrementalSmoother(const IncrementalSmootherParams& params)
    : s_(std::make_unique<State>()) {
  if (!(params.relinearize_threshold >= 0.0) || !(params.wildfire_threshold >= 0.0) ||
      !(params.exact_error_step >= 0.0) || !(params.trust_region_initial > 0.0) ||
      !(params.trust_region_max >= params.trust_region_initial) || params.max_trust_region_tries < 1 ||
      params.relinearize_skip < 1 || !(params.rank_tolerance >= 0.0) ||
      !(params.relinearize_max_mflop >= 0.0) || !(params.relinearize_now_multiple >= 0.0))
    throw std::invalid_argument(
        "IncrementalSmoother: thresholds and exact_error_step must be ≥ 0, trust_region_initial > 0, "
        "trust_region_max ≥ "
        "trust_region_initial, max_trust_region_tries ≥ 1, relinearize_skip ≥ 1, "
        "relinearize_now_multiple ≥ 0 and relinearize_max_mflop ≥ 0");
  for (const auto& [symbol, thr] : params.relinearize_threshold_by_symbol)
    if (!(thr >= 0.0))
      throw std::invalid_argument(std::string("IncrementalSmoother: relinearize threshold for '") + symbol +
                                  "' must be ≥ 0");
  s_->params = params;
  s_->radius = params.trust_region_initial;
}
IncrementalSmoother::~IncrementalSmoother() = default;
IncrementalSmoother::IncrementalSmoother(IncrementalSmoother&&) noexcept = default;
IncrementalSmoother& IncrementalSmoother::operator=(IncrementalSmoother&&) noexcept = default;

IncrementalUpdateResult IncrementalSmoother::update(const FactorGraph& new_factors, const Values& new_values,
                                                    const std::vector<std::size_t>& factors_to_remove) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  State& s = *s_;
  IncrementalUpdateResult result;
  // 1. Validation: nothing changes the smoother before the journal is open.
  const Request req = validate(s, new_factors, new_values, factors_to_remove);
  Journal j = openJournal(s);
  Replaced top;
  incremental::EliminationResult er;
  auto t1 = t0;
  try {
    // 2. Variables, relinearisation and factors; `touched`: the variables whose cliques change.
    addVariables(s, new_values);
    const std::vector<int> relin = chooseRelinearized(s, new_factors, req);
    std::vector<int> touched;
    relinearize(s, relin, req, j, touched);
    result.variables_relinearized = static_cast<int>(relin.size());
    result.factors_recomputed = static_cast<int>(j.lin.size() + new_factors.size());
    result.new_factor_indices = addFactors(s, new_factors, touched);
    deactivateFactors(s, req, j, touched);
    // 3. Re-elimination of the top of the tree they touch, into new cliques beside the old ones.
    top = replacedTop(s, touched, req.observed, j.num_vars);
    result.work_estimate_mflop = top.mflop;
    t1 = Clock::now();
    if (!top.affected.empty()) er = incremental::eliminate(s, top.affected, top.orphans, top.constrained, j);
  } catch (...) {
    rollback(s, j);
    throw;
  }
  // 4. Commit: from here on the update cannot fail (but in a factor's error(), see takeStep).
  commit(s, top, er, j);
  result.variables_reeliminated = static_cast<int>(top.affected.size());
  result.cliques_reeliminated = static_cast<int>(er.new_cliques.size());
  for (int c : er.new_cliques) result.elimination_mflop += eliminationMflop(s.cliques[c]);
  const auto t2 = Clock::now();
  // 5. Back-substitution into the Gauss-Newton solution.
  std::vector<char> is_new(s.cliques.size(), 0);
  for (int c : er.new_cliques) is_new[c] = 1;
  const std::vector<int> candidates =
      stepCandidates(s, incremental::backSubstitute(s, is_new, result.variables_solved), j.num_vars);
  const auto t3 = Clock::now();
  // 6. The step of the estimate towards it.
  incremental::takeStep(s, candidates, result);
  const auto t4 = Clock::now();
  using Seconds = std::chrono::duration<double>;
  result.time_s = Seconds(t4 - t0).count();
  result.time_linearize_s = Seconds(t1 - t0).count();
  result.time_eliminate_s = Seconds(t2 - t1).count();
  result.time_solve_s = Seconds(t3 - t2).count();
  result.time_step_s = Seconds(t4 - t3).count();
#ifndef NDEBUG
  incremental::checkInvariants(s);  // (outside the timings)
#endif
  return result;
}

const Values& IncrementalSmoother::estimate() const {
  s_->freshenAllEstimates();
  return s_->estimate;
}

const Values& IncrementalSmoother::estimateWith(Key k) const {
  if (const auto it = s_->index.find(k); it != s_->index.end()) s_->freshenEstimate(it->second);
  return s_->estimate;
}

bool IncrementalSmoother::contains(Key k) const { return s_->index.count(k) > 0; }

Eigen::VectorXd IncrementalSmoother::delta(Key k) const {
  const auto it = s_->index.find(k);
  if (it == s_->index.end())
    throw ValuesError("IncrementalSmoother::delta: variable " + keyName(k) + " is not in the smoother");
  return s_->deltaOf(it->second);
}
const Values& IncrementalSmoother::linearizationPoint() const { return s_->theta; }

Eigen::MatrixXd IncrementalSmoother::marginalCovariance(Key k) const {
  const auto it = s_->index.find(k);
  if (it == s_->index.end())
    throw ValuesError("IncrementalSmoother::marginalCovariance: variable " + keyName(k) +
                      " is not in the smoother");
  return incremental::marginalCovariance(*s_, it->second);
}

FactorGraph IncrementalSmoother::factors() const {
  FactorGraph g;
  for (const FactorSlot& f : s_->factors)
    if (f.active) g.add(f.factor);
  return g;
}

double IncrementalSmoother::error() const {
  s_->freshenAllEstimates();
  double e = 0.0;
  for (const FactorSlot& f : s_->factors)
    if (f.active) e += f.factor->error(s_->estimate);
  return e;
}

std::size_t IncrementalSmoother::numVariables() const { return s_->vars.size(); }

std::size_t IncrementalSmoother::numCliques() const { return s_->cliques.size() - s_->free_cliques.size(); }

int IncrementalSmoother::maxCliqueDim() const {
  int m = 0;
  for (const Clique& c : s_->cliques)
    if (c.alive) m = std::max(m, c.frontal_dim + c.separator_dim);
  return m;
}

std::size_t IncrementalSmoother::factorNonzeros() const {
  std::size_t n = 0;
  for (const Clique& c : s_->cliques)
    if (c.alive) {
      const std::size_t nf = static_cast<std::size_t>(c.frontal_dim);
      n += nf * (nf + 1) / 2 + nf * static_cast<std::size_t>(c.separator_dim);
    }
  return n;
}

}  // namespace strata
