// One-pose-at-a-time replay of a pose-graph file, the way an online SLAM system meets it: poses in
// increasing id, each with all the edges whose newest pose it is, and an initial guess composed
// from the current estimate of an earlier pose (the odometry chain when the previous id is a
// neighbour). Drives IncrementalSmoother and FixedLagSmoother on the benchmark graphs.
#pragma once

#include <cstddef>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/values.hpp>
#include <strata/factors/pose_graph_io.hpp>

namespace strata::datasets {

class PoseGraphReplay {
 public:
  struct Step {
    Key pose = 0;
    FactorGraph factors;  ///< the edges whose newest pose is `pose` (+ the gauge prior at step 0)
    Values values;        ///< `pose` with its initial guess
    /// Edges of this step that reach a pose no longer in the estimate (fixed-lag replays drop them).
    int dropped_edges = 0;
  };

  /// The first pose gets a prior at its file value (identity without vertices) with this standard
  /// deviation on every tangent component: the gauge, which the batch solver fixes instead.
  /// Throws InputError when a pose has no edge to an earlier one (it could not be initialised).
  explicit PoseGraphReplay(const PoseGraphFile& file, double prior_sigma = 1e-4);
  /// The replay refers to the file: it must outlive the replay.
  PoseGraphReplay(PoseGraphFile&&, double = 1e-4) = delete;

  std::size_t numSteps() const { return poses_.size(); }
  /// Step i against the current `estimate` (which holds poses 0 … i−1, or the ones a fixed-lag
  /// window kept: edges to the others are dropped and counted).
  Step step(std::size_t i, const Values& estimate) const;
  /// The earlier poses that step i's edges reach, each once: all that step(i, ·) reads of the
  /// estimate.
  std::vector<Key> earlierPoses(std::size_t i) const;
  /// The file's between factors (no prior): the error figures are measured on these.
  const FactorGraph& fileFactors() const { return file_factors_; }

 private:
  const PoseGraphFile& file_;
  double prior_sigma_;
  std::vector<Key> poses_;
  std::vector<std::vector<std::size_t>> edges_at_;  // edge indices per step
  FactorGraph file_factors_;
};

}  // namespace strata::datasets
