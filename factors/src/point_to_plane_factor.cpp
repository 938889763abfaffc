#include <cmath>
#include <stdexcept>
#include <string>

#include <strata/factors/point_to_plane_factor.hpp>

namespace strata {

NoiseModel defaultPointToPlaneNoise() { return NoiseModel::isotropic(1, 0.05).robust(RobustKernel::huber(1.345)); }

namespace {
void validate(const Eigen::Vector3d& p, const Plane& plane, const std::string& who) {
  if (!p.allFinite() || !plane.normal.allFinite() || !std::isfinite(plane.offset))
    throw std::invalid_argument(who + ": non-finite point or plane");
  if (std::abs(plane.normal.norm() - 1.0) > 1e-6)
    throw std::invalid_argument(who + ": plane normal must be unit length, has norm " +
                                std::to_string(plane.normal.norm()));
}
}  // namespace

PointToPlaneFactor::PointToPlaneFactor(Key pose, const Eigen::Vector3d& point_body, const Plane& plane,
                                       const NoiseModel& noise)
    : NoiseModelFactor(noise, {pose}), point_(point_body), plane_(plane) {
  validate(point_, plane_, "PointToPlaneFactor(" + keyName(pose) + ")");
}

PointToPlaneFactor::Residual PointToPlaneFactor::evaluate(const SE3& T_W_B, Jacobian<SE3>* H) const {
  Eigen::Matrix<double, 3, 6> J;
  const Eigen::Vector3d q = T_W_B.act(point_, H ? &J : nullptr, nullptr);
  if (H) *H = plane_.normal.transpose() * J;
  return Residual(plane_.signedDistance(q));
}

PointToPlaneExtrinsicFactor::PointToPlaneExtrinsicFactor(Key pose, Key extrinsic, const Eigen::Vector3d& point_lidar,
                                                         const Plane& plane, const NoiseModel& noise)
    : NoiseModelFactor(noise, {pose, extrinsic}), point_(point_lidar), plane_(plane) {
  validate(point_, plane_, "PointToPlaneExtrinsicFactor(" + keyName(pose) + ", " + keyName(extrinsic) + ")");
}

PointToPlaneExtrinsicFactor::Residual PointToPlaneExtrinsicFactor::evaluate(const SE3& T_W_B, const SE3& T_B_L,
                                                                            Jacobian<SE3>* H_pose,
                                                                            Jacobian<SE3>* H_extrinsic) const {
  Eigen::Matrix<double, 3, 6> J_BL, J_WB;
  const Eigen::Vector3d p_B = T_B_L.act(point_, H_extrinsic ? &J_BL : nullptr, nullptr);
  const Eigen::Vector3d q = T_W_B.act(p_B, H_pose ? &J_WB : nullptr, nullptr);
  if (H_pose) *H_pose = plane_.normal.transpose() * J_WB;
  if (H_extrinsic) *H_extrinsic = plane_.normal.transpose() * T_W_B.rotation().matrix() * J_BL;
  return Residual(plane_.signedDistance(q));
}

}  // namespace strata
