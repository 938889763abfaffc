// ImuFactor and BiasRandomWalkFactor: residual at the predicted state, analytic Jacobians (with
// bias change, extrinsic and Earth rate), and a small smoothing problem.
#include <catch2/catch.hpp>
#include <jacobian_check.hpp>
#include <random>
#include <strata/core/factor_graph.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/imu_factor.hpp>
#include <strata/factors/position_prior_factor.hpp>
#include <strata/factors/prior_factor.hpp>

#include "imu_test_motion.hpp"

using namespace strata;

namespace {
ImuParams params(bool earth_rate, bool extrinsic) {
  ImuParams p;
  p.gyro_noise_density = 1.7e-4;
  p.accel_noise_density = 2e-3;
  p.gyro_random_walk = 2e-5;
  p.accel_random_walk = 3e-3;
  p.integration_noise_density = 1e-4;
  if (earth_rate) p.earth_rate = Vector3(0.0, 4.9e-5, 5.4e-5) * 50.0;  // exaggerated, so it matters
  if (extrinsic) p.T_B_S = SE3(SO3::exp(Vector3(0.02, -0.01, 1.5)), Vector3(0.05, 0.0, -0.02));
  return p;
}

ImuPreintegrator coningPreintegration(const ImuParams& p, const ImuBias& bias_hat) {
  const testing::ConingMotion m;
  ImuPreintegrator pim(p, bias_hat);
  integrateImuInterval(m.samples(5'000'000, 1'000'000'000), 0, 800'000'000, pim);
  return pim;
}

Values valuesAt(const NavState& si, const NavState& sj, const ImuBias& b) {
  Values v;
  v.insert(X(0), si.pose);
  v.insert(V(0), si.velocity);
  v.insert(X(1), sj.pose);
  v.insert(V(1), sj.velocity);
  v.insert(B(0), b);
  return v;
}
}  // namespace

TEST_CASE("ImuFactor residual vanishes at the NavState prediction, for any bias", "[imu]") {
  for (int variant = 0; variant < 4; ++variant) {
    const ImuParams p = params(variant & 1, variant & 2);
    const ImuBias bias_hat = makeImuBias(Vector3(0.01, -0.02, 0.005), Vector3(0.1, 0.05, -0.2));
    const ImuPreintegrator pim = coningPreintegration(p, bias_hat);
    const ImuFactor f(X(0), V(0), X(1), V(1), B(0), pim);
    const NavState si{SE3(SO3::exp(Vector3(0.4, -0.3, 2.0)), Vector3(3, -1, 2)), Vector3(1.0, -0.5, 0.2)};
    const ImuBias b = bias_hat + makeImuBias(Vector3(1e-3, 2e-3, -1e-3), Vector3(0.01, -0.02, 0.03));
    const NavState sj = predictNavState(si, pim, b);
    const auto r = f.evaluate(si.pose, si.velocity, sj.pose, sj.velocity, b, nullptr, nullptr, nullptr, nullptr, nullptr);
    INFO("variant " << variant << " residual " << r.transpose());
    CHECK(r.norm() < 1e-10);
    // A known pose error shows up in the residual: translate j by d in its own frame.
    const Vector3 d(0.01, -0.02, 0.03);
    const SE3 moved = sj.pose * SE3(SO3(), d);
    const auto r2 = f.evaluate(si.pose, si.velocity, moved, sj.velocity, b, nullptr, nullptr, nullptr, nullptr, nullptr);
    CHECK((r2.segment<3>(3) - si.pose.rotation().inverse() * (sj.pose.rotation() * d)).norm() < 1e-10);
    CHECK(r2.head<3>().norm() < 1e-10);
  }
}

TEST_CASE("ImuFactor Jacobians agree with numerical differentiation", "[imu]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  auto rnd3 = [&](double s) -> Vector3 { return Vector3(g(rng), g(rng), g(rng)) * s; };
  for (int variant = 0; variant < 4; ++variant) {
    const ImuParams p = params(variant & 1, variant & 2);
    const ImuPreintegrator pim = coningPreintegration(p, makeImuBias(rnd3(0.01), rnd3(0.1)));
    const ImuFactor f(X(0), V(0), X(1), V(1), B(0), pim);
    for (int trial = 0; trial < 5; ++trial) {
      // Away from the prediction (non-zero residual) and with a bias change, so no term vanishes.
      const NavState si{SE3(SO3::exp(rnd3(1.0)), rnd3(2.0)), rnd3(1.0)};
      const ImuBias b = pim.biasHat() + makeImuBias(rnd3(3e-3), rnd3(3e-2));
      NavState sj = predictNavState(si, pim, b);
      sj.pose = sj.pose * SE3::exp((Vector6() << rnd3(0.2), rnd3(0.3)).finished());
      sj.velocity += rnd3(0.2);
      const Values v = valuesAt(si, sj, b);
      const auto check = testing::checkJacobians(f, v);
      INFO("variant " << variant << ": " << check.report);
      CHECK(check.ok);
      const auto whitened = testing::checkFactorJacobians(f, v, 1e-6, 1e-4);
      INFO(whitened.report);
      CHECK(whitened.ok);
    }
  }
}

TEST_CASE("BiasRandomWalkFactor: noise from the random walk densities, exact Jacobians", "[imu]") {
  const ImuParams p = params(false, false);
  const BiasRandomWalkFactor f(B(0), B(1), p, 0.25);
  const ImuBias bi = makeImuBias(Vector3(0.01, 0.02, 0.03), Vector3(0.1, 0.2, 0.3));
  const ImuBias bj = bi + makeImuBias(Vector3(1e-5, 0, 0), Vector3(0, 0, 3e-3));
  Values v;
  v.insert(B(0), bi);
  v.insert(B(1), bj);
  // Whitened: (1e-5 / (σ_gw √dt))² + (3e-3 / (σ_aw √dt))².
  const double expected = 0.5 * (std::pow(1e-5 / (2e-5 * 0.5), 2) + std::pow(3e-3 / (3e-3 * 0.5), 2));
  CHECK(f.error(v) == Approx(expected));
  const auto check = testing::checkJacobians(f, v);
  INFO(check.report);
  CHECK(check.ok);
  CHECK_THROWS_AS(BiasRandomWalkFactor(B(0), B(1), p, 0.0), std::invalid_argument);
  ImuParams zero = p;
  zero.gyro_random_walk = 0.0;
  CHECK_THROWS_AS(BiasRandomWalkFactor(B(0), B(1), zero, 0.1), std::invalid_argument);
}

TEST_CASE("PositionPriorFactor constrains the translation only", "[imu]") {
  const SE3 T(SO3::exp(Vector3(0.3, -1.2, 2.0)), Vector3(1, 2, 3));
  const PositionPriorFactor f(X(0), Vector3(1.1, 1.9, 3.2), NoiseModel::isotropic(3, 0.1));
  Values v;
  v.insert(X(0), T);
  CHECK((f.evaluate(T, nullptr) - Vector3(-0.1, 0.1, -0.2)).norm() < 1e-12);
  CHECK(f.error(v) == Approx(0.5 * (0.01 + 0.01 + 0.04) / 0.01));
  // A pure rotation about the body origin leaves the residual unchanged.
  const SE3 turned = T * SE3(SO3::exp(Vector3(0.5, 0.5, 0.5)), Vector3::Zero());
  CHECK((f.evaluate(turned, nullptr) - f.evaluate(T, nullptr)).norm() < 1e-12);
  const auto check = testing::checkJacobians(f, v);
  INFO(check.report);
  CHECK(check.ok);
}

TEST_CASE("ImuFactor rejects an empty or noise-free preintegration", "[imu]") {
  ImuParams p = params(false, false);
  CHECK_THROWS_WITH(ImuFactor(X(0), V(0), X(1), V(1), B(0), ImuPreintegrator(p)), Catch::Contains("no samples"));
  p.gyro_noise_density = p.accel_noise_density = p.integration_noise_density = 0.0;
  CHECK_THROWS_WITH(ImuFactor(X(0), V(0), X(1), V(1), B(0), coningPreintegration(p, ImuBias::Zero())),
                    Catch::Contains("not positive definite"));
}

TEST_CASE("Smoothing with IMU factors recovers velocities and the IMU bias", "[imu]") {
  // Five keyframes 0.25 s apart on the coning motion, an IMU with a constant bias, the first state
  // known and the poses observed (σ = 1 mrad, 1 mm, like a visual odometry): LM from zero
  // velocities and zero bias must find the true velocities and bias.
  const testing::ConingMotion m;
  ImuParams p = params(false, false);
  p.gravity = m.gravity;
  const ImuBias true_bias = makeImuBias(Vector3(0.004, -0.003, 0.002), Vector3(0.05, -0.04, 0.03));
  auto samples = m.samples(200'000, 1'000'000'000);  // 5 kHz keeps the discretisation error small
  for (auto& s : samples) {
    s.gyro += gyroBias(true_bias);
    s.accel += accelBias(true_bias);
  }
  const int n = 5;
  const std::int64_t step = 250'000'000;
  FactorGraph graph;
  Values init;
  for (int k = 0; k < n; ++k) {
    const NavState s = m.state(k * step * 1e-9);
    if (k > 0) {
      ImuPreintegrator pim(p, ImuBias::Zero());
      integrateImuInterval(samples, (k - 1) * step, k * step, pim, ImuInterpolation::kLinear);
      graph.emplace<ImuFactor>(X(k - 1), V(k - 1), X(k), V(k), B(k - 1), pim);
      graph.emplace<BiasRandomWalkFactor>(B(k - 1), B(k), p, step * 1e-9);
    }
    graph.emplace<PriorFactor<SE3>>(X(k), s.pose, NoiseModel::isotropic(6, 1e-3));
    if (k == 0) graph.emplace<PriorFactor<Vector3>>(V(k), s.velocity, NoiseModel::isotropic(3, 1e-3));
    init.insert(X(k), s.pose * SE3::exp((Vector6() << 0.02, -0.01, 0.03, 0.1, -0.1, 0.05).finished()));
    init.insert(V(k), Vector3(Vector3::Zero()));
    init.insert(B(k), ImuBias(ImuBias::Zero()));
  }
  graph.emplace<PriorFactor<ImuBias>>(B(0), ImuBias::Zero(), NoiseModel::isotropic(6, 1.0));
  const OptimizerResult result = optimize(graph, init);
  REQUIRE(result.converged);
  for (int k = 0; k < n; ++k) {
    const auto err =
        testing::stateError({result.values.at<SE3>(X(k)), result.values.at<Vector3>(V(k))}, m.state(k * step * 1e-9));
    INFO("keyframe " << k << ": " << err.rot << " rad, " << err.pos << " m, " << err.vel << " m/s");
    CHECK(err.rot < 1e-4);
    CHECK(err.pos < 1e-4);
    CHECK(err.vel < 1e-3);
  }
  const ImuBias b0 = result.values.at<ImuBias>(B(0));
  INFO("bias " << b0.transpose() << ", true " << true_bias.transpose());
  CHECK((gyroBias(b0) - gyroBias(true_bias)).norm() < 2e-5);
  CHECK((accelBias(b0) - accelBias(true_bias)).norm() < 2e-3);
}
