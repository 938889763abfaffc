// The pieces of the LiDAR frontend: downsampling, the voxel map (cap, nearest neighbour, plane
// fits, trimming), deskew, odometry on a synthetic moving sensor, and odometry on a simulated
// dataset read back by loadEuroc (the path real data takes).
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/lidar/deskew.hpp>
#include <strata/frontends/lidar/lidar_odometry.hpp>
#include <strata/frontends/lidar/voxel_downsample.hpp>

#include <temp_files.hpp>

#include "lidar_scenes.hpp"

using namespace strata;
using namespace strata::lidar;

namespace {
// Distance from x (inside) to the nearest wall of a one-box scene.
double distanceToWalls(const scenes::Scene& scene, const Eigen::Vector3d& x) {
  const auto& b = scene.spaces.at(0);
  return std::min((x - b.lo).cwiseAbs().minCoeff(), (b.hi - x).cwiseAbs().minCoeff());
}
}  // namespace

TEST_CASE("Voxel downsampling keeps the measured point nearest each voxel's centroid", "[lidar]") {
  const PointCloud in = {{0.1, 0.1, 0.1}, {0.3, 0.3, 0.3},  {0.25, 0.2, 0.2},
                         {1.2, 0.1, 0.1}, {-0.1, 0.1, 0.1}, {std::nan(""), 0, 0}};
  const PointCloud out = voxelDownsample(in, 0.5);
  REQUIRE(out.size() == 3);
  CHECK((out[0] - Eigen::Vector3d(0.25, 0.2, 0.2)).norm() < 1e-12);  // centroid (0.217, 0.2, 0.2)
  CHECK((out[1] - Eigen::Vector3d(1.2, 0.1, 0.1)).norm() < 1e-12);
  CHECK((out[2] - Eigen::Vector3d(-0.1, 0.1, 0.1)).norm() < 1e-12);  // floor(−0.2) = −1: own voxel
  // A voxel holding a floor and a wall: its centroid lies on neither, the kept point on one.
  const PointCloud corner = {
      {0.1, 0.1, 0.0}, {0.3, 0.2, 0.0}, {0.4, 0.1, 0.0}, {0.0, 0.2, 0.3}, {0.0, 0.1, 0.4}};
  const Eigen::Vector3d kept = voxelDownsample(corner, 0.5).at(0);
  CHECK(std::min(std::abs(kept.z()), std::abs(kept.x())) < 1e-12);
  CHECK_THROWS_AS(voxelDownsample(in, 0.0), std::invalid_argument);
  CHECK(rangeFilter(in, 0.2, 1.0).size() == 2);  // ‖(0.3, 0.3, 0.3)‖ = 0.52, ‖(0.25, 0.2, 0.2)‖ = 0.38
}

TEST_CASE("VoxelMap caps voxels, finds exact nearest neighbours and trims far voxels", "[lidar]") {
  VoxelMapParams p;
  p.voxel_m = 0.5;
  p.max_points_per_voxel = 5;
  p.min_point_distance_m = 0.0;
  p.max_distance_m = 3.0;
  VoxelMap map(p);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  PointCloud pts;
  for (int i = 0; i < 100000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  map.insert(pts);
  CHECK(map.numPoints() <= 5 * map.numVoxels());
  CHECK(map.numVoxels() == 16 * 16 * 16);
  // Brute force over what the map kept.
  PointCloud kept;
  for (const auto& q : pts) {
    const auto ref = map.nearest(q, 1e-9 + 1e-12);
    if (ref.found() && ref.squared_distance == 0.0) kept.push_back(q);
  }
  REQUIRE(kept.size() == map.numPoints());
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    double best = 1e9;
    for (const auto& k : kept) best = std::min(best, (k - q).squaredNorm());
    const auto ref = map.nearest(q, 0.5);
    if (best < 0.25) {
      REQUIRE(ref.found());
      CHECK(ref.squared_distance == Approx(best));
    } else {
      CHECK_FALSE(ref.found());
    }
  }
  map.removeFar(Eigen::Vector3d::Zero());
  CHECK(map.numVoxels() < 16 * 16 * 16);
  CHECK(map.numVoxels() > 0);
  CHECK_FALSE(map.nearest(Eigen::Vector3d(3.9, 3.9, 3.9), 0.5).found());
}

TEST_CASE("VoxelMap plane fits: planes accepted with the right normal, lines and blobs rejected", "[lidar]") {
  VoxelMapParams p;
  p.voxel_m = 0.5;
  VoxelMap plane_map(p), line_map(p), blob_map(p);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PointCloud plane, line, blob;
  for (int i = 0; i < 2000; ++i) {
    plane.push_back(u(rng) * a + u(rng) * b + 0.7 * n);
    line.push_back(u(rng) * a);
    blob.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5);
  }
  plane_map.insert(plane);
  line_map.insert(line);
  blob_map.insert(blob);
  const auto ref = plane_map.nearest(0.7 * n, 0.5);
  REQUIRE(ref.found());
  const MapPlane& mp = plane_map.plane(ref);
  REQUIRE(mp.valid);
  CHECK(std::abs(mp.plane.normal.dot(n)) > 1 - 1e-9);
  CHECK(std::abs(mp.plane.signedDistance(Eigen::Vector3d::Zero())) == Approx(0.7));
  CHECK_FALSE(line_map.plane(line_map.nearest(Eigen::Vector3d::Zero(), 0.5)).valid);
  CHECK_FALSE(blob_map.plane(blob_map.nearest(Eigen::Vector3d::Zero(), 0.5)).valid);
}

// A 16-beam scanner 1.5 m above a floor: the −15° and −13° rings meet it 5.6 and 6.5 m away, so
// within a 0.5 m neighbourhood each ring is a line (its normal arbitrary about the arc).
TEST_CASE("VoxelMap plane fits: sparse floor rings span a plane, a wall at their edge stays out", "[lidar]") {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  PointCloud floor_and_wall;
  for (const double r : {5.6, 6.5})
    for (double a = -0.5; a <= 0.5; a += 0.3 / r)  // one point per 0.3 m of arc
      if (r * std::cos(a) < 6.8) floor_and_wall.emplace_back(r * std::cos(a), r * std::sin(a), noise(rng));
  for (double y = -3.0; y <= 3.0; y += 0.2)  // a wall 0.3 m beyond the outer ring
    for (double z = 0.0; z <= 2.0; z += 0.2) floor_and_wall.emplace_back(6.8 + noise(rng), y, z);
  VoxelMapParams p;
  p.sparse_plane_radius_m = 1.5;
  VoxelMap map(p);
  map.insert(floor_and_wall);
  p.sparse_plane_radius_m = 0.0;
  VoxelMap fine_only(p);
  fine_only.insert(floor_and_wall);

  // On the inner ring, away from the wall: one arc within voxel_m (a line), two within 1.5 m.
  const Eigen::Vector3d on_ring(5.6 * std::cos(0.3), 5.6 * std::sin(0.3), 0.0);
  CHECK_FALSE(fine_only.plane(fine_only.nearest(on_ring, 0.2)).valid);
  const MapPlane& grown = map.plane(map.nearest(on_ring, 0.2));
  REQUIRE(grown.valid);
  CHECK(std::abs(grown.plane.normal.z()) > std::cos(2.0 * M_PI / 180.0));
  CHECK(std::abs(grown.plane.signedDistance(on_ring)) < 0.01);
  // Every floor point gets the floor's plane or none (the wall is never mixed in); the wall keeps
  // its own plane.
  int floor_planes = 0;
  for (const Eigen::Vector3d& q : floor_and_wall) {
    if (q.x() > 6.7) continue;
    const MapPlane& mp = map.plane(map.nearest(q, 1e-6));
    if (!mp.valid) continue;
    ++floor_planes;
    CHECK(std::abs(mp.plane.normal.z()) > std::cos(2.0 * M_PI / 180.0));
  }
  CHECK(floor_planes > 0);
  const MapPlane& wall = map.plane(map.nearest(Eigen::Vector3d(6.8, 0.1, 1.0), 0.2));
  REQUIRE(wall.valid);
  CHECK(std::abs(wall.plane.normal.x()) > std::cos(2.0 * M_PI / 180.0));
}

TEST_CASE("Deskew moves every point of a moving sweep onto the scene at the scan end", "[lidar]") {
  const scenes::Scene scene = scenes::boxRoom();
  datasets::sim::LidarConfig m = scenes::scanner();
  m.beams = 32;
  m.min_elevation_deg = -30;
  m.max_elevation_deg = 30;
  const SE3 T_end = SE3::exp((Vector6() << 0.01, 0.02, 0.3, 0.5, 0.2, 0.1).finished());
  Vector6 twist;
  twist << 0.05, -0.02, 0.8, 2.0, 0.5, 0.1;  // 46°/s yaw and 2 m/s: up to 8 cm of skew at 0.1 s
  std::mt19937_64 rng(1);                    // no range noise: the draws are unused
  const LidarScan s = scenes::scanMoving(scene, T_end, twist, m, rng);
  const PointCloud fixed = deskew(s, twist);
  double worst_fixed = 0.0, worst_raw = 0.0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    worst_fixed = std::max(worst_fixed, distanceToWalls(scene, T_end * fixed[i]));
    worst_raw = std::max(worst_raw, distanceToWalls(scene, T_end * s.points[i]));
  }
  CHECK(worst_fixed < 1e-5);
  CHECK(worst_raw > 0.05);
  LidarScan bad = s;
  bad.t_offset_ns.pop_back();
  CHECK_THROWS_AS(deskew(bad, twist), InputError);
}

TEST_CASE("Odometry follows a moving sensor in a room and emits pose factors", "[lidar]") {
  const scenes::Scene scene = scenes::boxRoom();
  datasets::sim::LidarConfig m = scenes::scanner();
  m.beams = 32;
  m.min_elevation_deg = -30;
  m.max_elevation_deg = 30;
  m.range_noise_sigma_m = 0.005;
  Vector6 twist;
  twist << 0.0, 0.0, 0.3, 0.8, 0.1, 0.0;
  LidarOdometryParams p;
  p.min_range_m = 0.5;
  p.scan_voxel_m = 0.2;
  p.map.voxel_m = 0.5;
  p.point_factors = true;
  LidarOdometry odo(p);
  std::mt19937_64 rng(3);
  SE3 truth = SE3::exp((Vector6() << 0, 0, 0, -2.0, -0.5, 0).finished());
  const SE3 first = truth;
  double worst = 0.0;
  for (int k = 0; k < 15; ++k) {
    LidarScan s = scenes::scanMoving(scene, truth, twist, m, rng);
    s.t_ns = 100'000'000LL * k;
    // An IMU-like motion prior for the first two sweeps only; constant velocity afterwards.
    const LidarOdometryResult r = k < 2 ? odo.process(s, twist) : odo.process(s);
    CHECK(r.t_ns == s.t_ns + 100'000'000LL);
    // Poses are in the frame of the first scan.
    const SE3 expected = first.inverse() * truth;
    worst = std::max(worst, (r.T_map_sensor.translation() - expected.translation()).norm());
    if (k > 0) {
      REQUIRE(r.pose_factor);
      CHECK_FALSE(r.registration.degeneracy.degenerate());
      CHECK(r.point_factors.size() == static_cast<std::size_t>(r.registration.correspondences));
      CHECK(r.pose_factor->keys()[0] == X(k));
      // The pose factor's information is the registration Hessian.
      CHECK((r.pose_factor->noiseModel().information() - r.registration.hessian).norm() <
            1e-6 * r.registration.hessian.norm());
    }
    truth = truth * SE3::exp(0.1 * twist);
  }
  CHECK(worst < 0.01);
  LidarScan late;
  late.points = {{1, 0, 0}};
  late.t_ns = 0;
  CHECK_THROWS_AS(odo.process(late), InputError);
}

TEST_CASE("Odometry runs on loadEuroc output: the simulator's room, scans and stamps from lidar0/",
          "[lidar][sim]") {
  namespace sim = datasets::sim;
  sim::SimConfig c;
  c.camera.enabled = false;
  c.lidar.horizontal_resolution_deg = 2.0;  // 180 columns: a light sweep, files stay small
  const std::string dir = testing::tempPath("room");
  // The first leg of the room's loop at walking pace (yawing along the path); 4 s of it are used.
  sim::Scenario room = sim::makeScenario("room");
  room.waypoints.resize(4);
  REQUIRE(sim::runSimulation(room, c, 11, 16.0, dir).max_speed_mps < 2.0);
  const datasets::EurocDataset ds = datasets::loadEuroc(dir);
  REQUIRE(ds.lidar0.size() == 160);
  REQUIRE(ds.lidar0_calibration);
  const SE3 T_B_L = ds.lidar0_calibration->T_B_L;
  // Ground truth (200 Hz) nearest a stamp: ≤ 2.5 ms away.
  auto T_W_L = [&](std::int64_t t) {
    const auto& g = ds.ground_truth.states;
    const auto it = std::min_element(g.begin(), g.end(), [t](const auto& a, const auto& b) {
      return std::llabs(a.t_ns - t) < std::llabs(b.t_ns - t);
    });
    return it->T_W_B() * T_B_L;
  };
  LidarOdometryParams p;
  p.scan_voxel_m = 0.2;
  p.map.voxel_m = 0.5;
  LidarOdometry odo(p);
  SE3 first;
  double worst_m = 0.0, worst_deg = 0.0;
  for (std::size_t k = 0; k < 40; ++k) {
    const LidarOdometryResult r = odo.process(datasets::readScan(ds.lidar0[k]));
    CHECK(r.t_ns > ds.lidar0[k].t_ns);  // the scan end
    if (k == 0) first = T_W_L(r.t_ns);
    const SE3 err = (first.inverse() * T_W_L(r.t_ns)).inverse() * r.T_map_sensor;
    worst_m = std::max(worst_m, err.translation().norm());
    worst_deg = std::max(worst_deg, err.rotation().log().norm() * 180.0 / M_PI);
  }
  INFO("worst " << worst_m << " m, " << worst_deg << " deg over 4 s");
  CHECK(worst_m < 0.1);
  CHECK(worst_deg < 1.0);
}

TEST_CASE(
    "Odometry at its defaults registers every sweep of the simulator's elevator shaft, vertical flagged",
    "[lidar][sim]") {
  // A 2.5 m shaft seen by the default 16-beam sensor (±15°): every beam ends on a wall within
  // ~2 m, so no sweep sees a floor or a ceiling and every wall normal is horizontal. The vertical
  // translation is then the scene's analytic null direction in every sweep after the first: the
  // expected share of sweeps flagged along it is all of them; "most" (≥ 90 %) leaves room for
  // sweeps whose noisy normals tilt enough inlier weight towards the vertical.
  namespace sim = datasets::sim;
  sim::SimConfig c;
  c.camera.enabled = false;
  const std::string dir = testing::tempPath("shaft");
  // A climbing pace (the 28 m of the scenario in 3 s would be ~9 m/s): 1.5 m up the first leg's
  // direction in 3 s, peaking near 2 m/s as the path starts and stops.
  sim::Scenario shaft = sim::makeScenario("elevator_shaft");
  shaft.waypoints = {{0, 0, 1.0}, {0.04, 0.02, 2.5}};
  REQUIRE(sim::runSimulation(shaft, c, 3, 3.0, dir).max_speed_mps < 2.5);
  const datasets::EurocDataset ds = datasets::loadEuroc(dir);
  REQUIRE(ds.lidar0.size() >= 20);
  LidarOdometry odo;  // the defaults, as a new user runs it
  int registered = 0, vertical = 0;
  for (std::size_t k = 0; k < ds.lidar0.size(); ++k) {
    LidarOdometryResult r;
    REQUIRE_NOTHROW(r = odo.process(datasets::readScan(ds.lidar0[k])));
    if (k == 0) continue;
    registered += r.registration.correspondences >= LidarOdometryParams{}.registration.min_correspondences;
    vertical += translationDegenerateAlong(r, Vector3::UnitZ());
  }
  const int after_first = static_cast<int>(ds.lidar0.size()) - 1;
  INFO(vertical << " of " << after_first << " sweeps flagged vertical");
  CHECK(registered == after_first);
  CHECK(vertical >= 0.9 * after_first);
}

// The plane cache refits a map point's plane only when a new point comes within its k-th
// neighbour (VoxelMap::insert): a map queried between insertions must hold exactly the planes of
// a map that received the same points and was queried only at the end.
TEST_CASE("VoxelMap plane cache: planes queried between insertions equal those fitted afresh", "[lidar]") {
  VoxelMapParams p;
  p.voxel_m = 0.5;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  // A floor and a wall meeting at x = 0; the second batch fills in the same surfaces (some points
  // land among a fit's neighbours, most beyond them) and adds clutter near the corner.
  const auto surfaces = [&](int n) {
    PointCloud pts;
    for (int i = 0; i < n; ++i) {
      pts.emplace_back(u(rng), u(rng), noise(rng));
      pts.emplace_back(noise(rng), u(rng), u(rng));
    }
    return pts;
  };
  const PointCloud first = surfaces(1500);
  PointCloud second = surfaces(1500);
  for (int i = 0; i < 200; ++i) second.emplace_back(0.3 * u(rng), u(rng), 0.3 * u(rng));
  VoxelMap queried(p), fresh(p);
  const auto planes = [](const VoxelMap& map, const PointCloud& pts) {
    std::vector<MapPlane> out;
    for (const auto& q : pts) {
      const auto ref = map.nearest(q, 1e-6);
      if (ref.found() && ref.squared_distance == 0.0) out.push_back(map.plane(ref));
    }
    return out;
  };
  queried.insert(first);
  const std::vector<MapPlane> before = planes(queried, first);
  queried.insert(second);
  fresh.insert(first);
  fresh.insert(second);
  PointCloud all = first;
  all.insert(all.end(), second.begin(), second.end());
  const std::vector<MapPlane> a = planes(queried, all), b = planes(fresh, all);
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() > before.size());
  int changed = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].valid == b[i].valid);
    CHECK(a[i].plane.normal.isApprox(b[i].plane.normal, 1e-12));
    CHECK(a[i].plane.offset == Approx(b[i].plane.offset).margin(1e-12));
    if (i < before.size())
      changed += before[i].valid != a[i].valid || !before[i].plane.normal.isApprox(a[i].plane.normal, 1e-12);
  }
  INFO(changed << " of " << before.size() << " planes changed by the second batch");
  CHECK(changed > 0);
}
