// Pose-graph optimisation, Strata vs Ceres 2.1, on identical residuals in one run.
//
//   bench_pose_graph [FILE ...] [--max-iterations N] [--ceres-max-iterations N] [--json]
//
// Our BetweenFactor<SE3>/<SE2> are wrapped as ceres::CostFunctions (whitened residual and analytic
// tangent Jacobians, padded to the parameter block's ambient size) on a ceres::Manifold with our
// retraction T·Exp(δ) whose PlusJacobian is [I; 0], so both solvers see the same problem and the
// same Jacobians. Ceres: Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY over SuiteSparse, one thread,
// function_tolerance equal to our relative_error_tol. The first pose is constant in both.
// Times are thread CPU seconds (everything runs on one thread), so a busy second core does not
// distort the ratio.
// Default files: ../shared/data/pose_graphs/sphere2500.g2o and w20000.g2o.
#include <ceres/ceres.h>

#include <time.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <strata/core/optimizer.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <vector>

// Ceres' CHOLMOD runs OpenMP threads on large supernodes; ours does not (LinearSolverParams::
// cholmod_threads). For a one-core comparison, Ceres' solve runs with OpenMP regions inactive too.
extern "C" {
int omp_get_max_active_levels(void) __attribute__((weak));
void omp_set_max_active_levels(int) __attribute__((weak));
}

using namespace strata;

namespace {

/// CPU time of this thread: with every solver single-threaded it equals wall time on an idle
/// core, and it does not count time taken by other processes on a loaded machine.
double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Parameter layouts: SE3 = [qx qy qz qw tx ty tz], SE2 = [x y θ].
template <class T>
struct Layout;
template <>
struct Layout<SE3> {
  static constexpr int kAmbient = 7;
  static SE3 get(const double* p) { return SE3(Eigen::Quaterniond(p[3], p[0], p[1], p[2]), Vector3(p[4], p[5], p[6])); }
  static void set(const SE3& T, double* p) {
    const Eigen::Quaterniond q = T.quaternion();
    p[0] = q.x(), p[1] = q.y(), p[2] = q.z(), p[3] = q.w();
    p[4] = T.translation().x(), p[5] = T.translation().y(), p[6] = T.translation().z();
  }
};
template <>
struct Layout<SE2> {
  static constexpr int kAmbient = 3;
  static SE2 get(const double* p) { return SE2(p[0], p[1], p[2]); }
  static void set(const SE2& T, double* p) { p[0] = T.x(), p[1] = T.y(), p[2] = T.theta(); }
};

/// Our retraction as a Ceres manifold; the cost function already returns tangent Jacobians.
template <class T>
class TangentManifold final : public ceres::Manifold {
  static constexpr int A = Layout<T>::kAmbient, D = T::kDim;

 public:
  int AmbientSize() const override { return A; }
  int TangentSize() const override { return D; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Layout<T>::set(Layout<T>::get(x).retract(Eigen::Map<const Eigen::Matrix<double, D, 1>>(delta)), x_plus_delta);
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, A, D, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.template topRows<D>().setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Eigen::Matrix<double, D, 1>> out(y_minus_x);
    out = Layout<T>::get(x).localCoordinates(Layout<T>::get(y));
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, D, A, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.template leftCols<D>().setIdentity();
    return true;
  }
};

/// A Strata BetweenFactor evaluated by Ceres.
template <class T>
class BetweenCost final : public ceres::SizedCostFunction<T::kDim, Layout<T>::kAmbient, Layout<T>::kAmbient> {
  static constexpr int D = T::kDim, A = Layout<T>::kAmbient;

 public:
  explicit BetweenCost(const BetweenFactor<T>& f) : f_(f) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const T xi = Layout<T>::get(params[0]), xj = Layout<T>::get(params[1]);
    Eigen::Matrix<double, D, D> Hi, Hj;
    const bool want = jacobians && (jacobians[0] || jacobians[1]);
    Eigen::Map<Eigen::Matrix<double, D, 1>> r(residuals);
    r = f_.whitenedEvaluate(xi, xj, want ? &Hi : nullptr, want ? &Hj : nullptr);
    for (int k = 0; k < 2 && want; ++k) {
      if (!jacobians[k]) continue;
      Eigen::Map<Eigen::Matrix<double, D, A, Eigen::RowMajor>> J(jacobians[k]);
      J.setZero();
      J.template leftCols<D>() = k == 0 ? Hi : Hj;
    }
    return true;
  }

 private:
  const BetweenFactor<T>& f_;
};

struct RunResult {
  double initial_error, final_error, time_s;
  int iterations;
};

template <class T>
RunResult solveCeres(const FactorGraph& graph, const Values& init, Key anchor, int max_iterations, double rel_tol) {
  std::map<Key, std::vector<double>> params;
  for (const auto& kv : init) {
    auto& p = params[kv.first];
    p.resize(Layout<T>::kAmbient);
    Layout<T>::set(init.at<T>(kv.first), p.data());
  }
  ceres::Problem::Options popts;
  popts.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popts);
  TangentManifold<T> manifold;
  for (const auto& f : graph) {
    const auto& b = static_cast<const BetweenFactor<T>&>(*f);
    problem.AddResidualBlock(new BetweenCost<T>(b), nullptr, params[b.keys()[0]].data(), params[b.keys()[1]].data());
  }
  for (auto& kv : params) problem.SetManifold(kv.second.data(), &manifold);
  problem.SetParameterBlockConstant(params[anchor].data());
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.num_threads = 1;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = rel_tol;
  o.gradient_tolerance = 1e-10;
  o.parameter_tolerance = 1e-9;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary s;
  const int levels = omp_get_max_active_levels ? omp_get_max_active_levels() : 1;
  if (omp_set_max_active_levels) omp_set_max_active_levels(0);
  const double t0 = threadCpuSeconds();
  ceres::Solve(o, &problem, &s);
  const double t = threadCpuSeconds() - t0;
  if (omp_set_max_active_levels) omp_set_max_active_levels(levels);
  return {s.initial_cost, s.final_cost, t, static_cast<int>(s.iterations.size()) - 1};
}

RunResult solveStrata(const FactorGraph& graph, const Values& init, Key anchor, int max_iterations, double rel_tol,
                      OptimizerMethod method) {
  OptimizerParams p;
  p.method = method;
  p.fixed = {anchor};
  p.max_iterations = max_iterations;
  p.relative_error_tol = rel_tol;
  const double t0 = threadCpuSeconds();
  const OptimizerResult r = optimize(graph, init, p);
  return {r.initial_error, r.final_error, threadCpuSeconds() - t0, r.iterations};
}

void print(const std::string& file, const std::string& solver, const std::string& init, const RunResult& r,
           double ceres_time, double init_s) {
  std::printf("%-16s %-22s %-9s %14.6g %14.6f %6d %9.3f %9.3f %8.3f\n", file.c_str(), solver.c_str(), init.c_str(),
              r.initial_error, r.final_error, r.iterations, r.time_s + init_s, ceres_time,
              (r.time_s + init_s) / ceres_time);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int max_it = 100, ceres_max_it = 100;
  double rel_tol = 1e-5;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::cout << "bench_pose_graph [FILE ...] [--max-iterations N] [--ceres-max-iterations N] [--json]\n"
                   "Solves each pose graph with Strata and Ceres 2.1 on identical residuals; prints times,\n"
                   "final errors and our time / Ceres time.\n";
      return 0;
    } else if (a == "--max-iterations" && i + 1 < argc) {
      max_it = std::atoi(argv[++i]);
    } else if (a == "--ceres-max-iterations" && i + 1 < argc) {
      ceres_max_it = std::atoi(argv[++i]);
    } else if (a == "--json") {
      json = true;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "error: unknown option " << a << ", command line\n";
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty())
    for (const char* f : {"pose_graphs/sphere2500.g2o", "pose_graphs/w20000.g2o"})
      files.push_back(std::string(STRATA_DATA_DIR) + "/" + f);

  std::printf("%-16s %-22s %-9s %14s %14s %6s %9s %9s %8s\n", "file", "solver", "init", "initial_error", "final_error",
              "iters", "time_s", "ceres_s", "ratio");
  std::string json_runs;
  for (const std::string& path : files) {
    PoseGraphFile file;
    try {
      file = readPoseGraph(path);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    const std::string name = path.substr(path.find_last_of('/') + 1);
    const FactorGraph graph = file.factors();
    const Values odometry = file.initialGuess();
    const Key anchor = file.poseKeys().front();
    const double t0 = threadCpuSeconds();
    const Values chordal = chordalInitialization(file, anchor, odometry);
    const double chordal_s = threadCpuSeconds() - t0;

    auto ceres = [&](const Values& init) {
      return file.is3d ? solveCeres<SE3>(graph, init, anchor, ceres_max_it, rel_tol)
                       : solveCeres<SE2>(graph, init, anchor, ceres_max_it, rel_tol);
    };
    const RunResult c_odo = ceres(odometry), c_chordal = ceres(chordal);
    const RunResult lm_odo = solveStrata(graph, odometry, anchor, max_it, rel_tol, OptimizerMethod::kLevenbergMarquardt);
    const RunResult lm_ch = solveStrata(graph, chordal, anchor, max_it, rel_tol, OptimizerMethod::kLevenbergMarquardt);
    const RunResult dl_ch = solveStrata(graph, chordal, anchor, max_it, rel_tol, OptimizerMethod::kDogleg);
    print(name, "ceres_lm", "odometry", c_odo, c_odo.time_s, 0.0);
    print(name, "ceres_lm", "chordal", c_chordal, c_odo.time_s, chordal_s);
    print(name, "strata_lm", "odometry", lm_odo, c_odo.time_s, 0.0);
    print(name, "strata_lm", "chordal", lm_ch, c_odo.time_s, chordal_s);
    print(name, "strata_dogleg", "chordal", dl_ch, c_odo.time_s, chordal_s);
    std::printf("%-16s same start (odometry): strata/ceres time %.3f; same start (chordal): %.3f\n", name.c_str(),
                lm_odo.time_s / c_odo.time_s, lm_ch.time_s / c_chordal.time_s);
    char buf[1024];
    std::snprintf(buf, sizeof(buf),
                  "%s{\"file\": \"%s\", \"ceres_odometry_error\": %.10g, \"ceres_odometry_s\": %.6g, "
                  "\"ceres_chordal_error\": %.10g, \"ceres_chordal_s\": %.6g, \"strata_lm_odometry_error\": %.10g, "
                  "\"strata_lm_odometry_s\": %.6g, \"strata_lm_chordal_error\": %.10g, \"strata_lm_chordal_s\": %.6g, "
                  "\"strata_dogleg_chordal_error\": %.10g, \"strata_dogleg_chordal_s\": %.6g, \"chordal_init_s\": %.6g}",
                  json_runs.empty() ? "" : ", ", name.c_str(), c_odo.final_error, c_odo.time_s, c_chordal.final_error,
                  c_chordal.time_s + chordal_s, lm_odo.final_error, lm_odo.time_s, lm_ch.final_error,
                  lm_ch.time_s + chordal_s, dl_ch.final_error, dl_ch.time_s + chordal_s, chordal_s);
    json_runs += buf;
  }
  if (json) std::cout << "{\"runs\": [" << json_runs << "]}\n";
  return 0;
}
