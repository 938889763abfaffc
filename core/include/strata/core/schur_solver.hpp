// Levenberg-Marquardt with the Schur complement over landmarks (the "reduced camera system" of
// bundle adjustment; Triggs et al., "Bundle Adjustment — A Modern Synthesis", 2000, §6.1; Ceres'
// SPARSE_SCHUR). Variables chosen by `eliminate` (landmarks L(j) / inverse depths D(j)) are solved
// first: with H = [[U, W], [Wᵀ, V]] and V block diagonal (each factor touches at most one
// eliminated variable),
//   S = U − W V⁻¹ Wᵀ,   S δ_c = −g_c + W V⁻¹ g_l,   δ_l = V⁻¹(−g_l − Wᵀ δ_c),
// so the sparse Cholesky only sees the cameras/poses. It uses the same factor linearisation, the
// same LM damping (Marquardt's diag(H), Nielsen's λ rule) and the same stopping rules as
// optimize(), so the two solvers give the same iterates up to rounding.
#pragma once

#include <functional>

#include <strata/core/optimizer.hpp>

namespace strata {

/// Keys with this symbol are eliminated ('l' landmarks, 'd' inverse depths).
std::function<bool(Key)> eliminateSymbols(const std::string& symbols = "ld");

/// LM on `graph` eliminating the variables for which `eliminate(key)` holds. Throws
/// std::invalid_argument when a factor touches two eliminated variables (V would not be block
/// diagonal). Uses params' LM settings, tolerances, `fixed` and `verbose`; the reduced system is
/// solved densely up to linear_solver.dense_max_dim unknowns, with CHOLMOD (AMD ordering) above.
/// Requires x ⊕ δ ⊕ (−δ) = x, true of every strata variable (Lie groups and vectors), because a
/// rejected step is undone in place instead of copying all variables.
OptimizerResult optimizeSchur(const FactorGraph& graph, const Values& initial, const OptimizerParams& params,
                              const std::function<bool(Key)>& eliminate = eliminateSymbols());

}  // namespace strata
