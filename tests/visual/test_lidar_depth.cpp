// LiDAR depth for features: refusals on synthetic geometry (edge, spread, too near, not
// surrounded), and on the simulator's 16-beam sweeps (deskewed with the ground-truth motion)
// against the ground-truth range of each feature's ray, at 2, 5 and 10 m.
#include <catch2/catch.hpp>
#include <iostream>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/lidar_depth.hpp>
#include <strata/frontends/visual/track_history.hpp>

using namespace strata;
using namespace strata::visual;
using namespace strata::datasets::sim;

namespace {
const Camera kCamera(PinholeCamera(PinholeIntrinsics{400, 400, 319.5, 239.5}), 640, 480);

// A grid of points on z = depth(x) seen by the camera (LiDAR frame = camera frame), spaced `step` m.
std::vector<Vector3> wall(double (*depth)(double), double step) {
  std::vector<Vector3> pts;
  for (double x = -3; x <= 3; x += step)
    for (double y = -2; y <= 2; y += step) pts.emplace_back(x, y, depth(x));
  return pts;
}
double flat(double) { return 4.0; }
double step_edge(double x) { return x < 0.0 ? 2.0 : 5.0; }
double slanted(double x) { return 4.0 + 10.0 * x; }

FeatureDepth at(const LidarDepth& d, const Vector2& px) { return d.depth(px, *kCamera.unproject(px)); }
}  // namespace

TEST_CASE("A feature on a LiDAR plane gets the ray-plane intersection, bad neighbourhoods are refused",
          "[visual][depth]") {
  LidarDepth d(kCamera);
  d.setCloud(wall(flat, 0.05), SE3());
  const Vector2 px(350.3, 260.7);
  const FeatureDepth f = at(d, px);
  REQUIRE(f.ok());
  CHECK(f.range_m == Approx(4.0 / kCamera.unproject(px)->z()).epsilon(1e-9));  // range along the ray
  CHECK(f.sigma_m > 0.0);
  CHECK(f.neighbours == 8);
  // Far from any projected point: too few neighbours.
  d.setCloud({Vector3(0, 0, 4), Vector3(0.05, 0, 4)}, SE3());
  CHECK(at(d, Vector2(319.5, 239.5)).refusal == DepthRefusal::kTooFewNeighbours);
  // At the step from 2 m to 5 m: a depth edge.
  d.setCloud(wall(step_edge, 0.02), SE3());
  CHECK(at(d, Vector2(319.5, 200)).refusal == DepthRefusal::kDepthEdge);
  CHECK(at(d, Vector2(150, 200)).ok());
  // A surface seen nearly edge-on: the neighbours' ranges spread, the ray grazes the plane.
  d.setCloud(wall(slanted, 0.01), SE3());
  const DepthRefusal edge_on = at(d, Vector2(330, 200)).refusal;
  CHECK((edge_on == DepthRefusal::kSpread || edge_on == DepthRefusal::kGrazing));
  // Under the minimum depth.
  LidarDepthOptions o;
  o.min_depth_m = 5.0;
  LidarDepth near(kCamera, o);
  near.setCloud(wall(flat, 0.05), SE3());
  CHECK(at(near, px).refusal == DepthRefusal::kTooNear);
  // Points on one side only (the last scan line above the feature): not surrounded.
  std::vector<Vector3> half;
  for (const auto& p : wall(flat, 0.05))
    if (p.y() < -0.02) half.push_back(p);
  d.setCloud(half, SE3());
  CHECK(at(d, Vector2(319.5, 239.5)).refusal == DepthRefusal::kNotSurrounded);
}

TEST_CASE("Simulated 16-beam LiDAR depth of tracked features against the ground truth at 2, 5, 10 m",
          "[visual][depth][sim][sanitizer_slow]") {
  const SimConfig cfg;
  const Camera camera =
      cameraFromCalibration(cameraCalibration(cfg.camera), CameraOptions{cfg.camera.fov_deg});
  const SE3 T_C_L = cfg.camera.T_B_C.inverse() * cfg.lidar.T_B_L;
  LidarDepthOptions o;
  o.lidar_sigma_m = cfg.lidar.range_noise_sigma_m;
  LidarDepth depth(camera, o);
  struct Bin {
    double lo, hi;
    std::vector<double> err;
    int features = 0;
  };
  std::vector<Bin> bins = {{1.5, 2.5, {}, 0}, {4.0, 6.0, {}, 0}, {8.0, 12.0, {}, 0}};
  std::mt19937_64 rng(3);
  for (const char* name : {"room", "corridor"}) {
    const Scenario s = makeScenario(name);
    const SplineTrajectory traj(s.waypoints, 60.0);
    for (double t_sweep = 5.0; t_sweep < 55.0; t_sweep += 5.0) {
      // A sweep, each point moved with the ground-truth motion into the LiDAR frame at the image
      // time (mid-sweep): a deskewed cloud.
      const double t_img = t_sweep + 0.5 / cfg.lidar.rate_hz;
      const SE3 T_L_W = (traj.pose(t_img) * cfg.lidar.T_B_L).inverse();
      std::vector<Vector3> cloud;
      const datasets::LidarScan scan = simulateLidarScan(s.scene, traj, cfg.lidar, t_sweep, 0, rng);
      for (std::size_t i = 0; i < scan.points.size(); ++i)
        cloud.push_back(T_L_W * traj.pose(t_sweep + 1e-9 * scan.t_offset_ns[i]) * cfg.lidar.T_B_L *
                        scan.points[i]);
      depth.setCloud(cloud, T_C_L);
      // The features a tracker would hand over: Shi-Tomasi corners of the rendered frame.
      const SE3 T_W_C = traj.pose(t_img) * cfg.camera.T_B_C;
      auto pixels = renderFisheye(s.scene, cfg.camera, T_W_C, rng);
      FeatureTracker tracker(camera);
      const FrameTracks& ft =
          tracker.track(cv::Mat(cfg.camera.height, cfg.camera.width, CV_8U, pixels.data()), 0);
      for (const auto& f : ft.features) {
        const RayHit truth = s.scene.cast(T_W_C.translation(), T_W_C.rotation() * f.bearing, 200.0);
        if (!truth.hit) continue;
        const FeatureDepth d = depth.depth(f.px, f.bearing);
        for (auto& b : bins) {
          if (truth.range < b.lo || truth.range > b.hi) continue;
          ++b.features;
          if (d.ok()) b.err.push_back(std::abs(d.range_m - truth.range));
        }
      }
    }
  }
  for (const auto& b : bins) {
    const double median = quantile(b.err, 0.5),
                 share = static_cast<double>(b.err.size()) / std::max(1, b.features);
    std::cout << "LiDAR depth " << b.lo << "-" << b.hi << " m: " << b.features << " features, "
              << 100.0 * share << " % given a depth, median error " << median << " m, 90% "
              << quantile(b.err, 0.9) << " m\n";
    REQUIRE(b.err.size() >= 10);
    CHECK(median < 0.05 * b.hi);
  }
}
