// The incremental smoother's state invariants (incremental_state.hpp), checked between updates in
// builds without NDEBUG: what every phase of an update may assume of the state it is given.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "incremental_state.hpp"

namespace strata::incremental {

namespace {

[[noreturn]] void broken(const std::string& what) {
  throw std::logic_error("IncrementalSmoother: broken state invariant: " + what);
}

std::string cliqueName(int c) { return "clique " + std::to_string(c); }

/// Parents and children agree, roots are exactly the live parentless cliques, the free list holds
/// exactly the dead ones, and each separator lies among its parent's variables (the running
/// intersection property of a Bayes tree).
void checkTree(const State& s) {
  const int nc = static_cast<int>(s.cliques.size());
  std::vector<char> listed(nc, 0);
  for (int c : s.free_cliques) {
    if (c < 0 || c >= nc || s.cliques[c].alive || listed[c])
      broken(cliqueName(c) + " wrongly on the free list");
    listed[c] = 1;
  }
  for (int c : s.roots) {
    if (c < 0 || c >= nc || !s.cliques[c].alive || s.cliques[c].parent != -1 || listed[c] == 2)
      broken(cliqueName(c) + " listed as a root");
    listed[c] = 2;
  }
  std::vector<int> mark(s.vars.size(), -1);
  for (int c = 0; c < nc; ++c) {
    const Clique& q = s.cliques[c];
    if (!q.alive) {
      if (listed[c] != 1) broken(cliqueName(c) + " is dead but not free");
      continue;
    }
    if (q.parent < 0 && listed[c] != 2) broken(cliqueName(c) + " has no parent and is not a root");
    if (q.parent >= 0) {
      if (q.parent >= nc || !s.cliques[q.parent].alive) broken(cliqueName(c) + " has a dead parent");
      const auto& siblings = s.cliques[q.parent].children;
      if (std::count(siblings.begin(), siblings.end(), c) != 1)
        broken(cliqueName(c) + " is not once among its parent's children");
      const Clique& p = s.cliques[q.parent];
      for (int v : p.frontals) mark[v] = c;
      for (int v : p.separator) mark[v] = c;
      for (int v : q.separator)
        if (mark[v] != c)
          broken(cliqueName(c) + ": separator variable " + keyName(s.vars[v].key) + " not in its parent");
    } else if (!q.separator.empty()) {
      broken(cliqueName(c) + " is a root with a separator");
    }
    for (int ch : q.children)
      if (ch < 0 || ch >= nc || !s.cliques[ch].alive || s.cliques[ch].parent != c)
        broken(cliqueName(c) + ": child " + std::to_string(ch) + " does not have it as its parent");
    int nf = 0, ns = 0;
    for (int v : q.frontals) nf += s.vars[v].dim;
    for (int v : q.separator) ns += s.vars[v].dim;
    if (nf != q.frontal_dim || ns != q.separator_dim || q.frontals.empty())
      broken(cliqueName(c) + ": dimensions do not match its variables");
    if (!q.storage) broken(cliqueName(c) + " has no storage");
  }
}

/// Every variable is a frontal of exactly one live clique, the one it names; keys, offsets and
/// per-variable vectors agree.
void checkVariables(const State& s) {
  const std::size_t n = s.vars.size();
  if (s.index.size() != n || s.lagging.size() != n || s.relinearize.size() != n ||
      s.estimate_stale.size() > n)
    broken("per-variable vectors do not match the variables");
  std::vector<int> frontal_of(n, -1);
  for (int c = 0; c < static_cast<int>(s.cliques.size()); ++c) {
    if (!s.cliques[c].alive) continue;
    for (int v : s.cliques[c].frontals) {
      if (frontal_of[v] >= 0) broken("variable " + keyName(s.vars[v].key) + " is a frontal of two cliques");
      frontal_of[v] = c;
    }
  }
  int offset = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const Variable& var = s.vars[v];
    if (frontal_of[v] < 0 || frontal_of[v] != var.clique)
      broken("variable " + keyName(var.key) + " is not a frontal of the clique it names");
    const auto it = s.index.find(var.key);
    if (it == s.index.end() || it->second != static_cast<int>(v) || var.offset != offset)
      broken("variable " + keyName(var.key) + ": index or offset out of place");
    offset += var.dim;
  }
  if (s.delta.size() != static_cast<std::size_t>(offset) || s.delta_gn.size() != s.delta.size())
    broken("delta vectors do not match the variables' dimensions");
}

/// A variable lists exactly the active factors on it.
void checkFactorLists(const State& s) {
  std::size_t listed = 0, expected = 0;
  for (std::size_t v = 0; v < s.vars.size(); ++v)
    for (int fi : s.vars[v].factors) {
      const FactorSlot& f = s.factors[fi];
      if (!f.active || std::find(f.vars.begin(), f.vars.end(), static_cast<int>(v)) == f.vars.end())
        broken("variable " + keyName(s.vars[v].key) + " lists factor " + std::to_string(fi) +
               ", not active on it");
      ++listed;
    }
  for (const FactorSlot& f : s.factors)
    if (f.active) expected += f.vars.size();
  if (listed != expected) broken("an active factor is missing from its variables' lists");
}

/// relinearize[v] is set exactly for the variables of relinearize_list and sweep_list, each in
/// one of them once; lagging[v] exactly for those of lagging_list.
void checkMarks(const State& s) {
  std::vector<char> seen(s.vars.size(), 0);
  std::size_t marked = 0;
  for (const auto* list : {&s.relinearize_list, &s.sweep_list})
    for (int v : *list) {
      if (seen[v] || !s.relinearize[v])
        broken("variable " + keyName(s.vars[v].key) + " listed for relinearisation wrongly");
      seen[v] = 1;
    }
  for (char r : s.relinearize) marked += r != 0;
  if (marked != s.relinearize_list.size() + s.sweep_list.size())
    broken("a relinearisation mark without a list entry");
  std::fill(seen.begin(), seen.end(), 0);
  for (int v : s.lagging_list) {
    if (!s.lagging[v]) broken("variable " + keyName(s.vars[v].key) + " listed as lagging but not marked");
    seen[v] = 1;
  }
  for (std::size_t v = 0; v < s.vars.size(); ++v)
    if (s.lagging[v] && !seen[v])
      broken("variable " + keyName(s.vars[v].key) + " marked lagging but not listed");
}

/// Every estimate not marked stale is θ ⊕ δ.
void checkEstimates(const State& s) {
  Eigen::VectorXd diff;
  for (std::size_t v = 0; v < s.vars.size(); ++v) {
    if (s.estimateStale(static_cast<int>(v))) continue;
    const Variable& var = s.vars[v];
    auto expected = var.theta->clone();
    expected->retractInPlace(s.delta.data() + var.offset);
    diff.resize(var.dim);
    expected->local(*var.estimate, diff.data());
    if (!(diff.cwiseAbs().maxCoeff() <= 1e-9))
      broken("the estimate of " + keyName(var.key) + " is neither θ ⊕ δ nor marked stale");
  }
}

}  // namespace

void checkInvariants(const State& s) {
  checkTree(s);
  checkVariables(s);
  checkFactorLists(s);
  checkMarks(s);
  checkEstimates(s);
}

}  // namespace strata::incremental
