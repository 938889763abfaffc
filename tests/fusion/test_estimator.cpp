// The estimator on synthetic streams: initialisation (given state, static start), bad input
// refused without a trace, sensor outages reported while the estimator carries on, configuration.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <random>

#include <strata/core/errors.hpp>
#include <strata/frontends/fusion/estimator.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>
#include <strata/frontends/fusion/image_feed.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::fusion;

namespace {
constexpr std::int64_t kT0 = 1'000'000'000'000LL;
constexpr std::int64_t kImuPeriod = 5'000'000;  // 200 Hz

struct Recorder {
  std::vector<std::string> lines;
  bool contains(const std::string& s) const {
    for (const auto& l : lines)
      if (l.find(s) != std::string::npos) return true;
    return false;
  }
};

EstimatorParams testParams(Recorder& rec) {
  EstimatorParams p;
  p.imu.gyro_noise_density = 1.2e-4;
  p.imu.accel_noise_density = 1.2e-3;
  p.imu.gyro_random_walk = 2e-5;
  p.imu.accel_random_walk = 2e-4;
  p.on_message = [&rec](const std::string& m) { rec.lines.push_back(m); };
  return p;
}

// A body at rest with attitude R_W_B: the accelerometer measures R_W_Bᵀ·(−g) + b_a.
ImuSample restingSample(std::int64_t t, const SO3& R_W_B, const ImuBias& bias, std::mt19937& rng,
                        double noise) {
  std::normal_distribution<double> n(0.0, 1.0);
  ImuSample s;
  s.t_ns = t;
  s.gyro = gyroBias(bias) + noise * 0.0017 * Vector3(n(rng), n(rng), n(rng));
  s.accel = R_W_B.inverse() * Vector3(0, 0, 9.81) + accelBias(bias) +
            noise * 0.017 * Vector3(n(rng), n(rng), n(rng));
  return s;
}

EstimatorState restingState(std::int64_t t) {
  EstimatorState s;
  s.t_ns = t;
  return s;
}
}  // namespace

TEST_CASE("a static start recovers gravity's direction and the gyro bias from the first second") {
  Recorder rec;
  Estimator est(testParams(rec));
  const SO3 R_true = SO3::exp(Vector3(0.05, -0.08, 0.3));  // roll/pitch of a few degrees
  const ImuBias bias = makeImuBias(Vector3(0.004, -0.003, 0.002), Vector3::Zero());
  std::mt19937 rng(1);
  for (int i = 0; i <= 200; ++i) est.addImu(restingSample(kT0 + i * kImuPeriod, R_true, bias, rng, 1.0));
  REQUIRE(est.initialized());
  CHECK(rec.contains("initialised from a static start"));
  const EstimatorState s = est.estimate();
  // Gravity direction in the body: 200 samples of 0.017 m/s² noise give 1.2e-3 m/s² on the mean,
  // 1.2e-4 rad of tilt; the gyro bias mean is good to 0.0017/√200 = 1.2e-4 rad/s.
  const Vector3 up_est = s.nav.pose.rotation().inverse() * Vector3::UnitZ();
  const Vector3 up_true = R_true.inverse() * Vector3::UnitZ();
  CHECK(std::acos(std::min(1.0, up_est.dot(up_true))) < 5 * 1.2e-4);
  CHECK((gyroBias(s.bias) - gyroBias(bias)).norm() < 5 * 1.2e-4 * std::sqrt(3.0));
}

TEST_CASE("a static start refuses an IMU that moves, naming what it measured") {
  Recorder rec;
  Estimator est(testParams(rec));
  std::mt19937 rng(2);
  std::string what;
  try {
    for (int i = 0; i <= 200; ++i) {
      ImuSample s = restingSample(kT0 + i * kImuPeriod, SO3(), ImuBias::Zero(), rng, 1.0);
      s.gyro.z() += 0.5 * std::sin(0.1 * i);  // turning back and forth
      est.addImu(s);
    }
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  CHECK(what.find("not at rest") != std::string::npos);
  CHECK(what.find("gyro std") != std::string::npos);
}

TEST_CASE("bad IMU input is refused with its stamp and leaves the estimator as it was") {
  Recorder rec;
  Estimator a(testParams(rec)), b(testParams(rec));
  a.initialize(restingState(kT0));
  b.initialize(restingState(kT0));
  std::mt19937 rng_a(3), rng_b(3), rng_bad(4);
  for (int i = 0; i <= 300; ++i) {
    const std::int64_t t = kT0 + i * kImuPeriod;
    a.addImu(restingSample(t, SO3(), ImuBias::Zero(), rng_a, 1.0));
    b.addImu(restingSample(t, SO3(), ImuBias::Zero(), rng_b, 1.0));
    if (i == 150) {
      ImuSample nan = restingSample(t + 1, SO3(), ImuBias::Zero(), rng_bad, 0.0);
      nan.accel.y() = std::nan("");
      CHECK_THROWS_WITH(b.addImu(nan),
                        Catch::Contains("non-finite") && Catch::Contains(std::to_string(t + 1)));
      ImuSample back = restingSample(t - kImuPeriod, SO3(), ImuBias::Zero(), rng_bad, 0.0);
      CHECK_THROWS_WITH(b.addImu(back),
                        Catch::Contains(std::to_string(t - kImuPeriod)) && Catch::Contains("not after"));
    }
  }
  // Both made the same IMU-only states (every max_state_interval_s) with the same estimates.
  REQUIRE(a.numStates() == b.numStates());
  CHECK(a.numStates() == 3);  // the start and one IMU-only state per 0.5 s of samples (1.5 s)
  CHECK(a.estimate().nav.pose.translation().isApprox(b.estimate().nav.pose.translation(), 1e-12));
}

TEST_CASE(
    "bad sweeps are refused with their stamp, an empty sweep is reported and the run goes on on the IMU") {
  Recorder rec;
  Estimator est(testParams(rec));
  est.initialize(restingState(kT0));
  std::mt19937 rng(4);
  int next = 1;
  auto imuUntil = [&](std::int64_t t) {
    for (; kT0 + next * kImuPeriod <= t; ++next)
      est.addImu(restingSample(kT0 + next * kImuPeriod, SO3(), ImuBias::Zero(), rng, 1.0));
  };
  datasets::LidarScan empty;
  empty.t_ns = kT0 + 100'000'000;
  imuUntil(empty.t_ns);
  est.addLidarScan(empty);
  CHECK(rec.contains("lidar: empty sweep"));
  CHECK(est.numStates() == 2);
  CHECK(est.lidarLog().back().note == "empty sweep");

  datasets::LidarScan nan;
  nan.t_ns = kT0 + 200'000'000;
  nan.points = {Vector3(1, 2, 3), Vector3(std::nan(""), 0, 0)};
  CHECK_THROWS_WITH(est.addLidarScan(nan),
                    Catch::Contains("non-finite point 1") && Catch::Contains(std::to_string(nan.t_ns)));
  datasets::LidarScan old;
  old.t_ns = kT0 + 50'000'000;
  CHECK_THROWS_WITH(est.addLidarScan(old),
                    Catch::Contains(std::to_string(old.t_ns)) && Catch::Contains("does not end after"));
  CHECK(est.pendingScans() == 0);

  // No sweep for over sensor_timeout_s: reported once, and the IMU keeps making states.
  imuUntil(kT0 + 2'500'000'000LL);
  CHECK(rec.contains("lidar: no sweep since"));
  CHECK(est.numStates() >= 5);
  // At rest on a noise-free model the IMU-only states stay where they were (0.5 s of 0.017 m/s²
  // white noise: millimetres).
  CHECK(est.estimate().nav.pose.translation().norm() < 0.05);
}

TEST_CASE("an IMU gap is reported and bridged") {
  Recorder rec;
  Estimator est(testParams(rec));
  est.initialize(restingState(kT0));
  std::mt19937 rng(5);
  for (int i = 1; i <= 60; ++i)
    est.addImu(restingSample(kT0 + i * kImuPeriod, SO3(), ImuBias::Zero(), rng, 1.0));
  for (int i = 120; i <= 260; ++i)
    est.addImu(restingSample(kT0 + i * kImuPeriod, SO3(), ImuBias::Zero(), rng, 1.0));
  CHECK(rec.contains("imu: no sample for 0.3"));
  CHECK(est.numStates() >= 3);
  CHECK(est.estimate().nav.pose.translation().norm() < 0.05);
}

TEST_CASE("the configuration file overrides parameters and names an unknown key's file and line") {
  EstimatorParams p;
  applyConfig(defaultConfigPath(), p);  // the documented defaults are the code's defaults
  EstimatorParams d;
  CHECK(p.window_states == d.window_states);
  CHECK(p.lidar.scan_voxel_m == d.lidar.scan_voxel_m);
  CHECK(p.lidar.min_scan_points == d.lidar.min_scan_points);
  CHECK(p.lidar.map.voxel_m == d.lidar.map.voxel_m);
  CHECK(p.lidar.map.min_spread == d.lidar.map.min_spread);
  CHECK(p.lidar.map.plane_neighbors == d.lidar.map.plane_neighbors);
  CHECK(p.lidar.map.sparse_plane_radius_m == d.lidar.map.sparse_plane_radius_m);
  CHECK(p.lidar.map.max_distance_m == d.lidar.map.max_distance_m);
  CHECK(p.lidar.registration.sigma_m == d.lidar.registration.sigma_m);
  CHECK(p.lidar.min_aligned_fraction == d.lidar.min_aligned_fraction);
  CHECK(p.gate.condition_enter == d.gate.condition_enter);
  CHECK(p.gate.signal == d.gate.signal);
  CHECK(p.prior_accel_bias_sigma == d.prior_accel_bias_sigma);

  const std::string good = testing::writeTempFile(
      "good.yaml", "gate:\n  enabled: false\n  signal: either\nestimator:\n  window_states: 7\n");
  applyConfig(good, p);
  CHECK_FALSE(p.gate_enabled);
  CHECK(p.gate.signal == GatePolicy::Signal::kEither);
  CHECK(p.window_states == 7);

  const std::string bad = testing::writeTempFile("bad.yaml", "gate:\n  enabled: true\n  condition_entr: 3\n");
  CHECK_THROWS_WITH(applyConfig(bad, p),
                    Catch::Contains(bad + ":3") && Catch::Contains("gate.condition_entr"));
  const std::string range = testing::writeTempFile("range.yaml", "estimator:\n  window_states: 1\n");
  CHECK_THROWS_WITH(applyConfig(range, p), Catch::Contains(range + ":2") && Catch::Contains("at least 2"));
}

TEST_CASE("the visual section: the documented defaults are the code's, and bad values name file and line") {
  // Every field moved off its default first: a key missing from the file would leave it there.
  EstimatorParams p;
  ImageFrontendParams f;
  VisualSourceParams& v = p.visual;
  visual::HealthThresholds& h = f.health;
  for (double* x :
       {&v.pixel_sigma, &v.keyframe_parallax_px, &v.keyframe_max_interval_s, &v.keyframe_min_interval_s,
        &v.max_prediction_error_px, &v.min_parallax_deg, &v.default_depth_m, &v.min_depth_m, &v.max_depth_m,
        &v.inverse_depth_prior_sigma, &v.stationary_parallax_px, &v.stationary_velocity_sigma,
        &h.failed_min_snr, &h.degraded_min_snr})
    *x = 2.0 * *x + 1.0;
  v.keyframe_min_shared_ratio = 0.9;
  h.failed_outlier_share = h.degraded_outlier_share = 0.99;
  for (int* x : {&v.stationary_min_shared, &v.max_landmarks, &v.failed_frames_to_declare,
                 &f.tracker.max_features, &f.tracker.window_px, &h.failed_min_tracked,
                 &h.degraded_min_tracked})
    *x = 2 * *x + 1;
  f.max_depth_age_s = -1.0;  // LiDAR depth off
  f.tracker.refine_against_first = !f.tracker.refine_against_first;
  applyConfig(defaultConfigPath(), p, f);
  const VisualSourceParams dv;
  const ImageFrontendParams df;
  CHECK(v.pixel_sigma == dv.pixel_sigma);
  CHECK(v.keyframe_parallax_px == dv.keyframe_parallax_px);
  CHECK(v.keyframe_min_shared_ratio == dv.keyframe_min_shared_ratio);
  CHECK(v.keyframe_max_interval_s == dv.keyframe_max_interval_s);
  CHECK(v.keyframe_min_interval_s == dv.keyframe_min_interval_s);
  CHECK(v.max_prediction_error_px == dv.max_prediction_error_px);
  CHECK(v.min_parallax_deg == dv.min_parallax_deg);
  CHECK(v.default_depth_m == dv.default_depth_m);
  CHECK(v.min_depth_m == dv.min_depth_m);
  CHECK(v.max_depth_m == dv.max_depth_m);
  CHECK(v.inverse_depth_prior_sigma == dv.inverse_depth_prior_sigma);
  CHECK(v.stationary_parallax_px == dv.stationary_parallax_px);
  CHECK(v.stationary_min_shared == dv.stationary_min_shared);
  CHECK(v.stationary_velocity_sigma == dv.stationary_velocity_sigma);
  CHECK(v.max_landmarks == dv.max_landmarks);
  CHECK(v.failed_frames_to_declare == dv.failed_frames_to_declare);
  CHECK(f.tracker.max_features == df.tracker.max_features);
  CHECK(f.tracker.window_px == df.tracker.window_px);
  CHECK(f.tracker.refine_against_first == df.tracker.refine_against_first);
  CHECK(f.max_depth_age_s == df.max_depth_age_s);
  CHECK(h.failed_min_tracked == df.health.failed_min_tracked);
  CHECK(h.degraded_min_tracked == df.health.degraded_min_tracked);
  CHECK(h.failed_outlier_share == df.health.failed_outlier_share);
  CHECK(h.degraded_outlier_share == df.health.degraded_outlier_share);
  CHECK(h.failed_min_snr == df.health.failed_min_snr);
  CHECK(h.degraded_min_snr == df.health.degraded_min_snr);

  // A key changes its one field; lidar_depth: false turns the frontend's depth off.
  const std::string good = testing::writeTempFile(
      "visual.yaml",
      "visual:\n  keyframe_parallax_px: 20\n  lidar_depth: false\n  health_failed_min_snr: 2\n");
  applyConfig(good, p, f);
  CHECK(v.keyframe_parallax_px == 20.0);
  CHECK(f.max_depth_age_s < 0.0);
  CHECK(h.failed_min_snr == 2.0);
  CHECK(v.pixel_sigma == dv.pixel_sigma);

  const std::string range =
      testing::writeTempFile("share.yaml", "visual:\n  keyframe_min_shared_ratio: 1.5\n");
  CHECK_THROWS_WITH(applyConfig(range, p, f), Catch::Contains(range + ":2") &&
                                                  Catch::Contains("visual.keyframe_min_shared_ratio") &&
                                                  Catch::Contains("must be in"));
  const std::string type = testing::writeTempFile("type.yaml", "visual:\n\n  max_landmarks: many\n");
  CHECK_THROWS_WITH(applyConfig(type, p, f), Catch::Contains(type + ":3") && Catch::Contains("wrong type"));
  const std::string depths =
      testing::writeTempFile("depths.yaml", "visual:\n  min_depth_m: 10\n  max_depth_m: 1\n");
  CHECK_THROWS_WITH(applyConfig(depths, p, f), Catch::Contains("inconsistent settings") &&
                                                   Catch::Contains("min_depth_m") && Catch::EndsWith(depths));
  const std::string health = testing::writeTempFile(
      "health.yaml", "visual:\n  health_failed_min_tracked: 50\n");  // above degraded (40)
  EstimatorParams fresh;
  ImageFrontendParams fresh_frontend;
  CHECK_THROWS_WITH(applyConfig(health, fresh, fresh_frontend),
                    Catch::Contains("inconsistent settings") && Catch::Contains("degraded_min_tracked"));
  // The overload without the frontend checks its keys all the same.
  EstimatorParams q;
  CHECK_THROWS_WITH(applyConfig(range, q), Catch::Contains(range + ":2"));
}

TEST_CASE("estimatorMotion follows the states up to the newest and their last twist beyond it") {
  Recorder rec;
  Estimator est(testParams(rec));
  CHECK(!estimatorMotion(est));  // nothing to follow before initialisation
  EstimatorState s = restingState(kT0);
  s.nav.velocity = Vector3(1.0, 0.0, 0.0);  // gliding along x at 1 m/s, the IMU measuring gravity alone
  est.initialize(s);
  std::mt19937 rng(1);
  int next = 1;
  auto imuUntil = [&](std::int64_t t) {
    for (; kT0 + next * kImuPeriod <= t; ++next)
      est.addImu(restingSample(kT0 + next * kImuPeriod, SO3(), ImuBias::Zero(), rng, 0.0));
  };
  CHECK((estimatorMotion(est)(kT0 + 200'000'000).translation() - s.nav.pose.translation()).norm() < 1e-12);
  imuUntil(kT0 + 800'000'000);  // an IMU-only state at 0.5 s (max_state_interval_s)
  REQUIRE(est.numStates() == 2);
  const lidar::PoseAtTime f = estimatorMotion(est);
  CHECK((f(kT0 + 250'000'000).translation() - Vector3(0.25, 0, 0)).norm() < 1e-3);  // between the states
  CHECK((f(kT0 + 700'000'000).translation() - Vector3(0.70, 0, 0)).norm() < 1e-3);  // on past the newest
  CHECK(f(kT0 - 1).translation().norm() < 1e-12);                                   // held before the first
}

TEST_CASE("a sweep moved to an image's time puts every point where the LiDAR sees it from there") {
  // The body moves at 2 m/s while turning at 0.5 rad/s; the LiDAR (offset and rotated on the body)
  // fires at fixed world points over 0.1 s. Seen from the LiDAR at the image's time, each point is
  // T_W_L(t)⁻¹·P_W; the sweep as taken is off by the motion since each point fired.
  const std::int64_t t0 = kT0;
  const lidar::PoseAtTime T_W_B = [&](std::int64_t t) {
    const double dt = 1e-9 * static_cast<double>(t - t0);
    return SE3(SO3::exp(Vector3(0, 0, 0.5 * dt)), Vector3(2.0 * dt, 0.1 * dt, 1.5));
  };
  const SE3 T_B_L(SO3::exp(Vector3(0.02, -0.03, 0.1)), Vector3(0.05, 0.0, 0.12));
  datasets::LidarScan scan;
  scan.t_ns = t0;
  scan.end_offset_ns = 100'000'000;
  std::vector<Vector3> world;
  for (int i = 0; i < 360; ++i) {
    const double az = 2.0 * M_PI * i / 360.0;
    world.emplace_back(4.0 * std::cos(az), 3.0 * std::sin(az), 1.5 + 0.5 * std::sin(3.0 * az));
    const std::uint32_t offset = static_cast<std::uint32_t>(100'000'000LL * i / 360);
    scan.t_offset_ns.push_back(offset);
    scan.points.push_back((T_W_B(t0 + offset) * T_B_L).inverse() * world.back());
  }
  const std::int64_t t_image = t0 + 66'666'667;
  const datasets::PointCloud moved = sweepAtTime(scan, T_B_L, T_W_B, t_image);
  REQUIRE(moved.size() == world.size());
  const SE3 T_L_W = (T_W_B(t_image) * T_B_L).inverse();
  double worst = 0.0, as_taken = 0.0;
  for (std::size_t i = 0; i < world.size(); ++i) {
    worst = std::max(worst, (moved[i] - T_L_W * world[i]).norm());
    as_taken = std::max(as_taken, (scan.points[i] - T_L_W * world[i]).norm());
  }
  CHECK(worst < 1e-9);
  CHECK(as_taken > 0.1);  // the error the sweep as taken would put into the depth
}
