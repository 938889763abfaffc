// Cost of integrating one IMU sample (deltas + 9×9 covariance + bias Jacobians) and of one ImuFactor
// linearisation (residual, five Jacobians, whitening). Reference on this machine (issue 4): GTSAM
// 4.3's PreintegratedImuMeasurements::integrateMeasurement ≈ 1.0 µs per sample; target ≤ 150 ns.
// GTSAM is not installed here, so its figure is the issue's, not measured side by side.
#include <benchmark/benchmark.h>

#include <gbench_main.hpp>

#include <random>
#include <strata/core/values.hpp>
#include <strata/factors/imu_factor.hpp>
#include <strata/factors/imu_nav_state.hpp>
#include <vector>

using namespace strata;

namespace {
ImuParams eurocParams() {
  ImuParams p;
  p.gyro_noise_density = 1.6968e-4;
  p.gyro_random_walk = 1.9393e-5;
  p.accel_noise_density = 2.0e-3;
  p.accel_random_walk = 3.0e-3;
  return p;
}

/// 200 samples of a smooth, rotating motion (1 s at 200 Hz).
std::vector<ImuSample> makeSamples() {
  std::vector<ImuSample> s;
  for (int k = 0; k < 200; ++k) {
    const double t = k * 5e-3;
    s.push_back({k * 5'000'000LL, Vector3(0.3 * std::sin(t), 0.2 * std::cos(2 * t), 0.5),
                 Vector3(0.5 * std::cos(t), 0.1, 9.81 + 0.3 * std::sin(3 * t))});
  }
  return s;
}

void BM_IntegrateMeasurement(benchmark::State& state) {
  const auto samples = makeSamples();
  const ImuParams params = eurocParams();
  const ImuBias bias = makeImuBias(Vector3(1e-3, -2e-3, 3e-3), Vector3(0.02, 0.01, -0.03));
  ImuPreintegrator pim(params, bias);
  for (auto _ : state) {
    // A keyframe interval of 200 samples; the reset is amortised over them.
    pim.reset(bias);
    for (const ImuSample& s : samples) pim.integrateMeasurement(s.gyro, s.accel, 5e-3);
    benchmark::DoNotOptimize(pim.covariance().data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(state.iterations() * samples.size()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_IntegrateMeasurement)->Unit(benchmark::kMicrosecond);

void BM_ImuFactorLinearize(benchmark::State& state) {
  const auto samples = makeSamples();
  const ImuParams params = eurocParams();
  ImuPreintegrator pim(params, ImuBias::Zero());
  for (const ImuSample& s : samples) pim.integrateMeasurement(s.gyro, s.accel, 5e-3);
  const ImuFactor factor(X(0), V(0), X(1), V(1), B(0), pim);
  const NavState si{SE3(SO3::exp(Vector3(0.1, 0.2, 0.3)), Vector3(1, 2, 3)), Vector3(0.5, 0.1, 0.0)};
  const ImuBias b = makeImuBias(Vector3(1e-3, 0, 0), Vector3(0, 0.01, 0));
  const NavState sj = predictNavState(si, pim, b);
  Values v;
  v.insert(X(0), si.pose);
  v.insert(V(0), si.velocity);
  v.insert(X(1), SE3(sj.pose.rotation() * SO3::exp(Vector3(1e-3, 0, 0)), sj.pose.translation()));
  v.insert(V(1), sj.velocity);
  v.insert(B(0), b);
  LinearizedFactor lin;
  for (auto _ : state) {
    benchmark::DoNotOptimize(factor.linearize(v, lin));
    benchmark::DoNotOptimize(lin.A.data());
  }
}
BENCHMARK(BM_ImuFactorLinearize)->Unit(benchmark::kNanosecond);

void BM_ImuFactorEvaluate(benchmark::State& state) {
  // The factor's own work: the typed, unwhitened evaluate with all five Jacobians, without the Values
  // look-ups and the noise model's (dynamic-size) whitening that linearize adds.
  const auto samples = makeSamples();
  ImuPreintegrator pim(eurocParams(), ImuBias::Zero());
  for (const ImuSample& s : samples) pim.integrateMeasurement(s.gyro, s.accel, 5e-3);
  const ImuFactor factor(X(0), V(0), X(1), V(1), B(0), pim);
  const NavState si{SE3(SO3::exp(Vector3(0.1, 0.2, 0.3)), Vector3(1, 2, 3)), Vector3(0.5, 0.1, 0.0)};
  const ImuBias b = makeImuBias(Vector3(1e-3, 0, 0), Vector3(0, 0.01, 0));
  const NavState sj = predictNavState(si, pim, b);
  ImuFactor::Jacobian<SE3> Hpi, Hpj;
  ImuFactor::Jacobian<Vector3> Hvi, Hvj;
  ImuFactor::Jacobian<ImuBias> Hb;
  for (auto _ : state) {
    auto r = factor.evaluate(si.pose, si.velocity, sj.pose, sj.velocity, b, &Hpi, &Hvi, &Hpj, &Hvj, &Hb);
    benchmark::DoNotOptimize(r.data());
    benchmark::DoNotOptimize(Hb.data());
  }
}
BENCHMARK(BM_ImuFactorEvaluate)->Unit(benchmark::kNanosecond);
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"IMU preintegration: one integrated sample and one ImuFactor linearisation / evaluation."};
  return strata::benchmarks::runBenchmarks(app, argc, argv);
}
