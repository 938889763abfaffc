// FactorGate and partial (subspace) factors: the information a degenerate batch may add, the
// decisions, their hysteresis and their log.
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <catch2/catch.hpp>
#include <cmath>
#include <jacobian_check.hpp>
#include <random>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/core/factor_gate.hpp>
#include <strata/core/factor_graph.hpp>
#include <strata/core/linearized_prior_factor.hpp>
#include <strata/core/marginals.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/partial_pose_factor.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/point_to_plane_factor.hpp>
#include <strata/factors/prior_factor.hpp>

#include "random_orthonormal.hpp"

using namespace strata;

namespace {

using testing::randomOrthonormal;

Vector6 randomVector6(std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  Vector6 v;
  for (int i = 0; i < 6; ++i) v(i) = g(rng);
  return v;
}

Vector6 lengthScale(double L) { return (Vector6() << L, L, L, 1, 1, 1).finished(); }

double largestEigenvalue(const Matrix6& H) {
  return Eigen::SelfAdjointEigenSolver<Matrix6>(H, Eigen::EigenvaluesOnly).eigenvalues()(5);
}

// Information the factor adds at `at` along the unit direction u, and its largest eigenvalue.
std::pair<double, double> informationAlong(const Factor& f, const Values& at, const Vector6& u) {
  LinearizedFactor lin;
  f.linearize(at, lin);
  const Matrix6 I = lin.A.transpose() * lin.A;
  return {u.dot(I * u), largestEigenvalue(I)};
}

// A report with λmax = 1e6 and the weakest scaled eigenvalue at condition number `kappa`
// (no rotation scaling, axis-aligned eigenvectors: the weakest is translation along z).
DegeneracyReport reportWithCondition(double kappa) {
  Vector6 d;
  d << 5e5, 6e5, 7e5, 8e5, 1e6, 1e6 / kappa;
  DegeneracyParams p;
  p.rotation_scale_m = 1.0;
  return analyzeDegeneracy(Matrix6(d.asDiagonal()), p);
}

GateInput lidarBatch(std::int64_t stamp, const DegeneracyReport& rep, const std::string& source = "lidar") {
  GateInput in;
  in.source = source;
  in.stamp_ns = stamp;
  in.key = X(stamp);
  in.degeneracy = rep;
  in.pose = SE3();
  return in;
}

int transitions(const std::vector<GateOutcome>& o) {
  int n = 0;
  for (std::size_t i = 1; i < o.size(); ++i) n += o[i] != o[i - 1];
  return n;
}

}  // namespace

TEST_CASE("Projector and withheld information: P² = P, P u = 0, nothing along u", "[gate]") {
  const double L = 4.0;
  const Matrix6 Q = randomOrthonormal(5);
  Vector6 s;
  s << 1e-3, 2.0, 300, 500, 800, 1000;  // condition numbers 1e6 and 500 exceed 100; 3.3 does not
  const Vector6 D = lengthScale(L);
  const Matrix6 H = D.asDiagonal() * Q * s.asDiagonal() * Q.transpose() * D.asDiagonal();
  DegeneracyParams p{L, 1e-6, 100.0};
  const DegeneracyReport rep = analyzeDegeneracy(H, p);
  REQUIRE(rep.numDegenerate() == 2);

  std::mt19937 rng(3);
  const Vector6 g = randomVector6(rng, 10.0);
  const SubspaceInformation sub = withholdDirections(H, g, rep.degenerate_directions, L);
  REQUIRE(sub.withheld == 2);
  CHECK((sub.projector - rep.projector).norm() < 1e-9 * rep.projector.norm());
  for (const Matrix6& P : {rep.projector, sub.projector}) {
    CHECK((P * P - P).norm() < 1e-9 * P.norm());
    for (const Vector6& u : rep.degenerate_directions) CHECK((P * u).norm() < 1e-9);
  }
  const double lmax = largestEigenvalue(sub.information);
  for (const Vector6& u : rep.degenerate_directions) {
    CHECK(u.dot(sub.information * u) < 1e-6 * lmax);
    CHECK((sub.information * u).norm() < 1e-9 * lmax);
    CHECK(std::abs(u.dot(sub.gradient)) < 1e-9 * g.norm());
  }
  // For eigen-directions the restriction is the eigen-truncation D Σ_kept s v vᵀ D, which keeps
  // the information of every kept direction unchanged.
  Matrix6 expected = Matrix6::Zero();
  for (int i = 2; i < 6; ++i)
    expected += s(i) * (D.asDiagonal() * Q.col(i)) * (D.asDiagonal() * Q.col(i)).transpose();
  CHECK((sub.information - expected).norm() < 1e-9 * expected.norm());
  for (int i = 2; i < 6; ++i) {
    const Vector6 t = D.cwiseInverse().asDiagonal() * Q.col(i);
    CHECK(t.dot(sub.information * t) == Approx(t.dot(H * t)).epsilon(1e-9));
  }
  // The factor made from it adds < 1e-6 of its largest information along each withheld u.
  const SE3 z = SE3::exp(randomVector6(rng, 0.5));
  const PartialPoseFactor f(X(0), z, 0.5 * (sub.information + sub.information.transpose()));
  CHECK(f.dim() == 4);
  Values at;
  at.insert(X(0), z);
  for (const Vector6& u : rep.degenerate_directions) {
    const auto [along, largest] = informationAlong(f, at, u);
    CHECK(along < 1e-6 * largest);
  }
}

TEST_CASE("Withholding arbitrary directions is the Schur complement along them", "[gate]") {
  const Matrix6 Q = randomOrthonormal(9);
  Vector6 s;
  s << 10, 20, 40, 80, 160, 320;
  const Matrix6 H = Q * s.asDiagonal() * Q.transpose();
  std::mt19937 rng(4);
  const Vector6 g = randomVector6(rng, 1.0);
  Vector6 u1 = randomVector6(rng, 1.0), u2 = randomVector6(rng, 1.0);
  Eigen::Matrix<double, 6, 2> U;
  U << u1, u2;
  const Eigen::Matrix2d S = U.transpose() * H * U;
  const Matrix6 schur = H - H * U * S.inverse() * U.transpose() * H;
  const Vector6 g_schur = g - H * U * S.inverse() * U.transpose() * g;
  // u1 + u2 repeats the span: still two directions withheld.
  const SubspaceInformation sub = withholdDirections(H, g, {u1, u2, u1 + u2});
  CHECK(sub.withheld == 2);
  CHECK((sub.information - schur).norm() < 1e-9 * H.norm());
  CHECK((sub.gradient - g_schur).norm() < 1e-9 * g.norm());
  CHECK((sub.projector * U).norm() < 1e-9);
  CHECK((sub.projector * sub.projector - sub.projector).norm() < 1e-9);
  CHECK(withholdDirections(H, g, {}).information.isApprox(H));
  Vector6 bad = Vector6::Zero();
  bad(2) = std::nan("");
  CHECK_THROWS_AS(withholdDirections(H, g, {bad}), std::invalid_argument);
}

TEST_CASE("PartialPoseFactor: analytic Jacobian, and no cost along a withheld translation", "[gate]") {
  std::mt19937 rng(11);
  // Information of a shaft scan: everything but vertical translation.
  Matrix6 H = Matrix6::Zero();
  const Matrix6 Q = randomOrthonormal(2);
  for (int i = 0; i < 5; ++i) {
    Vector6 v = Q.col(i);
    v(5) = 0.0;
    H += (100.0 * (i + 1)) * v * v.transpose();
  }
  const SE3 z = SE3::exp(randomVector6(rng, 0.7));
  const PartialPoseFactor f(X(3), z, H);
  REQUIRE(f.dim() == 5);
  CHECK(f.information().isApprox(H, 1e-9));
  for (unsigned trial = 0; trial < 5; ++trial) {
    Values v;
    v.insert(X(3), SE3(z * SE3::exp(randomVector6(rng, 0.4))));
    const testing::JacobianCheck check = testing::checkFactorJacobians(f, v);
    INFO(check.report);
    CHECK(check.ok);
  }
  // Sliding along Z's vertical costs nothing, with or without a rotation error.
  const SE3 tilted = z * SE3(SO3::exp(Vector3(0.2, -0.1, 0.3)), Vector3::Zero());
  const SE3 lift(SO3(), z.rotation() * Vector3(0, 0, 2.5));
  Values at, along, tilted_at, tilted_along, across;
  at.insert(X(3), z);
  along.insert(X(3), SE3(lift * z));
  tilted_at.insert(X(3), tilted);
  tilted_along.insert(X(3), SE3(lift * tilted));
  across.insert(X(3), SE3(z * SE3::exp((Vector6() << 0, 0, 0, 0.1, 0, 0).finished())));
  CHECK(f.error(at) < 1e-20);
  CHECK(f.error(along) < 1e-20);
  CHECK(f.error(tilted_along) == Approx(f.error(tilted_at)).epsilon(1e-12));
  CHECK(f.error(across) > 0.1);
  CHECK_THROWS_AS(PartialPoseFactor(X(0), z, Matrix6::Zero()), std::invalid_argument);
}

TEST_CASE("A batch of point-to-plane factors restricted to the well-constrained subspace", "[gate]") {
  // A corridor along x: walls y = ±1, floor z = 0, ceiling z = 3; the points lie on the planes
  // at the pose T, so the batch is at its optimum there.
  const SE3 T(SO3::exp(Vector3(0.02, -0.01, 0.3)), Vector3(4.0, 0.2, 1.4));
  const Plane planes[] = {
      {Vector3::UnitY(), 1.0}, {-Vector3::UnitY(), 1.0}, {Vector3::UnitZ(), 0.0}, {-Vector3::UnitZ(), 3.0}};
  std::vector<FactorPtr> batch;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (const Plane& pl : planes)
    for (int i = 0; i < 40; ++i) {
      Vector3 w(T.translation().x() + u(rng), u(rng) / 8.0, 1.5 + u(rng) / 6.0);
      w -= pl.normal * pl.signedDistance(w);  // onto the plane
      batch.push_back(std::make_shared<PointToPlaneFactor>(X(7), T.inverse() * w, pl));
    }
  Matrix6 H;
  Vector6 g;
  linearizeOnPose(batch, X(7), T, H, g);
  const DegeneracyReport rep = analyzeDegeneracy(H, DegeneracyParams{0.0, 1e-6, 1000.0});
  REQUIRE(rep.numDegenerate() == 1);
  const Vector3 axis_body = T.rotation().inverse() * Vector3::UnitX();
  CHECK(std::abs(rep.degenerate_directions[0].tail<3>().dot(axis_body)) > 1 - 1e-9);

  const auto restricted = restrictFactors(batch, X(7), T, rep.degenerate_directions);
  REQUIRE(restricted);
  Values at;
  at.insert(X(7), T);
  const auto [along, largest] = informationAlong(*restricted, at, rep.degenerate_directions[0]);
  CHECK(along < 1e-6 * largest);
  // Nothing else was lost: the corridor's axis carried no information to begin with.
  CHECK((restricted->information() - H).norm() < 1e-6 * H.norm());
  Values moved;
  moved.insert(X(7), SE3(T * SE3::exp((Vector6() << 0.05, -0.02, 0.1, 0.3, -0.2, 0.1).finished())));
  const testing::JacobianCheck check = testing::checkFactorJacobians(*restricted, moved);
  INFO(check.report);
  CHECK(check.ok);

  std::vector<FactorPtr> mixed = batch;
  mixed.push_back(std::make_shared<BetweenFactor<SE3>>(X(6), X(7), SE3(), NoiseModel::isotropic(6, 0.1)));
  CHECK_THROWS_AS(restrictFactors(mixed, X(7), T, rep.degenerate_directions), std::invalid_argument);
}

namespace {
// An IMU-like chain: a prior on X(0) and weak odometry between consecutive poses.
struct Chain {
  FactorGraph graph;
  Values values;
  int last = 0;
};
Chain makeChain(int n, bool moving) {
  Chain c;
  c.last = n - 1;
  const NoiseModel odo =
      NoiseModel::diagonal((Eigen::VectorXd(6) << 0.01, 0.01, 0.01, 0.05, 0.05, 0.05).finished());
  c.graph.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 1e-3));
  c.values.insert(X(0), SE3());
  SE3 pose;
  for (int k = 1; k < n; ++k) {
    const SE3 step = moving ? SE3(SO3::exp(Vector3(0.01, -0.02, 0.1)), Vector3(1.0, 0.1, 0.05)) : SE3();
    pose = pose * step;
    c.graph.emplace<BetweenFactor<SE3>>(X(k - 1), X(k), step, odo);
    c.values.insert(X(k), pose);
  }
  return c;
}
// LiDAR information on a pose that fixes everything but translation along z (index 5).
Matrix6 verticallyDegenerateInformation() {
  Matrix6 H = Matrix6::Zero();
  const Matrix6 Q = randomOrthonormal(21);
  for (int i = 0; i < 5; ++i) {
    Vector6 v = Q.col(i);
    v(5) = 0.0;
    H += 1e4 * (i + 1) * v * v.transpose();
  }
  return H;
}
}  // namespace

TEST_CASE("IMU chain: the partial factor leaves the marginal covariance along z as IMU alone gives",
          "[gate]") {
  // Stationary chain: the IMU-only marginal of the last pose is diagonal, so the partial factor
  // can change the variance along z only by adding information there.
  Chain c = makeChain(5, false);
  const Key xk = X(c.last);
  const Matrix6 imu_only = Marginals(c.graph, c.values).covariance(xk);

  FactorGate gate;
  GateInput in;
  in.source = "lidar";
  in.stamp_ns = 100;
  in.key = xk;
  in.degeneracy = analyzeDegeneracy(verticallyDegenerateInformation(), DegeneracyParams{0.0, 1e-6, 1000.0});
  in.pose = c.values.at<SE3>(xk);
  const GateDecision d = gate.submit(in);
  REQUIRE(d.outcome == GateOutcome::kPartial);
  REQUIRE(d.factors.size() == 1);
  CHECK(d.record.directions_kept == 5);
  // An exact null space, lever arm ≠ 1: still the report's projector.
  REQUIRE(in.degeneracy->params.rotation_scale_m != Approx(1.0));  // precondition of the case
  CHECK((d.projector - in.degeneracy->projector).norm() < 1e-9);

  FactorGraph with = c.graph;
  with.add(d.factors[0]);
  const Matrix6 fused = Marginals(with, c.values).covariance(xk);
  CHECK(fused(5, 5) == Approx(imu_only(5, 5)).epsilon(1e-9));
  for (int i = 0; i < 5; ++i) CHECK(fused(i, i) < 0.5 * imu_only(i, i));

  // The same batch entered whole (with its small information along z) does change z: the test
  // above can tell the two apart.
  Matrix6 whole = verticallyDegenerateInformation();
  whole(5, 5) += 1e3;
  FactorGraph naive = c.graph;
  naive.emplace<PartialPoseFactor>(xk, c.values.at<SE3>(xk), whole);
  CHECK(Marginals(naive, c.values).covariance(xk)(5, 5) < 0.9 * imu_only(5, 5));
}

TEST_CASE("IMU chain: the partial factor adds exactly its kept information to the pose marginal", "[gate]") {
  // Moving chain: the IMU couples z with pitch, so the variance along z may shrink through that
  // correlation; what must hold is that the marginal information grows by H_w, nothing along z.
  Chain c = makeChain(6, true);
  const Key xk = X(c.last);
  const Matrix6 before = Marginals(c.graph, c.values).information({xk});
  const DegeneracyReport rep =
      analyzeDegeneracy(verticallyDegenerateInformation(), DegeneracyParams{0.0, 1e-6, 1000.0});
  const SubspaceInformation sub =
      withholdDirections(rep.information, Vector6::Zero(), rep.degenerate_directions);
  FactorGraph with = c.graph;
  with.emplace<PartialPoseFactor>(xk, c.values.at<SE3>(xk),
                                  0.5 * (sub.information + sub.information.transpose()));
  const Matrix6 added = Marginals(with, c.values).information({xk}) - before;
  CHECK((added - sub.information).norm() < 1e-6 * sub.information.norm());
  const Vector6 ez = Vector6::Unit(5);
  CHECK((added * ez).norm() < 1e-6 * largestEigenvalue(sub.information));
}

TEST_CASE("IMU chain: a LiDAR offset along the withheld direction does not move the estimate", "[gate]") {
  Chain c = makeChain(4, false);
  const Key xk = X(c.last);
  const SE3 lidar(SO3(), Vector3(0.3, -0.2, 0.5));  // disagrees with the chain in x, y and z
  const DegeneracyReport rep =
      analyzeDegeneracy(verticallyDegenerateInformation(), DegeneracyParams{0.0, 1e-6, 1000.0});
  const SubspaceInformation sub =
      withholdDirections(rep.information, Vector6::Zero(), rep.degenerate_directions);
  FactorGraph g = c.graph;
  g.emplace<PartialPoseFactor>(xk, lidar, 0.5 * (sub.information + sub.information.transpose()));
  const OptimizerResult r = optimize(g, c.values);
  REQUIRE(r.converged);
  const Vector3 t = r.values.at<SE3>(xk).translation();
  CHECK(std::abs(t.z()) < 1e-6);  // what the chain alone says
  CHECK(t.x() > 0.1);             // pulled towards the LiDAR where it has information
  CHECK(t.y() < -0.05);
}

TEST_CASE("Hysteresis: a condition number oscillating around the threshold does not flap", "[gate]") {
  const double kappas[] = {800, 1200, 900, 1100, 950, 1050, 980, 1020, 900, 1100, 960, 1040};
  FactorGate gate;
  GatePolicy memoryless;
  memoryless.condition_leave = memoryless.condition_enter;
  memoryless.min_dwell = 1;
  FactorGate flappy(memoryless);
  std::vector<GateOutcome> with, without;
  std::int64_t stamp = 0;
  for (double k : kappas) {
    with.push_back(gate.submit(lidarBatch(++stamp, reportWithCondition(k))).outcome);
    without.push_back(flappy.submit(lidarBatch(stamp, reportWithCondition(k))).outcome);
  }
  CHECK(with.front() == GateOutcome::kAccept);
  CHECK(with.back() == GateOutcome::kPartial);
  CHECK(transitions(with) == 1);  // flagged once, kept
  CHECK(transitions(without) == static_cast<int>(std::size(kappas)) - 1);

  // Released only after min_dwell batches below the leave threshold.
  const int dwell = gate.policy().min_dwell;
  for (int i = 1; i <= dwell; ++i) {
    const GateDecision d = gate.submit(lidarBatch(++stamp, reportWithCondition(100.0)));
    CHECK(d.outcome == (i < dwell ? GateOutcome::kPartial : GateOutcome::kAccept));
  }
  // Between the thresholds after release: stays accepted (the leave threshold is not the enter one).
  CHECK(gate.submit(lidarBatch(++stamp, reportWithCondition(600.0))).outcome == GateOutcome::kAccept);
  // A batch above the leave threshold restarts the count.
  gate.submit(lidarBatch(++stamp, reportWithCondition(2000.0)));
  for (int i = 0; i < dwell - 1; ++i) gate.submit(lidarBatch(++stamp, reportWithCondition(100.0)));
  CHECK(gate.submit(lidarBatch(++stamp, reportWithCondition(500.0))).outcome == GateOutcome::kPartial);
  // Sources keep separate state.
  CHECK(gate.submit(lidarBatch(stamp, reportWithCondition(600.0), "lidar_rear")).outcome ==
        GateOutcome::kAccept);
}

TEST_CASE("Decisions on health verdicts", "[gate]") {
  FactorGate gate;
  auto verdict = [&](std::int64_t stamp, Health h) {
    GateInput in;
    in.source = "cam0";
    in.stamp_ns = stamp;
    in.key = X(stamp);
    in.health = h;
    in.factors.push_back(std::make_shared<PriorFactor<SE3>>(X(stamp), SE3(), NoiseModel::isotropic(6, 0.1)));
    return std::make_pair(gate.submit(in), in.factors[0]);
  };
  const auto [healthy, f] = verdict(1, Health::kHealthy);
  CHECK(healthy.outcome == GateOutcome::kAccept);
  REQUIRE(healthy.factors.size() == 1);
  CHECK(healthy.factors[0] == f);  // entered as is
  CHECK(verdict(2, Health::kFailed).first.outcome == GateOutcome::kReject);
  CHECK(verdict(2, Health::kFailed).first.factors.empty());
  const int dwell = gate.policy().min_dwell;
  for (int i = 1; i <= dwell; ++i)
    CHECK(verdict(2 + i, Health::kHealthy).first.outcome ==
          (i < dwell ? GateOutcome::kReject : GateOutcome::kAccept));
  CHECK(verdict(20, Health::kDegraded).first.outcome == GateOutcome::kReject);

  GatePolicy lenient;
  lenient.accept_degraded = true;
  FactorGate tolerant(lenient);
  GateInput in;
  in.source = "cam0";
  in.stamp_ns = 5;
  in.health = Health::kDegraded;
  CHECK(tolerant.submit(in).outcome == GateOutcome::kAccept);

  // Bad input names the source and stamp.
  in.stamp_ns = 4;
  CHECK_THROWS_WITH(tolerant.submit(in), Catch::Contains("backwards") && Catch::Contains("cam0"));
  GateInput empty;
  empty.source = "lidar";
  empty.stamp_ns = 7;
  CHECK_THROWS_WITH(tolerant.submit(empty), Catch::Contains("neither") && Catch::Contains("stamp 7"));
  in.source = "a,b";
  CHECK_THROWS_AS(tolerant.submit(in), InputError);
}

TEST_CASE("refuseLast turns the last decision on a source into a failed verdict", "[gate]") {
  FactorGate gate;
  CHECK_THROWS_AS(gate.refuseLast("lidar", "moved"), std::logic_error);
  const GateDecision partial = gate.submit(lidarBatch(1, reportWithCondition(1e4)));
  REQUIRE(partial.outcome == GateOutcome::kPartial);
  gate.submit(lidarBatch(1, reportWithCondition(10.0), "cam0"));
  gate.refuseLast("lidar", "moved too far");
  const GateRecord& r = gate.log().at(0);
  CHECK(r.outcome == GateOutcome::kReject);
  CHECK(r.health == Health::kFailed);
  CHECK(r.directions_kept == 0);
  CHECK(r.withheld.empty());
  CHECK_THAT(r.reason, Catch::Contains("moved too far"));
  CHECK(gate.log().at(1).outcome == GateOutcome::kAccept);  // the other source's decision stands
  // As after a failed verdict, the source recovers after min_dwell healthy ones.
  GateInput next = lidarBatch(2, reportWithCondition(10.0));
  next.health = Health::kHealthy;
  CHECK(gate.submit(next).outcome == GateOutcome::kReject);
}

TEST_CASE("Rejection: no usable subspace, too little information, partial acceptance off", "[gate]") {
  FactorGate gate;
  DegeneracyParams p;
  p.rotation_scale_m = 1.0;
  // Well-conditioned but weak: every σ above 0.1 m (λ < 100).
  GateDecision weak = gate.submit(lidarBatch(1, analyzeDegeneracy(Matrix6::Identity() * 10.0, p)));
  CHECK(weak.outcome == GateOutcome::kReject);
  CHECK(weak.factors.empty());
  CHECK(weak.record.reason == "all directions degenerate");
  CHECK(gate.submit(lidarBatch(1, analyzeDegeneracy(Matrix6::Zero(), p), "other")).outcome ==
        GateOutcome::kReject);

  GatePolicy strict;
  strict.partial = false;
  FactorGate all_or_nothing(strict);
  CHECK(all_or_nothing.submit(lidarBatch(1, reportWithCondition(1e5))).outcome == GateOutcome::kReject);
  CHECK(all_or_nothing.submit(lidarBatch(2, reportWithCondition(10))).outcome ==
        GateOutcome::kReject);  // hysteresis
  GatePolicy needs_six;
  needs_six.min_kept_directions = 6;
  CHECK(FactorGate(needs_six).submit(lidarBatch(1, reportWithCondition(1e5))).outcome ==
        GateOutcome::kReject);

  GatePolicy bad;
  bad.condition_leave = 2000.0;
  CHECK_THROWS_AS(FactorGate(bad), std::invalid_argument);
}

TEST_CASE("A gated batch of factors: accepted as is, or restricted when degenerate", "[gate]") {
  // Information only about rotation and x, y (a shaft seen by a few planes): z is withheld.
  std::vector<FactorPtr> batch;
  const Plane walls[] = {
      {Vector3::UnitX(), 1.0}, {-Vector3::UnitX(), 1.0}, {Vector3::UnitY(), 1.0}, {-Vector3::UnitY(), 1.0}};
  for (const Plane& w : walls)
    for (int i = 0; i < 30; ++i) {
      Vector3 p(std::sin(i), std::cos(i), -10.0 + 0.7 * i);
      p -= w.normal * w.signedDistance(p);
      batch.push_back(std::make_shared<PointToPlaneFactor>(X(2), p, w));
    }
  GateInput in;
  in.source = "lidar";
  in.stamp_ns = 10;
  in.key = X(2);
  in.factors = batch;
  in.pose = SE3();
  FactorGate gate;
  const GateDecision d = gate.submit(in);  // no report: the gate analyses the factors itself
  REQUIRE(d.outcome == GateOutcome::kPartial);
  REQUIRE(d.factors.size() == 1);
  REQUIRE(dynamic_cast<const LinearizedPriorFactor*>(d.factors[0].get()));
  REQUIRE(d.record.withheld.size() == 1);
  CHECK(std::abs(d.record.withheld[0](5)) > 1 - 1e-9);
  Values at;
  at.insert(X(2), SE3());
  const auto [along, largest] = informationAlong(*d.factors[0], at, Vector6::Unit(5));
  CHECK(along < 1e-6 * largest);

  // Restricting factors needs the pose they are linearised at.
  Matrix6 H;
  Vector6 g;
  linearizeOnPose(batch, X(2), SE3(), H, g);
  GateInput no_pose = in;
  no_pose.stamp_ns = 11;
  no_pose.pose.reset();
  no_pose.degeneracy = analyzeDegeneracy(H, DegeneracyParams{0.0, 1e-6, 1000.0});
  CHECK_THROWS_WITH(gate.submit(no_pose), Catch::Contains("needs its pose"));

  // With a floor the same batch is well constrained and enters unchanged.
  const Plane floor{Vector3::UnitZ(), 2.0};
  for (int i = 0; i < 30; ++i)
    in.factors.push_back(
        std::make_shared<PointToPlaneFactor>(X(2), Vector3(std::sin(i), std::cos(2 * i), -2.0), floor));
  GateDecision whole = FactorGate().submit(in);
  CHECK(whole.outcome == GateOutcome::kAccept);
  CHECK(whole.factors == in.factors);
}

TEST_CASE("A withheld translation near the reference direction is withheld exactly along it, and logged so",
          "[gate]") {
  // The weakest direction of the report is the body z translation; the pose is tilted `tilt_deg`
  // about x, so the world vertical in the tangent, Rᵀe_z, is tilt_deg off it.
  const auto decide = [](double tilt_deg, bool with_reference) {
    Vector6 d;
    d << 5e5, 6e5, 7e5, 8e5, 9e5, 1e2;
    DegeneracyParams dp;
    dp.rotation_scale_m = 1.0;
    GatePolicy policy;
    if (with_reference) policy.reference_translation = 3.0 * Vector3::UnitZ();  // any length
    GateInput in = lidarBatch(1, analyzeDegeneracy(Matrix6(d.asDiagonal()), dp));
    const SO3 R = SO3::exp(Vector3(tilt_deg * M_PI / 180.0, 0.0, 0.0));
    in.pose = SE3(R, Vector3(1.0, 2.0, 3.0));
    return std::make_pair(FactorGate(policy).submit(in), Vector3(R.inverse() * Vector3::UnitZ()));
  };
  Values at;
  at.insert(X(1), SE3(SO3::exp(Vector3(8.0 * M_PI / 180.0, 0.0, 0.0)), Vector3(1.0, 2.0, 3.0)));

  const auto [snapped, up] = decide(8.0, true);
  REQUIRE(snapped.outcome == GateOutcome::kPartial);
  REQUIRE(snapped.record.withheld.size() == 1);
  CHECK(snapped.record.withheld[0].head<3>().norm() == 0.0);
  CHECK((snapped.record.withheld[0].tail<3>() - up).norm() < 1e-12);
  CHECK_THAT(snapped.record.reason, Catch::Contains("reference snapped"));
  // The factor says nothing along the vertical, and along the body z it replaced it keeps about
  // what the report had there (λ = 1e2; withholding z itself would leave nothing).
  const auto [along_up, largest] =
      informationAlong(*snapped.factors[0], at, (Vector6() << 0, 0, 0, up).finished());
  CHECK(along_up < 1e-6 * largest);
  CHECK(informationAlong(*snapped.factors[0], at, Vector6::Unit(5)).first > 0.5 * 1e2);

  // Without the hint, or beyond reference_snap_deg (15°), the eigen-direction itself is withheld.
  for (const auto& [tilt, ref] : {std::make_pair(8.0, false), std::make_pair(30.0, true)}) {
    const GateDecision d = decide(tilt, ref).first;
    REQUIRE(d.record.withheld.size() == 1);
    CHECK(std::abs(d.record.withheld[0](5)) > 1 - 1e-12);
    CHECK_THAT(d.record.reason, !Catch::Contains("snapped"));
  }
}

TEST_CASE("The decision log round-trips through CSV", "[gate]") {
  FactorGate gate;
  gate.submit(lidarBatch(100, reportWithCondition(10)));
  gate.submit(lidarBatch(200, reportWithCondition(5000)));
  GateInput v;
  v.source = "cam0";
  v.stamp_ns = 150;
  v.health = Health::kFailed;
  gate.submit(v);
  std::ostringstream os;
  gate.writeCsv(os);
  std::istringstream is(os.str());
  std::string line;
  std::getline(is, line);
  CHECK(line ==
        "stamp_ns,source,decision,health,condition_number,condition_number_rotation,condition_number_"
        "translation,"
        "min_eigenvalue,directions_kept,withheld,reason");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(is, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  REQUIRE(rows.size() == gate.log().size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    REQUIRE(rows[i].size() == 11);
    const GateRecord& r = gate.log()[i];
    CHECK(std::stoll(rows[i][0]) == r.stamp_ns);
    CHECK(rows[i][1] == r.source);
    CHECK(rows[i][2] == toString(r.outcome));
    CHECK(std::stoi(rows[i][8]) == r.directions_kept);
    CHECK(rows[i][10] == r.reason);
  }
  CHECK(rows[0][2] == "accept");
  CHECK(std::stod(rows[0][4]) == Approx(10.0));
  CHECK(rows[1][2] == "partial");
  CHECK(std::stod(rows[1][7]) == Approx(1e6 / 5000));
  std::stringstream withheld(rows[1][9]);
  Vector6 u;
  for (int k = 0; k < 6; ++k) withheld >> u(k);
  CHECK(std::abs(u(5)) == Approx(1.0));
  CHECK(rows[2][3] == "failed");
  CHECK(rows[2][4].empty());  // a verdict has no condition number
  CHECK_THROWS_AS(gate.writeCsv(std::string("/nonexistent/dir/gate.csv")), InputError);
}
