// Unprojection with its Jacobian, for any camera model of strata/factors/camera/.
//
// The models depend on the direction of a point only, π(s·p) = π(p) for s > 0, so Jπ(b)·b = 0:
// the rows of Jπ span the tangent plane of the unit sphere at the bearing b. The bearing b(uv)
// obeys π(b(uv)) = uv and bᵀb = 1, hence Jπ·J_b = I and bᵀJ_b = 0, solved by
//   J_b = Jπᵀ (Jπ Jπᵀ)⁻¹   (the pseudo-inverse; the implicit function theorem on the sphere).
// Jπ Jπᵀ is singular only where the model folds, where unproject() fails already.
#pragma once

#include <Eigen/LU>
#include <cmath>
#include <optional>

#include <strata/factors/camera/pinhole_camera.hpp>

namespace strata {

template <class Camera>
std::optional<Eigen::Vector3d> unprojectWithJacobian(const Camera& camera, const Vector2& uv,
                                                     Eigen::Matrix<double, 3, 2>* H = nullptr) {
  const auto b = camera.unproject(uv);
  if (!b || !H) return b;
  Vector2 again;
  Matrix23 J;
  if (!camera.project(*b, again, &J)) return std::nullopt;
  const Eigen::Matrix2d JJt = J * J.transpose();
  const double det = JJt.determinant();
  if (!(std::abs(det) > 1e-12 * JJt.squaredNorm())) return std::nullopt;
  *H = J.transpose() * JJt.inverse();
  return b;
}

}  // namespace strata
