// The visual source inside the estimator, on a simulated room: landmarks from the simulator's
// surfaces seen through its fisheye, the simulator's IMU. Specifications: vision recovers the
// trajectory the IMU alone loses; a failed frame's factors are rejected by the gate (and logged as
// "visual"); the window stays bounded however long the run.
#include <catch2/catch.hpp>
#include <random>
#include <set>

#include <strata/core/key.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/fusion/estimator.hpp>

using namespace strata;
using namespace strata::fusion;
namespace sim = strata::datasets::sim;

namespace {

struct Scene {
  sim::SimConfig config;
  std::unique_ptr<sim::SplineTrajectory> traj;
  sim::ImuSimulation imu;
  std::vector<Vector3> points;
  visual::Camera camera = visual::cameraFromCalibration(sim::cameraCalibration(sim::CameraConfig()));
};

// `duration_s` of the room flight after 1 s at rest; landmarks on the walls every 0.5 m.
Scene makeRoom(double duration_s) {
  Scene s;
  const sim::Scenario room = sim::makeScenario("room");
  s.traj =
      std::make_unique<sim::SplineTrajectory>(room.waypoints, duration_s, s.config.control_spacing_m, 1.0);
  std::mt19937_64 rng(3);
  s.imu = sim::simulateImu(*s.traj, s.config.imu, s.config.start_time_ns, rng);
  s.points = sim::sampleSurfaces(room.scene, 1.0, s.traj->pose(0.0).translation(), 30.0);
  return s;
}

// The frame at time t: every landmark in front of the camera that the fisheye model projects into
// the image, with σ = 0.5 px noise; the landmark index is the track id.
VisualFrame frameAt(const Scene& s, std::int64_t t_ns, std::mt19937_64& rng) {
  const double t = 1e-9 * static_cast<double>(t_ns - s.config.start_time_ns);
  const SE3 T_C_W = (s.traj->pose(t) * s.config.camera.T_B_C).inverse();
  std::normal_distribution<double> n(0.0, 0.5);
  VisualFrame f;
  f.t_ns = t_ns;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Vector3 p_C = T_C_W * s.points[i];
    Vector2 uv;
    if (p_C.z() < 0.5 * p_C.norm() || p_C.norm() > 12.0 || !s.camera.project(p_C, uv) ||
        !s.camera.inImage(uv, 10.0))
      continue;
    f.features.push_back({static_cast<int>(i), uv + Vector2(n(rng), n(rng))});
  }
  return f;
}

EstimatorParams params(const Scene& s) {
  EstimatorParams p;
  const sim::ImuConfig& c = s.config.imu;
  p.imu.gyro_noise_density = c.gyroscope_noise_density;
  p.imu.accel_noise_density = c.accelerometer_noise_density;
  p.imu.gyro_random_walk = c.gyroscope_random_walk;
  p.imu.accel_random_walk = c.accelerometer_random_walk;
  p.visual.camera = s.camera;
  p.visual.T_B_C = s.config.camera.T_B_C;
  p.visual.pixel_sigma = 0.5;
  p.on_message = [](const std::string&) {};
  return p;
}

// Feeds the IMU and, when `with_camera`, a frame every 1/15 s (`health` decides each verdict).
// `on_frame` sees the estimator after each frame.
void run(const Scene& s, Estimator& est, bool with_camera,
         const std::function<Health(std::int64_t)>& health = {},
         const std::function<void(const Estimator&)>& on_frame = {}) {
  // The start is off as a real one is: 5 cm/s of velocity error, biases unknown (zero).
  const datasets::GroundTruthState& g0 = s.imu.ground_truth.front();
  NavState start = g0.state;
  start.velocity += Vector3(0.05, -0.05, 0.0);
  est.initialize({g0.t_ns, start, ImuBias::Zero()});
  std::mt19937_64 rng(5);
  const std::int64_t dt = static_cast<std::int64_t>(1e9 / 15.0);
  std::int64_t next_frame = g0.t_ns + dt;
  for (const ImuSample& m : s.imu.samples) {
    if (m.t_ns <= g0.t_ns) continue;
    est.addImu(m);
    if (with_camera && m.t_ns >= next_frame) {
      VisualFrame f = frameAt(s, next_frame, rng);
      if (health) f.health = health(next_frame);
      est.addVisualFrame(f);
      if (on_frame) on_frame(est);
      next_frame += dt;
    }
  }
}

double ate(const Scene& s, const Estimator& est) {
  datasets::EvaluationOptions eo;
  eo.alignment = datasets::Alignment::PosYaw;
  return datasets::evaluateTrajectory(datasets::toTrajectory(s.imu.ground_truth), est.trajectory(), eo)
      .ate_rmse_m;
}

}  // namespace

TEST_CASE("a visual-inertial estimator recovers a simulated room flight the IMU alone loses",
          "[visual][sanitizer_slow]") {
  const Scene s = makeRoom(12.0);
  Estimator vio(params(s)), imu_only(params(s));
  run(s, vio, true);
  run(s, imu_only, false);
  const double e_vio = ate(s, vio), e_imu = ate(s, imu_only);
  INFO("ATE vio " << e_vio << " m, IMU only " << e_imu << " m, keyframes " << vio.visualKeyframes());
  // 0.5 px at f = 90 px (5.6 mrad) over landmarks 1–6 m away: centimetres; the IMU alone, from a
  // start 5 cm/s off with unknown biases, drifts by decimetres to metres.
  CHECK(e_vio < 0.1);
  CHECK(e_vio < 0.25 * e_imu);
  CHECK(vio.visualFailures() == 0);
  int with_landmarks = 0;
  for (const VisualRecord& r : vio.visualLog()) with_landmarks += r.keyframe && r.observations > 0;
  CHECK(with_landmarks > vio.visualKeyframes() / 2);
}

TEST_CASE("a frame whose health failed is rejected by the gate and logged as visual", "[visual]") {
  const Scene s = makeRoom(6.0);
  const std::int64_t t_bad = s.config.start_time_ns + 3'000'000'000LL;  // 3.0–3.3 s: 5 frames
  Estimator est(params(s));
  run(s, est, true, [&](std::int64_t t) {
    return t >= t_bad && t < t_bad + 300'000'000LL ? Health::kFailed : Health::kHealthy;
  });
  int failed_seen = 0, recovering = 0;
  for (const GateRecord& g : est.gate().log()) {
    if (g.source != "visual") continue;
    if (g.health == Health::kFailed) {
      ++failed_seen;
      CHECK(g.outcome == GateOutcome::kReject);
    }
    // After a failure the gate waits for min_dwell healthy verdicts.
    if (g.stamp_ns >= t_bad + 300'000'000LL && g.outcome == GateOutcome::kReject) ++recovering;
  }
  int failed_frames = 0;
  for (const VisualRecord& r : est.visualLog()) failed_frames += r.health == Health::kFailed;
  REQUIRE(failed_frames >= 4);  // 0.3 s at 15 Hz
  CHECK(failed_seen == failed_frames);
  CHECK(recovering == est.gate().policy().min_dwell - 1);
  for (const VisualRecord& r : est.visualLog())
    if (r.health == Health::kFailed) CHECK((r.state < 0 && r.observations == 0));
  // 5 refused + 4 recovering frames < failed_frames_to_declare: not declared failed.
  CHECK(est.visualFailures() == 0);
}

TEST_CASE("a long failure is declared once and the visual side restarts from the fused state", "[visual]") {
  const Scene s = makeRoom(8.0);
  const std::int64_t t_bad = s.config.start_time_ns + 3'000'000'000LL;
  Estimator est(params(s));
  run(s, est, true, [&](std::int64_t t) {
    return t >= t_bad && t < t_bad + 1'500'000'000LL ? Health::kFailed : Health::kHealthy;
  });
  CHECK(est.visualFailures() == 1);
  int new_after = 0;
  for (const VisualRecord& r : est.visualLog())
    if (r.t_ns > t_bad + 2'000'000'000LL) new_after += r.new_landmarks;
  CHECK(new_after > 20);
  // Restarted, vision still holds the drift the IMU alone makes over the whole flight.
  Estimator imu_only(params(s));
  run(s, imu_only, false);
  INFO("ATE " << ate(s, est) << " m, IMU only " << ate(s, imu_only) << " m");
  CHECK(ate(s, est) < 0.5 * ate(s, imu_only));
}

TEST_CASE("the window stays bounded: keyframes and their landmarks are marginalised",
          "[visual][sanitizer_slow]") {
  const Scene s = makeRoom(20.0);
  EstimatorParams p = params(s);
  Estimator est(p);
  std::size_t max_vars = 0, max_factors = 0;
  run(s, est, true, {}, [&](const Estimator& e) {
    max_vars = std::max(max_vars, e.smoother().estimate().size());
    max_factors = std::max(max_factors, e.smoother().factors().size());
  });
  const int states = p.window_states;
  INFO("max variables " << max_vars << ", factors " << max_factors << ", keyframes "
                        << est.visualKeyframes());
  REQUIRE(est.visualKeyframes() > 3 * states);
  // X V B per state + the live landmarks (at most max_landmarks), and their landmarks' factors.
  CHECK(max_vars <= static_cast<std::size_t>(3 * (states + 1) + p.visual.max_landmarks));
  CHECK(max_factors <= static_cast<std::size_t>(2 * states + 2 + p.visual.max_landmarks * (states + 2)));
  // Every landmark in the window shares its stamp with a keyframe in the window (its host).
  std::set<std::int64_t> pose_stamps;
  for (const auto& [k, t] : est.smoother().timestamps())
    if (keySymbol(k) == 'x') pose_stamps.insert(t);
  for (const auto& [k, t] : est.smoother().timestamps())
    if (keySymbol(k) == 'd') CHECK(pose_stamps.count(t) == 1);
}
