// Reprojection, inverse-depth reprojection and LiDAR depth factors: residual definitions, Jacobians
// against numerical differences (testing::checkJacobians), cheirality behaviour, robust defaults, and
// small optimisations with known answers.
#include <catch2/catch.hpp>
#include <jacobian_check.hpp>
#include <random>
#include <strata/core/optimizer.hpp>
#include <strata/factors/camera/equidistant_camera.hpp>
#include <strata/factors/camera/radtan_camera.hpp>
#include <strata/factors/depth_factor.hpp>
#include <strata/factors/inverse_depth_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/factors/reprojection_factor.hpp>

using namespace strata;

namespace {

SE3 randomPose(std::mt19937& rng, double rot, double trans) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector6 xi;
  for (int i = 0; i < 6; ++i) xi(i) = g(rng) * (i < 3 ? rot : trans);
  return SE3::exp(xi);
}

const RadTanCamera kEuroc(PinholeIntrinsics{458.654, 457.296, 367.215, 248.375},
                          RadTanDistortion{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
const EquidistantCamera kFisheye(PinholeIntrinsics{285.0, 286.0, 640.0, 512.0},
                                 EquidistantDistortion{-0.012, 0.004, -0.0015, 0.0002}, 97.5 * M_PI / 180.0);
// EuRoC cam0's T_BS, rounded.
const SE3 kTbc(Eigen::Quaterniond(0.7123, -0.0077, 0.0105, 0.7018), Vector3(-0.0216, -0.0647, 0.0098));

/// World point at `depth` along the camera ray of pixel-space direction `dir_C` from pose T_W_B.
Vector3 pointInView(const SE3& T_W_B, const Vector3& dir_C, double depth) {
  return T_W_B * (kTbc * (depth * dir_C.normalized()));
}

}  // namespace

TEST_CASE("ReprojectionFactor residual is pi(T_BC^-1 T_WB^-1 p) - z with exact Jacobians", "[camera]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 T = randomPose(rng, 1.0, 2.0);
    const Vector3 p = pointInView(T, Vector3(0.2 * (trial % 5 - 2), 0.1 * (trial % 3 - 1), 1.0), 2.0 + trial * 0.3);
    Vector2 uv;
    REQUIRE(kEuroc.project(kTbc.inverse() * (T.inverse() * p), uv));
    const Vector2 z = uv + Vector2(1.5, -0.5);
    const ReprojectionFactor<RadTanCamera> f(X(0), L(0), z, kEuroc, kTbc);
    Values v;
    v.insert(X(0), T);
    v.insert(L(0), p);
    CHECK((f.evaluate(T, p, nullptr, nullptr) - Vector2(-1.5, 0.5)).norm() < 1e-9);
    const auto check = testing::checkJacobians(f, v);
    INFO(check.report);
    CHECK(check.ok);
  }
}

TEST_CASE("ReprojectionExtrinsicFactor Jacobians on a fisheye ray beyond 90 degrees", "[camera]") {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 10; ++trial) {
    const SE3 T = randomPose(rng, 1.0, 2.0), Ext = randomPose(rng, 0.3, 0.1);
    const double theta = (80.0 + 1.7 * trial) * M_PI / 180.0;
    const Vector3 dir(std::sin(theta) * std::cos(trial), std::sin(theta) * std::sin(trial), std::cos(theta));
    const Vector3 p = T * (Ext * (3.0 * dir));
    const ReprojectionExtrinsicFactor<EquidistantCamera> f(X(1), L(2), E(0), Vector2(600, 500), kFisheye);
    Values v;
    v.insert(X(1), T);
    v.insert(L(2), p);
    v.insert(E(0), Ext);
    const auto check = testing::checkJacobians(f, v);
    INFO("theta " << theta << "\n" << check.report);
    CHECK(check.ok);
  }
}

TEST_CASE("Reprojection factors are robust by default and finite when the point is not visible", "[camera]") {
  const SE3 T = SE3::identity();
  const Vector3 p = kTbc * Vector3(0.1, 0.0, 2.0);
  Vector2 uv;
  REQUIRE(kEuroc.project(kTbc.inverse() * p, uv));
  const ReprojectionFactor<RadTanCamera> f(X(0), L(0), uv + Vector2(20.0, 0.0), kEuroc, kTbc);
  CHECK(f.noiseModel().kernel().type() == RobustKernel::Type::kHuber);
  Values v;
  v.insert(X(0), T);
  v.insert(L(0), p);
  // Huber: a 20 σ outlier costs k(|r| − k/2), far less than ½ r² = 200.
  CHECK(f.error(v) == Approx(1.345 * (20.0 - 0.5 * 1.345)));
  // Behind the camera: constant penalty 2f, zero Jacobians, no NaN.
  v.update(L(0), Vector3(kTbc * Vector3(0.1, 0.0, -2.0)));
  LinearizedFactor lin;
  const double e = f.linearize(v, lin);
  CHECK(std::isfinite(e));
  CHECK(lin.A.isZero());
  CHECK(e > f.error([&] {
    Values w = v;
    w.update(L(0), p);
    return w;
  }()));
}

TEST_CASE("InverseDepthReprojectionFactor equals the world-point reprojection and has exact Jacobians", "[camera]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 Th = randomPose(rng, 1.0, 2.0);
    const SE3 Tt = Th * randomPose(rng, 0.1, 0.3);
    const Vector3 b = Vector3(0.1 * (trial % 4 - 1.5), 0.05 * (trial % 3 - 1), 1.0).normalized();
    const double range = 1.5 + 0.4 * trial;
    const Vector3 p_W = Th * (kTbc * (range * b));
    const Vector2 z(350.0 + trial, 240.0 - trial);
    const InverseDepthReprojectionFactor<RadTanCamera> f(X(0), X(1), D(3), b, z, kEuroc, kTbc);
    const ReprojectionFactor<RadTanCamera> world(X(1), L(3), z, kEuroc, kTbc);
    CHECK((f.evaluate(Th, Tt, 1.0 / range, nullptr, nullptr, nullptr) - world.evaluate(Tt, p_W, nullptr, nullptr)).norm() <
          1e-8);
    Values v;
    v.insert(X(0), Th);
    v.insert(X(1), Tt);
    v.insert(D(3), 1.0 / range);
    const auto check = testing::checkJacobians(f, v);
    INFO(check.report);
    CHECK(check.ok);
  }
  // Fisheye host bearing past 90°.
  const Vector3 b(std::sin(1.6), 0.0, std::cos(1.6));
  const InverseDepthReprojectionFactor<EquidistantCamera> g(X(0), X(1), D(0), b, Vector2(900, 500), kFisheye, kTbc);
  Values v;
  v.insert(X(0), SE3::identity());
  v.insert(X(1), SE3::exp((Vector6() << 0.02, -0.01, 0.03, 0.1, 0.05, -0.02).finished()));
  v.insert(D(0), 0.3);
  const auto check = testing::checkJacobians(g, v);
  INFO(check.report);
  CHECK(check.ok);
}

TEST_CASE("InverseDepthReprojectionFactor: points at infinity and behind the host camera", "[camera]") {
  const SE3 Th = SE3::identity();
  const SE3 Tt(SO3::exp(Vector3(0.0, 0.02, 0.0)), Vector3(0.5, 0.0, 0.0));
  const Vector3 b = Vector3(0.05, -0.02, 1.0).normalized();
  const InverseDepthReprojectionFactor<RadTanCamera> f(X(0), X(1), D(0), b, Vector2(360, 250), kEuroc, kTbc);
  // ρ → 0: the pure-rotation limit, finite and smooth.
  const Vector2 r0 = f.evaluate(Th, Tt, 1e-12, nullptr, nullptr, nullptr);
  const Vector2 r1 = f.evaluate(Th, Tt, 1e-7, nullptr, nullptr, nullptr);
  CHECK(r0.allFinite());
  CHECK((r0 - r1).norm() < 1e-3);
  Values v;
  v.insert(X(0), Th);
  v.insert(X(1), Tt);
  v.insert(D(0), 1e-6);
  const auto check = testing::checkJacobians(f, v, 1e-8);
  INFO(check.report);
  CHECK(check.ok);
  // ρ ≤ 0 is behind the host camera: penalty, zero Jacobians.
  v.update(D(0), -0.5);
  LinearizedFactor lin;
  CHECK(std::isfinite(f.linearize(v, lin)));
  CHECK(lin.A.isZero());
  CHECK_THROWS_AS(InverseDepthReprojectionFactor<RadTanCamera>(X(0), X(0), D(0), b, Vector2(1, 1), kEuroc, kTbc),
                  std::invalid_argument);
}

TEST_CASE("DepthFactor residual is in depth space with exact Jacobians", "[camera]") {
  const DepthFactor f = DepthFactor::range(D(0), 2.0, 0.05, 0.1);
  Values v;
  v.insert(D(0), 0.4);  // range 2.5 m
  CHECK(f.evaluate(0.4, nullptr)(0) == Approx(0.5));
  CHECK(f.error(v) == Approx(1.345 * (10.0 - 0.5 * 1.345)));  // 10 σ: Huber tail
  for (double rho : {0.05, 0.4, 2.0, 8.0}) {
    v.update(D(0), rho);
    const auto check = testing::checkJacobians(f, v, 1e-8);
    INFO("rho " << rho << "\n" << check.report);
    CHECK(check.ok);
  }
  // z-depth of a bearing with b_z = 0.8: predicted z = 0.8/ρ.
  const DepthFactor fz = DepthFactor::zDepth(D(0), 2.0, 0.05, 0.8);
  CHECK(fz.evaluate(0.4, nullptr)(0) == Approx(0.0).margin(1e-12));
  // Bad input.
  CHECK_THROWS_AS(DepthFactor::range(D(0), 0.05, 0.01, 0.1), std::invalid_argument);  // below minimum range
  CHECK_THROWS_AS(DepthFactor::range(D(0), 2.0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(DepthFactor::range(D(0), NAN, 0.1), std::invalid_argument);
  CHECK_THROWS_AS(DepthFactor::zDepth(D(0), 2.0, 0.1, -0.2), std::invalid_argument);
}

TEST_CASE("DepthFactor stays finite and continuous for far, zero and negative inverse depths", "[camera]") {
  const DepthFactor f = DepthFactor::range(D(0), 2.0, 0.05);
  const double floor = 1.0 / 2000.0;
  const double below = f.evaluate(floor * (1.0 - 1e-9), nullptr)(0), above = f.evaluate(floor * (1.0 + 1e-9), nullptr)(0);
  CHECK(below == Approx(above).epsilon(1e-6));
  for (double rho : {0.0, -1.0, 1e-12}) {
    Eigen::Matrix<double, 1, 1> H;
    const double r = f.evaluate(rho, &H)(0);
    CHECK(std::isfinite(r));
    CHECK(H(0) < 0.0);  // a step along −g raises ρ back towards 1/d
  }
  Values v;
  v.insert(D(0), -0.3);
  CHECK(testing::checkJacobians(f, v).ok);
}

TEST_CASE("Near the minimum range, fused LiDAR depths give the maximum-likelihood depth", "[camera]") {
  // Two readings 0.20 m and 0.25 m with the same σ (a short-range LiDAR with min range 0.15 m):
  // the Gaussian-in-depth ML estimate is their mean 0.225 m; a residual linearised in inverse depth
  // would give the harmonic mean 0.2222 m.
  FactorGraph g;
  g.add(std::make_shared<DepthFactor>(DepthFactor::range(D(0), 0.20, 0.05, 0.15)));
  g.add(std::make_shared<DepthFactor>(DepthFactor::range(D(0), 0.25, 0.05, 0.15)));
  Values init;
  init.insert(D(0), 1.0);  // 1 m: far off
  OptimizerParams p;
  p.relative_error_tol = 1e-14;
  p.absolute_error_tol = 0.0;
  const auto res = optimize(g, init, p);
  CHECK(1.0 / res.values.at<double>(D(0)) == Approx(0.225).epsilon(1e-8));
  CHECK(1.0 / res.values.at<double>(D(0)) != Approx(2.0 / (1.0 / 0.20 + 1.0 / 0.25)).epsilon(1e-4));
}

TEST_CASE("Inverse-depth landmarks with LiDAR depth recover perturbed poses and depths", "[camera]") {
  // 4 keyframes looking at 40 landmarks anchored in keyframe 0; pose 0 held by a prior. Without
  // depth the scale would be free; the depth factors on a few landmarks fix it.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<SE3> poses;
  for (int i = 0; i < 4; ++i) poses.emplace_back(SO3::exp(Vector3(0.0, 0.02 * i, 0.01 * i)), Vector3(0.3 * i, 0.05 * i, 0.0));
  FactorGraph g;
  Values truth, init;
  for (int i = 0; i < 4; ++i) {
    truth.insert(X(i), poses[i]);
    init.insert(X(i), i == 0 ? poses[i] : poses[i].retract((Vector6() << 0.01, -0.01, 0.02, 0.05, -0.04, 0.03).finished()));
  }
  g.add(std::make_shared<PriorFactor<SE3>>(X(0), poses[0], NoiseModel::isotropic(6, 1e-4)));
  for (int j = 0; j < 40; ++j) {
    const Vector3 b = Vector3(0.4 * U(rng), 0.3 * U(rng), 1.0).normalized();
    const double range = 3.0 + 2.0 * (U(rng) + 1.0);
    const Vector3 p_W = poses[0] * (kTbc * (range * b));
    truth.insert(D(j), 1.0 / range);
    init.insert(D(j), 1.0 / 5.0);
    for (int i = 1; i < 4; ++i) {
      Vector2 uv;
      REQUIRE(kEuroc.project(kTbc.inverse() * (poses[i].inverse() * p_W), uv));
      g.emplace<InverseDepthReprojectionFactor<RadTanCamera>>(X(0), X(i), D(j), b, uv, kEuroc, kTbc);
    }
    if (j % 4 == 0) g.add(std::make_shared<DepthFactor>(DepthFactor::range(D(j), range, 0.01)));
  }
  OptimizerParams p;
  p.relative_error_tol = 1e-12;
  const auto res = optimize(g, init, p);
  CHECK(res.final_error < 1e-8);
  for (int i = 1; i < 4; ++i) CHECK(res.values.at<SE3>(X(i)).localCoordinates(poses[i]).norm() < 1e-5);
  for (int j = 0; j < 40; ++j) CHECK(res.values.at<double>(D(j)) == Approx(truth.at<double>(D(j))).epsilon(1e-5));
}
