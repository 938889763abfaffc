// pose_graph: optimises a 2D or 3D pose graph (g2o or TORO file) with the batch solvers, or
// replays it one pose at a time through the incremental (or fixed-lag) smoother.
//
//   pose_graph INPUT [--output OUT.g2o] [--solver gn|lm|dogleg] [--max-iterations N] [--json]
//   pose_graph INPUT --incremental [--lag N] [--json]
//
// Incremental replay: each step adds the next pose (increasing id) with the odometry-chain guess
// from the current estimate and all edges whose newest pose it is; the first pose gets a tight
// prior (the gauge). A step's time covers reading the estimates the guess starts from, the update
// and reading the newest pose's estimate. The
// final error is that of the full estimate after the last step, on the file's edges only. With
// --lag N the FixedLagSmoother keeps the newest N poses; edges to poses that already left the
// window are dropped (and counted), and a pose keeps the estimate it had when it left.
//
// The smallest pose id is held fixed (the gauge), as are FIX'ed vertices. By default the initial
// guess comes from chordal relaxation (--init odometry uses the file's vertices instead). Errors follow
// GTSAM's convention, ½ Σ rᵀΩr, so figures compare with it.
#include <chrono>
#include <cli.hpp>
#include <iostream>
#include <map>
#include <stdexcept>
#include <strata/core/errors.hpp>
#include <strata/core/fixed_lag_smoother.hpp>
#include <strata/core/incremental_smoother.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <strata/frontends/datasets/pose_graph_replay.hpp>

using namespace strata;
using namespace strata::examples;

namespace {

struct ReplayOptions {
  int lag = 0;
  std::size_t max_steps = 0;
  IncrementalSmootherParams params;
  bool verbose = false;
};

struct ReplayStats {
  double final_error = 0.0, total_s = 0.0, max_step_s = 0.0;
  std::size_t steps = 0, max_step_index = 0;
  long dropped_edges = 0;
  long relinearized = 0, reeliminated = 0, rejected_steps = 0;
  int max_clique_dim = 0;
  std::size_t factor_nonzeros = 0;
};

template <class T>
ReplayStats replay(const PoseGraphFile& file, const ReplayOptions& opt) {
  datasets::PoseGraphReplay replay(file);
  ReplayStats st;
  Values full;
  std::unique_ptr<IncrementalSmoother> isam;
  std::unique_ptr<FixedLagSmoother> window;
  if (opt.lag > 0) {
    FixedLagSmootherParams p;
    p.max_states = opt.lag;
    window = std::make_unique<FixedLagSmoother>(p);
  } else {
    isam = std::make_unique<IncrementalSmoother>(opt.params);
  }
  const std::size_t steps =
      opt.max_steps > 0 ? std::min(opt.max_steps, replay.numSteps()) : replay.numSteps();
  for (std::size_t i = 0; i < steps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    // The guess reads the earlier poses' current estimates, inside the step's time: from the
    // incremental smoother one pose at a time (its estimate is retracted on demand).
    Values earlier;
    if (isam)
      for (Key k : replay.earlierPoses(i))
        if (isam->contains(k)) earlier.insert(k, isam->estimate<T>(k));
    datasets::PoseGraphReplay::Step step = replay.step(i, isam ? earlier : window->estimate());
    st.dropped_edges += step.dropped_edges;
    if (isam) {
      const IncrementalUpdateResult r = isam->update(step.factors, step.values);
      st.relinearized += r.variables_relinearized;
      st.reeliminated += r.variables_reeliminated;
      st.rejected_steps += r.step_accepted ? 0 : 1;
      if (opt.verbose)
        std::cerr << "step " << i << ": relinearised " << r.variables_relinearized << ", re-eliminated "
                  << r.variables_reeliminated << " (" << r.cliques_reeliminated << " cliques, "
                  << r.elimination_mflop << " Mflop; replaced " << r.work_estimate_mflop << " Mflop), solved "
                  << r.variables_solved << ", moved " << r.variables_moved << ", tries "
                  << r.trust_region_tries
                  << (r.step_accepted ? (r.full_step ? "" : " (cut)") : " (carried over)") << ", radius "
                  << r.trust_region_radius << ", " << r.time_s * 1e3 << " ms (linearise "
                  << r.time_linearize_s * 1e3 << ", eliminate " << r.time_eliminate_s * 1e3 << ", solve "
                  << r.time_solve_s * 1e3 << ", step " << r.time_step_s * 1e3 << ")"
                  << ", touched error " << r.touched_error_before << " -> " << r.touched_error_after << "\n";
      (void)isam->estimate<T>(step.pose);
    } else {
      window->update(step.factors, step.values);
      (void)window->estimate<T>(step.pose);
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.total_s += dt;
    if (dt > st.max_step_s) st.max_step_s = dt, st.max_step_index = i;
    if (window)
      for (const auto& kv : window->estimate())
        full.insertOrAssign(kv.first, window->estimate().at<T>(kv.first));
    if (opt.verbose && (i % 500 == 0 || i + 1 == steps))
      std::cerr << "step " << i << " (" << keyName(step.pose) << "): " << dt * 1e3 << " ms\n";
  }
  st.steps = steps;
  if (isam) {
    full = isam->estimate();
    st.max_clique_dim = isam->maxCliqueDim();
    st.factor_nonzeros = isam->factorNonzeros();
  }
  for (const auto& f : replay.fileFactors()) {
    bool present = true;
    for (Key k : f->keys()) present = present && full.exists(k);
    if (present) st.final_error += f->error(full);  // all of them unless --steps cut the replay
  }
  return st;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Optimise a pose graph (g2o VERTEX_SE2/EDGE_SE2/VERTEX_SE3:QUAT/EDGE_SE3:QUAT or TORO "
      "VERTEX2/EDGE2/VERTEX3/EDGE3). The smallest pose id is fixed."};
  std::string input, output, solver = "lm", ordering = "amd", linear = "auto", init = "chordal";
  int max_iterations = 100;
  double rel_tol = 1e-5;
  bool json = false, verbose = false;
  app.add_option("input", input, "pose-graph file")->required();
  app.add_option("--output", output, "write the optimised graph here (g2o)");
  app.add_option("--solver", solver, "gn | lm | dogleg")->check(CLI::IsMember({"gn", "lm", "dogleg"}));
  app.add_option("--max-iterations", max_iterations, "iteration limit")->check(CLI::PositiveNumber);
  app.add_option("--relative-tolerance", rel_tol,
                 "stop when an accepted step lowers the error by less than this fraction");
  app.add_option("--ordering", ordering,
                 "amd | colamd | metis | natural; with --incremental, the constrained ordering of the "
                 "re-eliminated poses: amd (CAMD, the default) | colamd (CCOLAMD)")
      ->check(CLI::IsMember({"amd", "colamd", "metis", "natural"}));
  app.add_option("--linear-solver", linear, "auto | supernodal | simplicial | dense")
      ->check(CLI::IsMember({"auto", "supernodal", "simplicial", "dense"}));
  app.add_option(
         "--init", init,
         "initial guess: chordal (rotations by chordal relaxation, then translations; the default) or "
         "odometry (the file's vertices, or the odometry chain when it has none)")
      ->check(CLI::IsMember({"chordal", "odometry"}));
  bool incremental = false, no_trust_region = false;
  ReplayOptions replay_opt;
  app.add_flag("--incremental", incremental,
               "replay the file one pose at a time through the incremental smoother (iSAM2-class)");
  app.add_option("--lag", replay_opt.lag,
                 "with --incremental: fixed-lag smoothing over the newest N poses (0: keep all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--relinearize-threshold", replay_opt.params.relinearize_threshold,
                 "with --incremental: relinearise a pose when a tangent component of its delta exceeds this")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
         "--relinearize-skip", replay_opt.params.relinearize_skip,
         "with --incremental: relinearise only in every N-th update (GTSAM's relinearizeSkip; default 20, "
         "GTSAM's 10)")
      ->check(CLI::PositiveNumber);
  app.add_option("--relinearize-now", replay_opt.params.relinearize_now_multiple,
                 "with --incremental: relinearise a pose in any update once its delta exceeds this multiple "
                 "of the threshold (default 10; 0: wait for the skip)")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
         "--relinearize-budget-mflop", replay_opt.params.relinearize_max_mflop,
         "with --incremental: relinearise per update only as many poses as keep the dense Cholesky "
         "flops of the re-eliminated cliques within this many millions; the sweep goes on in the next "
         "updates (default 200; 0: no bound)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wildfire-threshold", replay_opt.params.wildfire_threshold,
                 "with --incremental: stop back-substitution where the solution moved less than this")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
         "--exact-error-step", replay_opt.params.exact_error_step,
         "with --incremental: the dogleg evaluates the error only of edges on a pose whose step exceeds "
         "this, and takes the linear model's change for the rest (default 0.05; 0: evaluate all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--steps", replay_opt.max_steps, "with --incremental: replay only the first N poses");
  app.add_flag("--no-trust-region", no_trust_region,
               "with --incremental: plain Gauss-Newton updates (no dogleg)");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  app.add_flag("--verbose", verbose, "progress per iteration on stderr");

  return runProgram(app, argc, argv, [&] {
    const PoseGraphFile file = readPoseGraph(input);
    const std::vector<Key> poses = file.poseKeys();
    const Key anchor = poses.front();
    const std::vector<Key> lost = file.unreachableFrom(anchor);
    if (!lost.empty()) {
      std::string names;
      for (std::size_t i = 0; i < lost.size() && i < 20; ++i) names += (i ? ", " : "") + keyName(lost[i]);
      if (lost.size() > 20) names += ", … (" + std::to_string(lost.size()) + " in all)";
      throw BadInput("under-constrained pose graph: poses " + names +
                         " are not connected to the fixed pose " + keyName(anchor),
                     input);
    }
    if (file.ignored_equivalences > 0)
      std::cerr << "warning: " << file.ignored_equivalences << " EQUIV records ignored, " << input << "\n";
    if (incremental) {
      if (replay_opt.lag == 0 && ordering != "amd" && ordering != "colamd")
        throw std::invalid_argument("--ordering " + ordering +
                                    " is not available with --incremental (amd | colamd)");
      replay_opt.params.ordering = ordering == "amd"
                                       ? IncrementalSmootherParams::Ordering::kConstrainedAmd
                                       : IncrementalSmootherParams::Ordering::kConstrainedColamd;
      replay_opt.params.use_trust_region = !no_trust_region;
      replay_opt.verbose = verbose;
      const ReplayStats st = file.is3d ? replay<SE3>(file, replay_opt) : replay<SE2>(file, replay_opt);
      const double mean = st.steps ? st.total_s / static_cast<double>(st.steps) : 0.0;
      std::cout << input << ": " << st.steps << " poses, " << file.numEdges() << " edges ("
                << (file.is3d ? "3D" : "2D") << "), "
                << (replay_opt.lag > 0 ? "fixed-lag smoother (" + std::to_string(replay_opt.lag) + " poses)"
                                       : std::string("incremental smoother"))
                << ": final error " << st.final_error << ", total " << st.total_s << " s, mean step "
                << mean * 1e3 << " ms, max step " << st.max_step_s * 1e3 << " ms (step " << st.max_step_index
                << ")";
      if (replay_opt.lag > 0)
        std::cout << ", " << st.dropped_edges << " edges to poses outside the window dropped";
      else
        std::cout << ", " << st.relinearized << " relinearisations, " << st.rejected_steps
                  << " steps carried over, largest clique " << st.max_clique_dim;
      std::cout << "\n";
      if (json) {
        JsonObject j;
        j.add("final_error", st.final_error)
            .add("steps", st.steps)
            .add("total_s", st.total_s)
            .add("mean_step_s", mean)
            .add("max_step_s", st.max_step_s)
            .add("max_step_index", st.max_step_index)
            .add("lag", replay_opt.lag)
            .add("dropped_edges", st.dropped_edges)
            .add("relinearized", st.relinearized)
            .add("reeliminated", st.reeliminated)
            .add("carried_over_steps", st.rejected_steps)
            .add("max_clique_dim", st.max_clique_dim)
            .add("factor_nonzeros", st.factor_nonzeros);
        std::cout << j.str() << "\n";
      }
      return 0;
    }
    const FactorGraph graph = file.factors();
    const auto t_init = std::chrono::steady_clock::now();
    const Values odometry = file.initialGuess();
    const Values initial = init == "chordal" ? chordalInitialization(file, anchor, odometry) : odometry;
    const double init_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_init).count();

    OptimizerParams params;
    params.method = solver == "gn"       ? OptimizerMethod::kGaussNewton
                    : solver == "dogleg" ? OptimizerMethod::kDogleg
                                         : OptimizerMethod::kLevenbergMarquardt;
    params.max_iterations = max_iterations;
    params.relative_error_tol = rel_tol;
    params.verbose = verbose;
    params.fixed = file.fixed;
    params.fixed.insert(anchor);
    const std::map<std::string, OrderingMethod> orderings{{"amd", OrderingMethod::kAmd},
                                                          {"colamd", OrderingMethod::kColamd},
                                                          {"metis", OrderingMethod::kMetis},
                                                          {"natural", OrderingMethod::kNatural}};
    const std::map<std::string, LinearSolverType> solvers{
        {"auto", LinearSolverType::kAuto},
        {"supernodal", LinearSolverType::kCholmodSupernodal},
        {"simplicial", LinearSolverType::kCholmodSimplicial},
        {"dense", LinearSolverType::kDense}};
    params.linear_solver.ordering = orderings.at(ordering);
    params.linear_solver.type = solvers.at(linear);

    const OptimizerResult r = optimize(graph, initial, params);
    const double total_s = init_s + r.time_s;
    if (!output.empty()) writeG2o(output, file, r.values);

    std::cout << input << ": " << poses.size() << " poses, " << graph.size() << " factors ("
              << (file.is3d ? "3D" : "2D") << ")\n"
              << toString(params.method) << " with " << r.linear_solver << ": error " << r.initial_error
              << " -> " << r.final_error << " in " << r.iterations << " iterations (" << r.linear_solves
              << " linear solves), " << total_s << " s (" << init << " initial guess " << init_s << " s); "
              << r.termination << "\n";
    if (json) {
      JsonObject j;
      j.add("initial_error", r.initial_error)
          .add("final_error", r.final_error)
          .add("iterations", r.iterations)
          .add("time_s", total_s)
          .add("init", init)
          .add("init_time_s", init_s)
          .add("variables", poses.size())
          .add("factors", graph.size())
          .add("linear_solves", r.linear_solves)
          .add("converged", r.converged)
          .add("termination", r.termination);
      std::cout << j.str() << "\n";
    }
    return 0;
  });
}
