#include <algorithm>
#include <chrono>
#include <filesystem>

#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>

namespace strata::fusion {

FeedResult feedDataset(const datasets::EurocDataset& data, const std::string& root, Estimator& estimator,
                       const FeedOptions& options) {
  FeedResult r;
  const std::string imu_file = (std::filesystem::path(root) / "mav0" / "imu0" / "data.csv").string();
  auto timed = [&](const auto& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    r.estimator_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto pushImuUntil = [&](std::int64_t t) {
    for (; r.imu_samples < data.imu.size() && data.imu[r.imu_samples].t_ns <= t; ++r.imu_samples) {
      try {
        timed([&] { estimator.addImu(data.imu[r.imu_samples]); });
      } catch (const InputError& e) {
        throw InputError(std::string(e.what()) + ", " + imu_file);
      }
    }
  };
  std::int64_t last_end = data.imu.empty() ? 0 : data.imu.back().t_ns;
  for (const datasets::LidarScanRef& ref : data.lidar0) {
    if (ref.t_ns > options.t_stop_ns) {
      last_end = std::min(last_end, options.t_stop_ns);
      break;
    }
    if (!data.imu.empty() && ref.t_ns > data.imu.back().t_ns) {
      for (const datasets::LidarScanRef& rest : data.lidar0)
        r.sweeps_after_imu += rest.t_ns >= ref.t_ns && rest.t_ns <= options.t_stop_ns;
      break;
    }
    datasets::LidarScan scan = datasets::readScan(ref);
    pushImuUntil(scan.t_ns + scan.endOffsetNs());
    try {
      timed([&] { estimator.addLidarScan(std::move(scan)); });
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + ", " + ref.scan_path);
    }
    ++r.sweeps;
    if (options.after_sweep) options.after_sweep(r.sweeps);
  }
  pushImuUntil(std::min(last_end, options.t_stop_ns));
  return r;
}

const datasets::GroundTruthState* nearestTruth(const datasets::GroundTruth& gt, std::int64_t t) {
  const auto& s = gt.states;
  if (s.empty()) return nullptr;
  auto it = std::lower_bound(s.begin(), s.end(), t,
                             [](const datasets::GroundTruthState& g, std::int64_t x) { return g.t_ns < x; });
  if (it == s.end()) return &s.back();
  if (it != s.begin() && t - (it - 1)->t_ns < it->t_ns - t) --it;
  return &*it;
}

EstimatorParams datasetParams(const datasets::EurocDataset& data, const std::string& root) {
  EstimatorParams p;
  if (!data.imu_calibration) throw InputError("no imu0/sensor.yaml (IMU noise densities), " + root);
  const ImuParams& cal = data.imu_calibration->params;
  p.imu.gyro_noise_density = cal.gyro_noise_density;
  p.imu.accel_noise_density = cal.accel_noise_density;
  p.imu.gyro_random_walk = cal.gyro_random_walk;
  p.imu.accel_random_walk = cal.accel_random_walk;
  p.imu.T_B_S = cal.T_B_S;
  if (data.lidar0_calibration) p.lidar.T_B_L = data.lidar0_calibration->T_B_L;
  return p;
}

EstimatorState groundTruthStart(const datasets::EurocDataset& data) {
  if (data.imu.empty() || data.ground_truth.states.empty())
    throw InputError("a ground-truth start needs IMU samples and a ground truth");
  const std::int64_t t_first =
      data.lidar0.empty() ? data.imu.front().t_ns : std::max(data.imu.front().t_ns, data.lidar0.front().t_ns);
  const datasets::GroundTruthState* g = nearestTruth(data.ground_truth, t_first);
  return {std::max(g->t_ns, data.imu.front().t_ns), g->state, g->bias};
}

}  // namespace strata::fusion
