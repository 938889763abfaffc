// Simulator cost per sensor sample and parsing of a real EuRoC ground-truth file. (Trajectory
// alignment is Eigen::umeyama itself now, so it is not benchmarked against it.)
#include <benchmark/benchmark.h>

#include <filesystem>
#include <gbench_main.hpp>
#include <random>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/simulator.hpp>

using namespace strata;
using namespace strata::datasets;

namespace {
const sim::Scenario& course() {
  static const sim::Scenario s = sim::makeScenario("subt_course");
  return s;
}
const sim::SplineTrajectory& courseTrajectory() {
  static const sim::SplineTrajectory t(course().waypoints, 60.0);
  return t;
}

void BM_RayCast(benchmark::State& st) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  std::vector<Vector3> dirs;
  for (int i = 0; i < 1024; ++i) dirs.push_back(Vector3(g(rng), g(rng), g(rng)).normalized());
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(course().scene.cast(Vector3(30, 0, 1.5), dirs[i++ & 1023], 100.0));
}
BENCHMARK(BM_RayCast);

void BM_LidarScan(benchmark::State& st) {
  sim::LidarConfig c;
  std::mt19937_64 rng(1);
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(sim::simulateLidarScan(course().scene, courseTrajectory(), c, t, 0, rng));
    t = t > 58.0 ? 0.0 : t + 0.1;
  }
  st.SetLabel("16 x 1800 rays");
}
BENCHMARK(BM_LidarScan)->Unit(benchmark::kMillisecond);

void BM_FisheyeFrame(benchmark::State& st) {
  sim::CameraConfig c;
  std::mt19937_64 rng(1);
  double t = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(sim::renderFisheye(course().scene, c, courseTrajectory().pose(t) * c.T_B_C, rng));
    t = t > 58.0 ? 0.0 : t + 1.0 / 15.0;
  }
  st.SetLabel("320 x 256");
}
BENCHMARK(BM_FisheyeFrame)->Unit(benchmark::kMillisecond);

void BM_ImuSecond(benchmark::State& st) {
  sim::ImuConfig c;
  std::mt19937_64 rng(1);
  const sim::SplineTrajectory one_second(course().waypoints, 1.0);
  for (auto _ : st) benchmark::DoNotOptimize(sim::simulateImu(one_second, c, 0, rng));
  st.SetLabel("201 samples");
}
BENCHMARK(BM_ImuSecond)->Unit(benchmark::kMicrosecond);

void BM_ReadEurocGroundTruth(benchmark::State& st) {
  const std::string p = std::string(STRATA_DATA_DIR) + "/euroc_gt/V2_02_medium.csv";
  if (!std::filesystem::exists(p)) {
    st.SkipWithError("shared data missing");
    return;
  }
  for (auto _ : st) benchmark::DoNotOptimize(readGroundTruthCsv(p));
  st.SetLabel("23091 states");
}
BENCHMARK(BM_ReadEurocGroundTruth)->Unit(benchmark::kMillisecond);
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulator cost per sensor sample and parsing of a real EuRoC ground-truth file."};
  return strata::benchmarks::runBenchmarks(app, argc, argv);
}
