// Simulator cost per sensor sample, trajectory alignment against Eigen's own Umeyama, and parsing
// of a real EuRoC ground-truth file.
#include <benchmark/benchmark.h>
#include <filesystem>
#include <random>
#include <Eigen/Geometry>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>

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

void points(std::vector<Vector3>& src, std::vector<Vector3>& dst, int n) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 5.0);
  const SO3 R = SO3::exp(Vector3(0.3, -0.2, 1.0));
  for (int i = 0; i < n; ++i) {
    src.emplace_back(g(rng), g(rng), g(rng));
    dst.push_back(1.3 * (R * src.back()) + Vector3(1, 2, 3));
  }
}

void BM_UmeyamaStrata(benchmark::State& st) {
  std::vector<Vector3> src, dst;
  points(src, dst, static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(umeyamaAlignment(src, dst, true));
}
BENCHMARK(BM_UmeyamaStrata)->Arg(20000)->Unit(benchmark::kMicrosecond);

void BM_UmeyamaEigen(benchmark::State& st) {
  std::vector<Vector3> src, dst;
  points(src, dst, static_cast<int>(st.range(0)));
  Eigen::Matrix3Xd S(3, src.size()), D(3, dst.size());
  for (std::size_t i = 0; i < src.size(); ++i) {
    S.col(static_cast<Eigen::Index>(i)) = src[i];
    D.col(static_cast<Eigen::Index>(i)) = dst[i];
  }
  for (auto _ : st) benchmark::DoNotOptimize(Eigen::umeyama(S, D, true));
}
BENCHMARK(BM_UmeyamaEigen)->Arg(20000)->Unit(benchmark::kMicrosecond);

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

BENCHMARK_MAIN();
