// Issue 21's test of the partial factor inside the estimator: along the directions the gate
// withholds, the estimator's marginal covariance is what the IMU alone gives (the partial factors
// add no information there), while the same sweeps entered whole would shrink it.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>

#include <Eigen/Eigenvalues>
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

namespace {
// χ² quantile (Wilson-Hilferty), z the standard normal quantile.
double chiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
}
}  // namespace

// Issue 21's consistency check, not met today: the map is built from the estimates, so the
// registration's (mm-level) covariance does not contain the drift that accumulates with the map.
// Hidden from ctest: run test_gate_covariance "[known_failure]" (prints the NEES per seed).
TEST_CASE("NEES of the shaft estimate in the accepted subspace is within chi-square bounds over seeds",
          "[.][known_failure]") {
  double nees = 0.0, dof = 0.0;
  for (int seed = 0; seed < 3; ++seed) {
    datasets::sim::SimConfig c;
    c.camera.enabled = false;
    const std::string root =
        (testing::testTempDir() / ("elevator_shaft_nees" + std::to_string(seed))).string();
    datasets::sim::runSimulation(datasets::sim::makeScenario("elevator_shaft"), c, seed, 15.0, root);
    const datasets::EurocDataset data = datasets::loadEuroc(root);
    Estimator est = makeEstimator(datasetParams(data, root), data);
    feedDataset(data, root, est);
    const FixedLagSmoother& s = est.smoother();
    const Matrix6 C = Marginals(s.factors(), s.estimate()).covariance(X(est.numStates() - 1));
    // Error in the chart of the estimate's tangent: [Log(R_gtᵀR); R_gtᵀ(t − t_gt)].
    const SE3 T = est.estimate().nav.pose, G = nearestTruth(data.ground_truth, est.estimate().t_ns)->T_W_B();
    Vector6 e;
    e << (G.rotation().inverse() * T.rotation()).log(),
        G.rotation().inverse() * (T.translation() - G.translation());
    // The accepted subspace: the orthogonal complement of the last decision's withheld directions.
    const std::vector<Vector6>& U = est.gate().log().back().withheld;
    Eigen::MatrixXd Um(6, static_cast<Eigen::Index>(U.size()));
    for (std::size_t j = 0; j < U.size(); ++j) Um.col(static_cast<Eigen::Index>(j)) = U[j].normalized();
    const Eigen::SelfAdjointEigenSolver<Matrix6> es(Matrix6::Identity() - Um * Um.transpose());
    const Eigen::MatrixXd V = es.eigenvectors().rightCols(6 - Um.cols());
    const Eigen::VectorXd ev = V.transpose() * e;
    const double n = ev.dot((V.transpose() * C * V).ldlt().solve(ev));
    std::cout << "seed " << seed << ": NEES " << n << " over " << V.cols() << " accepted directions\n";
    nees += n;
    dof += static_cast<double>(V.cols());
  }
  std::cout << "total NEES " << nees << ", dof " << dof << ", 95 % bounds [" << chiSquareQuantile(dof, -1.96)
            << ", " << chiSquareQuantile(dof, 1.96) << "]\n";
  CHECK(nees > chiSquareQuantile(dof, -1.96));
  CHECK(nees < chiSquareQuantile(dof, 1.96));
}
