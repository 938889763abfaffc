// PointToPlaneFactor: residual definition, Jacobians vs numerical differences, and a pose solved
// from point-to-plane constraints alone.
#include <catch2/catch.hpp>
#include <jacobian_check.hpp>
#include <random>
#include <strata/core/factor_graph.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/point_to_plane_factor.hpp>

using namespace strata;

namespace {
SE3 randomPose(std::mt19937& rng, double rot, double trans) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector6 xi;
  for (int i = 0; i < 6; ++i) xi(i) = g(rng) * (i < 3 ? rot : trans);
  return SE3::exp(xi);
}
Plane randomPlane(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Plane p;
  p.normal = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  p.offset = 3.0 * g(rng);
  return p;
}
}  // namespace

TEST_CASE("PointToPlaneFactor residual is n'(Rp + t) + d with exact Jacobians", "[lidar][factors]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 T = randomPose(rng, 1.0, 3.0);
    const Eigen::Vector3d p(g(rng), g(rng), g(rng));
    const Plane pl = randomPlane(rng);
    const PointToPlaneFactor f(X(3), p, pl);
    Values v;
    v.insert(X(3), T);
    const double r = f.evaluate(T, nullptr)(0);
    CHECK(r == Approx(pl.normal.dot(T.rotation().matrix() * p + T.translation()) + pl.offset));
    const auto check = testing::checkJacobians(f, v);
    INFO(check.report);
    CHECK(check.ok);
  }
}

TEST_CASE("PointToPlaneExtrinsicFactor Jacobians w.r.t. pose and extrinsic", "[lidar][factors]") {
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 T_W_B = randomPose(rng, 1.0, 3.0), T_B_L = randomPose(rng, 0.5, 0.3);
    const Eigen::Vector3d p(g(rng), g(rng), g(rng));
    const Plane pl = randomPlane(rng);
    const PointToPlaneExtrinsicFactor f(X(0), E(0), p, pl);
    Values v;
    v.insert(X(0), T_W_B);
    v.insert(E(0), T_B_L);
    CHECK(f.evaluate(T_W_B, T_B_L, nullptr, nullptr)(0) == Approx(pl.signedDistance(T_W_B * (T_B_L * p))));
    const auto check = testing::checkJacobians(f, v);
    INFO(check.report);
    CHECK(check.ok);
  }
}

TEST_CASE("PointToPlaneFactor is robust by default and rejects bad planes", "[lidar][factors]") {
  const PointToPlaneFactor f(X(0), Eigen::Vector3d(1, 0, 0), Plane{});
  CHECK(f.noiseModel().kernel().type() == RobustKernel::Type::kHuber);
  Plane bad;
  bad.normal = Eigen::Vector3d(0, 0, 2);
  CHECK_THROWS_AS(PointToPlaneFactor(X(0), Eigen::Vector3d::Zero(), bad), std::invalid_argument);
  CHECK_THROWS_AS(PointToPlaneFactor(X(0), Eigen::Vector3d(std::nan(""), 0, 0), Plane{}), std::invalid_argument);
  // Huber: a 1 m residual (20 σ) costs linearly, 0.5·(2k·20 − k²), not 0.5·400.
  Values v;
  v.insert(X(0), SE3(SO3(), Eigen::Vector3d(0, 0, 1)));
  const double k = 1.345;
  CHECK(f.error(v) == Approx(0.5 * (2 * k * 20.0 - k * k)));
}

TEST_CASE("Point-to-plane factors on the six faces of a box fix the pose", "[lidar][factors]") {
  // Points sampled on the faces of a 10×8×3 m room, seen from the true pose; the optimiser starts
  // 0.3 m / 5° away and must land on the truth.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const SE3 truth = SE3::exp((Vector6() << 0.05, -0.02, 0.3, 1.0, -0.5, 0.2).finished());
  const Eigen::Vector3d half(5.0, 4.0, 1.5);
  FactorGraph graph;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const double sign = face % 2 ? 1.0 : -1.0;
    Plane pl;
    pl.normal = Eigen::Vector3d::Unit(axis);
    pl.offset = -sign * half(axis);
    for (int k = 0; k < 30; ++k) {
      Eigen::Vector3d w(u(rng) * half.x(), u(rng) * half.y(), u(rng) * half.z());
      w(axis) = sign * half(axis);
      graph.emplace<PointToPlaneFactor>(X(0), truth.inverse() * w, pl);
    }
  }
  Values init;
  init.insert(X(0), truth * SE3::exp((Vector6() << 0.05, 0.06, -0.07, 0.3, -0.2, 0.1).finished()));
  const OptimizerResult res = optimize(graph, init);
  CHECK(res.values.at<SE3>(X(0)).localCoordinates(truth).norm() < 1e-6);
}
