// Point-to-plane factors for LiDAR: a point p measured in the sensor frame lies on a map plane
// {x : nᵀx + d = 0} (unit normal n, offset d, in the map/world frame W).
//
//   PointToPlaneFactor:          r = nᵀ(R p + t) + d,  T_W_B = (R, t), p in B.
//   PointToPlaneExtrinsicFactor: r = nᵀ(T_W_B · T_B_L · p_L) + d, p in L, on X(i) and E(k).
//
// Jacobians (right perturbation, [ω; ρ]; SE3::act gives ∂(T p)/∂δ = [−R p^, R]):
//   ∂r/∂δ_WB = nᵀ [−R p^, R]
//   ∂r/∂δ_BL = nᵀ R_WB [−R_BL p_L^, R_BL]
// Default noise: σ = 5 cm along the normal with a Huber kernel at 1.345 σ, since correspondences
// from nearest-neighbour plane fits contain outliers.
#pragma once

#include <Eigen/Core>
#include <string>

#include <strata/core/factor.hpp>
#include <strata/core/se3.hpp>

namespace strata {

/// A plane nᵀx + d = 0 with unit normal n.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double signedDistance(const Eigen::Vector3d& x) const { return normal.dot(x) + offset; }
};

/// σ = 0.05 m, Huber k = 1.345.
NoiseModel defaultPointToPlaneNoise();

class PointToPlaneFactor final : public NoiseModelFactor<1, SE3> {
 public:
  /// Throws std::invalid_argument when the normal is not unit length (|‖n‖ − 1| > 1e-6) or any
  /// input is not finite.
  PointToPlaneFactor(Key pose, const Eigen::Vector3d& point_body, const Plane& plane,
                     const NoiseModel& noise = defaultPointToPlaneNoise());

  Residual evaluate(const SE3& T_W_B, Jacobian<SE3>* H) const override;

  const Eigen::Vector3d& point() const { return point_; }
  const Plane& plane() const { return plane_; }
  std::string name() const override { return "PointToPlaneFactor"; }

 private:
  Eigen::Vector3d point_;
  Plane plane_;
};

class PointToPlaneExtrinsicFactor final : public NoiseModelFactor<1, SE3, SE3> {
 public:
  PointToPlaneExtrinsicFactor(Key pose, Key extrinsic, const Eigen::Vector3d& point_lidar, const Plane& plane,
                              const NoiseModel& noise = defaultPointToPlaneNoise());

  Residual evaluate(const SE3& T_W_B, const SE3& T_B_L, Jacobian<SE3>* H_pose,
                    Jacobian<SE3>* H_extrinsic) const override;

  const Eigen::Vector3d& point() const { return point_; }
  const Plane& plane() const { return plane_; }
  std::string name() const override { return "PointToPlaneExtrinsicFactor"; }

 private:
  Eigen::Vector3d point_;
  Plane plane_;
};

}  // namespace strata
