// pose_graph: optimises a 2D or 3D pose graph (g2o or TORO file) with the batch solvers.
//
//   pose_graph INPUT [--output OUT.g2o] [--solver gn|lm|dogleg] [--max-iterations N] [--json]
//
// The smallest pose id is held fixed (the gauge), as are FIX'ed vertices. By default the initial
// guess comes from chordal relaxation (--init odometry uses the file's vertices instead). Errors follow GTSAM's
// convention, ½ Σ rᵀΩr, so figures compare with it.
#include <cli.hpp>
#include <chrono>
#include <iostream>
#include <map>
#include <strata/core/errors.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>

using namespace strata;
using namespace strata::examples;

int main(int argc, char** argv) {
  CLI::App app{"Optimise a pose graph (g2o VERTEX_SE2/EDGE_SE2/VERTEX_SE3:QUAT/EDGE_SE3:QUAT or TORO "
               "VERTEX2/EDGE2/VERTEX3/EDGE3). The smallest pose id is fixed."};
  std::string input, output, solver = "lm", ordering = "amd", linear = "auto", init = "chordal";
  int max_iterations = 100;
  double rel_tol = 1e-5;
  bool json = false, verbose = false;
  app.add_option("input", input, "pose-graph file")->required();
  app.add_option("--output", output, "write the optimised graph here (g2o)");
  app.add_option("--solver", solver, "gn | lm | dogleg")->check(CLI::IsMember({"gn", "lm", "dogleg"}));
  app.add_option("--max-iterations", max_iterations, "iteration limit")->check(CLI::PositiveNumber);
  app.add_option("--relative-tolerance", rel_tol, "stop when an accepted step lowers the error by less than this fraction");
  app.add_option("--ordering", ordering, "amd | colamd | metis | natural")
      ->check(CLI::IsMember({"amd", "colamd", "metis", "natural"}));
  app.add_option("--linear-solver", linear, "auto | supernodal | simplicial | dense")
      ->check(CLI::IsMember({"auto", "supernodal", "simplicial", "dense"}));
  app.add_option("--init", init,
                 "initial guess: chordal (rotations by chordal relaxation, then translations; the default) or "
                 "odometry (the file's vertices, or the odometry chain when it has none)")
      ->check(CLI::IsMember({"chordal", "odometry"}));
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
      throw BadInput("under-constrained pose graph: poses " + names + " are not connected to the fixed pose " +
                         keyName(anchor),
                     input);
    }
    if (file.ignored_equivalences > 0)
      std::cerr << "warning: " << file.ignored_equivalences << " EQUIV records ignored, " << input << "\n";
    const FactorGraph graph = file.factors();
    const auto t_init = std::chrono::steady_clock::now();
    const Values odometry = file.initialGuess();
    const Values initial = init == "chordal" ? chordalInitialization(file, anchor, odometry) : odometry;
    const double init_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_init).count();

    OptimizerParams params;
    params.method = solver == "gn" ? OptimizerMethod::kGaussNewton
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
    const std::map<std::string, LinearSolverType> solvers{{"auto", LinearSolverType::kAuto},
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
              << toString(params.method) << " with " << r.linear_solver << ": error " << r.initial_error << " -> "
              << r.final_error << " in " << r.iterations << " iterations (" << r.linear_solves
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
