// Noise models whiten so that ½‖L r‖² = ½ rᵀΣ⁻¹r; kernels have the documented ρ and ρ' = dρ/ds.
#include <catch2/catch.hpp>
#include <strata/core/noise_model.hpp>

using namespace strata;

TEST_CASE("Isotropic, diagonal and full noise models whiten to the Mahalanobis norm", "[noise]") {
  const Eigen::Vector3d r(0.3, -1.2, 2.0);
  Eigen::Matrix3d S;
  S << 2.0, 0.3, 0.1, 0.3, 1.0, -0.2, 0.1, -0.2, 0.5;
  const Eigen::Vector3d sig(0.5, 2.0, 0.1);
  struct Case {
    NoiseModel m;
    Eigen::Matrix3d cov;
  };
  const Case cases[] = {
      {NoiseModel::isotropic(3, 0.2), Eigen::Matrix3d::Identity() * 0.04},
      {NoiseModel::diagonal(sig), Eigen::Matrix3d(sig.cwiseAbs2().asDiagonal())},
      {NoiseModel::covariance(S), S},
      {NoiseModel::information(S.inverse()), S},
  };
  for (const auto& c : cases) {
    Eigen::Vector3d rw = r;
    c.m.whitenInPlace(rw);
    CHECK(rw.squaredNorm() == Approx(r.dot(c.cov.inverse() * r)).epsilon(1e-10));
    CHECK((c.m.covariance() - c.cov).norm() < 1e-10);
    // Jacobians whiten with the same L.
    Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
    Eigen::Vector3d r2 = r;
    c.m.whitenInPlace(r2, J);
    CHECK((J * r - rw).norm() < 1e-12);
  }
}

TEST_CASE("Noise models reject invalid parameters", "[noise]") {
  CHECK_THROWS(NoiseModel::isotropic(3, 0.0));
  CHECK_THROWS(NoiseModel::isotropic(3, std::nan("")));
  CHECK_THROWS(NoiseModel::diagonal(Eigen::Vector3d(1, -1, 1)));
  Eigen::Matrix2d notSpd;
  notSpd << 1, 2, 2, 1;
  CHECK_THROWS_WITH(NoiseModel::covariance(notSpd), Catch::Contains("positive definite"));
  Eigen::Matrix2d asym;
  asym << 1, 0.5, 0, 1;
  CHECK_THROWS_WITH(NoiseModel::information(asym), Catch::Contains("symmetric"));
}

TEST_CASE("Robust kernels: quadratic core, documented tails, weight is dρ/ds", "[noise]") {
  const RobustKernel kernels[] = {RobustKernel::huber(1.5), RobustKernel::cauchy(2.0), RobustKernel::tukey(3.0),
                                  RobustKernel::gemanMcClure(1.2)};
  for (const auto& k : kernels) {
    INFO(k.name());
    // Near zero every kernel is least squares.
    CHECK(k.rho(1e-8) == Approx(1e-8).epsilon(1e-6));
    CHECK(k.weight(0.0) == Approx(1.0));
    for (double s : {0.1, 1.0, 2.0, 5.0, 20.0, 100.0}) {
      const double h = 1e-6 * s;
      CHECK(k.weight(s) == Approx((k.rho(s + h) - k.rho(s - h)) / (2 * h)).epsilon(1e-5).margin(1e-9));
      CHECK(k.rho(s) <= s + 1e-12);  // never more than least squares
    }
  }
  CHECK(RobustKernel::huber(1.0).rho(4.0) == Approx(2.0 * 2.0 - 1.0));
  CHECK(RobustKernel::tukey(2.0).rho(100.0) == Approx(4.0 / 3.0));
  CHECK(RobustKernel::tukey(2.0).weight(100.0) == 0.0);
  CHECK(RobustKernel::cauchy(1.0).rho(std::exp(1.0) - 1.0) == Approx(1.0));
  CHECK_THROWS(RobustKernel::huber(-1.0));
}

TEST_CASE("A robust noise model scales residual and Jacobian by sqrt of the weight", "[noise]") {
  const NoiseModel m = NoiseModel::isotropic(2, 1.0).robust(RobustKernel::huber(1.0));
  Eigen::Vector2d r(3.0, 4.0);  // s = 25, beyond the Huber threshold
  Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
  const double cost = m.robustifyInPlace(r, J);
  CHECK(cost == Approx(0.5 * (2.0 * 5.0 - 1.0)));
  CHECK(r.norm() == Approx(5.0 * std::sqrt(1.0 / 5.0)));
  CHECK(J(0, 0) == Approx(std::sqrt(0.2)));
}
