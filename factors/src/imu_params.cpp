#include <cmath>
#include <stdexcept>
#include <strata/factors/imu_params.hpp>

namespace strata {

namespace {
void requireNonNegative(double v, const char* name) {
  if (!(std::isfinite(v) && v >= 0.0))
    throw std::invalid_argument(std::string("ImuParams.") + name + " must be finite and >= 0, got " +
                                std::to_string(v));
}
}  // namespace

void ImuParams::validate() const {
  if (!gravity.allFinite()) throw std::invalid_argument("ImuParams.gravity is not finite");
  requireNonNegative(gyro_noise_density, "gyro_noise_density");
  requireNonNegative(accel_noise_density, "accel_noise_density");
  requireNonNegative(gyro_random_walk, "gyro_random_walk");
  requireNonNegative(accel_random_walk, "accel_random_walk");
  requireNonNegative(integration_noise_density, "integration_noise_density");
  requireNonNegative(reintegration_gyro_bias, "reintegration_gyro_bias");
  requireNonNegative(reintegration_accel_bias, "reintegration_accel_bias");
  if (!earth_rate.allFinite()) throw std::invalid_argument("ImuParams.earth_rate is not finite");
  if (!T_B_S.translation().allFinite() || !T_B_S.quaternion().coeffs().allFinite())
    throw std::invalid_argument("ImuParams.T_B_S is not finite");
  if (max_sample_gap_ns <= 0)
    throw std::invalid_argument("ImuParams.max_sample_gap_ns must be > 0, got " + std::to_string(max_sample_gap_ns));
}

}  // namespace strata
