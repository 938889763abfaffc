// Marginalisation of variables out of a factor graph by Schur complement (the "marginal factor"
// of fixed-lag smoothers: Sibley et al., "Sliding window filter", JFR 2010; Leutenegger et al.,
// OKVIS, IJRR 2015).
//
// The factors touching the variables M to remove are linearised at `values`; with B their Markov
// blanket (the other variables of those factors) and the dense normal equations of those factors
//   [H_mm H_mb; H_bm H_bb], [g_m; g_b]   (H = Σ AᵀA, g = Σ Aᵀb),
// the marginal on B is H' = H_bb − H_bm H_mm⁺ H_mb, g' = g_b − H_bm H_mm⁺ g_m, returned as one
// LinearizedPriorFactor frozen at the current values of B. H_mm⁺ is the pseudo-inverse (eigen-
// decomposition, relative threshold): a direction of M no factor constrains has H_bm·v = 0 (H is
// positive semi-definite), so it carries nothing to B and is dropped rather than failing. Any
// variable can be removed, not only leaves of an elimination tree. Robust factors enter with
// their IRLS weights at `values` (the weight is frozen in the prior with the linearisation).
#pragma once

#include <memory>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/linearized_prior_factor.hpp>
#include <strata/core/values.hpp>

namespace strata {

struct MarginalizationResult {
  /// The factors that touch no removed variable, followed by `prior` (if any).
  FactorGraph graph;
  /// The marginal on the blanket; null when the removed variables share no factor with the rest
  /// (or those factors carry no information to it).
  std::shared_ptr<LinearizedPriorFactor> prior;
  /// Keys of the prior, sorted.
  std::vector<Key> blanket;
  /// Number of factors replaced by the prior.
  int factors_removed = 0;
};

/// Throws ValuesError naming the key when a key to marginalise is absent from `values` or from
/// every factor of `graph`, or when a factor touching it has a key missing from `values`.
MarginalizationResult marginalize(const FactorGraph& graph, const Values& values,
                                  const std::vector<Key>& keys_to_marginalize);

}  // namespace strata
