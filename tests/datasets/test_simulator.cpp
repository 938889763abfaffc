// The simulator against its own ground truth: IMU integration, noise statistics, LiDAR geometry
// (a ray hits the wall it should, the shaft is degenerate, motion during the sweep), fisheye
// rendering (texture has trackable corners, the dark room has almost none), the written dataset.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/sensor_stream.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::datasets;
using namespace strata::datasets::sim;
namespace fs = std::filesystem;

namespace {
// Strapdown integration of the IMU in W (gravity −g e_z), trapezoidal in rotation and acceleration.
struct Strapdown {
  SO3 R;
  Vector3 v, p;
};
Strapdown integrate(const Strapdown& x0, const std::vector<ImuSample>& imu, std::size_t from, std::size_t to,
                    const Vector3& bg = Vector3::Zero(), const Vector3& ba = Vector3::Zero()) {
  Strapdown x = x0;
  const Vector3 g(0, 0, -kGravity);
  for (std::size_t k = from; k < to; ++k) {
    const double dt = 1e-9 * static_cast<double>(imu[k + 1].t_ns - imu[k].t_ns);
    const SO3 R1 = x.R * SO3::exp(0.5 * dt * (imu[k].gyro + imu[k + 1].gyro - 2.0 * bg));
    const Vector3 a0 = x.R * (imu[k].accel - ba) + g, a1 = R1 * (imu[k + 1].accel - ba) + g;
    x.p += x.v * dt + dt * dt / 6.0 * (2.0 * a0 + a1);
    x.v += 0.5 * dt * (a0 + a1);
    x.R = R1;
  }
  return x;
}

double cornerCount(const cv::Mat& img, double threshold) {
  cv::Mat eig, dil;
  cv::cornerMinEigenVal(img, eig, 3, 3);
  cv::dilate(eig, dil, cv::Mat::ones(7, 7, CV_8U));
  int n = 0;
  for (int y = 0; y < eig.rows; ++y)
    for (int x = 0; x < eig.cols; ++x)
      n += eig.at<float>(y, x) > threshold && eig.at<float>(y, x) == dil.at<float>(y, x);
  return n;
}

cv::Mat render(const Scenario& s, const CameraConfig& c, const SE3& T_W_B, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto img = renderFisheye(s.scene, c, T_W_B * c.T_B_C, rng);
  return cv::Mat(c.height, c.width, CV_8U, const_cast<std::uint8_t*>(img.data())).clone();
}
}  // namespace

TEST_CASE("Noise-free IMU integrates back to the ground truth of every scenario", "[datasets][sim]") {
  for (const auto& name : scenarioNames()) {
    INFO(name);
    const Scenario s = makeScenario(name);
    const SplineTrajectory traj(s.waypoints, 40.0);
    ImuConfig c;
    c.rate_hz = 400.0;
    std::mt19937_64 rng(1);
    const ImuSimulation sim = simulateImu(traj, c, 0, rng, false);
    const auto& gt = sim.ground_truth;
    // Starts at rest, level and gravity-only specific force.
    CHECK(gt.front().v_W().norm() < 1e-9);
    CHECK((sim.samples.front().accel - Vector3(0, 0, kGravity)).norm() < 1e-6);
    // Whole-flight dead reckoning (40 s, 16000 steps): the trapezoidal scheme's error is O(Δt²).
    const Strapdown x0{gt.front().T_W_B().rotation(), gt.front().v_W(), gt.front().T_W_B().translation()};
    const Strapdown x = integrate(x0, sim.samples, 0, sim.samples.size() - 1);
    const auto& end = gt.back();
    INFO("dead-reckoning error after 40 s: "
         << (x.p - end.T_W_B().translation()).norm() << " m, "
         << (x.R.inverse() * end.T_W_B().rotation()).log().norm() * 180.0 / M_PI << " deg");
    CHECK((x.p - end.T_W_B().translation()).norm() < 0.05);
    CHECK((x.v - end.v_W()).norm() < 0.01);
    CHECK((x.R.inverse() * end.T_W_B().rotation()).log().norm() * 180.0 / M_PI < 0.05);
  }
}

TEST_CASE("IMU noise and bias random walk have the configured densities", "[datasets][sim]") {
  const Scenario s = makeScenario("room");
  const SplineTrajectory traj(s.waypoints, 100.0);
  ImuConfig c;
  std::mt19937_64 a(7), b(7);
  const ImuSimulation clean = simulateImu(traj, c, 0, a, false), noisy = simulateImu(traj, c, 0, b, true);
  const double dt = 1.0 / c.rate_hz;
  double g2 = 0, a2 = 0;
  ImuBias wb2 = ImuBias::Zero();  // squared bias steps per component
  const std::size_t n = clean.samples.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto& gt = noisy.ground_truth[k];
    g2 += (noisy.samples[k].gyro - clean.samples[k].gyro - gyroBias(gt.bias)).squaredNorm();
    a2 += (noisy.samples[k].accel - clean.samples[k].accel - accelBias(gt.bias)).squaredNorm();
    if (k > 0) wb2 += (gt.bias - noisy.ground_truth[k - 1].bias).cwiseAbs2();
  }
  const double m = 3.0 * static_cast<double>(n);
  // 60000 squared normals: the sample standard deviation is within 1 % with overwhelming probability.
  CHECK(std::sqrt(g2 / m) == Approx(c.gyroscope_noise_density / std::sqrt(dt)).epsilon(0.02));
  CHECK(std::sqrt(a2 / m) == Approx(c.accelerometer_noise_density / std::sqrt(dt)).epsilon(0.02));
  const double wg2 = wb2.head<3>().sum(), wa2 = wb2.tail<3>().sum();
  CHECK(std::sqrt(wg2 / (m - 3)) == Approx(c.gyroscope_random_walk * std::sqrt(dt)).epsilon(0.02));
  CHECK(std::sqrt(wa2 / (m - 3)) == Approx(c.accelerometer_random_walk * std::sqrt(dt)).epsilon(0.02));
  // Known biases removed, 1 s of dead reckoning from the true state stays within a few cm.
  const auto& g0 = noisy.ground_truth[4000];
  const Strapdown x = integrate({g0.T_W_B().rotation(), g0.v_W(), g0.T_W_B().translation()}, noisy.samples,
                                4000, 4200, gyroBias(g0.bias), accelBias(g0.bias));
  CHECK((x.p - noisy.ground_truth[4200].T_W_B().translation()).norm() < 0.02);
  // Deterministic for a seed, different across seeds.
  std::mt19937_64 c1(7), c2(8);
  CHECK(simulateImu(traj, c, 0, c1, true).samples[100].gyro == noisy.samples[100].gyro);
  CHECK(simulateImu(traj, c, 0, c2, true).samples[100].gyro != noisy.samples[100].gyro);
}

TEST_CASE("Ground-truth velocity and attitude agree with the spline's position", "[datasets][sim]") {
  const Scenario s = makeScenario("subt_course");
  const SplineTrajectory traj(s.waypoints, 60.0);
  CHECK(traj.maxSpeed() < 4.0);
  for (double t = 0.5; t < 59.5; t += 0.37) {
    const double h = 1e-4;
    const KinematicState a = traj.state(t);
    const Vector3 fd = (traj.pose(t + h).translation() - traj.pose(t - h).translation()) / (2 * h);
    CHECK((fd - a.v_W).norm() < 1e-6);
    // Body z is along the thrust; the drone stays inside free space.
    CHECK((a.T_W_B.rotation() * Vector3::UnitZ() - (a.a_W + Vector3(0, 0, kGravity)).normalized()).norm() <
          1e-9);
    INFO("t = " << t << " p = " << a.T_W_B.translation().transpose());
    CHECK(s.scene.inFreeSpace(a.T_W_B.translation()));
  }
  // Continuous acceleration and angular rate: no jumps between samples 0.1 ms apart anywhere (a
  // cubic spline's angular rate jumps by ~0.1 rad/s at its knots; the quintic's does not).
  double da = 0.0, dw = 0.0;
  for (double t = 0.0; t < 60.0; t += 0.0005) {
    const KinematicState a = traj.state(t), b = traj.state(t + 1e-4);
    da = std::max(da, (b.a_W - a.a_W).norm());
    dw = std::max(dw, (b.omega_B - a.omega_B).norm());
  }
  INFO("largest change over 0.1 ms: acceleration " << da << " m/s^2, angular rate " << dw << " rad/s");
  CHECK(da < 2e-3);
  CHECK(dw < 2e-3);
}

TEST_CASE("A LiDAR ray hits the wall it should", "[datasets][sim]") {
  const Scenario s = makeScenario("corridor");  // free space [−100, 160] × [−1, 1] × [0, 3]
  LidarConfig c;
  const Vector3 o(10, 0, 1.5);
  const int cols = lidarColumns(c);
  REQUIRE(cols == 1800);
  // Beam 7 points 1° down; column 450 is azimuth 90°: the +y wall at distance 1 / cos 1°.
  const Vector3 ray = lidarRay(c, 7, 450);
  CHECK(std::asin(ray.z()) * 180.0 / M_PI == Approx(-1.0));
  RayHit h = s.scene.cast(o, ray, 100.0);
  REQUIRE(h.hit);
  CHECK(h.range == Approx(1.0 / std::cos(M_PI / 180.0)).epsilon(1e-9));
  CHECK((h.normal - Vector3(0, -1, 0)).norm() < 1e-12);
  CHECK(h.point.y() == Approx(1.0));
  // Beam 7 along the corridor (column 0) meets the floor at 1.5 m / tan 1°; a level ray goes on to
  // the end wall x = 160, 150 m away: beyond the 100 m range on purpose (the axis must be degenerate).
  h = s.scene.cast(o, lidarRay(c, 7, 0), 100.0);
  REQUIRE(h.hit);
  CHECK(h.range == Approx(1.5 / std::sin(M_PI / 180.0)));
  h = s.scene.cast(o, Vector3(1, 0, 0), 200.0);
  REQUIRE(h.hit);
  CHECK(h.range == Approx(150.0));
  CHECK((h.normal - Vector3(-1, 0, 0)).norm() < 1e-12);
  CHECK(!s.scene.cast(o, Vector3(1, 0, 0), 100.0).hit);  // beyond max range
  // The pillar in the room: from (2, 4, 1) towards +x it is hit at x = 4.5.
  const Scenario r = makeScenario("room");
  h = r.scene.cast(Vector3(2, 4, 1), Vector3(1, 0, 0), 100.0);
  REQUIRE(h.hit);
  CHECK(h.range == Approx(2.5));
  CHECK(h.box == static_cast<int>(r.scene.spaces.size()));
  // subt_course: looking down the corridor from the room passes through the opening, under the
  // shaft's foot, to the corridor's far end x = 175 — out of the 100 m range.
  const Scenario sc = makeScenario("subt_course");
  CHECK(!sc.scene.cast(Vector3(8, 0, 1.5), Vector3(1, 0, 0), 100.0).hit);
  h = sc.scene.cast(Vector3(8, 0, 1.5), Vector3(1, 0, 0), 200.0);
  REQUIRE(h.hit);
  CHECK(h.point.x() == Approx(175.0));
}

TEST_CASE("A moving LiDAR sweep lands on the walls when each point uses its own time", "[datasets][sim]") {
  const Scenario s = makeScenario("corridor");
  const SplineTrajectory traj(s.waypoints, 20.0);  // ~2.9 m/s
  LidarConfig c;
  c.range_noise_sigma_m = 0.0;
  std::mt19937_64 rng(3);
  const double t0 = 10.0;
  const LidarScan scan = simulateLidarScan(s.scene, traj, c, t0, 0, rng);
  // Every ray returns but the few near-level ones along the axis that run out of range (the end
  // walls are > 100 m away): they are missing, not placed at max range.
  CHECK(scan.points.size() <= static_cast<std::size_t>(16 * 1800));
  CHECK(scan.points.size() > static_cast<std::size_t>(0.98 * 16 * 1800));
  REQUIRE(scan.t_offset_ns.size() == scan.points.size());
  const Box& b = s.scene.spaces[0];
  auto wallDistance = [&](const Vector3& p) {
    return std::min({std::abs(p.x() - b.lo.x()), std::abs(p.x() - b.hi.x()), std::abs(p.y() - b.lo.y()),
                     std::abs(p.y() - b.hi.y()), std::abs(p.z() - b.lo.z()), std::abs(p.z() - b.hi.z())});
  };
  double own = 0.0, start = 0.0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Vector3& pl = scan.points[i];
    own = std::max(own, wallDistance(traj.pose(t0 + scan.offsetSeconds(i)) * c.T_B_L * pl));
    start = std::max(start, wallDistance(traj.pose(t0) * c.T_B_L * pl));
  }
  CHECK(own < 1e-4);   // ns rounding of the firing times
  CHECK(start > 0.1);  // ignoring the motion during the sweep is visibly wrong
  CHECK(scan.t_offset_ns.back() == static_cast<std::uint32_t>(std::llround(0.1 * 1799.0 / 1800.0 * 1e9)));
}

TEST_CASE("In the elevator shaft a horizontal LiDAR sees only walls (height is unobservable)",
          "[datasets][sim]") {
  const Scenario s = makeScenario("elevator_shaft");
  const SplineTrajectory traj(s.waypoints, 30.0);
  LidarConfig c;
  std::mt19937_64 rng(5);
  const double t = 15.0;
  const LidarScan scan = simulateLidarScan(s.scene, traj, c, t, 0, rng);
  REQUIRE(!scan.points.empty());
  const double z = (traj.pose(t) * c.T_B_L).translation().z();
  double dz = 0.0;
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    dz = std::max(dz, std::abs((traj.pose(t + scan.offsetSeconds(i)) * c.T_B_L * scan.points[i]).z() - z));
  // ±15° beams on walls ≤ 1.8 m away reach ±0.5 m (plus the tilt of the drone): no floor, no ceiling.
  CHECK(dz < 1.5);
  CHECK(z > 10.0);
}

TEST_CASE("Fisheye rendering: textured walls have corners, the dark room has almost none",
          "[datasets][sim]") {
  CameraConfig c;
  // The equidistant model: the centre pixel looks along +z, r = f·π/2 is 90° off axis.
  Vector3 ray;
  REQUIRE(fisheyeRay(c, 0.5 * (c.width - 1), 0.5 * (c.height - 1), ray));
  CHECK((ray - Vector3(0, 0, 1)).norm() < 1e-12);
  REQUIRE(fisheyeRay(c, 0.5 * (c.width - 1) + c.focal_px * M_PI / 2, 0.5 * (c.height - 1), ray));
  CHECK(std::abs(ray.z()) < 1e-12);
  CHECK(!fisheyeRay(c, 0.5 * (c.width - 1) + c.focal_px * 1.7, 0.5 * (c.height - 1), ray));  // 97° > fov / 2

  const SE3 pose(SO3::exp(Vector3(0, 0, 0.3)), Vector3(3, 3, 1.5));  // inside the room, facing the far wall
  const cv::Mat lit = render(makeScenario("room"), c, pose, 1);
  const cv::Mat dark = render(makeScenario("dark_room"), c, pose, 1);
  const Scenario corridor = makeScenario("corridor"), plain = makeScenario("textureless_corridor");
  const SE3 in_corridor(SO3(), Vector3(20, 0, 1.5));
  const cv::Mat textured = render(corridor, c, in_corridor, 2), untextured = render(plain, c, in_corridor, 2);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(lit, corners, 1000, 0.01, 5);
  const std::size_t lit_corners = corners.size();
  // An absolute threshold (1 % of the lit image's strongest corner), as a tracker tuned for a lit
  // scene would use: relative thresholds would find "corners" in pure read noise.
  cv::Mat eig;
  cv::cornerMinEigenVal(lit, eig, 3, 3);
  double max_eig = 0.0;
  cv::minMaxLoc(eig, nullptr, &max_eig);
  const double thr = 0.01 * max_eig;
  const double n_lit = cornerCount(lit, thr), n_dark = cornerCount(dark, thr);
  const double n_tex = cornerCount(textured, thr), n_plain = cornerCount(untextured, thr);
  INFO("goodFeaturesToTrack lit " << lit_corners << "; above threshold: lit " << n_lit << ", dark " << n_dark
                                  << ", textured corridor " << n_tex << ", textureless " << n_plain);
  CHECK(lit_corners > 150);
  CHECK(n_lit > 150);
  CHECK(n_tex > 150);
  CHECK(n_dark < 5);
  CHECK(n_plain < n_tex / 5);
  CHECK(cv::mean(dark)[0] < 8.0);
  CHECK(cv::mean(lit)[0] > 60.0);
}

TEST_CASE("simulate writes a readable EuRoC-layout dataset, PNGs decode, config defaults match",
          "[datasets][sim]") {
  const fs::path dir = testing::testTempDir() / "sim";
  fs::remove_all(dir);
  SimConfig c = loadSimConfig(defaultSimConfigPath());
  // The shipped YAML equals the built-in defaults.
  const SimConfig d;
  CHECK(c.imu.gyroscope_noise_density == d.imu.gyroscope_noise_density);
  CHECK(c.imu.accelerometer_random_walk == d.imu.accelerometer_random_walk);
  CHECK(c.lidar.beams == d.lidar.beams);
  CHECK(c.lidar.T_B_L.isApprox(d.lidar.T_B_L, 1e-12));
  CHECK(c.camera.T_B_C.isApprox(d.camera.T_B_C, 1e-12));
  CHECK(c.camera.width == d.camera.width);
  CHECK(c.start_time_ns == d.start_time_ns);
  CHECK(c.rest_s == d.rest_s);
  c.camera.width = 64;
  c.camera.height = 48;
  c.camera.focal_px = 18;
  const auto sum = runSimulation(makeScenario("subt_course"), c, 3, 2.0, dir.string());
  CHECK(sum.imu_samples == 401);
  CHECK(sum.lidar_scans == 20);
  CHECK(sum.camera_frames == 31);
  const EurocDataset ds = loadEuroc(dir.string());
  CHECK(ds.imu.size() == 401);
  CHECK(ds.cam0.size() == 31);
  CHECK(ds.lidar0.size() == 20);
  CHECK(ds.ground_truth.states.size() == 401);
  CHECK(ds.ground_truth.has_bias);
  REQUIRE(ds.cam0_calibration);
  CHECK(ds.cam0_calibration->distortion_model == "equidistant");
  REQUIRE(ds.lidar0_calibration);
  CHECK(ds.lidar0_calibration->beam_elevations_deg.size() == 16);
  CHECK(mergedEvents(ds).size() == 401 + 31 + 20);
  // The simulator's output read by the loader of real data: the scan at its data.csv stamp.
  const LidarScan scan = readScan(ds.lidar0[5]);
  // All rays but the few near-level ones down the corridor, whose far end is beyond range.
  CHECK(scan.points.size() <= 16u * 1800u);
  CHECK(scan.points.size() > 0.98 * 16 * 1800);
  CHECK(scan.hasTimes());
  CHECK(scan.ring.size() == scan.points.size());
  CHECK(scan.t_ns == ds.lidar0[5].t_ns);  // the first column hits a wall in the course
  const cv::Mat img = cv::imread(ds.cam0[10].image_path, cv::IMREAD_UNCHANGED);
  REQUIRE(!img.empty());
  CHECK(img.cols == 64);
  CHECK(img.type() == CV_8U);
  // The ground truth evaluates against itself with zero error.
  EvaluationOptions o;
  const auto gt = toTrajectory(ds.ground_truth.states);
  CHECK(evaluateTrajectory(gt, gt, o).ate_rmse_m < 1e-9);
  // Deterministic: a second run with the same seed writes the same IMU file.
  const fs::path dir2 = testing::testTempDir() / "sim2";
  fs::remove_all(dir2);
  c.camera.enabled = false;
  c.lidar.enabled = false;
  runSimulation(makeScenario("subt_course"), c, 3, 2.0, dir2.string());
  std::ifstream f1(dir / "mav0/imu0/data.csv"), f2(dir2 / "mav0/imu0/data.csv");
  const std::string s1((std::istreambuf_iterator<char>(f1)), {}),
      s2((std::istreambuf_iterator<char>(f2)), {});
  CHECK(s1 == s2);

  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << "imu:\n  rate_hz: 200\n  gyro_noise: 1\n";
  CHECK_THROWS_WITH(loadSimConfig(bad.string()),
                    Catch::Contains("bad.yaml:3") && Catch::Contains("imu.gyro_noise"));
  CHECK_THROWS_AS(makeScenario("cave"), InputError);
}

TEST_CASE("A static start: still at the first pose, the IMU reads gravity and bias, then the same path",
          "[datasets][sim]") {
  const Scenario s = makeScenario("room");
  const double rest = 1.0, flight = 20.0;
  const SplineTrajectory still(s.waypoints, flight, 2.0, rest), plain(s.waypoints, flight);
  CHECK(still.duration() == Approx(rest + flight));
  // The spline itself starts at rest, so leaving the static start is continuous.
  const KinematicState k0 = plain.state(0.0);
  CHECK(k0.v_W.norm() < 1e-12);
  CHECK(k0.a_W.norm() < 1e-12);
  CHECK(k0.omega_B.norm() < 1e-9);
  // After the rest the flight is the unchanged path, shifted by rest.
  for (double t : {0.0, 0.5, 3.0, 12.0, flight}) {
    CHECK(still.pose(rest + t).isApprox(plain.pose(t), 1e-12));
    CHECK((still.state(rest + t).v_W - plain.state(t).v_W).norm() < 1e-12);
  }
  ImuConfig c;
  std::mt19937_64 rng(11);
  const ImuSimulation imu = simulateImu(still, c, 0, rng, true);
  const auto N = static_cast<std::size_t>(rest * c.rate_hz);  // samples with t < rest
  const SE3 T0 = imu.ground_truth[0].T_W_B();
  Vector3 mean_a = Vector3::Zero(), mean_g = Vector3::Zero(), mean_ba = Vector3::Zero(), mean_bg = Vector3::Zero();
  for (std::size_t k = 0; k <= N; ++k) {  // ground truth constant up to and including t = rest
    const auto& gt = imu.ground_truth[k];
    CHECK(gt.T_W_B().matrix() == T0.matrix());
    CHECK(gt.v_W().norm() < 1e-15);  // the spline's start: rounding of a sum of equal control points
  }
  for (std::size_t k = 0; k < N; ++k) {
    mean_a += imu.samples[k].accel / static_cast<double>(N);
    mean_g += imu.samples[k].gyro / static_cast<double>(N);
    mean_ba += accelBias(imu.ground_truth[k].bias) / static_cast<double>(N);
    mean_bg += gyroBias(imu.ground_truth[k].bias) / static_cast<double>(N);
  }
  // Accelerometer at rest: R_W_Bᵀ·(0, 0, g) (world gravity −g e_z) + bias. The mean of N white
  // samples of σ_d = density / √Δt has σ_d / √N per axis; 4 of those bound it (p ≈ 6e-5 per axis).
  const double dt = 1.0 / c.rate_hz, n = static_cast<double>(N);
  const double tol_a = 4.0 * c.accelerometer_noise_density / std::sqrt(dt) / std::sqrt(n);
  const double tol_g = 4.0 * c.gyroscope_noise_density / std::sqrt(dt) / std::sqrt(n);
  const Vector3 f = T0.rotation().inverse() * Vector3(0, 0, kGravity);
  CHECK((mean_a - f - mean_ba).cwiseAbs().maxCoeff() < tol_a);
  CHECK((mean_g - mean_bg).cwiseAbs().maxCoeff() < tol_g);
  // The bias is visible above that noise (it is what the static initialisation estimates).
  CHECK(mean_bg.norm() > tol_g);

  // Config round trip keeps rest_s; a run lasts rest + flight; a negative rest names file and line.
  const fs::path dir = testing::testTempDir() / "sim_rest";
  fs::remove_all(dir);
  SimConfig sc;
  sc.rest_s = 1.5;
  sc.camera.enabled = false;
  sc.lidar.enabled = false;
  const auto sum = runSimulation(s, sc, 3, 1.0, dir.string());
  CHECK(sum.imu_samples == 501);
  CHECK(loadSimConfig((dir / "sim_config.yaml").string()).rest_s == 1.5);
  const fs::path bad = dir / "bad_rest.yaml";
  std::ofstream(bad) << "control_spacing_m: 2\nrest_s: -1\n";
  CHECK_THROWS_AS(loadSimConfig(bad.string()), InputError);
  CHECK_THROWS_WITH(loadSimConfig(bad.string()), Catch::Contains("bad_rest.yaml:2") && Catch::Contains("rest_s"));
}
