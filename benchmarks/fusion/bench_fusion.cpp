// bench_fusion [--scenario NAME]... [--duration S] [--seed N] [--json]
// Per-sweep time of the IMU-centric estimator (frontends/fusion) against LidarOdometry alone
// (frontends/lidar) on the same simulated sweeps, in one run, thread CPU time:
//  - each scenario is simulated in-process (camera off) into a temporary folder and read back once;
//    both sides then get the same in-memory LidarScan objects, the estimator also the IMU samples;
//  - estimator: per sweep, all its calls timed: the IMU samples up to the sweep's end and
//    addLidarScan. A sweep is processed (deskew, registration, gate, smoother update, map) when the
//    IMU covers its end, i.e. inside the next interval's first addImu, so each interval holds one
//    sweep's processing plus one sweep period of IMU propagation. Its own split, from lidarLog()
//    (wall time inside the call): registration vs the rest of the processing (deskew, gate,
//    smoother update, map insertion);
//  - LidarOdometry: every process() timed whole (deskew, downsampling, registration, map), with the
//    estimator's range limits, map and registration parameters and its own default scan voxel rule
//    (halved per sweep while fewer than min_scan_points remain, the estimator's rule and values);
//    constant-velocity prediction, no IMU
//    (what "alone" means). A sweep it fails to register counts its time and is reported lost;
//  - each side's final position error against the ground truth, its first pose put on the truth.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bench_timing.hpp>
#include <cli.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <strata/core/statistics.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/lidar/lidar_odometry.hpp>

using namespace strata;
namespace fs = std::filesystem;

namespace {

struct Times {
  std::vector<double> ms;
  double mean() const {
    double s = 0.0;
    for (double v : ms) s += v;
    return ms.empty() ? 0.0 : s / static_cast<double>(ms.size());
  }
  double p95() const { return ms.empty() ? 0.0 : quantile(ms, 0.95); }
  double max() const { return ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()); }
};

double cpuMs() { return 1e3 * benchmarks::threadCpuSeconds(); }

// The scenario's sweeps and IMU, read from disk once.
struct Input {
  datasets::EurocDataset data;
  std::string root;
  std::vector<datasets::LidarScan> scans;
};

Input simulate(const std::string& scenario, double duration_s, std::uint64_t seed, const fs::path& dir) {
  datasets::sim::SimConfig c;
  c.camera.enabled = false;
  Input in;
  in.root = (dir / scenario).string();
  datasets::sim::runSimulation(datasets::sim::makeScenario(scenario), c, seed, duration_s, in.root);
  in.data = datasets::loadEuroc(in.root);
  if (in.data.lidar0.empty() || in.data.imu.empty() || in.data.ground_truth.states.empty())
    throw std::runtime_error("the simulation wrote no sweeps, IMU or ground truth, " + in.root);
  for (const datasets::LidarScanRef& ref : in.data.lidar0) in.scans.push_back(datasets::readScan(ref));
  return in;
}

struct EstimatorRun {
  Times scan, registration, update;
  int accepted = 0, partial = 0, rejected = 0, failed = 0;
  double final_error_m = 0.0;
};

// The feed of dataset_feed.cpp (per sweep: the IMU up to its end, then the sweep) on the in-memory
// scans, each call timed.
EstimatorRun runEstimator(const Input& in) {
  fusion::EstimatorParams params = fusion::datasetParams(in.data, in.root);
  params.on_message = [](const std::string&) {};
  fusion::Estimator est(params);
  est.initialize(fusion::groundTruthStart(in.data));
  EstimatorRun r;
  std::size_t next_imu = 0;
  for (const datasets::LidarScan& s : in.scans) {
    datasets::LidarScan scan = s;  // copied outside the timing: addLidarScan takes it by value
    const double c0 = cpuMs();
    const std::int64_t end = scan.t_ns + scan.endOffsetNs();
    for (; next_imu < in.data.imu.size() && in.data.imu[next_imu].t_ns <= end; ++next_imu)
      est.addImu(in.data.imu[next_imu]);
    est.addLidarScan(std::move(scan));
    r.scan.ms.push_back(cpuMs() - c0);
  }
  for (const fusion::LidarRecord& l : est.lidarLog()) {
    if (!l.gated) continue;
    r.registration.ms.push_back(l.registration_ms);
    // update_ms is the whole processing of the sweep (it includes the registration).
    r.update.ms.push_back(l.update_ms - l.registration_ms);
    r.accepted += l.outcome == GateOutcome::kAccept;
    r.partial += l.outcome == GateOutcome::kPartial;
    r.rejected += l.outcome == GateOutcome::kReject;
    r.failed += !l.registered;
  }
  r.final_error_m =
      datasets::driftFromStart(datasets::toTrajectory(in.data.ground_truth.states), est.trajectory()).final_m;
  return r;
}

struct OdometryRun {
  Times scan;
  int failed = 0;
  double final_error_m = 0.0, mean_points = 0.0;
};

OdometryRun runOdometry(const Input& in) {
  const fusion::EstimatorParams e = fusion::datasetParams(in.data, in.root);
  lidar::LidarOdometryParams p;
  p.min_range_m = e.lidar.min_range_m;
  p.max_range_m = e.lidar.max_range_m;
  p.map = e.lidar.map;
  p.registration = e.lidar.registration;
  lidar::LidarOdometry odo(p);
  OdometryRun r;
  datasets::Trajectory poses;  // T_map_B of every registered sweep
  for (const datasets::LidarScan& scan : in.scans) {
    const double c0 = cpuMs();
    try {
      const lidar::LidarOdometryResult res = odo.process(scan);
      poses.push_back({res.t_ns, res.T_map_sensor * e.lidar.T_B_L.inverse()});
      r.mean_points += res.registered_points;
    } catch (const std::runtime_error&) {  // too few correspondences: the sweep is lost
      ++r.failed;
    }
    r.scan.ms.push_back(cpuMs() - c0);
  }
  if (poses.empty()) throw std::runtime_error("LidarOdometry registered no sweep, " + in.root);
  r.mean_points /= static_cast<double>(poses.size());
  r.final_error_m =
      datasets::driftFromStart(datasets::toTrajectory(in.data.ground_truth.states), poses).final_m;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Per-sweep time of the fusion estimator against LidarOdometry alone on the same simulated sweeps"};
  std::vector<std::string> scenarios{"room", "elevator_shaft"};
  double duration_s = 20.0;
  std::uint64_t seed = 7;
  bool json = false;
  app.add_option("--scenario", scenarios, "simulated scenarios (repeatable)")->capture_default_str();
  app.add_option("--duration", duration_s, "simulated seconds per scenario")->capture_default_str();
  app.add_option("--seed", seed, "simulator seed")->capture_default_str();
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(duration_s > 0.0)) throw examples::BadInput("must be > 0", "--duration");
    const auto names = datasets::sim::scenarioNames();
    for (const std::string& s : scenarios)
      if (std::find(names.begin(), names.end(), s) == names.end())
        throw examples::BadInput("unknown scenario '" + s + "'", "--scenario");
    const fs::path dir = fs::temp_directory_path() / ("bench_fusion_" + std::to_string(getpid()));
    struct Cleanup {
      fs::path d;
      ~Cleanup() {
        std::error_code ec;
        fs::remove_all(d, ec);
      }
    } cleanup{dir};
    examples::JsonObject out;
    std::printf(
        "thread CPU time per sweep (ms); estimator = all its calls per sweep (IMU + sweep), split (wall "
        "time) "
        "from its lidarLog\n");
    std::printf("%-15s %5s | %-20s | %-13s | %-20s | %6s | %-15s\n", "scenario", "sweeps",
                "estimator mean/p95/max", "reg / rest", "odometry mean/p95/max", "ratio",
                "final err est/odo");
    for (const std::string& name : scenarios) {
      const Input in = simulate(name, duration_s, seed, dir);
      const EstimatorRun e = runEstimator(in);
      const OdometryRun o = runOdometry(in);
      const double ratio = e.scan.mean() / o.scan.mean();
      std::printf(
          "%-15s %6zu | %6.2f %6.2f %6.2f | %5.2f / %5.2f | %6.2f %6.2f %6.2f | %6.2f | %6.3f / %6.3f m\n",
          name.c_str(), in.scans.size(), e.scan.mean(), e.scan.p95(), e.scan.max(), e.registration.mean(),
          e.update.mean(), o.scan.mean(), o.scan.p95(), o.scan.max(), ratio, e.final_error_m,
          o.final_error_m);
      std::printf(
          "  estimator: gate accept %d, partial %d, reject %d, registration failed %d;"
          " odometry: %.0f points per sweep, %d sweeps lost\n",
          e.accepted, e.partial, e.rejected, e.failed, o.mean_points, o.failed);
      examples::JsonObject j;
      j.add("sweeps", in.scans.size())
          .add("estimator_mean_ms", e.scan.mean())
          .add("estimator_p95_ms", e.scan.p95())
          .add("estimator_max_ms", e.scan.max())
          .add("registration_mean_ms", e.registration.mean())
          .add("rest_of_processing_mean_ms", e.update.mean())
          .add("odometry_mean_ms", o.scan.mean())
          .add("odometry_p95_ms", o.scan.p95())
          .add("odometry_max_ms", o.scan.max())
          .add("ratio_estimator_odometry", ratio)
          .add("estimator_final_error_m", e.final_error_m)
          .add("odometry_final_error_m", o.final_error_m)
          .add("odometry_lost_sweeps", o.failed)
          .add("odometry_mean_scan_points", o.mean_points);
      out.add(name, j.json());
      std::fflush(stdout);
    }
    if (json) std::cout << out.str() << "\n";
    return 0;
  });
}
