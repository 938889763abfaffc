// Time alignment with simulated jitter, drift, dropped frames and offsets.
#include <catch2/catch.hpp>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/time_alignment.hpp>
#include <test_data.hpp>

using namespace strata;
using namespace strata::datasets;

TEST_CASE("Camera stamps on the IMU clock from the PPS edge and clock increments", "[datasets][time]") {
  const double rate = 15.0;
  const std::int64_t pps = 1600000000000000000LL;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> jitter(-3e6, 3e6);  // ±3 ms, 0.045 periods
  // The camera clock: its own epoch, 50 ppm fast, jittery; trigger 37 produced no frame.
  std::vector<std::int64_t> truth_n, cam;
  for (std::int64_t n = 0; n < 300; ++n) {
    if (n == 37) continue;
    truth_n.push_back(n);
    cam.push_back(123456789LL + static_cast<std::int64_t>(n * 1e9 / rate * (1.0 + 50e-6) + jitter(rng)));
  }
  const TriggeredFrames f = cameraStampsOnImuClock(cam, pps, rate);
  CHECK(f.dropped == 1);
  REQUIRE(f.t_ns.size() == cam.size());
  CHECK(f.trigger_index == truth_n);
  const auto expected = triggerStamps(pps, rate, truth_n);
  CHECK(f.t_ns == expected);
  CHECK(f.t_ns[1] - f.t_ns[0] == 66666667);  // 1/15 s rounded, not accumulated
  CHECK(f.t_ns[200] == pps + static_cast<std::int64_t>(std::llround(truth_n[200] * 1e9 / 15.0)));

  // A repeated frame stamp and a half-period glitch are errors naming the frame.
  std::vector<std::int64_t> dup = cam;
  dup[10] = dup[9];
  CHECK_THROWS_WITH(cameraStampsOnImuClock(dup, pps, rate), Catch::Contains("frame 10"));
  std::vector<std::int64_t> glitch = cam;
  glitch[20] += 30000000;  // +30 ms ≈ 0.45 periods
  CHECK_THROWS_WITH(cameraStampsOnImuClock(glitch, pps, rate), Catch::Contains("frame 20"));
  CHECK_THROWS_AS(cameraStampsOnImuClock(cam, pps, 0.0), InputError);
}

namespace {
// φ(τ): rotation angle about a fixed axis, a sum of sinusoids; the angular rate is φ'(τ).
double phi(double t) { return 0.8 * std::sin(1.3 * t) + 0.5 * std::sin(2.9 * t + 1.0) + 0.3 * std::sin(5.1 * t + 2.0); }
double phiDot(double t) { return 0.8 * 1.3 * std::cos(1.3 * t) + 0.5 * 2.9 * std::cos(2.9 * t + 1.0) + 0.3 * 5.1 * std::cos(5.1 * t + 2.0); }

// IMU at 200 Hz with gyro noise; a rotation-only visual track at 20 Hz whose stamps read
// t_other = τ − offset; both 30 s.
void simulate(double offset_s, SampledSignal& imu, Trajectory& visual) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Vector3 axis = Vector3(1, 2, 2).normalized();
  std::vector<ImuSample> samples;
  for (int k = 0; k < 6000; ++k) {
    const double t = 0.005 * k;
    ImuSample s;
    s.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    s.gyro = axis * phiDot(t) + Vector3(noise(rng), noise(rng), noise(rng));
    samples.push_back(s);
  }
  imu = gyroRateMagnitude(samples);
  for (int k = 0; k < 600; ++k) {
    const double stamp = 0.05 * k;
    const double tau = stamp + offset_s;
    visual.push_back({static_cast<std::int64_t>(std::llround(stamp * 1e9)), SE3(SO3::exp(axis * phi(tau)), Vector3::Zero())});
  }
}
}  // namespace

TEST_CASE("Constant offset from cross-correlated angular-rate magnitudes", "[datasets][time]") {
  for (const double offset : {0.0373, -0.0215, 0.0}) {
    SampledSignal imu;
    Trajectory visual;
    simulate(offset, imu, visual);
    const TimeOffset est = estimateTimeOffset(imu, rotationRateMagnitude(visual), 100000000LL);
    INFO("true offset " << offset << " s, estimated " << est.offset_ns << " ns");
    CHECK(std::abs(static_cast<double>(est.offset_ns) * 1e-9 - offset) < 1e-3);
    CHECK(est.correlation > 0.9);
  }
  SampledSignal flat{{0, 1000000000, 2000000000, 3000000000}, {1, 1, 1, 1}};
  SampledSignal imu;
  Trajectory visual;
  simulate(0.01, imu, visual);
  CHECK_THROWS_AS(estimateTimeOffset(imu, flat, 1000000LL), InputError);
}

TEST_CASE("Non-monotonic stamps are rejected, keeping the longest increasing run", "[datasets][time]") {
  //                                0   1   2   3     4   5   6   7   8   9
  const std::vector<std::int64_t> s{0, 10, 20, 1000, 30, 40, 25, 50, 50, 60};
  const MonotonicFilter f = rejectNonMonotonic(s);
  CHECK(f.kept == std::vector<std::size_t>{0, 1, 2, 4, 5, 7, 9});
  CHECK(f.rejected == std::vector<std::size_t>{3, 6, 8});
  CHECK(rejectNonMonotonic({}).kept.empty());
  CHECK(rejectNonMonotonic({5, 6, 7}).rejected.empty());
}

TEST_CASE("Real EuRoC V1_01: gyro vs ground-truth rotation rate are aligned, a known shift is recovered",
          "[datasets][time][data]") {
  const auto imu = readEurocImu(testing::requireData("euroc_v1_01_micro/mav0/imu0/data.csv"));
  const Trajectory gt =
      toTrajectory(readGroundTruthCsv(testing::requireData("euroc_gt/V1_01_easy.csv")).states);
  const SampledSignal gyro = gyroRateMagnitude(imu);
  const TimeOffset aligned = estimateTimeOffset(gyro, rotationRateMagnitude(gt), 200000000LL);
  INFO("offset " << aligned.offset_ns * 1e-6 << " ms, correlation " << aligned.correlation);
  // The dataset's ground truth is stamped on the IMU clock: offset within a few ms (20 Hz poses).
  CHECK(std::abs(aligned.offset_ns) < 5000000);
  CHECK(aligned.correlation > 0.8);
  // Stamp the ground truth 73 ms early (t_other = τ − 73 ms): the estimate says +73 ms.
  Trajectory shifted = gt;
  for (auto& p : shifted) p.t_ns -= 73000000;
  const TimeOffset est = estimateTimeOffset(gyro, rotationRateMagnitude(shifted), 200000000LL);
  INFO("shifted: offset " << est.offset_ns * 1e-6 << " ms");
  CHECK(std::abs(est.offset_ns - aligned.offset_ns - 73000000) < 2000000);
}
