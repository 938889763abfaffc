// Uses an installed Strata the way a research project would, and checks each answer:
//  1. core + factors: a three-pose SE2 chain optimised to its known solution;
//  2. a dataset reader: a TUM trajectory written and read back;
//  3. the simulator: a LiDAR sweep of the "room" scenario;
//  4. the LiDAR frontend: that sweep registered against itself moved by a known transform;
//  5. the visual frontend (OpenCV): the simulator's fisheye calibration as a camera model, a ray
//     projected and unprojected through it.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <strata/core/optimizer.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/frontends/datasets/sim_scene.hpp>
#include <strata/frontends/datasets/sim_trajectory.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory.hpp>
#include <strata/frontends/lidar/pair_registration.hpp>
#include <strata/frontends/visual/camera.hpp>

using namespace strata;

namespace {

bool check(bool ok, const char* what) {
  std::printf("consumer: %-40s %s\n", what, ok ? "ok" : "FAILED");
  return ok;
}

bool poseChain() {
  FactorGraph graph;
  graph.emplace<PriorFactor<SE2>>(X(0), SE2(), NoiseModel::isotropic(3, 0.01));
  graph.emplace<BetweenFactor<SE2>>(X(0), X(1), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  graph.emplace<BetweenFactor<SE2>>(X(1), X(2), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  Values init;
  init.insert(X(0), SE2(0.1, 0.2, 0.1));
  init.insert(X(1), SE2(0.8, -0.3, 0.2));
  init.insert(X(2), SE2(2.3, 0.4, -0.2));
  const SE2 x2 = optimize(graph, init).values.at<SE2>(X(2));
  return check(std::abs(x2.x() - 2.0) < 1e-6 && std::abs(x2.y()) < 1e-6, "core + factors: SE2 chain");
}

bool tumRoundTrip() {
  datasets::Trajectory written;
  for (int i = 0; i < 5; ++i)
    written.push_back(
        {1'000'000'000LL * (i + 1), SE3(SO3::exp(Vector3(0, 0, 0.1 * i)), Vector3(i, 0.5 * i, 1.0))});
  const std::string path = (std::filesystem::temp_directory_path() / "strata_consumer.tum").string();
  datasets::writeTum(path, written);
  const datasets::Trajectory read = datasets::readTum(path);
  std::filesystem::remove(path);
  bool same = read.size() == written.size();
  for (std::size_t i = 0; same && i < read.size(); ++i)
    same = read[i].t_ns == written[i].t_ns && read[i].T_W_B.isApprox(written[i].T_W_B, 1e-6);
  return check(same, "datasets: TUM written and read back");
}

}  // namespace

int main() {
  bool ok = poseChain() && tumRoundTrip();

  const datasets::sim::Scenario room = datasets::sim::makeScenario("room");
  const datasets::sim::SplineTrajectory trajectory(room.waypoints, 10.0);
  std::mt19937_64 rng(7);
  const datasets::LidarScan sweep =
      datasets::sim::simulateLidarScan(room.scene, trajectory, datasets::sim::LidarConfig(), 1.0, 0, rng);
  ok = check(sweep.points.size() > 10000, "simulator: a LiDAR sweep of the room") && ok;

  const lidar::PointCloud& source = sweep.points;
  const SE3 T_target_source(SO3::exp(Vector3(0.0, 0.0, 0.05)), Vector3(0.2, -0.1, 0.05));
  lidar::PointCloud target;
  for (const Vector3& p : source) target.push_back(T_target_source * p);
  const SE3 estimate = lidar::registerScans(source, target, SE3()).registration.T_map_source;
  const SE3 error = T_target_source.inverse() * estimate;
  std::printf("consumer: %zu points, registration error %.4f m, %.5f rad\n", source.size(),
              error.translation().norm(), error.rotation().log().norm());
  // The bounds of the real-pair test of the lidar_registration program (tests/lidar).
  ok = check(error.translation().norm() < 0.05 && error.rotation().log().norm() < 0.5 * M_PI / 180.0,
             "lidar: registration recovers the motion") &&
       ok;

  const visual::Camera camera =
      visual::cameraFromCalibration(datasets::sim::cameraCalibration(datasets::sim::CameraConfig()));
  const Vector3 ray = Vector3(0.6, -0.3, 0.2).normalized();  // 72° off the axis: fisheye only
  Vector2 uv;
  const bool projected = camera.project(ray, uv);
  const auto back = projected ? camera.unproject(uv) : std::nullopt;
  ok = check(back && (*back - ray).norm() < 1e-6, "visual: fisheye camera from the calibration") && ok;
  return ok ? 0 : 1;
}
