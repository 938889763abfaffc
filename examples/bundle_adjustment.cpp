// bundle_adjustment FILE: reads a BAL problem ("Bundle Adjustment in the Large") and minimises
// ½ Σ squared pixel residuals by Levenberg-Marquardt, eliminating the points by the Schur
// complement (default) or on the full sparse system (--solver full).
//
// Ordering: with --solver schur all points are eliminated first (each is a 3 × 3 diagonal block of
// H, so eliminating it is exact, local and creates fill only between the cameras that see it), and
// the reduced camera system S (9 × 9 blocks) is ordered by AMD inside CHOLMOD. Points outnumber
// cameras by 100–250× in BAL, so this leaves a factorisation of 9·cameras unknowns instead of
// 9·cameras + 3·points: 200 cameras / 50 000 points / 275 k observations took 12.7 s with the
// Schur path and 56 s with AMD on the full system (both before the kernel tuning; the Schur path
// now takes ~3.5 s). --solver full keeps the core optimizer's AMD over all variables, which is the
// better choice only when landmarks are few and cameras many (pose-graph-like problems).
#include <cli.hpp>
#include <cstdio>
#include <iostream>
#include <strata/core/errors.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/schur_solver.hpp>
#include <strata/factors/bal_problem.hpp>

using namespace strata;

int main(int argc, char** argv) {
  CLI::App app{"Bundle adjustment of a BAL file (cameras X(i): pose, f, k1, k2; points L(j))"};
  std::string file, solver = "schur", output;
  bool json = false, verbose = false;
  int max_iterations = 50;
  double function_tolerance = 1e-6;
  app.add_option("file", file, "BAL problem (e.g. ../shared/data/gtsam_graphs/dubrovnik-3-7-pre.txt)")->required();
  app.add_option("--solver", solver, "schur: eliminate points first (reduced camera system); full: sparse LM on all variables")
      ->check(CLI::IsMember({"schur", "full"}));
  app.add_option("--max-iterations", max_iterations, "LM iteration limit")->check(CLI::PositiveNumber);
  app.add_option("--function-tolerance", function_tolerance, "stop when an accepted step lowers the cost by less than this fraction")
      ->check(CLI::PositiveNumber);
  app.add_option("--output", output, "write the optimised problem in BAL format");
  app.add_flag("--json", json, "print one JSON object as the last line");
  app.add_flag("--verbose", verbose, "one line per LM iteration on stderr");
  return examples::runProgram(app, argc, argv, [&] {
    const BalProblem problem = readBal(file);
    const FactorGraph graph = balGraph(problem);
    const Values initial = balValues(problem);
    OptimizerParams params;
    params.max_iterations = max_iterations;
    params.relative_error_tol = function_tolerance;
    params.gradient_tol = 1e-10;
    params.step_tol = 1e-8;
    params.absolute_error_tol = 0.0;
    params.check_underconstrained = false;  // the 7-dof gauge of BA is held by LM's damping
    params.verbose = verbose;
    const OptimizerResult r = solver == "schur" ? optimizeSchur(graph, initial, params) : optimize(graph, initial, params);
    if (!output.empty()) writeBal(output, balWithValues(problem, r.values));
    std::printf("cameras %zu  points %zu  observations %zu\n", problem.cameras.size(), problem.points.size(),
                problem.observations.size());
    std::printf("initial cost %.10g  final cost %.10g  iterations %d  time %.3f s\n", r.initial_error, r.final_error,
                r.iterations, r.time_s);
    std::printf("solver %s; %s\n", r.linear_solver.c_str(), r.termination.c_str());
    if (json) {
      examples::JsonObject o;
      o.add("initial_cost", r.initial_error)
          .add("final_cost", r.final_error)
          .add("iterations", r.iterations)
          .add("time_s", r.time_s)
          .add("cameras", problem.cameras.size())
          .add("points", problem.points.size())
          .add("observations", problem.observations.size())
          .add("solver", solver)
          .add("termination", r.termination);
      std::cout << o.str() << std::endl;
    }
    return 0;
  });
}
