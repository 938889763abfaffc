// Bundle adjustment, Strata vs Ceres 2.1 in one run, like for like: each BAL file is solved by our
// Schur LM (optimizeSchur) and by Ceres' LEVENBERG_MARQUARDT + SPARSE_SCHUR (SuiteSparse, points
// eliminated first, one thread), from the same start (the file's values) with the same stopping
// rules: at most 50 iterations, function tolerance 1e-6, gradient tolerance 1e-10, parameter
// tolerance 1e-8, initial damping 1e-4 (Ceres' trust region 1e4). Ceres twice:
//   - analytic: our BalReprojectionFactor (analytic Jacobians, as ours) as a ceres::CostFunction on
//     our camera manifold T·Exp(δ) (PlusJacobian [I; 0]): the same Jacobian kind and parameterisation;
//   - autodiff: the SnavelyReprojectionError of Ceres' bundle_adjuster example on angle-axis
//     cameras, the reference a Ceres user would write.
// All of each solver's work is timed (building the graph / the problem, and the solve), in thread
// CPU seconds with OpenMP regions inactive (one core each). Prints times, final costs and the
// ratios ours / Ceres per file; --json adds one JSON object as the last line.
//
//   bench_bundle_adjustment [--repeat N] [--json] FILE...
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <bench_timing.hpp>
#include <cli.hpp>
#include <cstdio>
#include <iostream>
#include <strata/core/schur_solver.hpp>
#include <strata/factors/bal_problem.hpp>
#include <string>
#include <vector>

using namespace strata;
using strata::benchmarks::threadCpuSeconds;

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

// Our camera as a Ceres parameter block: [qx qy qz qw tx ty tz f k1 k2].
constexpr int kCamAmbient = 10;
BalCamera getCamera(const double* p) {
  return {SE3(Eigen::Quaterniond(p[3], p[0], p[1], p[2]), Vector3(p[4], p[5], p[6])), p[7], p[8], p[9]};
}
void setCamera(const BalCamera& c, double* p) {
  const Eigen::Quaterniond q = c.T_C_W.quaternion();
  const Vector3& t = c.T_C_W.translation();
  const double v[kCamAmbient] = {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z(), c.f, c.k1, c.k2};
  std::copy_n(v, kCamAmbient, p);
}

/// BalCamera::retract as a Ceres manifold; the cost function returns tangent Jacobians already.
class CameraManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kCamAmbient; }
  int TangentSize() const override { return 9; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    setCamera(getCamera(x).retract(Eigen::Map<const Vector9>(delta)), x_plus_delta);
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, kCamAmbient, 9, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.topRows<9>().setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Vector9> out(y_minus_x);
    out = getCamera(x).localCoordinates(getCamera(y));
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 9, kCamAmbient, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.leftCols<9>().setIdentity();
    return true;
  }
};

/// Our BalReprojectionFactor (analytic Jacobians) evaluated by Ceres.
class AnalyticBalCost final : public ceres::SizedCostFunction<2, kCamAmbient, 3> {
 public:
  explicit AnalyticBalCost(const Eigen::Vector2d& uv) : factor_(X(0), L(0), uv) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    Eigen::Matrix<double, 2, 9> Hc;
    Eigen::Matrix<double, 2, 3> Hx;
    const bool want = jacobians && (jacobians[0] || jacobians[1]);
    Eigen::Map<Eigen::Vector2d> r(residuals);
    r = factor_.whitenedEvaluate(getCamera(params[0]), Eigen::Map<const Vector3>(params[1]),
                                 want ? &Hc : nullptr, want ? &Hx : nullptr);
    if (want && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 2, kCamAmbient, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J.leftCols<9>() = Hc;
    }
    if (want && jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[1]);
      J = Hx;
    }
    return true;
  }

 private:
  BalReprojectionFactor factor_;
};

struct Run {
  double time_s = 1e300, initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
};

enum class CeresJacobians { kAnalytic, kAutodiff };

Run runCeres(const BalProblem& bal, CeresJacobians kind) {
  const benchmarks::SingleThreadedOpenMP one_thread;
  const double t0 = threadCpuSeconds();
  const bool analytic = kind == CeresJacobians::kAnalytic;
  const int cam_size = analytic ? kCamAmbient : 9;
  std::vector<double> cams(cam_size * bal.cameras.size()), pts(3 * bal.points.size());
  for (std::size_t i = 0; i < bal.cameras.size(); ++i) {
    if (analytic)
      setCamera(balCameraFromParams(bal.cameras[i]), &cams[cam_size * i]);
    else
      std::copy_n(bal.cameras[i].data(), 9, &cams[cam_size * i]);
  }
  for (std::size_t j = 0; j < bal.points.size(); ++j) std::copy_n(bal.points[j].data(), 3, &pts[3 * j]);
  ceres::Problem::Options popts;
  popts.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popts);
  CameraManifold manifold;
  for (const auto& o : bal.observations) {
    ceres::CostFunction* cost = analytic ? static_cast<ceres::CostFunction*>(new AnalyticBalCost(o.uv))
                                         : new ceres::AutoDiffCostFunction<SnavelyReprojectionError, 2, 9, 3>(
                                               new SnavelyReprojectionError(o.uv.x(), o.uv.y()));
    problem.AddResidualBlock(cost, nullptr, &cams[cam_size * o.camera], &pts[3 * o.point]);
  }
  if (analytic)
    for (std::size_t i = 0; i < bal.cameras.size(); ++i) problem.SetManifold(&cams[cam_size * i], &manifold);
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
  opt.logging_type = ceres::SILENT;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (std::size_t j = 0; j < bal.points.size(); ++j) ordering->AddElementToGroup(&pts[3 * j], 0);
  for (std::size_t i = 0; i < bal.cameras.size(); ++i) ordering->AddElementToGroup(&cams[cam_size * i], 1);
  opt.linear_solver_ordering.reset(ordering);
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  const double t = threadCpuSeconds() - t0;
  return {t, summary.initial_cost, summary.final_cost, static_cast<int>(summary.iterations.size()) - 1};
}

Run runStrata(const BalProblem& bal) {
  const double t0 = threadCpuSeconds();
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
  return {threadCpuSeconds() - t0, r.initial_error, r.final_error, r.iterations};
}

void keepFaster(Run& best, const Run& r) {
  if (r.time_s < best.time_s) best = r;
}

nlohmann::ordered_json benchFile(const std::string& path, int repeat) {
  const BalProblem bal = readBal(path);
  // Best of `repeat` runs each, interleaved, so that load from other processes hits all alike.
  Run ours, analytic, autodiff;
  for (int r = 0; r < repeat; ++r) {
    keepFaster(ours, runStrata(bal));
    keepFaster(analytic, runCeres(bal, CeresJacobians::kAnalytic));
    keepFaster(autodiff, runCeres(bal, CeresJacobians::kAutodiff));
  }
  std::printf("%s: %zu cameras, %zu points, %zu observations\n", path.c_str(), bal.cameras.size(),
              bal.points.size(), bal.observations.size());
  nlohmann::ordered_json j;
  j["file"] = path;
  j["cameras"] = bal.cameras.size();
  j["points"] = bal.points.size();
  j["observations"] = bal.observations.size();
  for (const auto& [name, run] : {std::pair<std::string, const Run&>{"strata", ours},
                                  {"ceres_analytic", analytic},
                                  {"ceres_autodiff", autodiff}}) {
    std::printf("  %-15s %8.3f s  %3d iterations  cost %.10g -> %.10g  time ratio strata/this %.3f\n",
                name.c_str(), run.time_s, run.iterations, run.initial_cost, run.final_cost,
                ours.time_s / run.time_s);
    j[name + "_time_s"] = run.time_s;
    j[name + "_final_cost"] = run.final_cost;
    j[name + "_iterations"] = run.iterations;
  }
  j["time_ratio_analytic"] = ours.time_s / analytic.time_s;
  j["time_ratio_autodiff"] = ours.time_s / autodiff.time_s;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int repeat = 1;
  bool json = false;
  CLI::App app{
      "Bundle adjustment of BAL files: Strata's Schur LM vs Ceres SPARSE_SCHUR with analytic Jacobians\n"
      "(our factor) and with autodiff (Ceres' bundle_adjuster cost), same start and stopping rules."};
  app.add_option("files", files, "BAL files (make_synthetic_bal writes one)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--repeat", repeat, "best of N interleaved runs of each solver (default 1)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&] {
    nlohmann::ordered_json out;
    out["problems"] = nlohmann::ordered_json::array();
    for (const std::string& f : files) out["problems"].push_back(benchFile(f, repeat));
    if (json) std::cout << out.dump() << "\n";
    return 0;
  });
}
