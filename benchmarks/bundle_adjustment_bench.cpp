// Bundle adjustment, strata vs Ceres 2.1 in one run: each BAL file is solved by our Schur LM
// (optimizeSchur) and by Ceres' LEVENBERG_MARQUARDT + SPARSE_SCHUR (SuiteSparse, points eliminated
// first, one thread) with the same stopping rules: at most 50 iterations, function tolerance 1e-6,
// gradient tolerance 1e-10, parameter tolerance 1e-8, initial damping 1e-4 (Ceres' trust region
// 1e4). Ceres uses its own BAL cost (autodiff of the SnavelyReprojectionError of its
// bundle_adjuster example) on angle-axis cameras, the reference a Ceres user would write.
// Prints both times, both final costs and the time ratio (ours / Ceres) per file; --json adds one
// JSON object as the last line.
//
//   bench_bundle_adjustment [--repeat N] [--json] FILE...
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>
#include <strata/core/schur_solver.hpp>
#include <strata/factors/bal_problem.hpp>

using namespace strata;

namespace {

struct SnavelyReprojectionError {
  SnavelyReprojectionError(double u, double v) : u(u), v(v) {}
  template <class T>
  bool operator()(const T* camera, const T* point, T* residuals) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    const T xp = -p[0] / p[2], yp = -p[1] / p[2];
    const T r2 = xp * xp + yp * yp;
    const T distortion = 1.0 + r2 * (camera[7] + camera[8] * r2);
    residuals[0] = camera[6] * distortion * xp - u;
    residuals[1] = camera[6] * distortion * yp - v;
    return true;
  }
  double u, v;
};

struct Run {
  double time_s, initial_cost, final_cost;
  int iterations;
};

Run runCeres(const BalProblem& bal) {
  std::vector<double> cams(9 * bal.cameras.size()), pts(3 * bal.points.size());
  for (std::size_t i = 0; i < bal.cameras.size(); ++i) std::copy_n(bal.cameras[i].data(), 9, &cams[9 * i]);
  for (std::size_t j = 0; j < bal.points.size(); ++j) std::copy_n(bal.points[j].data(), 3, &pts[3 * j]);
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Problem problem;
  for (const auto& o : bal.observations) {
    auto* cost = new ceres::AutoDiffCostFunction<SnavelyReprojectionError, 2, 9, 3>(new SnavelyReprojectionError(o.uv.x(), o.uv.y()));
    problem.AddResidualBlock(cost, nullptr, &cams[9 * o.camera], &pts[3 * o.point]);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_SCHUR;
  opt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  opt.minimizer_type = ceres::TRUST_REGION;
  opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opt.initial_trust_region_radius = 1e4;
  opt.max_num_iterations = 50;
  opt.function_tolerance = 1e-6;
  opt.gradient_tolerance = 1e-10;
  opt.parameter_tolerance = 1e-8;
  opt.num_threads = 1;
  opt.minimizer_progress_to_stdout = false;
  opt.logging_type = ceres::SILENT;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (std::size_t j = 0; j < bal.points.size(); ++j) ordering->AddElementToGroup(&pts[3 * j], 0);
  for (std::size_t i = 0; i < bal.cameras.size(); ++i) ordering->AddElementToGroup(&cams[9 * i], 1);
  opt.linear_solver_ordering.reset(ordering);
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {t, summary.initial_cost, summary.final_cost, static_cast<int>(summary.iterations.size()) - 1};
}

Run runStrata(const BalProblem& bal) {
  const auto t0 = std::chrono::steady_clock::now();
  const FactorGraph graph = balGraph(bal);
  const Values values = balValues(bal);
  OptimizerParams p;
  p.max_iterations = 50;
  p.relative_error_tol = 1e-6;
  p.gradient_tol = 1e-10;
  p.step_tol = 1e-8;
  p.absolute_error_tol = 0.0;
  p.lambda_initial = 1e-4;
  p.check_underconstrained = false;
  const OptimizerResult r = optimizeSchur(graph, values, p);
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {t, r.initial_error, r.final_error, r.iterations};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int repeat = 1;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help")) {
      std::puts("bench_bundle_adjustment [--repeat N] [--json] FILE...  (BAL files; strata Schur LM vs Ceres SPARSE_SCHUR)");
      return 0;
    } else if (!std::strcmp(argv[i], "--json")) {
      json = true;
    } else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      files.push_back(argv[i]);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "error: no BAL file given, command line\n");
    return 2;
  }
  std::ostringstream js;
  js.precision(12);
  js << "{\"problems\": [";
  for (std::size_t f = 0; f < files.size(); ++f) {
    BalProblem bal;
    try {
      bal = readBal(files[f]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
    // Best of `repeat` runs each, alternating, so that load from other processes hits both alike.
    Run ours{1e300, 0, 0, 0}, ceres{1e300, 0, 0, 0};
    for (int r = 0; r < repeat; ++r) {
      const Run a = runStrata(bal);
      if (a.time_s < ours.time_s) ours = a;
      const Run b = runCeres(bal);
      if (b.time_s < ceres.time_s) ceres = b;
    }
    const double ratio = ours.time_s / ceres.time_s;
    const double cost_diff = (ours.final_cost - ceres.final_cost) / ceres.final_cost;
    std::printf("%s: %zu cameras, %zu points, %zu observations\n", files[f].c_str(), bal.cameras.size(), bal.points.size(),
                bal.observations.size());
    std::printf("  strata  %8.3f s  %3d iterations  cost %.10g -> %.10g\n", ours.time_s, ours.iterations, ours.initial_cost, ours.final_cost);
    std::printf("  ceres   %8.3f s  %3d iterations  cost %.10g -> %.10g\n", ceres.time_s, ceres.iterations, ceres.initial_cost, ceres.final_cost);
    std::printf("  time ratio strata/ceres %.3f   final cost difference %+.4f %%\n", ratio, 100.0 * cost_diff);
    js << (f ? ", " : "") << "{\"file\": \"" << files[f] << "\", \"strata_time_s\": " << ours.time_s
       << ", \"ceres_time_s\": " << ceres.time_s << ", \"strata_final_cost\": " << ours.final_cost
       << ", \"ceres_final_cost\": " << ceres.final_cost << ", \"strata_iterations\": " << ours.iterations
       << ", \"ceres_iterations\": " << ceres.iterations << ", \"time_ratio\": " << ratio
       << ", \"final_cost_rel_diff\": " << cost_diff << "}";
  }
  js << "]}";
  if (json) std::cout << js.str() << std::endl;
  return 0;
}
