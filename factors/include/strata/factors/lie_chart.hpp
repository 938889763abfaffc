// The error chart of a group type for prior and between residuals, chosen so that graph errors
// equal GTSAM's on the same file (CONVENTIONS.md):
//   SE3, SO3: the full logarithm of the error transform E.
//   SE2: (x, y, θ) of E with θ wrapped to (−π, π] (GTSAM's Pose2 chart, not the SE(2) log).
// `residual(E, C)` returns the chart coordinates and C = d residual / d δ for E·Exp(δ) at δ = 0.
#pragma once

#include <strata/core/se2.hpp>
#include <strata/core/se3.hpp>

namespace strata {

template <class T>
struct LieChart;

template <>
struct LieChart<SE3> {
  static Vector6 residual(const SE3& E, Matrix6* C) { return E.log(C); }
};

template <>
struct LieChart<SO3> {
  static Vector3 residual(const SO3& E, Matrix3* C) { return E.log(C); }
};

template <>
struct LieChart<SE2> {
  static Eigen::Vector3d residual(const SE2& E, Eigen::Matrix3d* C) {
    // E·Exp(δ) = (t_E + R_E ρ + O(δ²), θ_E + δθ).
    if (C) {
      C->setIdentity();
      C->topLeftCorner<2, 2>() = E.rotation().matrix();
    }
    return {E.x(), E.y(), wrapAngle(E.theta())};
  }
};

}  // namespace strata
