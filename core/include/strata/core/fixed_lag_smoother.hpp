// Fixed-lag smoother: batch nonlinear least squares (optimize) over a sliding window of states;
// the states that leave the window are marginalised (Schur complement) into one
// LinearizedPriorFactor on their Markov blanket, frozen at the estimate of the moment they leave.
// The window holds either the newest `max_states` distinct time stamps or every variable within
// `lag_ns` of the newest stamp, so the number of variables and factors, and the cost per update,
// stay bounded over an unbounded run.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/values.hpp>

namespace strata {

struct FixedLagSmootherParams {
  /// Window by count: keep the variables of the newest this many distinct time stamps (0: off).
  int max_states = 0;
  /// Window by time: keep the variables stamped within this many ns of the newest stamp (0: off).
  /// With both set, a variable leaves when either rule says so.
  std::int64_t lag_ns = 0;
  OptimizerParams optimizer;
  /// Levenberg-Marquardt: start each update's damping where the previous update's ended (at most
  /// optimizer.lambda_initial, at least 1e-16) instead of at lambda_initial. The window is the
  /// previous optimum plus one predicted state, so the Gauss-Newton step is good from the first
  /// iteration; restarting at lambda_initial spends most iterations only shrinking λ (λ falls at
  /// most 3× per accepted step). The trade: restarting damps every update, which also holds
  /// directions that only weak or inconsistent factors observe; warm-started, the window converges
  /// fully along them (in the estimator's elevator shaft, with the vertical withheld from the
  /// LiDAR, the height then runs away), so it is off by default. A step that fails still raises λ
  /// as usual.
  bool warm_start_damping = false;
};

struct FixedLagUpdateResult {
  std::vector<Key> marginalized;  ///< variables that left the window in this update
  int num_variables = 0;          ///< in the window after the update
  int num_factors = 0;            ///< including the marginal prior
  int prior_dim = 0;              ///< residual rows of the marginal prior (0: none)
  double error = 0.0;             ///< window cost after the optimisation (before marginalising)
  int iterations = 0;
  double optimize_s = 0.0, marginalize_s = 0.0, total_s = 0.0;
};

class FixedLagSmoother {
 public:
  /// Throws std::invalid_argument when neither window rule is set or one is negative.
  explicit FixedLagSmoother(const FixedLagSmootherParams& params);

  /// Adds the factors and variables, optimises the window and marginalises what left it.
  /// `timestamps` (ns) may stamp any new variable; a new variable without a stamp gets the newest
  /// stamp of this update, or, when the update has none, the last stamp + 1 (so with a count
  /// window and no stamps, each update is one state). Throws ValuesError on a new variable that
  /// exists already, a stamp for an unknown variable, or a factor on a variable not in the window
  /// (never added, or already marginalised); the smoother is unchanged when it throws.
  FixedLagUpdateResult update(const FactorGraph& new_factors, const Values& new_values,
                              const std::map<Key, std::int64_t>& timestamps = {});

  const Values& estimate() const { return values_; }
  template <class T>
  const T& estimate(Key k) const {
    return values_.at<T>(k);
  }
  /// The window's factors, the marginal prior last (the problem the smoother solves).
  const FactorGraph& factors() const { return graph_; }
  const std::map<Key, std::int64_t>& timestamps() const { return stamps_; }

 private:
  std::vector<Key> keysLeavingWindow() const;

  FixedLagSmootherParams params_;
  FactorGraph graph_;
  Values values_;
  std::map<Key, std::int64_t> stamps_;
  std::int64_t last_stamp_ = -1;
  bool has_stamp_ = false;
  double last_lambda_ = 0.0;  // LM's damping at the end of the last update (0: none yet)
};

}  // namespace strata
