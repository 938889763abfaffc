// The IMU bias variable B(i): a plain 6-vector [gyro bias (rad/s); accel bias (m/s²)], both in the
// IMU sensor frame, so that the solver treats it as a vector space (b ⊕ δ = b + δ).
#pragma once

#include <Eigen/Core>

namespace strata {

using ImuBias = Eigen::Matrix<double, 6, 1>;

inline ImuBias makeImuBias(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  ImuBias b;
  b << gyro, accel;
  return b;
}
inline auto gyroBias(const ImuBias& b) { return b.head<3>(); }
inline auto accelBias(const ImuBias& b) { return b.tail<3>(); }

}  // namespace strata
