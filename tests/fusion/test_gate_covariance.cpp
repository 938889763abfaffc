// Issue 21's test of the partial factor inside the estimator: along the directions the gate
// withholds, the estimator's marginal covariance is what the IMU alone gives (the partial factors
// add no information there), while the same sweeps entered whole would shrink it.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>

#include <strata/core/key.hpp>
#include <strata/core/marginals.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::fusion;

namespace {
// Variance of the newest pose along the world vertical (a translation in its body tangent),
// from the smoother's window (marginal prior included) at its estimate.
double verticalVariance(const Estimator& est) {
  const FixedLagSmoother& s = est.smoother();
  const Marginals m(s.factors(), s.estimate());
  const Eigen::MatrixXd C = m.covariance(X(static_cast<std::uint64_t>(est.numStates() - 1)));
  Vector6 u = Vector6::Zero();
  u.tail<3>() = est.estimate().nav.pose.rotation().inverse() * Vector3::UnitZ();
  return u.dot(C * u);
}

Estimator makeEstimator(EstimatorParams p, const datasets::EurocDataset& data) {
  p.on_message = [](const std::string&) {};
  Estimator est(p);
  est.initialize(groundTruthStart(data));
  return est;
}
}  // namespace

TEST_CASE(
    "in a simulated shaft the vertical's marginal variance is the IMU's alone, and whole sweeps shrink it") {
  datasets::sim::SimConfig c;
  c.camera.enabled = false;
  const std::string root = (testing::testTempDir() / "elevator_shaft_covariance").string();
  datasets::sim::runSimulation(datasets::sim::makeScenario("elevator_shaft"), c, 7, 6.0, root);
  const datasets::EurocDataset data = datasets::loadEuroc(root);
  const EstimatorParams params = datasetParams(data, root);

  Estimator gated = makeEstimator(params, data);
  feedDataset(data, root, gated);
  EstimatorParams off = params;
  off.gate_enabled = false;
  Estimator whole = makeEstimator(off, data);
  feedDataset(data, root, whole);
  // The IMU alone over the same span, a state every ~15 ms so that its newest state is within
  // 20 ms of the others' (the vertical variance grows as t³: ≤ 1 % at 6 s).
  EstimatorParams imu_only = params;
  imu_only.max_state_interval_s = 0.01;
  Estimator imu = makeEstimator(imu_only, data);
  for (const ImuSample& s : data.imu)
    if (s.t_ns <= gated.estimate().t_ns) imu.addImu(s);

  int partial = 0, accepted = 0, gated_sweeps = 0;
  for (const LidarRecord& l : gated.lidarLog()) {
    gated_sweeps += l.gated;
    partial += l.outcome == GateOutcome::kPartial;
    accepted += l.outcome == GateOutcome::kAccept;
  }
  // No sweep enters whole: each is partial with the vertical withheld or rejected (nothing).
  REQUIRE(gated_sweeps > 40);
  REQUIRE(partial >= 0.8 * gated_sweeps);
  REQUIRE(accepted == 0);

  REQUIRE(std::abs(imu.estimate().t_ns - gated.estimate().t_ns) <= 20000000);
  const double v_gated = verticalVariance(gated), v_imu = verticalVariance(imu),
               v_whole = verticalVariance(whole);
  std::cout << "shaft 6 s: vertical sigma gate on " << std::sqrt(v_gated) << " m, IMU alone "
            << std::sqrt(v_imu) << " m, gate off " << std::sqrt(v_whole) << " m\n";
  // Equal up to the different linearisation points and state spacing of the two runs (10 %).
  CHECK(v_gated == Approx(v_imu).epsilon(0.1));
  CHECK(v_whole < 0.25 * v_imu);  // the sweeps do carry height information: the check can fail
}
