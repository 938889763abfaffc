// Reading and writing the BAL text format (grail.cs.washington.edu/projects/bal): a header
// `cameras points observations`, one `camera point u v` line per observation, then 9 numbers per
// camera (Rodrigues rotation r, translation t, f, k1, k2: P = R(r) X + t) and 3 per point.
#pragma once

#include <string>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/values.hpp>
#include <strata/factors/bal_camera.hpp>

namespace strata {

struct BalObservation {
  int camera, point;
  Eigen::Vector2d uv;
};

struct BalProblem {
  std::vector<Vector9> cameras;  ///< BAL's 9 numbers each
  std::vector<Vector3> points;
  std::vector<BalObservation> observations;
};

/// Throws InputError naming the file and line for a malformed file, an index out of range, or a
/// non-finite number.
BalProblem readBal(const std::string& path);
void writeBal(const std::string& path, const BalProblem& problem);

/// BAL's 9 numbers ↔ a BalCamera (the rotation converted from Rodrigues' vector).
BalCamera balCameraFromParams(const Vector9& params);
Vector9 balCameraToParams(const BalCamera& camera);

/// Keys: camera i is X(i), point j is L(j).
FactorGraph balGraph(const BalProblem& problem);
Values balValues(const BalProblem& problem);
/// The problem with the cameras and points of `values` (for writing a solution).
BalProblem balWithValues(const BalProblem& problem, const Values& values);

}  // namespace strata
