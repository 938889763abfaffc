#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets::sim {
namespace fs = std::filesystem;

bool inAnyWindow(const std::vector<TimeWindow>& windows, double t_s) {
  for (const TimeWindow& w : windows)
    if (w.contains(t_s)) return true;
  return false;
}

namespace {
double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}
}  // namespace

SimulationSummary runSimulation(const Scenario& scenario, const SimConfig& c, std::uint64_t seed,
                                double duration_s, const std::string& out_dir,
                                const std::function<void(double)>& progress) {
  SimulationSummary sum;
  const SplineTrajectory traj(scenario.waypoints, duration_s, c.control_spacing_m, c.rest_s);
  const double run_s = traj.duration();  // rest + flight
  for (std::size_t i = 1; i < scenario.waypoints.size(); ++i)
    sum.path_length_m += (scenario.waypoints[i] - scenario.waypoints[i - 1]).norm();
  sum.max_speed_mps = traj.maxSpeed();
  const fs::path mav0 = fs::path(out_dir) / "mav0";
  // Independent streams per sensor, so that turning one sensor off leaves the others unchanged.
  std::mt19937_64 rng_imu(seed * 4 + 1), rng_lidar(seed * 4 + 2), rng_cam(seed * 4 + 3);

  auto t0 = std::chrono::steady_clock::now();
  const ImuSimulation imu = simulateImu(traj, c.imu, c.start_time_ns, rng_imu);
  sum.imu_samples = imu.samples.size();
  sum.imu_s = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  fs::create_directories(mav0 / "imu0");
  fs::create_directories(mav0 / "state_groundtruth_estimate0");
  writeEurocImu((mav0 / "imu0" / "data.csv").string(), imu.samples);
  writeImuSensorYaml((mav0 / "imu0" / "sensor.yaml").string(), imuCalibration(c.imu));
  writeEurocGroundTruth((mav0 / "state_groundtruth_estimate0" / "data.csv").string(), imu.ground_truth);
  writeSimConfig((fs::path(out_dir) / "sim_config.yaml").string(), c);
  writeTextFile((fs::path(out_dir) / "sim_scenario.yaml").string(),
                "# the simulated scenario (sim::makeScenario); its analytic null space scores the gate\n"
                "scenario: " +
                    scenario.name + "\ndescription: \"" + scenario.description + "\"\n");
  sum.write_s += seconds(t0);

  const auto stamp = [&](double t) {
    return c.start_time_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
  };
  const std::size_t scans =
      c.lidar.enabled ? static_cast<std::size_t>(std::floor(run_s * c.lidar.rate_hz)) : 0;
  const std::size_t frames =
      c.camera.enabled ? static_cast<std::size_t>(std::floor(run_s * c.camera.rate_hz)) + 1 : 0;
  const double total = static_cast<double>(scans + frames) + 1.0;
  if (scans > 0) {
    fs::create_directories(mav0 / "lidar0" / "data");
    std::vector<std::int64_t> stamps;
    for (std::size_t k = 0; k < scans; ++k) {
      const double t = static_cast<double>(k) / c.lidar.rate_hz;
      t0 = std::chrono::steady_clock::now();
      stamps.push_back(stamp(t));
      const LidarScan scan = simulateLidarScan(scenario.scene, traj, c.lidar, t, stamps.back(), rng_lidar);
      sum.lidar_s += seconds(t0);
      if (inAnyWindow(c.lidar.drop, t)) {  // simulated (the generator advances), not written
        stamps.pop_back();
        ++sum.lidar_dropped;
        continue;
      }
      t0 = std::chrono::steady_clock::now();
      writePcd((mav0 / "lidar0" / "data" / (std::to_string(stamps.back()) + ".pcd")).string(), scan);
      sum.write_s += seconds(t0);
      sum.lidar_points += scan.points.size();
      if (progress && k % 20 == 0) progress(static_cast<double>(k) / total);
    }
    writeEurocFrameList((mav0 / "lidar0" / "data.csv").string(), stamps, "pcd");
    writeLidarSensorYaml((mav0 / "lidar0" / "sensor.yaml").string(), lidarCalibration(c.lidar));
    sum.lidar_scans = stamps.size();
  }
  if (frames > 0) {
    fs::create_directories(mav0 / "cam0" / "data");
    std::vector<std::int64_t> stamps;
    for (std::size_t k = 0; k < frames; ++k) {
      const double t = std::min(run_s, static_cast<double>(k) / c.camera.rate_hz);
      t0 = std::chrono::steady_clock::now();
      auto img = renderFisheye(scenario.scene, c.camera, traj.pose(t) * c.camera.T_B_C, rng_cam);
      if (inAnyWindow(c.camera.blank, t)) {  // rendered (the generator advances), written blank
        std::fill(img.begin(), img.end(), static_cast<std::uint8_t>(c.camera.blank_level));
        ++sum.camera_blanked;
      }
      sum.camera_s += seconds(t0);
      t0 = std::chrono::steady_clock::now();
      stamps.push_back(stamp(t));
      writePngGray((mav0 / "cam0" / "data" / (std::to_string(stamps.back()) + ".png")).string(),
                   c.camera.width, c.camera.height, img);
      sum.write_s += seconds(t0);
      if (progress && k % 20 == 0) progress(static_cast<double>(scans + k) / total);
    }
    writeEurocFrameList((mav0 / "cam0" / "data.csv").string(), stamps, "png");
    writeCameraSensorYaml((mav0 / "cam0" / "sensor.yaml").string(), cameraCalibration(c.camera));
    sum.camera_frames = frames;
  }
  return sum;
}

}  // namespace strata::datasets::sim
