// bench_long_run [--scenario NAME] [--duration S] [--seed N] [--bin S] [--gate on|off] [--json]
// The fusion estimator (frontends/fusion) over a long simulated run, fed in process: whether its
// per-update time and its memory stay flat (issue 21). No files: the simulator's IMU is generated
// up front (as `simulate` does) and each sweep is simulated just before it is fed, so a 3600 s run
// needs no 36 000 .pcd files. With the same scenario, duration and seed, the IMU and sweeps are
// those `simulate --no-camera` writes (the .pcd files round the points to float).
//
// Per bin of --bin seconds of data:
//  - per-update time: thread CPU time of the estimator's calls per sweep (the IMU samples up to the
//    sweep's end, then addLidarScan, which processes it: deskew, registration, gate, smoother,
//    map), median / p99 / max;
//  - memory at the bin's end: resident set size, and the heap in use (mallinfo2) minus what was in
//    use before the estimator was made (the simulated IMU and ground truth), split into the
//    estimator's run-long records, O(run) by design (trajectory(), lidarLog(), gate().log(): what
//    vlio_run writes out; counted from their containers' capacities, as malloc's chunks) and
//    everything else;
//  - the map's points and the smoother's window (factors), which must saturate.
// A progress line per bin goes to stderr.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <bench_memory.hpp>
#include <bench_timing.hpp>
#include <chrono>
#include <cli.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <strata/core/statistics.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>

using namespace strata;

namespace {

// The heap a request of n bytes takes as glibc malloc counts it in mallinfo2: a chunk of n plus its
// 8-byte header, rounded up to 16, at least 32 bytes (none for no request).
std::size_t chunk(std::size_t n) { return n == 0 ? 0 : std::max<std::size_t>(32, (n + 8 + 15) / 16 * 16); }
// A std::string's heap beyond the object (libstdc++ keeps up to 15 characters inline).
std::size_t stringHeap(const std::string& s) { return s.capacity() > 15 ? chunk(s.capacity() + 1) : 0; }
template <class T>
std::size_t vectorHeap(const std::vector<T>& v) {
  return chunk(v.capacity() * sizeof(T));
}

// What the estimator keeps per state or per sweep for the whole run, by design.
std::size_t recordBytes(const fusion::Estimator& est) {
  std::size_t b = vectorHeap(est.trajectory()) + vectorHeap(est.lidarLog()) + vectorHeap(est.gate().log());
  for (const fusion::LidarRecord& r : est.lidarLog()) b += stringHeap(r.note);
  for (const GateRecord& r : est.gate().log())
    b += vectorHeap(r.withheld) + stringHeap(r.source) + stringHeap(r.reason);
  return b;
}

constexpr double kMiB = 1024.0 * 1024.0;

struct Bin {
  double t_end_s = 0.0;
  std::vector<double> update_ms;
  double rss_mib = 0.0, heap_mib = 0.0, records_mib = 0.0;
  std::size_t map_points = 0, window_factors = 0;
  int partial = 0;
  double other_mib() const { return heap_mib - records_mib; }
};

// The simulated run in memory: the scene, the trajectory, and a dataset holding the IMU, the ground
// truth and the calibrations (no sweeps: they are simulated one by one).
struct Simulation {
  datasets::sim::Scenario scenario;
  datasets::sim::SimConfig config;
  datasets::sim::SplineTrajectory trajectory;
  datasets::EurocDataset data;
  std::mt19937_64 rng_lidar;
  std::size_t sweeps = 0;

  Simulation(const std::string& name, double duration_s, std::uint64_t seed)
      : scenario(datasets::sim::makeScenario(name)),
        trajectory(scenario.waypoints, duration_s, config.control_spacing_m, config.rest_s),
        rng_lidar(seed * 4 + 2) {  // runSimulation's streams: IMU seed·4 + 1, LiDAR seed·4 + 2
    config.camera.enabled = false;
    std::mt19937_64 rng_imu(seed * 4 + 1);
    datasets::sim::ImuSimulation imu =
        datasets::sim::simulateImu(trajectory, config.imu, config.start_time_ns, rng_imu);
    data.imu = std::move(imu.samples);
    data.ground_truth.states = std::move(imu.ground_truth);
    data.ground_truth.has_velocity = data.ground_truth.has_bias = true;
    data.imu_calibration = datasets::sim::imuCalibration(config.imu);
    data.lidar0_calibration = datasets::sim::lidarCalibration(config.lidar);
    sweeps = static_cast<std::size_t>(std::floor(trajectory.duration() * config.lidar.rate_hz));
  }
  double sweepStart(std::size_t k) const { return static_cast<double>(k) / config.lidar.rate_hz; }
  datasets::LidarScan sweep(std::size_t k) {
    const double t = sweepStart(k);
    return datasets::sim::simulateLidarScan(scenario.scene, trajectory, config.lidar, t,
                                            config.start_time_ns + std::llround(t * 1e9), rng_lidar);
  }
};

void closeBin(Bin& bin, const fusion::Estimator& est, double heap_before_mib) {
  bin.rss_mib = benchmarks::residentMiB();
  bin.heap_mib = benchmarks::heapInUseMiB() - heap_before_mib;
  bin.records_mib = static_cast<double>(recordBytes(est)) / kMiB;
  bin.map_points = est.map().numPoints();
  bin.window_factors = est.smoother().factors().size();
}

void printBin(const Bin& b) {
  std::printf("%7.0f %6zu | %7.1f %7.2f %7.2f %7.2f | %6.2f %6.2f %7.2f | %7zu %4zu %6d\n", b.t_end_s,
              b.update_ms.size(), b.rss_mib, b.heap_mib, b.records_mib, b.other_mib(),
              quantile(b.update_ms, 0.5), quantile(b.update_ms, 0.99),
              *std::max_element(b.update_ms.begin(), b.update_ms.end()), b.map_points, b.window_factors,
              b.partial);
  std::fflush(stdout);
}

nlohmann::ordered_json binJson(const Bin& b) {
  return examples::JsonObject()
      .add("t_end_s", b.t_end_s)
      .add("sweeps", b.update_ms.size())
      .add("rss_mib", b.rss_mib)
      .add("heap_mib", b.heap_mib)
      .add("records_mib", b.records_mib)
      .add("other_heap_mib", b.other_mib())
      .add("median_ms", quantile(b.update_ms, 0.5))
      .add("p99_ms", quantile(b.update_ms, 0.99))
      .add("max_ms", *std::max_element(b.update_ms.begin(), b.update_ms.end()))
      .add("map_points", b.map_points)
      .add("window_factors", b.window_factors)
      .add("partial", b.partial)
      .json();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The fusion estimator over a long simulated run fed in process: per-update time and memory per bin"};
  std::string scenario = "room", gate = "on";
  double duration_s = 3600.0, bin_s = 60.0;
  std::uint64_t seed = 0;
  bool json = false;
  app.add_option("--scenario", scenario, "simulated scenario")->capture_default_str();
  app.add_option("--duration", duration_s, "simulated seconds of flight")->capture_default_str();
  app.add_option("--seed", seed, "simulator seed")->capture_default_str();
  app.add_option("--bin", bin_s, "seconds of data per reported bin")->capture_default_str();
  app.add_option("--gate", gate, "on | off (off: every registration enters with its full information)")
      ->capture_default_str();
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(duration_s > 0.0)) throw examples::BadInput("must be > 0", "--duration");
    if (!(bin_s > 0.0)) throw examples::BadInput("must be > 0", "--bin");
    if (gate != "on" && gate != "off") throw examples::BadInput("must be on or off", "--gate");
    Simulation sim(scenario, duration_s, seed);  // InputError naming an unknown scenario
    const datasets::EurocDataset& data = sim.data;
    fusion::EstimatorParams params = fusion::datasetParams(data, "simulated " + scenario);
    params.gate_enabled = gate == "on";
    const double heap_before_mib = benchmarks::heapInUseMiB();
    const double rss_before_mib = benchmarks::residentMiB();
    fusion::Estimator est(params);
    est.initialize(fusion::groundTruthStart(data));

    std::printf(
        "%s, %.0f s, seed %llu, gate %s: per bin of %.0f s; update = thread CPU ms per sweep "
        "(IMU + sweep); heap = in use minus %.1f MiB before the estimator (simulated IMU and "
        "ground truth; RSS then %.1f MiB); records = trajectory + LiDAR log + gate log\n",
        scenario.c_str(), duration_s, static_cast<unsigned long long>(seed), gate.c_str(), bin_s,
        heap_before_mib, rss_before_mib);
    std::printf("%7s %6s | %7s %7s %7s %7s | %6s %6s %7s | %7s %4s %6s\n", "t_s", "sweeps", "rss_MiB", "heap",
                "records", "other", "median", "p99", "max", "map_pts", "win", "part.");
    std::vector<Bin> bins;
    Bin bin;
    bin.t_end_s = bin_s;
    std::size_t next_imu = 0, next_log = 0;
    double estimator_s = 0.0;
    const auto wall0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < sim.sweeps; ++k) {
      datasets::LidarScan scan = sim.sweep(k);
      const std::int64_t end = scan.t_ns + scan.endOffsetNs();
      const double c0 = benchmarks::threadCpuSeconds();
      for (; next_imu < data.imu.size() && data.imu[next_imu].t_ns <= end; ++next_imu)
        est.addImu(data.imu[next_imu]);
      est.addLidarScan(std::move(scan));
      const double s = benchmarks::threadCpuSeconds() - c0;
      estimator_s += s;
      bin.update_ms.push_back(1e3 * s);
      for (; next_log < est.lidarLog().size(); ++next_log)
        bin.partial += est.lidarLog()[next_log].outcome == GateOutcome::kPartial;
      const bool last = k + 1 == sim.sweeps;
      if (sim.sweepStart(k + 1) >= bin.t_end_s - 1e-9 || last) {
        closeBin(bin, est, heap_before_mib);
        if (last) bin.t_end_s = sim.sweepStart(k + 1);
        printBin(bin);
        bins.push_back(std::move(bin));
        bin = Bin();
        bin.t_end_s = bins.back().t_end_s + bin_s;
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        std::fprintf(stderr, "bench_long_run: %.0f of %.0f s of data, %.0f s wall\n", bins.back().t_end_s,
                     sim.trajectory.duration(), wall);
      }
    }
    for (; next_imu < data.imu.size(); ++next_imu) est.addImu(data.imu[next_imu]);

    // Growth from the first bin to the last, and how much of it the run-long records are.
    const Bin &first = bins.front(), &last_bin = bins.back();
    const std::size_t later_sweeps = sim.sweeps - first.update_ms.size();
    const datasets::Trajectory& traj = est.trajectory();
    const double final_drift_m =
        datasets::driftFromStart(datasets::toTrajectory(data.ground_truth.states), traj).final_m;
    std::printf(
        "growth from the first bin to the last: RSS %+.2f MiB, heap %+.2f MiB, of which records "
        "%+.2f MiB (%.0f B per sweep), other %+.2f MiB; final drift %.3f m; %zu states; "
        "estimator %.1f s CPU for %.0f s of data\n",
        last_bin.rss_mib - first.rss_mib, last_bin.heap_mib - first.heap_mib,
        last_bin.records_mib - first.records_mib,
        later_sweeps ? (last_bin.records_mib - first.records_mib) * kMiB / static_cast<double>(later_sweeps)
                     : 0.0,
        last_bin.other_mib() - first.other_mib(), final_drift_m, traj.size(), estimator_s,
        sim.trajectory.duration());
    if (json) {
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (const Bin& b : bins) rows.push_back(binJson(b));
      std::cout << examples::JsonObject()
                       .add("scenario", scenario)
                       .add("duration_s", sim.trajectory.duration())
                       .add("seed", seed)
                       .add("gate", gate)
                       .add("sweeps", sim.sweeps)
                       .add("states", traj.size())
                       .add("heap_before_mib", heap_before_mib)
                       .add("rss_growth_mib", last_bin.rss_mib - first.rss_mib)
                       .add("heap_growth_mib", last_bin.heap_mib - first.heap_mib)
                       .add("records_growth_mib", last_bin.records_mib - first.records_mib)
                       .add("other_heap_growth_mib", last_bin.other_mib() - first.other_mib())
                       .add("final_drift_m", final_drift_m)
                       .add("estimator_cpu_s", estimator_s)
                       .add("bins", rows)
                       .str()
                << "\n";
    }
    return 0;
  });
}
