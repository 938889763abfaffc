// Kalibr / EuRoC imu `sensor.yaml`: noise densities, random walks, rate and T_BS into ImuParams.
#pragma once

#include <string>

#include <strata/factors/imu_params.hpp>

namespace strata::frontends {

struct ImuSensorConfig {
  ImuParams params;
  double rate_hz = 0.0;
};

/// Reads `gyroscope_noise_density`, `gyroscope_random_walk`, `accelerometer_noise_density`,
/// `accelerometer_random_walk`, `rate_hz` and `T_BS` (4×4, row-major `data`). The OpenCV
/// `%YAML:1.0` first line is accepted. Missing or invalid fields are InputError naming the file
/// and the key. Gravity keeps the ImuParams default (Z up).
ImuSensorConfig readImuSensorYaml(const std::string& path);

}  // namespace strata::frontends
