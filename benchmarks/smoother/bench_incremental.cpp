// Incremental smoother against its reference, the batch optimiser re-solving the whole graph
// (warm-started) after every new pose, which is what an online system does without one; in the
// same run, on the same factors, as a ratio. Then whole one-pose-at-a-time replays of the real
// pose graphs (the pose_graph example's --incremental mode), next to one batch solve of the file.
//
//   bench_incremental [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <sys/stat.h>
#include <chrono>
#include <strata/core/incremental_smoother.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <strata/frontends/datasets/pose_graph_replay.hpp>
#include <string>

#include "se3_stream.hpp"

using namespace strata;

namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// After `range(0)` poses of the synthetic SE3 stream (odometry, a loop edge every 4th pose, a
// position fix every 5th), 50 more poses one at a time: the incremental update per pose against a
// warm-started batch LM solve of all factors per pose. Both end at the same error (reported).
void BM_IncrementalVsBatchPerPose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    testing::Se3Stream stream;
    IncrementalSmoother smoother;
    FactorGraph all;
    Values batch_values;
    for (int i = 0; i < n; ++i) {
      FactorGraph f;
      Values v;
      stream.step(i, f, v, smoother.estimate());
      smoother.update(f, v);
      all.add(f);
    }
    batch_values = smoother.estimate();
    double incremental_s = 0.0, batch_s = 0.0;
    constexpr int kPoses = 50;
    for (int i = n; i < n + kPoses; ++i) {
      FactorGraph f;
      Values v;
      stream.step(i, f, v, smoother.estimate());
      auto t0 = std::chrono::steady_clock::now();
      smoother.update(f, v);
      incremental_s += seconds(t0);
      all.add(f);
      batch_values.insert(v);
      t0 = std::chrono::steady_clock::now();
      batch_values = optimize(all, batch_values).values;
      batch_s += seconds(t0);
    }
    state.counters["incremental_ms_per_pose"] = 1e3 * incremental_s / kPoses;
    state.counters["batch_ms_per_pose"] = 1e3 * batch_s / kPoses;
    state.counters["batch_over_incremental"] = batch_s / incremental_s;
    state.counters["incremental_error"] = smoother.error();
    state.counters["batch_error"] = all.error(batch_values);
  }
}
BENCHMARK(BM_IncrementalVsBatchPerPose)->Arg(1000)->Arg(5000)->Iterations(1)->Unit(benchmark::kMillisecond);

// The whole replay of a pose-graph file, one pose at a time, as the pose_graph example's
// --incremental mode runs it: each step's time covers reading the earlier poses' estimates the
// guess starts from (one at a time, as the smoother retracts them on demand), composing the
// step, the update and reading the newest pose; then one batch solve of the file (chordal guess,
// LM) for reference.
template <class T>
void replaySteps(const PoseGraphFile& file, IncrementalSmoother& smoother, double& total, double& slowest) {
  datasets::PoseGraphReplay replay(file);
  for (std::size_t i = 0; i < replay.numSteps(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    Values earlier;
    for (Key k : replay.earlierPoses(i))
      if (smoother.contains(k)) earlier.insert(k, smoother.estimate<T>(k));
    datasets::PoseGraphReplay::Step step = replay.step(i, earlier);
    smoother.update(step.factors, step.values);
    benchmark::DoNotOptimize(smoother.estimate<T>(step.pose));
    const double s = seconds(t0);
    total += s;
    slowest = std::max(slowest, s);
  }
}

void replayFile(benchmark::State& state, const std::string& name, int relinearize_skip) {
  const std::string path = std::string(STRATA_DATA_DIR) + "/pose_graphs/" + name;
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    state.SkipWithError(("shared data file not found: " + path).c_str());
    return;
  }
  const PoseGraphFile file = readPoseGraph(path);
  for (auto _ : state) {
    IncrementalSmootherParams params;
    params.relinearize_skip = relinearize_skip;
    IncrementalSmoother smoother(params);
    double total = 0.0, slowest = 0.0;
    if (file.is3d)
      replaySteps<SE3>(file, smoother, total, slowest);
    else
      replaySteps<SE2>(file, smoother, total, slowest);
    const std::size_t steps = file.poseKeys().size();
    const Key anchor = file.poseKeys().front();
    auto t0 = std::chrono::steady_clock::now();
    const Values initial = chordalInitialization(file, anchor, file.initialGuess());
    OptimizerParams p;
    p.fixed = file.fixed;
    p.fixed.insert(anchor);
    const OptimizerResult batch = optimize(file.factors(), initial, p);
    const double batch_s = seconds(t0);
    state.counters["total_s"] = total;
    state.counters["mean_step_ms"] = 1e3 * total / static_cast<double>(steps);
    state.counters["max_step_ms"] = 1e3 * slowest;
    state.counters["final_error"] = file.factors().error(smoother.estimate());
    state.counters["batch_error"] = batch.final_error;
    state.counters["batch_s"] = batch_s;
    state.counters["replay_over_batch_time"] = total / batch_s;
  }
}
void BM_ReplaySphere2500(benchmark::State& state) {
  replayFile(state, "sphere2500.g2o", static_cast<int>(state.range(0)));
}
void BM_ReplayW20000(benchmark::State& state) {
  replayFile(state, "w20000.g2o", static_cast<int>(state.range(0)));
}
BENCHMARK(BM_ReplaySphere2500)
    ->ArgName("relinearize_skip")
    ->Arg(1)
    ->Arg(10)
    ->Arg(20)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_ReplayW20000)->ArgName("relinearize_skip")->Arg(20)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
