// The IMU-only prediction benchmark of issue 4: from the ground-truth state and biases at t_i,
// predict the state at t_i + horizon from the IMU alone, for every ground-truth time, and report
// the median and 95th percentile of the rotation and position errors.
#pragma once

#include <cstdint>
#include <vector>

#include <strata/factors/imu_params.hpp>
#include <strata/factors/imu_preintegrator.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>

namespace strata::imu {

struct PredictionErrorStats {
  std::size_t count = 0;
  double rot_median_deg = 0.0, rot_p95_deg = 0.0;
  double pos_median_m = 0.0, pos_p95_m = 0.0;
  std::vector<double> rot_deg, pos_m;  ///< per start time
};

/// The target time is the ground-truth stamp nearest t_i + horizon (within 10 ms); start states
/// whose target falls outside the IMU or ground-truth span are skipped. Needs ground truth with
/// velocity and bias; throws InputError otherwise.
PredictionErrorStats evaluateImuPrediction(const std::vector<ImuSample>& imu, const datasets::GroundTruth& gt,
                                           const ImuParams& params, std::int64_t horizon_ns = 1'000'000'000,
                                           ImuInterpolation mode = ImuInterpolation::kZeroOrderHold);

}  // namespace strata::imu
