// Feeds a loaded EuRoC-layout dataset to an Estimator in time order: per sweep, the IMU samples up
// to its end, then the sweep; the remaining IMU at the end. One loop for the program and the tests.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>

#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/fusion/estimator.hpp>

namespace strata::fusion {

struct FeedOptions {
  /// Sweeps stamped after this are not fed (nor the IMU after the last fed one).
  std::int64_t t_stop_ns = std::numeric_limits<std::int64_t>::max();
  /// Called after each sweep with the number fed so far.
  std::function<void(std::size_t)> after_sweep;
};

struct FeedResult {
  std::size_t sweeps = 0, imu_samples = 0;
  /// Sweeps that start after the last IMU sample (the IMU stream ended early): never processable,
  /// so not read. With Estimator::pendingScans() (fed, but not covered by the IMU) they are what
  /// an early end of the IMU left out.
  std::size_t sweeps_after_imu = 0;
  double estimator_s = 0.0;  ///< wall time inside addImu / addLidarScan (reading excluded)
};

/// InputError from the estimator is re-thrown with the file it came from (imu0/data.csv or the
/// sweep's file) appended.
FeedResult feedDataset(const datasets::EurocDataset& data, const std::string& root, Estimator& estimator,
                       const FeedOptions& options = {});

/// The ground-truth state nearest to t (null when there is none).
const datasets::GroundTruthState* nearestTruth(const datasets::GroundTruth& gt, std::int64_t t);

/// EstimatorParams from a dataset's imu0 / lidar0 sensor.yaml (noise densities, T_B_S, T_B_L);
/// InputError naming the folder without imu0/sensor.yaml.
EstimatorParams datasetParams(const datasets::EurocDataset& data, const std::string& root);

/// The initial state from the ground truth at the first sweep's start (or the first IMU sample).
EstimatorState groundTruthStart(const datasets::EurocDataset& data);

}  // namespace strata::fusion
