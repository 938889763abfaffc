// IMU model parameters: gravity, continuous-time noise densities (as Kalibr / EuRoC `sensor.yaml`
// state them), the body-from-IMU extrinsic and an optional Earth rate for Coriolis terms.
#pragma once

#include <cstdint>
#include <string>

#include <strata/core/se3.hpp>

namespace strata {

struct ImuParams {
  /// Gravity in the world frame W (Z up: (0, 0, −9.81); a Z-down world: (0, 0, +9.81)).
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);
  /// White-noise densities: rad/s/√Hz and m/s²/√Hz.
  double gyro_noise_density = 0.0;
  double accel_noise_density = 0.0;
  /// Bias random walks (bias diffusion): rad/s²/√Hz and m/s³/√Hz.
  double gyro_random_walk = 0.0;
  double accel_random_walk = 0.0;
  /// Uncertainty of the position integration itself, m/s/√Hz: adds σ²·dt to the position block
  /// per sample (GTSAM's integrationCovariance). Zero keeps the pure sensor-noise model.
  double integration_noise_density = 0.0;
  /// T_B_S: pose of the IMU sensor frame S in the body frame B (EuRoC's T_BS). Measurements are
  /// rotated into B, and a lever arm adds the centripetal term ω×(ω×p_B_S).
  SE3 T_B_S;
  /// Earth rotation rate in W (rad/s), for Coriolis terms; zero disables them.
  Vector3 earth_rate = Vector3::Zero();
  /// Two consecutive samples further apart than this are a gap (an input error).
  std::int64_t max_sample_gap_ns = 100'000'000;
  /// Bias changes (norm, from the bias the deltas were integrated with) above which the first-order
  /// correction is no longer trusted and the deltas are re-integrated.
  double reintegration_gyro_bias = 5e-3;   // rad/s
  double reintegration_accel_bias = 5e-2;  // m/s²

  /// Throws std::invalid_argument naming the first field that is negative, NaN or inconsistent.
  void validate() const;
};

}  // namespace strata
