// ImuPreintegrator: closed-form motions, Monte-Carlo covariance, bias correction, partial intervals
// and bad input.
#include <catch2/catch.hpp>
#include <random>
#include <strata/core/errors.hpp>

#include "imu_test_motion.hpp"

using namespace strata;
using testing::ConingMotion;

namespace {
ImuParams noisyParams(double gyro = 1.7e-4, double accel = 2e-3) {
  ImuParams p;
  p.gyro_noise_density = gyro;
  p.accel_noise_density = accel;
  p.gyro_random_walk = 2e-5;
  p.accel_random_walk = 3e-3;
  return p;
}

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSec = 1'000'000'000;
}  // namespace

TEST_CASE("Constant angular rate: exact rotation, no velocity change when the specific force is gravity",
          "[imu]") {
  const Vector3 w(0.3, -0.5, 0.9);
  const ImuParams params = noisyParams();
  const double T = 2.0;
  const int n = 400;
  const double dt = T / n;

  // Free fall (zero specific force): ΔR = Exp(ωT), Δv = Δp = 0 exactly under a zero-order hold.
  ImuPreintegrator free_fall(params);
  for (int k = 0; k < n; ++k) free_fall.integrateMeasurement(w, Vector3::Zero(), dt);
  CHECK(free_fall.deltaR().localCoordinates(SO3::exp(w * T)).norm() < 1e-12);
  CHECK(free_fall.deltaV().norm() == 0.0);
  CHECK(free_fall.deltaP().norm() == 0.0);
  CHECK(free_fall.deltaT() == Approx(T).epsilon(1e-12));
  const NavState s0{SE3(SO3::exp(Vector3(0.2, 0.1, -0.4)), Vector3(1, 2, 3)), Vector3(0.5, -0.2, 1.0)};
  const NavState fall = predictNavState(s0, free_fall, ImuBias::Zero());
  CHECK((fall.pose.translation() - (s0.pose.translation() + s0.velocity * T + 0.5 * T * T * params.gravity)).norm() <
        1e-12);
  CHECK((fall.velocity - (s0.velocity + params.gravity * T)).norm() < 1e-12);

  // Spinning in place at constant velocity: the accelerometer reads −R(t)ᵀg, R(t) = R_0 Exp(ωt).
  // Under a zero-order hold ΔR_k·â_k = −R_0ᵀg for every sample, so the scheme is exact here.
  std::vector<ImuSample> samples;
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    samples.push_back({static_cast<std::int64_t>(k) * 5 * kMs, w,
                       -((s0.pose.rotation() * SO3::exp(w * t)).inverse() * params.gravity)});
  }
  ImuPreintegrator spin(params);
  integrateImuInterval(samples, 0, 2 * kSec, spin, ImuInterpolation::kZeroOrderHold);
  const NavState s1 = predictNavState(s0, spin, ImuBias::Zero());
  CHECK(s1.pose.rotation().localCoordinates(s0.pose.rotation() * SO3::exp(w * T)).norm() < 1e-12);
  CHECK((s1.velocity - s0.velocity).norm() < 1e-11);
  CHECK((s1.pose.translation() - (s0.pose.translation() + s0.velocity * T)).norm() < 1e-11);
}

TEST_CASE("Constant acceleration without rotation is integrated exactly, Z-up and Z-down", "[imu]") {
  for (const Vector3& gravity : {Vector3(0, 0, -9.81), Vector3(0, 0, 9.81)}) {
    ImuParams params = noisyParams();
    params.gravity = gravity;
    const NavState s0{SE3(SO3::exp(Vector3(-0.3, 0.6, 1.2)), Vector3(-1, 0, 2)), Vector3(0.1, 0.2, -0.3)};
    const Vector3 a_world(0.7, -1.1, 0.4);
    const Vector3 f = s0.pose.rotation().inverse() * (a_world - params.gravity);
    const double T = 1.5, dt = 0.01;
    ImuPreintegrator pim(params);
    for (int k = 0; k < 150; ++k) pim.integrateMeasurement(Vector3::Zero(), f, dt);
    CHECK((pim.deltaV() - f * T).norm() < 1e-12);
    CHECK((pim.deltaP() - 0.5 * f * T * T).norm() < 1e-12);
    const NavState s1 = predictNavState(s0, pim, ImuBias::Zero());
    CHECK(s1.pose.rotation().localCoordinates(s0.pose.rotation()).norm() < 1e-14);
    CHECK((s1.velocity - (s0.velocity + a_world * T)).norm() < 1e-11);
    CHECK((s1.pose.translation() - (s0.pose.translation() + s0.velocity * T + 0.5 * a_world * T * T)).norm() < 1e-11);
  }
}

TEST_CASE("Coning motion matches the analytic trajectory, second-order with linear interpolation", "[imu]") {
  const ConingMotion m;
  const std::int64_t end = 2 * kSec;
  const NavState s0 = m.state(0.0), s_end = m.state(2.0);
  auto errorAt = [&](std::int64_t dt_ns, ImuInterpolation mode) {
    ImuParams params = noisyParams();
    params.gravity = m.gravity;
    ImuPreintegrator pim(params);
    integrateImuInterval(m.samples(dt_ns, end), 0, end, pim, mode);
    return testing::stateError(predictNavState(s0, pim, ImuBias::Zero()), s_end);
  };
  const auto lin1 = errorAt(2 * kMs, ImuInterpolation::kLinear);
  const auto lin2 = errorAt(1 * kMs, ImuInterpolation::kLinear);
  const auto zoh1 = errorAt(2 * kMs, ImuInterpolation::kZeroOrderHold);
  const auto zoh2 = errorAt(1 * kMs, ImuInterpolation::kZeroOrderHold);
  INFO("linear 2ms: " << lin1.rot << " " << lin1.pos << " " << lin1.vel << "; 1ms: " << lin2.rot << " " << lin2.pos
                      << " " << lin2.vel);
  INFO("zoh 2ms: " << zoh1.rot << " " << zoh1.pos << " " << zoh1.vel << "; 1ms: " << zoh2.rot << " " << zoh2.pos
                   << " " << zoh2.vel);
  // Forster's scheme rotates â_k with ΔR at the interval start: first order in dt for v and p, so
  // halving dt halves their error. With linear interpolation the rotation (a product of midpoint
  // increments) is second order: halving dt quarters it.
  CHECK(lin2.rot < 1e-6);
  CHECK(lin2.rot < lin1.rot / 3.5);
  CHECK(zoh2.rot < 1e-3);
  CHECK(zoh2.rot == Approx(zoh1.rot / 2.0).epsilon(0.1));
  for (const auto& [e1, e2] : {std::pair{zoh1, zoh2}, std::pair{lin1, lin2}}) {
    CHECK(e2.pos < 1e-2);
    CHECK(e2.vel < 1e-2);
    CHECK(e2.pos == Approx(e1.pos / 2.0).epsilon(0.1));
    CHECK(e2.vel == Approx(e1.vel / 2.0).epsilon(0.1));
  }
}

TEST_CASE("Keyframe times between samples: partial intervals are integrated for their true length", "[imu]") {
  // Motions the scheme integrates exactly with linear interpolation, so that any mishandled partial
  // interval shows: a spin about a fixed axis with linearly growing rate (rotations commute, the
  // midpoint value integrates a linear rate exactly), and a translation with acceleration
  // a(t) = a0 + j t without rotation (Δv exact; Δp leaves j dt³/12 per step).
  ImuParams params = noisyParams();
  const Vector3 axis = Vector3(1.0, -2.0, 0.5).normalized();
  const double w0 = 0.4, alpha = 1.3;  // rad/s, rad/s²
  const Vector3 a0(0.5, -0.3, 0.2), jerk(0.4, 0.1, -0.6);
  std::vector<ImuSample> spin, push;
  for (std::int64_t t = 0; t <= 2 * kSec; t += 5 * kMs) {
    const double ts = t * 1e-9;
    spin.push_back({t, (w0 + alpha * ts) * axis, Vector3::Zero()});
    push.push_back({t, Vector3::Zero(), a0 + jerk * ts});
  }
  const std::int64_t t0 = 12 * kMs + 300'000, t1 = 1 * kSec + 7 * kMs + 100'000;  // both between samples
  const double T0 = t0 * 1e-9, T1 = t1 * 1e-9, T = T1 - T0;
  const double angle = w0 * T + 0.5 * alpha * (T1 * T1 - T0 * T0);
  const Vector3 dv = a0 * T + 0.5 * jerk * (T1 * T1 - T0 * T0);
  // Δp = ∫∫ a = a0 T²/2 + j (T1³/6 − T0³/6 − T0² T/2).
  const Vector3 dp = 0.5 * a0 * T * T + jerk * (T1 * T1 * T1 / 6.0 - T0 * T0 * T0 / 6.0 - 0.5 * T0 * T0 * T);

  auto errors = [&](std::int64_t from, std::int64_t to) {
    ImuPreintegrator r(params), l(params);
    integrateImuInterval(spin, from, to, r, ImuInterpolation::kLinear);
    integrateImuInterval(push, from, to, l, ImuInterpolation::kLinear);
    return std::tuple{r.deltaR().localCoordinates(SO3::exp(angle * axis)).norm(), (l.deltaV() - dv).norm(),
                      (l.deltaP() - dp).norm(), r.deltaT()};
  };
  const auto [rot, vel, pos, dt_sum] = errors(t0, t1);
  INFO("exact ends: " << rot << " rad, " << vel << " m/s, " << pos << " m");
  CHECK(dt_sum == Approx(T).epsilon(1e-12));
  CHECK(rot < 1e-12);
  CHECK(vel < 1e-12);
  CHECK(pos < 1.01 * 200 * jerk.norm() * std::pow(5e-3, 3) / 12.0);  // ≤ 200 whole steps × |j| dt³/12
  // Snapping the ends to the enclosing samples is visibly wrong.
  const auto [rot_s, vel_s, pos_s, dt_s] = errors(10 * kMs, 1 * kSec + 10 * kMs);
  INFO("snapped: " << rot_s << " rad, " << vel_s << " m/s, " << pos_s << " m");
  CHECK(rot_s > 1e-3);
  CHECK(vel_s > 1e-3);
  CHECK(dt_s != Approx(T));
}

TEST_CASE("Monte-Carlo covariance of the deltas agrees with the propagated covariance", "[imu]") {
  const ConingMotion m;
  // Without and with an extrinsic (rotation + lever arm: the gyro noise then also enters the
  // specific force through ω×(ω×p)). The samples are fed as sensor-frame readings either way; the
  // covariance test does not need them to be physically consistent.
  for (const bool extrinsic : {false, true}) {
    ImuParams params = noisyParams(1.7e-3, 2e-2);  // 10× EuRoC, so the noise dominates round-off
    params.gravity = m.gravity;
    if (extrinsic) params.T_B_S = SE3(SO3::exp(Vector3(0.4, -0.3, 1.0)), Vector3(0.3, -0.2, 0.1));
    const auto samples = m.samples(5 * kMs, 1 * kSec);
    const double dt = 5e-3;
    ImuPreintegrator reference(params);
    for (std::size_t k = 0; k + 1 < samples.size(); ++k)
      reference.integrateMeasurement(samples[k].gyro, samples[k].accel, dt);

    // Discrete white noise of density σ: per-sample standard deviation σ/√dt.
    std::mt19937 rng(42);
    std::normal_distribution<double> gyro_noise(0.0, params.gyro_noise_density / std::sqrt(dt));
    std::normal_distribution<double> accel_noise(0.0, params.accel_noise_density / std::sqrt(dt));
    const int runs = 2000;
    Matrix9 sample_cov = Matrix9::Zero();
    Eigen::Matrix<double, 9, 1> mean = Eigen::Matrix<double, 9, 1>::Zero();
    std::vector<Eigen::Matrix<double, 9, 1>> errors;
    for (int run = 0; run < runs; ++run) {
      ImuPreintegrator pim(params);
      for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
        const Vector3 ng(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng));
        const Vector3 na(accel_noise(rng), accel_noise(rng), accel_noise(rng));
        pim.integrateMeasurement(samples[k].gyro + ng, samples[k].accel + na, dt);
      }
      Eigen::Matrix<double, 9, 1> e;
      e << reference.deltaR().localCoordinates(pim.deltaR()), pim.deltaP() - reference.deltaP(),
          pim.deltaV() - reference.deltaV();
      errors.push_back(e);
      mean += e / runs;
    }
    for (const auto& e : errors) sample_cov += (e - mean) * (e - mean).transpose() / (runs - 1);
    const Matrix9 propagated = reference.covariance();
    INFO("extrinsic: " << extrinsic);
    for (int i = 0; i < 9; ++i) {
      INFO("diagonal " << i << ": Monte-Carlo " << sample_cov(i, i) << ", propagated " << propagated(i, i));
      CHECK(sample_cov(i, i) == Approx(propagated(i, i)).epsilon(0.15));
    }
    // The position–velocity correlation is strong (≈ √3/2 per axis for accel noise); check it too.
    for (int i = 0; i < 3; ++i) CHECK(sample_cov(3 + i, 6 + i) == Approx(propagated(3 + i, 6 + i)).epsilon(0.15));
  }
}

TEST_CASE("First-order bias correction matches re-integration to second order", "[imu]") {
  const ConingMotion m;
  ImuParams params = noisyParams();
  params.gravity = m.gravity;
  const auto samples = m.samples(5 * kMs, 1 * kSec);
  ImuPreintegrator pim(params, ImuBias::Zero());
  integrateImuInterval(samples, 0, 1 * kSec, pim);

  auto errors = [&](const ImuBias& b) {
    ImuPreintegrator truth(params, b);
    integrateImuInterval(samples, 0, 1 * kSec, truth);
    const ImuDeltas c = pim.correctedDeltas(b);
    struct {
      double corrected, uncorrected;
    } e;
    e.corrected = truth.deltaR().localCoordinates(c.R).norm() + (truth.deltaP() - c.p).norm() + (truth.deltaV() - c.v).norm();
    e.uncorrected = truth.deltaR().localCoordinates(pim.deltaR()).norm() + (truth.deltaP() - pim.deltaP()).norm() +
                    (truth.deltaV() - pim.deltaV()).norm();
    return e;
  };
  const ImuBias db = makeImuBias(Vector3(2e-3, -1e-3, 3e-3), Vector3(2e-2, 3e-2, -1e-2));
  const auto e1 = errors(db), e2 = errors(0.5 * db);
  INFO("corrected " << e1.corrected << " vs uncorrected " << e1.uncorrected << "; half step: " << e2.corrected);
  CHECK(e1.corrected < 0.01 * e1.uncorrected);
  // Second-order remainder: halving the change quarters it.
  CHECK(e2.corrected < e1.corrected / 3.5);

  CHECK_FALSE(pim.needsReintegration(db));
  const ImuBias large = makeImuBias(Vector3(0.02, 0, 0), Vector3::Zero());
  CHECK(pim.needsReintegration(large));
  ImuPreintegrator redo = pim;
  redo.reintegrate(large);
  ImuPreintegrator fresh(params, large);
  integrateImuInterval(samples, 0, 1 * kSec, fresh);
  CHECK(redo.biasHat() == large);
  CHECK(redo.numSamples() == fresh.numSamples());
  CHECK(redo.deltaR().localCoordinates(fresh.deltaR()).norm() < 1e-14);
  CHECK((redo.deltaV() - fresh.deltaV()).norm() < 1e-14);
  CHECK((redo.covariance() - fresh.covariance()).norm() < 1e-18);
}

TEST_CASE("A rotated, offset IMU gives the same body-frame prediction", "[imu]") {
  // The same coning motion seen by a sensor at T_B_S: ω_S = R_SB ω_B, and the sensor at p_BS feels
  // f_S = R_SB (f_B + α×p + ω×(ω×p)); the model drops α×p, so the motion spins at a constant rate.
  const Vector3 w_B(0.0, 0.0, 1.2);
  ImuParams params = noisyParams();
  params.T_B_S = SE3(SO3::exp(Vector3(0.3, -0.2, 0.5)), Vector3(0.1, 0.05, -0.07));
  const Matrix3 R_SB = params.T_B_S.rotation().inverse().matrix();
  const Vector3 lever = params.T_B_S.translation();
  ImuParams body_params = noisyParams();
  ImuPreintegrator sensor(params), body(body_params);
  const NavState s0{SE3(SO3::exp(Vector3(0.1, 0.2, 0.3)), Vector3::Zero()), Vector3(0.3, 0, 0)};
  const ImuBias bias_S = makeImuBias(Vector3(1e-3, 2e-3, -1e-3), Vector3(0.02, -0.01, 0.03));
  const double dt = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    const SO3 R = s0.pose.rotation() * SO3::exp(w_B * (k * dt));
    const Vector3 f_B = -(R.inverse() * params.gravity);
    body.integrateMeasurement(w_B, f_B, dt);
    const Vector3 w_S = R_SB * w_B + gyroBias(bias_S);
    const Vector3 f_S = R_SB * (f_B + w_B.cross(w_B.cross(lever))) + accelBias(bias_S);
    sensor.integrateMeasurement(w_S, f_S, dt);
  }
  // Re-integrated at the true bias: the body-frame deltas exactly.
  ImuPreintegrator replay = sensor;
  replay.reintegrate(bias_S);
  CHECK(replay.deltaR().localCoordinates(body.deltaR()).norm() < 1e-12);
  CHECK((replay.deltaV() - body.deltaV()).norm() < 1e-10);
  CHECK((replay.deltaP() - body.deltaP()).norm() < 1e-10);
  // First-order correction through the extrinsic: a remainder far below the uncorrected error.
  const ImuDeltas d = sensor.correctedDeltas(bias_S);
  const double corrected = d.R.localCoordinates(body.deltaR()).norm() + (d.v - body.deltaV()).norm() +
                           (d.p - body.deltaP()).norm();
  const double uncorrected = sensor.deltaR().localCoordinates(body.deltaR()).norm() +
                             (sensor.deltaV() - body.deltaV()).norm() + (sensor.deltaP() - body.deltaP()).norm();
  INFO("corrected " << corrected << ", uncorrected " << uncorrected);
  CHECK(corrected < 0.01 * uncorrected);
}

TEST_CASE("Bad IMU input is reported with the sample time", "[imu]") {
  const ConingMotion m;
  ImuParams params = noisyParams();
  const auto good = m.samples(5 * kMs, 1 * kSec);
  auto expectError = [&](const std::vector<ImuSample>& s, std::int64_t t0, std::int64_t t1, const std::string& part) {
    ImuPreintegrator pim(params);
    try {
      integrateImuInterval(s, t0, t1, pim);
      FAIL("no error for " << part);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(part) != std::string::npos);
    }
  };
  auto nan = good;
  nan[40].accel.y() = std::numeric_limits<double>::quiet_NaN();
  expectError(nan, 0, 1 * kSec, "t=200000000 ns");
  auto inf = good;
  inf[41].gyro.x() = std::numeric_limits<double>::infinity();
  expectError(inf, 0, 1 * kSec, "NaN or Inf, imu stream sample at t=205000000 ns");
  auto backwards = good;
  backwards[50].t_ns = backwards[49].t_ns;
  expectError(backwards, 0, 1 * kSec, "not strictly increasing");
  auto gap = good;
  gap.erase(gap.begin() + 60, gap.begin() + 90);  // 155 ms gap
  expectError(gap, 0, 1 * kSec, "gap of 0.155");
  expectError(good, 0, 2 * kSec, "not the interval");
  expectError(good, 5 * kMs, 5 * kMs, "not after its start");
  CHECK_THROWS_AS(validateImuStream(nan, params, "imu0"), InputError);

  ImuPreintegrator pim(params);
  CHECK_THROWS_AS(pim.integrateMeasurement(Vector3::Zero(), Vector3::Zero(), 0.0), InputError);
  CHECK_THROWS_AS(pim.integrateMeasurement(Vector3::Constant(NAN), Vector3::Zero(), 0.01), InputError);
  CHECK(pim.numSamples() == 0);
  CHECK(pim.covariance().allFinite());

  ImuParams bad = params;
  bad.gyro_noise_density = -1.0;
  CHECK_THROWS_WITH(ImuPreintegrator(bad), Catch::Contains("gyro_noise_density"));
}
