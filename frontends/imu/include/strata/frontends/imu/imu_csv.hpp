// Readers for the EuRoC ASL IMU csv and for ground-truth state csv files (EuRoC
// `state_groundtruth_estimate0/data.csv` or the OpenVINS `ov_data/euroc_mav/*.csv` layout; both
// are `t, p, q(w x y z), [v, b_g, b_a]`). Errors are InputError naming file and line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <strata/factors/imu_bias.hpp>
#include <strata/factors/imu_nav_state.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata::frontends {

/// `#timestamp [ns], w_x, w_y, w_z [rad/s], a_x, a_y, a_z [m/s²]`. Checks that the stamps are
/// strictly increasing and the values finite.
std::vector<ImuSample> readEurocImuCsv(const std::string& path);

struct GroundTruthState {
  std::int64_t t_ns = 0;
  NavState state;  ///< T_W_B and v_W
  ImuBias bias = ImuBias::Zero();
};

struct GroundTruth {
  std::vector<GroundTruthState> states;
  bool has_velocity = false;
  bool has_bias = false;
  std::string layout;  ///< "euroc", "openvins" or "pose-only"
};

/// Ground truth with 8 (t, p, q), 11 (+ v) or 17 (+ b_g, b_a) columns. The timestamp is ns, or
/// seconds when it has a decimal point. Quaternions are normalised.
GroundTruth readGroundTruthCsv(const std::string& path);

}  // namespace strata::frontends
