// Prior and between factors on SE3 / SE2: residual conventions and Jacobians.
#include <catch2/catch.hpp>
#include <jacobian_check.hpp>
#include <random>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/prior_factor.hpp>

using namespace strata;

namespace {
SE3 randomPose(std::mt19937& rng, double rot = 1.0, double trans = 2.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector6 xi;
  for (int i = 0; i < 6; ++i) xi(i) = g(rng) * (i < 3 ? rot : trans);
  return SE3::exp(xi);
}
}  // namespace

TEST_CASE("BetweenFactor<SE3> residual is Log(Z^-1 Ti^-1 Tj) and its Jacobians are exact", "[factors]") {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 Ti = randomPose(rng), Tj = randomPose(rng), Z = randomPose(rng, 0.5, 1.0);
    Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Identity();
    info(0, 1) = info(1, 0) = 0.2;
    const BetweenFactor<SE3> f(X(1), X(2), Z, NoiseModel::information(info * 10.0));
    Values v;
    v.insert(X(1), Ti);
    v.insert(X(2), Tj);
    const Vector6 r = f.evaluate(Ti, Tj, nullptr, nullptr);
    CHECK((r - (Z.inverse() * Ti.inverse() * Tj).log()).norm() < 1e-12);
    CHECK(f.error(v) == Approx(0.5 * r.dot(10.0 * info * r)));
    const auto check = testing::checkJacobians(f, v);
    INFO(check.report);
    CHECK(check.ok);
    const auto whitened = testing::checkFactorJacobians(f, v);
    INFO(whitened.report);
    CHECK(whitened.ok);
  }
}

TEST_CASE("BetweenFactor<SE2> uses the (x, y, theta) chart with wrapped angle", "[factors]") {
  const SE2 Ti(1, 2, 3.0), Tj(-1, 0.5, -3.0), Z(0.2, -0.1, 0.1);
  const BetweenFactor<SE2> f(X(0), X(1), Z, NoiseModel::diagonal(Eigen::Vector3d(0.1, 0.1, 0.05)));
  const Eigen::Vector3d r = f.evaluate(Ti, Tj, nullptr, nullptr);
  const SE2 E = Z.inverse() * Ti.inverse() * Tj;
  CHECK(r.x() == Approx(E.x()));
  CHECK(r.y() == Approx(E.y()));
  CHECK(std::abs(r.z()) <= M_PI);
  Values v;
  v.insert(X(0), Ti);
  v.insert(X(1), Tj);
  const auto check = testing::checkJacobians(f, v);
  INFO(check.report);
  CHECK(check.ok);
}

TEST_CASE("PriorFactor Jacobians on SE3, SE2 and vectors", "[factors]") {
  std::mt19937 rng(3);
  const SE3 T = randomPose(rng), Z = randomPose(rng);
  Values v;
  v.insert(X(0), T);
  v.insert(X(1), SE2(0.5, -2.0, 2.0));
  v.insert(L(0), Eigen::Vector3d(1, 2, 3));
  const PriorFactor<SE3> p3(X(0), Z, NoiseModel::isotropic(6, 0.1));
  const PriorFactor<SE2> p2(X(1), SE2(0.1, 0.2, -2.5), NoiseModel::isotropic(3, 0.1));
  const PriorFactor<Eigen::Vector3d> pv(L(0), Eigen::Vector3d(0, 0, 0), NoiseModel::isotropic(3, 0.5));
  for (auto check : {testing::checkJacobians(p3, v), testing::checkJacobians(p2, v), testing::checkJacobians(pv, v)}) {
    INFO(check.report);
    CHECK(check.ok);
  }
  CHECK(pv.error(v) == Approx(0.5 * 14.0 / 0.25));
  CHECK(p3.error(v) == Approx(0.5 * (Z.inverse() * T).log().squaredNorm() / 0.01));
}

TEST_CASE("The Jacobian checker catches a wrong Jacobian", "[factors]") {
  // A deliberately broken factor: the checker must report it, or the other tests prove nothing.
  struct Broken final : NoiseModelFactor<3, Eigen::Vector3d> {
    Broken() : NoiseModelFactor(NoiseModel::unit(3), {L(0)}) {}
    Residual evaluate(const Eigen::Vector3d& x, Jacobian<Eigen::Vector3d>* H) const override {
      if (H) *H = 2.0 * Eigen::Matrix3d::Identity();  // true derivative of x² is diag(2x)
      return x.cwiseAbs2();
    }
  };
  Values v;
  v.insert(L(0), Eigen::Vector3d(3, 1, 2));
  CHECK_FALSE(testing::checkJacobians(Broken(), v).ok);
  CHECK_FALSE(testing::checkFactorJacobians(Broken(), v).ok);
}

TEST_CASE("A factor names its keys and a noise model of the wrong size is refused", "[factors]") {
  const BetweenFactor<SE3> f(X(1), X(2), SE3(), NoiseModel::isotropic(6, 1.0));
  CHECK(f.describe() == "BetweenFactor<SE3>(x1, x2)");
  CHECK_THROWS_WITH(BetweenFactor<SE3>(X(1), X(2), SE3(), NoiseModel::isotropic(3, 1.0)),
                    Catch::Contains("dimension"));
}
