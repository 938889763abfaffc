// BAL camera factor, BAL file reading, and the Schur-complement LM against the plain sparse LM.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <jacobian_check.hpp>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/schur_solver.hpp>
#include <strata/factors/bal_problem.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/camera/radtan_camera.hpp>
#include <strata/factors/depth_factor.hpp>
#include <strata/factors/inverse_depth_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <temp_files.hpp>
#include <test_data.hpp>

using namespace strata;

namespace {

/// Ring of cameras looking at the centre, each point seen by a window of neighbouring cameras.
BalProblem syntheticBal(int nc, int np, unsigned seed, bool perturb) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  BalProblem p;
  const double R = 30.0;
  std::vector<BalCamera> cams;
  for (int i = 0; i < nc; ++i) {
    const double a = 2.0 * M_PI * i / nc;
    const Vector3 c(R * std::cos(a), R * std::sin(a), 0.0);
    // Camera −z towards the centre, y up: rows of R_C_W are the camera axes in the world.
    const Vector3 back = c.normalized(), up = Vector3::UnitZ(), right = up.cross(back);
    Matrix3 Rcw;
    Rcw.row(0) = right.transpose();
    Rcw.row(1) = up.transpose();
    Rcw.row(2) = back.transpose();
    cams.push_back({SE3(SO3(Rcw), -(Rcw * c)), 400.0, -0.05, 0.01});
  }
  for (int j = 0; j < np; ++j) {
    const int c0 = static_cast<int>(U(rng) * nc) % nc;
    const double a = 2.0 * M_PI * (c0 + 1.5) / nc, rad = 10.0 + 10.0 * U(rng);
    const Vector3 X(rad * std::cos(a), rad * std::sin(a), 6.0 * (U(rng) - 0.5));
    p.points.push_back(X);
    for (int k = 0; k < 4; ++k) {
      const int ci = (c0 + k) % nc;
      const BalReprojectionFactor f(strata::X(ci), L(j), Eigen::Vector2d::Zero());
      const Eigen::Vector2d uv = f.evaluate(cams[ci], X, nullptr, nullptr);
      p.observations.push_back({ci, j, uv + 0.5 * Eigen::Vector2d(N(rng), N(rng))});
    }
  }
  for (auto& c : cams) {
    Vector9 d = Vector9::Zero();
    if (perturb) {
      for (int i = 0; i < 6; ++i) d(i) = N(rng) * (i < 3 ? 5e-3 : 2e-1);
      d(6) = 2.0 * N(rng);
    }
    p.cameras.push_back(balCameraToParams(c.retract(d)));
  }
  if (perturb)
    for (auto& X : p.points) X += 0.05 * Vector3(N(rng), N(rng), N(rng));
  return p;
}

}  // namespace

TEST_CASE("BalReprojectionFactor follows BAL's convention and has exact Jacobians", "[camera][bal]") {
  Vector9 params;
  params << 0.1, -0.2, 0.3, 0.5, -0.4, 2.0, 500.0, -0.1, 0.02;
  const BalCamera cam = balCameraFromParams(params);
  const Vector3 X(0.3, -0.2, -6.0);
  // Closed form: P = R X + t, p = −P/P_z, uv = f (1 + k1 r² + k2 r⁴) p.
  const Eigen::Vector3d P = Eigen::AngleAxisd(params.head<3>().norm(), params.head<3>().normalized()) * X + params.segment<3>(3);
  const Eigen::Vector2d p = -P.head<2>() / P.z();
  const double r2 = p.squaredNorm();
  const Eigen::Vector2d uv = 500.0 * (1.0 - 0.1 * r2 + 0.02 * r2 * r2) * p;
  const BalReprojectionFactor f(strata::X(0), L(0), Eigen::Vector2d(10.0, -20.0));
  CHECK((f.evaluate(cam, X, nullptr, nullptr) - (uv - Eigen::Vector2d(10.0, -20.0))).norm() < 1e-9);
  CHECK((balCameraToParams(cam) - params).norm() < 1e-12);
  Values v;
  v.insert(strata::X(0), cam);
  v.insert(L(0), X);
  const auto check = testing::checkJacobians(f, v);
  INFO(check.report);
  CHECK(check.ok);
}

TEST_CASE("readBal reads the Dubrovnik problem and names the line of bad input", "[camera][bal]") {
  const auto path = testing::requireData("gtsam_graphs/dubrovnik-3-7-pre.txt");
  const BalProblem p = readBal(path);
  CHECK(p.cameras.size() == 3);
  CHECK(p.points.size() == 7);
  CHECK(p.observations.size() == 19);
  CHECK(p.cameras[0](6) == Approx(1.4300319432711681e+03));
  const std::string bad = testing::tempPath("bad_bal.txt");
  {
    std::ofstream out(bad);
    out << "2 1 2\n0 0 1.0 2.0\n5 0 1.0 2.0\n";
  }
  try {
    readBal(bad);
    FAIL("no error");
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("camera index") != std::string::npos);
    CHECK(std::string(e.what()).find("bad_bal.txt:3") != std::string::npos);
  }
}

TEST_CASE("Schur LM reaches the same minimum as the full sparse LM on bundle adjustment", "[camera][bal]") {
  const BalProblem p = syntheticBal(12, 300, 4, true);
  const FactorGraph g = balGraph(p);
  const Values init = balValues(p);
  OptimizerParams params;
  params.check_underconstrained = false;  // BA's 7-dof gauge is held by LM's damping
  params.max_iterations = 50;
  const auto full = optimize(g, init, params);
  const auto schur = optimizeSchur(g, init, params);
  INFO(full.termination << " / " << schur.termination << " / " << schur.linear_solver);
  CHECK(schur.final_error < 0.05 * schur.initial_error);
  CHECK(schur.final_error == Approx(full.final_error).epsilon(1e-6));
  // The same iterates up to rounding: the same number of accepted steps.
  CHECK(std::abs(schur.iterations - full.iterations) <= 1);
  // Noise 0.5 px per axis: the minimum is about ½·0.25·(2·obs − unknowns).
  const double dof = 2.0 * p.observations.size() - (9.0 * 12 + 3.0 * 300 - 7.0);
  CHECK(schur.final_error == Approx(0.5 * 0.25 * dof).epsilon(0.15));
  // One LM step: the eliminated solve is the same linear algebra as the full one.
  OptimizerParams one = params;
  one.max_iterations = 1;
  const auto full1 = optimize(g, init, one), schur1 = optimizeSchur(g, init, one);
  double worst = 0.0;
  for (int i = 0; i < 12; ++i)
    worst = std::max(worst, full1.values.at<BalCamera>(X(i)).localCoordinates(schur1.values.at<BalCamera>(X(i))).norm());
  for (int j = 0; j < 300; ++j) worst = std::max(worst, (full1.values.at<Vector3>(L(j)) - schur1.values.at<Vector3>(L(j))).norm());
  CHECK(worst < 1e-7);
  // Sparse reduced system (CHOLMOD) gives the same as dense.
  OptimizerParams sparse = params;
  sparse.linear_solver.dense_max_dim = 0;
  const auto schur_sparse = optimizeSchur(g, init, sparse);
  CHECK(schur_sparse.final_error == Approx(schur.final_error).epsilon(1e-9));
}

TEST_CASE("Schur LM on the Dubrovnik problem matches the full LM", "[camera][bal]") {
  const BalProblem p = readBal(testing::requireData("gtsam_graphs/dubrovnik-3-7-pre.txt"));
  OptimizerParams params;
  params.check_underconstrained = false;
  const auto full = optimize(balGraph(p), balValues(p), params);
  const auto schur = optimizeSchur(balGraph(p), balValues(p), params);
  CHECK(schur.final_error <= schur.initial_error);
  CHECK(schur.final_error == Approx(full.final_error).epsilon(1e-5));
}

TEST_CASE("Schur LM eliminates inverse depths between two reduced poses, with fixed variables", "[camera][bal]") {
  const RadTanCamera cam(PinholeIntrinsics{458.654, 457.296, 367.215, 248.375},
                         RadTanDistortion{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  const SE3 Tbc(Eigen::Quaterniond(0.7123, -0.0077, 0.0105, 0.7018), Vector3(-0.0216, -0.0647, 0.0098));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  FactorGraph g;
  Values init;
  std::vector<SE3> poses;
  for (int i = 0; i < 5; ++i) {
    poses.emplace_back(SO3::exp(Vector3(0.01 * i, 0.03 * i, 0.0)), Vector3(0.25 * i, 0.0, 0.05 * i));
    init.insert(X(i), i == 0 ? poses[i] : poses[i].retract(Vector6::Constant(0.01 * ((i % 2) ? 1 : -1))));
  }
  for (int j = 0; j < 60; ++j) {
    const int host = j % 2;
    const Vector3 b = Vector3(0.4 * U(rng), 0.3 * U(rng), 1.0).normalized();
    const double range = 4.0 + 2.0 * U(rng);
    const Vector3 pw = poses[host] * (Tbc * (range * b));
    init.insert(D(j), 0.2);
    for (int i = 0; i < 5; ++i) {
      if (i == host) continue;
      Vector2 uv;
      REQUIRE(cam.project(Tbc.inverse() * (poses[i].inverse() * pw), uv));
      g.emplace<InverseDepthReprojectionFactor<RadTanCamera>>(X(host), X(i), D(j), b, uv, cam, Tbc);
    }
    if (j % 5 == 0) g.add(std::make_shared<DepthFactor>(DepthFactor::range(D(j), range, 0.02)));
  }
  OptimizerParams params;
  params.fixed = {X(0)};
  params.relative_error_tol = 1e-12;
  const auto full = optimize(g, init, params);
  const auto schur = optimizeSchur(g, init, params);
  CHECK(schur.final_error < 1e-8);
  CHECK(full.final_error < 1e-8);
  for (int i = 1; i < 5; ++i) CHECK(schur.values.at<SE3>(X(i)).localCoordinates(poses[i]).norm() < 1e-5);
  CHECK(schur.values.at<SE3>(X(0)).localCoordinates(poses[0]).norm() == 0.0);
  // One step from the start: identical to the full system's step. Here every factor has two
  // reduced variables and each landmark meets its host pose in every factor, so the S blocks
  // that several factors of one landmark share, on and off the diagonal, are all exercised.
  OptimizerParams one = params;
  one.max_iterations = 1;
  const auto full1 = optimize(g, init, one), schur1 = optimizeSchur(g, init, one);
  for (int i = 1; i < 5; ++i) CHECK(full1.values.at<SE3>(X(i)).localCoordinates(schur1.values.at<SE3>(X(i))).norm() < 1e-9);
  for (int j = 0; j < 60; ++j) CHECK(full1.values.at<double>(D(j)) == Approx(schur1.values.at<double>(D(j))).epsilon(1e-9));
  // A factor on two eliminated variables is refused.
  FactorGraph two;
  two.emplace<BetweenFactor<Vector3>>(L(0), L(1), Vector3::Zero(), NoiseModel::unit(3));
  Values v2;
  v2.insert(L(0), Vector3(0, 0, 0));
  v2.insert(L(1), Vector3(1, 0, 0));
  CHECK_THROWS_AS(optimizeSchur(two, v2, params), std::invalid_argument);
}
