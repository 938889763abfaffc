// Pose-graph files: g2o (VERTEX_SE2, EDGE_SE2, VERTEX_SE3:QUAT, EDGE_SE3:QUAT, FIX) and TORO
// (VERTEX2, EDGE2, VERTEX3, EDGE3), read into between factors on X(id).
//
// Information matrices are read the way GTSAM 4.3 reads them, so that errors compare with its
// figures: g2o EDGE_SE3:QUAT stores the upper triangle in [t; r] order and is permuted to our
// [r; t]; TORO EDGE3's 21 numbers are used as given on [r; t]; TORO EDGE2's six numbers (upper
// triangle, row-major) are a covariance, g2o EDGE_SE2's an information matrix.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/se2.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/values.hpp>

namespace strata {

template <class T>
struct PoseEdge {
  std::uint64_t from, to;
  T measured;
  Eigen::Matrix<double, T::kDim, T::kDim> information;  // our tangent order
  int line;                                             // where it was read
};

struct PoseGraphFile {
  bool is3d = false;
  std::vector<PoseEdge<SE2>> edges2;
  std::vector<PoseEdge<SE3>> edges3;
  /// Vertices as read; empty when the file had none (initialGuess() then composes odometry).
  Values vertices;
  std::set<Key> fixed;  // FIX lines
  /// TORO EQUIV lines (two ids naming one place), ignored as GTSAM does.
  int ignored_equivalences = 0;
  std::string path;

  std::size_t numEdges() const { return is3d ? edges3.size() : edges2.size(); }
  /// Between factors on X(id), one per edge, in file order.
  FactorGraph factors() const;
  /// Every pose id an edge or vertex mentions, sorted.
  std::vector<Key> poseKeys() const;
  /// The file's vertices; where there are none, the odometry chain: a breadth-first spanning tree
  /// from the smallest id composing the measured edges (also for poses the vertices miss).
  /// Poses not connected to the smallest id are absent from the result.
  Values initialGuess() const;
  /// Poses with no path of edges to `anchor`.
  std::vector<Key> unreachableFrom(Key anchor) const;
};

/// Throws InputError("<what>, <file>:<line>") on a malformed or unsupported line, a non-finite
/// number, a zero quaternion, a non-positive-definite information matrix, or an edge between
/// unknown poses when the file has vertices.
PoseGraphFile readPoseGraph(const std::string& path);

/// Writes `values` as vertices and the file's edges (information back in g2o order) in g2o format.
void writeG2o(const std::string& path, const PoseGraphFile& file, const Values& values);

}  // namespace strata
