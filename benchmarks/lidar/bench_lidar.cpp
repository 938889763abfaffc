// LiDAR benchmarks, one run:
//  1. The real scan pair (lidar_small_gicp): ours (coarse-to-fine point-to-plane Gauss-Newton on a
//     voxel map) vs PCL 1.13's point-to-plane ICP (IterativeClosestPointWithNormals, whose default
//     estimator is the linearised point-to-plane least squares: the same algorithm class) and its
//     GeneralizedIterativeClosestPoint (plane-to-plane), with the same 0.25 m voxels, the same
//     1 m correspondence gate and the identity as initial guess. Each timing covers all work after
//     loading (downsampling, normals / covariances / target structure, registration), in thread CPU
//     seconds (all single-threaded); errors are against T_target_source.txt. The summary prints
//     the time ratios ours / PCL measured in this run.
//  2. One scan-to-map odometry update (deskew, downsampling, registration, map insertion and
//     trimming) on a synthetic 16-beam sweep of ~30 000 points in a warehouse-like hall.
#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <bench_timing.hpp>
#include <cstdio>
#include <fstream>
#include <gbench_main.hpp>
#include <iostream>
#include <map>
#include <string>

#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/lidar/lidar_odometry.hpp>
#include <strata/frontends/lidar/pair_registration.hpp>

#include "lidar_scenes.hpp"

using namespace strata;
using namespace strata::lidar;

namespace {
constexpr double kVoxel = 0.25;
const std::string kDir = std::string(STRATA_DATA_DIR) + "/lidar_small_gicp/";

struct Pair {
  PointCloud source, target;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_source{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_target{new pcl::PointCloud<pcl::PointXYZ>};
  SE3 reference;
  bool ok = false;
};

const Pair& pair() {
  static Pair p = [] {
    Pair q;
    std::ifstream in(kDir + "T_target_source.txt");
    Eigen::Matrix4d T;
    for (int i = 0; i < 16; ++i) in >> T(i / 4, i % 4);
    if (!in) return q;
    q.reference = SE3(T);
    q.source = datasets::readScan(kDir + "source.ply").points;
    q.target = datasets::readScan(kDir + "target.ply").points;
    for (const auto& v : q.source) q.pcl_source->push_back(pcl::PointXYZ(float(v.x()), float(v.y()), float(v.z())));
    for (const auto& v : q.target) q.pcl_target->push_back(pcl::PointXYZ(float(v.x()), float(v.y()), float(v.z())));
    q.ok = true;
    return q;
  }();
  return p;
}

struct Outcome {
  double mean_s = 0.0, rot_err_deg = 0.0, trans_err_m = 0.0;
};
std::map<std::string, Outcome>& outcomes() {
  static std::map<std::string, Outcome> m;
  return m;
}

void record(benchmark::State& state, const std::string& name, const Eigen::Matrix4d& T, double total_s) {
  const SE3 err = pair().reference.inverse() * SE3(T);
  Outcome o;
  o.mean_s = total_s / static_cast<double>(state.iterations());
  o.rot_err_deg = err.rotation().log().norm() * 180.0 / M_PI;
  o.trans_err_m = err.translation().norm();
  outcomes()[name] = o;
  state.counters["rot_err_deg"] = o.rot_err_deg;
  state.counters["trans_err_m"] = o.trans_err_m;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr pclDownsample(const pcl::PointCloud<pcl::PointXYZ>::Ptr& in) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setLeafSize(float(kVoxel), float(kVoxel), float(kVoxel));
  vg.setInputCloud(in);
  vg.filter(*out);
  return out;
}

void BM_PairOurs(benchmark::State& state) {
  if (!pair().ok) return state.SkipWithError("lidar_small_gicp data missing");
  Eigen::Matrix4d T;
  double total = 0.0;
  for (auto _ : state) {
    const double t0 = benchmarks::threadCpuSeconds();
    const PairRegistrationResult r = registerScans(pair().source, pair().target, SE3());
    total += benchmarks::threadCpuSeconds() - t0;
    T = r.registration.T_map_source.matrix();
    state.counters["iterations"] = r.registration.iterations;
  }
  record(state, "ours", T, total);
}

void BM_PairPclGicp(benchmark::State& state) {
  if (!pair().ok) return state.SkipWithError("lidar_small_gicp data missing");
  Eigen::Matrix4d T;
  double total = 0.0;
  for (auto _ : state) {
    const double t0 = benchmarks::threadCpuSeconds();
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setInputSource(pclDownsample(pair().pcl_source));
    gicp.setInputTarget(pclDownsample(pair().pcl_target));
    gicp.setMaxCorrespondenceDistance(1.0);
    gicp.setMaximumIterations(64);
    gicp.setTransformationEpsilon(1e-6);
    pcl::PointCloud<pcl::PointXYZ> aligned;
    gicp.align(aligned, Eigen::Matrix4f::Identity());
    total += benchmarks::threadCpuSeconds() - t0;
    T = gicp.getFinalTransformation().cast<double>();
  }
  record(state, "pcl_gicp", T, total);
}

pcl::PointCloud<pcl::PointNormal>::Ptr withNormals(const pcl::PointCloud<pcl::PointXYZ>::Ptr& pts) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setSearchMethod(tree);
  ne.setKSearch(10);
  ne.setInputCloud(pts);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr out(new pcl::PointCloud<pcl::PointNormal>);
  pcl::concatenateFields(*pts, normals, *out);
  return out;
}

void BM_PairPclIcpNormals(benchmark::State& state) {
  if (!pair().ok) return state.SkipWithError("lidar_small_gicp data missing");
  Eigen::Matrix4d T;
  double total = 0.0;
  for (auto _ : state) {
    const double t0 = benchmarks::threadCpuSeconds();
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    icp.setInputSource(withNormals(pclDownsample(pair().pcl_source)));
    icp.setInputTarget(withNormals(pclDownsample(pair().pcl_target)));
    icp.setMaxCorrespondenceDistance(1.0);
    icp.setMaximumIterations(64);
    icp.setTransformationEpsilon(1e-6);
    pcl::PointCloud<pcl::PointNormal> aligned;
    icp.align(aligned, Eigen::Matrix4f::Identity());
    total += benchmarks::threadCpuSeconds() - t0;
    T = icp.getFinalTransformation().cast<double>();
  }
  record(state, "pcl_icp_normals", T, total);
}

// A 40 × 24 × 8 m hall with pillars and shelves: every ray of the sweep hits something.
datasets::sim::Scene hall() {
  datasets::sim::Scene s = datasets::sim::boxScene({-20, -12, -1.8}, {20, 12, 6.2});
  for (int i = -3; i <= 3; ++i)
    for (int j = -1; j <= 1; j += 2)
      s.obstacles.push_back(
          {{i * 5.0 - 0.3, j * 6.0 - 0.3, -1.8}, {i * 5.0 + 0.3, j * 6.0 + 0.3, 6.2}, {}, "pillar"});
  s.obstacles.push_back({{-14, 8, -1.8}, {6, 9, 1.0}, {}, "shelf"});
  return s;
}

void BM_OdometryUpdate16Beam(benchmark::State& state) {
  // 1.0 m/s forward and 10°/s yaw, 10 Hz sweeps of 16 × 1875 rays; the first sweep seeds the map.
  const datasets::sim::Scene scene = hall();
  datasets::sim::LidarConfig m = scenes::scanner();
  m.horizontal_resolution_deg = 360.0 / 1875.0;
  m.range_noise_sigma_m = 0.01;
  Vector6 twist;
  twist << 0, 0, 10.0 * M_PI / 180.0, 1.0, 0, 0;
  const int n = static_cast<int>(state.max_iterations) + 1;
  std::vector<LidarScan> scans;
  std::vector<SE3> truth;
  std::mt19937_64 rng(1);
  SE3 T = SE3::exp((Vector6() << 0, 0, 0, -8, -3, 0).finished());
  for (int k = 0; k < n; ++k) {
    T = T * SE3::exp(0.1 * twist);
    LidarScan s = scenes::scanMoving(scene, T, twist, m, rng);
    s.t_ns = 100'000'000LL * k;
    scans.push_back(std::move(s));
    truth.push_back(T);
  }
  LidarOdometry odo;
  odo.process(scans[0], twist);  // an IMU-like motion prior for the first sweep only
  int k = 1, degenerate = 0;
  double points = 0.0;
  for (auto _ : state) {
    const LidarOdometryResult r = odo.process(scans[k++]);
    points += r.raw_points;
    degenerate += r.registration.degeneracy.degenerate();
  }
  state.counters["raw_points"] = points / static_cast<double>(state.iterations());
  state.counters["map_points"] = static_cast<double>(odo.map().numPoints());
  state.counters["degenerate_scans"] = degenerate;
  // Odometry poses are in the frame of the first sweep.
  const SE3 expected = truth.front().inverse() * truth[k - 1];
  state.counters["final_err_m"] = (expected.inverse() * odo.poses().back()).translation().norm();
  state.counters["path_m"] = expected.translation().norm();
}
}  // namespace

BENCHMARK(BM_PairOurs)->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_PairPclGicp)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PairPclIcpNormals)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_OdometryUpdate16Beam)->Unit(benchmark::kMillisecond)->Iterations(40);

int main(int argc, char** argv) {
  CLI::App app{
      "LiDAR registration on the real pair: Strata vs PCL point-to-plane ICP and GICP (same voxels, gate\n"
      "and start; ratios of thread CPU times in this run), and one 16-beam scan-to-map odometry update."};
  return benchmarks::runBenchmarks(app, argc, argv, [](nlohmann::ordered_json& j) {
    auto& o = outcomes();
    if (!o.count("ours")) return;
    std::printf(
        "\nreal pair, voxel %.2f m, identity start (CPU time per registration, errors vs reference):\n",
        kVoxel);
    for (const auto& [name, r] : o) {
      std::printf("  %-16s %8.1f ms  rot_err %.3f deg  trans_err %.4f m\n", name.c_str(), 1e3 * r.mean_s,
                  r.rot_err_deg, r.trans_err_m);
      j["pair"][name] = {
          {"mean_ms", 1e3 * r.mean_s}, {"rot_err_deg", r.rot_err_deg}, {"trans_err_m", r.trans_err_m}};
    }
    for (const char* ref : {"pcl_icp_normals", "pcl_gicp"}) {
      if (!o.count(ref)) continue;
      const double ratio = o["ours"].mean_s / o[ref].mean_s;
      std::printf("  time ratio strata / %-16s %.3f\n", ref, ratio);
      j["pair"][std::string("time_ratio_") + ref] = ratio;
    }
  });
}
