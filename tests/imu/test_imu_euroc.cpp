// Real data: EuRoC V1_01 IMU (200 Hz) with the OpenVINS ground truth (20 Hz, pose, velocity,
// biases). From the ground-truth state and biases at t_i, predict t_i + 1 s from the IMU alone for
// every ground-truth time; the errors must be no worse than GTSAM 4.3's preintegration run the same
// way on this machine (issue 4): median 0.091° / 0.023 m, 95th percentile 0.21° / 0.033 m. Those
// figures are rounded to the digits shown, so the bounds are the reference plus half its last digit.
// The zero-order hold is the scheme GTSAM integrates with and the one asserted; linear interpolation
// is reported for comparison (on this sequence it is worse in rotation, see the report).
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/imu/imu_prediction_eval.hpp>
#include <temp_files.hpp>
#include <test_data.hpp>

using namespace strata;
using namespace strata::datasets;
using namespace strata::imu;

namespace {
const std::string kImu = "euroc_v1_01_micro/mav0/imu0/data.csv";
const std::string kYaml = "euroc_v1_01_micro/mav0/imu0/sensor.yaml";
const std::string kGt = "euroc_v1_01_micro/groundtruth_V1_01_easy_openvins.csv";

std::string writeTemp(const std::string& name, const std::string& text) {
  return testing::writeTempFile(name, text);
}
}  // namespace

TEST_CASE("EuRoC V1_01: 1 s IMU-only prediction is at least as good as GTSAM's", "[imu][data]") {
  const auto imu = readEurocImu(testing::requireData(kImu));
  const auto cfg = readImuSensorYaml(testing::requireData(kYaml));
  const auto gt = readGroundTruthCsv(testing::requireData(kGt));
  REQUIRE(imu.size() == 29120);
  REQUIRE(gt.states.size() == 2895);
  REQUIRE(gt.layout == "openvins");
  CHECK(cfg.rate_hz == 200.0);
  CHECK(cfg.params.gyro_noise_density == 1.6968e-04);
  CHECK(cfg.params.accel_random_walk == 3.0e-3);
  CHECK(cfg.params.T_B_S.isApprox(SE3()));

  const auto stats =
      evaluateImuPrediction(imu, gt, cfg.params, 1'000'000'000, ImuInterpolation::kZeroOrderHold);
  const auto linear = evaluateImuPrediction(imu, gt, cfg.params, 1'000'000'000, ImuInterpolation::kLinear);
  for (const auto& [name, st] : {std::pair{"zero-order hold", &stats}, std::pair{"linear", &linear}})
    std::printf(
        "EuRoC V1_01 1 s prediction (%s, %zu starts): rotation median %.4f deg, p95 %.4f deg; "
        "position median %.4f m, p95 %.4f m\n",
        name, st->count, st->rot_median_deg, st->rot_p95_deg, st->pos_median_m, st->pos_p95_m);
  // Every ground-truth time with a state 1 s later: 2895 − 20.
  CHECK(stats.count == gt.states.size() - 20);
  CHECK(stats.rot_median_deg <= 0.0915);
  CHECK(stats.pos_median_m <= 0.0235);
  CHECK(stats.rot_p95_deg <= 0.215);
  CHECK(stats.pos_p95_m <= 0.0335);
}

TEST_CASE("Ground truth in the EuRoC layout (', ' separators, named header) reads like OpenVINS's", "[imu]") {
  const std::string header =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
      "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad "
      "s^-1], "
      "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";
  const std::string path =
      writeTemp("euroc_gt.csv", header +
                                    "1403715273262142976, 0.8, 2.1, 0.9, 0, 1, 0, 0, 0.1, 0.2, "
                                    "0.3, -0.002, 0.02, 0.07, -0.01, 0.06, 0.03\n");
  const GroundTruth gt = readGroundTruthCsv(path);
  REQUIRE(gt.states.size() == 1);
  CHECK(gt.layout == "euroc");
  CHECK(gt.has_velocity);
  CHECK(gt.has_bias);
  const auto& s = gt.states[0];
  CHECK(s.t_ns == 1403715273262142976LL);
  CHECK((s.state.pose.translation() - Vector3(0.8, 2.1, 0.9)).norm() < 1e-15);
  CHECK(s.state.pose.rotation().isApprox(SO3(Eigen::Quaterniond(0, 1, 0, 0))));  // w first in the file
  CHECK((s.state.velocity - Vector3(0.1, 0.2, 0.3)).norm() < 1e-15);
  CHECK(s.bias(2) == 0.07);
  CHECK(s.bias(5) == 0.03);
  // Seconds with a decimal point are accepted too.
  const std::string secs = writeTemp("secs_gt.csv", "1403715273.5 0 0 0 1 0 0 0\n");
  CHECK(readGroundTruthCsv(secs).states[0].t_ns == 1403715273500000000LL);
  // Exactly, to the nanosecond (through double, seconds near 1.4e9 are 238 ns apart).
  const std::string ns_secs = writeTemp("ns_secs_gt.csv", "1403715273.262142977 0 0 0 1 0 0 0\n");
  CHECK(readGroundTruthCsv(ns_secs).states[0].t_ns == 1403715273262142977LL);
  const std::string imu_secs = writeTemp(
      "ns_secs_imu.csv", "1403715273.262142977,0,0,0,0,0,9.8\n1403715273.267142977,0,0,0,0,0,9.8\n");
  const auto imu = readEurocImu(imu_secs);
  REQUIRE(imu.size() == 2);
  CHECK(imu[0].t_ns == 1403715273262142977LL);
  CHECK(imu[1].t_ns - imu[0].t_ns == 5000000);
  CHECK_THROWS_WITH(readEurocImu(writeTemp("bad_secs_imu.csv", "1403715273.26x,0,0,0,0,0,9.8\n")),
                    Catch::Contains("timestamp") && Catch::Contains(":1"));
}

TEST_CASE("IMU csv and sensor.yaml errors name the file and line", "[imu]") {
  const std::string bad_imu =
      writeTemp("bad.csv", "#t,wx,wy,wz,ax,ay,az\n100,0,0,0,0,0,9.8\n200,0,0,nan,0,0,9.8\n");
  CHECK_THROWS_WITH(readEurocImu(bad_imu), Catch::Contains(bad_imu + ":3") && Catch::Contains("w_z"));
  const std::string back = writeTemp("back.csv", "100,0,0,0,0,0,9.8\n99,0,0,0,0,0,9.8\n");
  CHECK_THROWS_WITH(readEurocImu(back), Catch::Contains("goes backwards") && Catch::Contains(back + ":2"));
  const std::string short_row = writeTemp("short.csv", "100,0,0,0,0,0\n");
  CHECK_THROWS_WITH(readEurocImu(short_row), Catch::Contains("7 fields"));
  CHECK_THROWS_AS(readEurocImu("/nonexistent/imu.csv"), InputError);

  const std::string gt =
      writeTemp("gt.csv", "#time(ns),px,py,pz,qw,qx,qy,qz\n1,0,0,0,1,0,0,0\n2,0,0,0,0,0,0,0\n");
  CHECK_THROWS_WITH(readGroundTruthCsv(gt),
                    Catch::Contains("quaternion norm 0") && Catch::Contains(gt + ":3"));

  const std::string yaml = writeTemp("sensor.yaml",
                                     "%YAML:1.0\ngyroscope_noise_density: 1e-4\n"
                                     "gyroscope_random_walk: 1e-5\naccelerometer_noise_density: 2e-3\n");
  CHECK_THROWS_WITH(readImuSensorYaml(yaml), Catch::Contains("accelerometer_random_walk"));
  const std::string neg = writeTemp("neg.yaml",
                                    "gyroscope_noise_density: -1\ngyroscope_random_walk: 1e-5\n"
                                    "accelerometer_noise_density: 2e-3\naccelerometer_random_walk: 3e-3\n");
  CHECK_THROWS_WITH(readImuSensorYaml(neg),
                    Catch::Contains("gyroscope_noise_density") && Catch::Contains(neg));
}

TEST_CASE("The simulator's dataset feeds the IMU prediction through the loaders of real data", "[imu][sim]") {
  // File to factor without conversion: loadEuroc's ImuSample stream, ImuParams from sensor.yaml and
  // GroundTruth (NavState + ImuBias) go straight into ImuPreintegrator / predictNavState.
  datasets::sim::SimConfig c;
  c.camera.enabled = false;
  c.lidar.enabled = false;
  const std::string dir = testing::tempPath("room");
  datasets::sim::runSimulation(datasets::sim::makeScenario("room"), c, 5, 20.0, dir);
  const EurocDataset ds = loadEuroc(dir);
  REQUIRE(ds.imu_calibration);
  REQUIRE(ds.ground_truth.has_bias);
  CHECK(ds.imu_calibration->params.gyro_noise_density == Approx(c.imu.gyroscope_noise_density));
  // Linear interpolation: the flight is smooth, so the scheme's error is second order (the
  // zero-order hold's first-order error, ~0.14° a second here, would hide the noise).
  const auto st = evaluateImuPrediction(ds.imu, ds.ground_truth, ds.imu_calibration->params, 1'000'000'000,
                                        ImuInterpolation::kLinear);
  std::printf(
      "simulated room, 1 s prediction (%zu starts): rotation median %.4f deg, p95 %.4f deg; position median "
      "%.4f m, p95 %.4f m\n",
      st.count, st.rot_median_deg, st.rot_p95_deg, st.pos_median_m, st.pos_p95_m);
  CHECK(st.count >= ds.ground_truth.states.size() - 200);  // every start with a state 1 s later
  // True biases and the simulator's own noise (1.2e-4 rad/s/√Hz, 1.2e-3 m/s²/√Hz): 1 s of it is
  // about 0.01° and 1 mm (3σ: 0.03°, 3 mm); the rest is the discretisation at 200 Hz.
  CHECK(st.rot_p95_deg < 0.05);
  CHECK(st.pos_p95_m < 0.02);
}
