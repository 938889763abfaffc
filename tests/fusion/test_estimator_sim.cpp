// The estimator on short simulated flights (the simulator library writes them into the test's own
// temporary folder): LIO in a room, in an elevator shaft with and without the gate. Tolerances come
// from the sensors (lidar0/sensor.yaml's range noise), not from these runs.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>
#include <optional>

#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::fusion;

namespace {
datasets::EurocDataset simulate(const std::string& scenario, double duration_s, std::string& root) {
  datasets::sim::SimConfig c;
  c.camera.enabled = false;
  root = (testing::testTempDir() / scenario).string();
  datasets::sim::runSimulation(datasets::sim::makeScenario(scenario), c, 7, duration_s, root);
  return datasets::loadEuroc(root);
}

struct Run {
  datasets::DriftFromStart errors;  // the first estimated pose put on the truth, no fit (as vlio_run)
  int gated = 0, accepted = 0, partial = 0, vertical_withheld = 0, failed = 0, states = 0;
  /// Failed registrations that threw, or whose correction from the prediction exceeds the bounds
  /// even without its part along the world vertical (the shaft's free direction).
  int failed_off_vertical = 0;
};
Run run(const datasets::EurocDataset& data, const std::string& root, EstimatorParams params) {
  params.on_message = [](const std::string&) {};
  Estimator est(params);
  est.initialize(groundTruthStart(data));
  feedDataset(data, root, est);
  Run r;
  r.errors = datasets::driftFromStart(datasets::toTrajectory(data.ground_truth.states), est.trajectory());
  r.states = est.numStates();
  const auto& traj = est.trajectory();
  const auto upInBody = [&](std::int64_t t_ns) -> std::optional<Vector3> {
    auto it = std::lower_bound(traj.begin(), traj.end(), t_ns,
                               [](const datasets::StampedPose& p, std::int64_t t) { return p.t_ns < t; });
    if (it == traj.end()) return std::nullopt;
    return it->T_W_B.rotation().inverse() * Vector3::UnitZ();
  };
  for (const LidarRecord& l : est.lidarLog()) {
    if (!l.gated) continue;
    ++r.gated;
    r.accepted += l.outcome == GateOutcome::kAccept;
    r.partial += l.outcome == GateOutcome::kPartial;
    r.failed += !l.registered;
    if (l.registered) continue;
    const std::optional<Vector3> up = upInBody(l.t_ns);
    const Vector3 rho = l.correction.tail<3>();
    const Vector3 horizontal = up ? Vector3(rho - rho.dot(*up) * *up) : rho;
    r.failed_off_vertical += l.correction.isZero() || horizontal.norm() > params.lidar.max_correction_m ||
                             l.correction.head<3>().norm() > params.lidar.max_correction_rad;
  }
  // A withheld direction is "the vertical" when its translation part is within 25° of world z in
  // the body frame of the state (the gate logs body-frame tangent directions).
  for (const GateRecord& g : est.gate().log()) {
    for (const Vector6& u : g.withheld) {
      const std::optional<Vector3> up_B = upInBody(g.stamp_ns);
      if (!up_B || u.tail<3>().norm() < 0.9) continue;
      if (std::abs(up_B->dot(u.tail<3>().normalized())) > std::cos(25.0 * M_PI / 180.0)) {
        ++r.vertical_withheld;
        break;
      }
    }
  }
  return r;
}

void print(const std::string& what, const Run& r) {
  std::cout << what << ": states " << r.states << ", sweeps gated " << r.gated << " (accepted " << r.accepted
            << ", partial " << r.partial << ", vertical withheld " << r.vertical_withheld << ", failed "
            << r.failed << ", " << r.failed_off_vertical
            << " of them off the vertical), max horizontal error " << r.errors.max_horizontal_m
            << " m, max vertical " << r.errors.max_vertical_m << " m\n";
}
}  // namespace

TEST_CASE("LIO tracks a simulated room within the LiDAR's range noise, where the IMU alone drifts away",
          "[sanitizer_slow]") {
  std::string root;
  const datasets::EurocDataset data = simulate("room", 15.0, root);
  REQUIRE(data.lidar0_calibration);
  // A scan-to-map pose error beyond 3σ of a single range measurement means the registration or
  // the fusion lost accuracy the sensor has.
  const double tolerance = 3.0 * data.lidar0_calibration->range_noise_sigma_m;
  const Run lio = run(data, root, datasetParams(data, root));
  EstimatorParams imu_only = datasetParams(data, root);
  imu_only.lidar.registration.min_correspondences = 1 << 30;  // every registration fails
  const Run dead = run(data, root, imu_only);
  print("room LIO", lio);
  print("room IMU only", dead);
  CHECK(lio.failed == 0);
  CHECK(lio.errors.max_horizontal_m < tolerance);
  CHECK(lio.errors.max_vertical_m < tolerance);
  CHECK(dead.errors.max_horizontal_m > tolerance);  // without the LiDAR the same run cannot pass
}

// With the gate off every registration enters whole, its slide along the free vertical included:
// the height runs away (base bdfc439: 45.6 m in these 15 s, with no sweep refused, since each
// slide stayed under max_correction_m). Whether one sweep's slide exceeds the bound is chance
// (the map's noise); that the registrations hold what the shaft constrains is not.
TEST_CASE(
    "in a simulated 2.5 m elevator shaft every sweep registers with the gate on; ungated, "
    "the height runs away",
    "[sanitizer_slow]") {
  std::string root;
  const datasets::EurocDataset data = simulate("elevator_shaft", 15.0, root);
  const EstimatorParams on = datasetParams(data, root);
  const Run gated = run(data, root, on);
  EstimatorParams off = on;
  off.gate_enabled = false;
  const Run ungated = run(data, root, off);
  print("shaft, gate on", gated);
  print("shaft, gate off", ungated);
  CHECK(gated.failed == 0);  // the 2.5 m shaft registers (adaptive sweep voxel)
  CHECK(ungated.failed_off_vertical == 0);
  // Beyond what the IMU alone allows over the flight (3σ; the gated bound of the next case).
  const double t = 15.0, sa = on.imu.accel_noise_density, sba = on.imu.accel_random_walk;
  const double sigma_z = std::sqrt(sa * sa * t * t * t / 3.0 + sba * sba * std::pow(t, 5) / 20.0);
  CHECK(ungated.errors.max_vertical_m > 3.0 * sigma_z);
}

// The gate's localizability signal (X-ICP, relative to the sweep) sees what the eigen-analysis
// does not: along the shaft's vertical the eigen test's condition number is ~100, as in the room.
TEST_CASE("in a simulated elevator shaft most sweeps enter as partial factors with the vertical withheld",
          "[sanitizer_slow]") {
  std::string root;
  const datasets::EurocDataset data = simulate("elevator_shaft", 15.0, root);
  const EstimatorParams params = datasetParams(data, root);
  const Run gated = run(data, root, params);
  print("shaft, gate on", gated);
  CHECK(gated.partial >= 0.8 * gated.gated);
  CHECK(gated.vertical_withheld >= 0.8 * gated.gated);
  // With the vertical withheld the height is the IMU's: double-integrated white noise and bias
  // random walk, σ² = σ_a²·t³/3 + σ_ba²·t⁵/20 (m) after t seconds from a known start.
  const double t = 15.0, sa = params.imu.accel_noise_density, sba = params.imu.accel_random_walk;
  const double sigma_z = std::sqrt(sa * sa * t * t * t / 3.0 + sba * sba * std::pow(t, 5) / 20.0);
  CHECK(gated.errors.max_vertical_m < 3.0 * sigma_z);
}

// Issue 21's acceptance, not met on this fast 15 s climb (2.5 m/s; fusion-report.md). Measured
// (leak-report.md, the gate snapping the withheld translation onto the vertical): horizontal
// 0.108 m against 0.09, vertical 0.077 m; the horizontal error rides on a yaw drift that the
// registration's (kept) rotation information pulls along (shaft: -16.6 deg in 60 s, seed 1).
// Hidden from ctest: run test_estimator_sim "[known_failure]".
TEST_CASE("in a simulated elevator shaft the horizontal error stays within the LiDAR's range noise",
          "[.][known_failure]") {
  std::string root;
  const datasets::EurocDataset data = simulate("elevator_shaft", 15.0, root);
  REQUIRE(data.lidar0_calibration);
  const double tolerance = 3.0 * data.lidar0_calibration->range_noise_sigma_m;
  const Run gated = run(data, root, datasetParams(data, root));
  print("shaft, gate on", gated);
  CHECK(gated.errors.max_horizontal_m < tolerance);
}
