// Fixed-lag smoother on the synthetic SE3 stream of the tests (odometry, a loop edge every 4th
// pose, a position fix every 5th): one update in steady state, and a whole run of --steps poses
// (per-update thread CPU time at its start and its end, window size, resident memory).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bench_memory.hpp>
#include <bench_timing.hpp>
#include <gbench_main.hpp>
#include <strata/core/fixed_lag_smoother.hpp>
#include <strata/core/optimizer.hpp>
#include <string>

#include "se3_stream.hpp"

using namespace strata;
using strata::benchmarks::residentMiB;

namespace {

int g_steps = 30000;  // --steps: the length of the long run

FixedLagSmoother makeSmoother(int window) {
  FixedLagSmootherParams params;
  params.max_states = window;
  return FixedLagSmoother(params);
}

void step(FixedLagSmoother& smoother, testing::Se3Stream& stream, int i,
          FixedLagUpdateResult* out = nullptr) {
  FactorGraph f;
  Values v;
  stream.step(i, f, v, smoother.estimate());
  FixedLagUpdateResult r = smoother.update(f, v);
  if (out) *out = std::move(r);
}

// 10 000, 30 000, 100 000, 300 000, ...: the steps after which the long run samples its memory.
bool isRssCheckpoint(int steps) {
  for (long decade = 10000; decade <= steps; decade *= 10)
    if (steps == decade || steps == 3 * decade) return true;
  return false;
}

// One update (add a pose and its factors, optimise the window, marginalise the oldest pose),
// after the window has filled.
void BM_FixedLagUpdate(benchmark::State& state) {
  const int window = static_cast<int>(state.range(0));
  FixedLagSmoother smoother = makeSmoother(window);
  testing::Se3Stream stream;
  int i = 0;
  for (; i < 2 * window; ++i) step(smoother, stream, i);
  FixedLagUpdateResult r;
  for (auto _ : state) step(smoother, stream, i++, &r);
  state.counters["variables"] = r.num_variables;
  state.counters["factors"] = r.num_factors;
}
BENCHMARK(BM_FixedLagUpdate)->Arg(10)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

// A run of g_steps updates: mean update time over the first and the last 1000 steps, the slowest
// update, the largest window, and resident memory after 1000 steps, at every power-of-ten step
// from 10 000 (and at 3 × those) and at the end, with the heap in use at the same steps: whether
// memory levels off, not only its two ends.
void BM_FixedLagRun(benchmark::State& state) {
  const int window = static_cast<int>(state.range(0));
  for (auto _ : state) {
    FixedLagSmoother smoother = makeSmoother(window);
    testing::Se3Stream stream;
    double first = 0.0, last = 0.0, slowest = 0.0, rss_1000 = 0.0;
    int max_vars = 0, max_factors = 0;
    FixedLagUpdateResult r;
    for (int i = 0; i < g_steps; ++i) {
      const double t0 = benchmarks::threadCpuSeconds();
      step(smoother, stream, i, &r);
      const double s = benchmarks::threadCpuSeconds() - t0;
      if (i < 1000) first += s;
      if (i >= g_steps - 1000) last += s;
      slowest = std::max(slowest, s);
      max_vars = std::max(max_vars, r.num_variables);
      max_factors = std::max(max_factors, r.num_factors);
      if (i == 999) rss_1000 = residentMiB();
      if (isRssCheckpoint(i + 1)) {
        state.counters["rss_" + std::to_string(i + 1) + "_MiB"] = residentMiB();
        state.counters["heap_" + std::to_string(i + 1) + "_MiB"] = benchmarks::heapInUseMiB();
      }
    }
    state.counters["mean_first1000_ms"] = first;  // s / 1000 steps = ms per step
    state.counters["mean_last1000_ms"] = last;
    state.counters["max_step_ms"] = 1e3 * slowest;
    state.counters["max_variables"] = max_vars;
    state.counters["max_factors"] = max_factors;
    state.counters["rss_1000_MiB"] = rss_1000;
    state.counters["rss_end_MiB"] = residentMiB();
    state.counters["steps"] = g_steps;
  }
}
BENCHMARK(BM_FixedLagRun)->Arg(10)->Iterations(1)->Unit(benchmark::kMillisecond);

// Accuracy of the approximation (not a timing): every 50th of 1000 steps, the newest pose of the
// fixed-lag estimate against a batch solve of every factor so far (what the smoother would give
// with an unbounded window). Differences come from the frozen linearisation of the prior.
void BM_FixedLagVsFullBatch(benchmark::State& state) {
  const int window = static_cast<int>(state.range(0));
  for (auto _ : state) {
    FixedLagSmoother smoother = makeSmoother(window);
    testing::Se3Stream stream;
    FactorGraph all;
    Values all_values;
    double max_pos = 0.0, max_rot = 0.0;
    for (int i = 0; i < 1000; ++i) {
      FactorGraph f;
      Values v;
      stream.step(i, f, v, smoother.estimate());
      smoother.update(f, v);
      all.add(f);
      all_values.insert(v);
      if (i % 50 != 49) continue;
      OptimizerParams params;
      params.relative_error_tol = 1e-10;
      all_values = optimize(all, all_values, params).values;
      const SE3 batch = all_values.at<SE3>(X(i)), lag = smoother.estimate<SE3>(X(i));
      max_pos = std::max(max_pos, (batch.translation() - lag.translation()).norm());
      max_rot = std::max(max_rot, batch.localCoordinates(lag).head<3>().norm());
    }
    state.counters["max_newest_pos_diff_mm"] = 1e3 * max_pos;  // plain numbers: no SI prefix
    state.counters["max_newest_rot_diff_mrad"] = 1e3 * max_rot;
  }
}
BENCHMARK(BM_FixedLagVsFullBatch)->Arg(10)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Fixed-lag smoother: steady-state update, a long run (time, window, memory), accuracy vs batch."};
  app.add_option("--steps", g_steps, "length of the long run, at least 2000 (default 30000)")
      ->check(CLI::Range(2000, 10000000));
  return benchmarks::runBenchmarks(app, argc, argv);
}
