// Pose-graph optimisation, Strata vs Ceres 2.1, on identical residuals in one run, like for like.
//
//   bench_pose_graph [FILE ...] [--max-iterations N] [--relative-tol T] [--json]
//
// Our BetweenFactor<SE3>/<SE2> are wrapped as ceres::CostFunctions (whitened residual and analytic
// tangent Jacobians, padded to the parameter block's ambient size) on a ceres::Manifold with our
// retraction T·Exp(δ) whose PlusJacobian is [I; 0], so both solvers see the same problem and the
// same Jacobians. Ceres: SPARSE_NORMAL_CHOLESKY over SuiteSparse, one thread,
// function_tolerance equal to our relative_error_tol, the same iteration limit. The first pose is
// constant in both. Rows, each a ratio of times measured in this run:
//   - same start, the file's guess: Strata LM vs Ceres LM;
//   - same start, the chordal guess: Strata LM vs Ceres LM, Strata Dogleg vs Ceres Dogleg (Powell's
//     dogleg both; the chordal guess itself is given to both and timed in neither);
//   - end to end: Strata chordal + LM (the chordal initialisation timed) vs Ceres LM from the
//     file's guess, the only start Ceres has on its own.
// All of each solver's work is timed: Ceres' problem construction (parameter blocks, residual
// blocks, manifolds) and Solve; Strata's optimize() from the same factor graph and guess. Times are
// thread CPU seconds (everything runs on one thread), so a busy second core does not distort the
// ratio. Default files: ../shared/data/pose_graphs/sphere2500.g2o and gtsam_graphs/w20000.txt.
#include <ceres/ceres.h>

#include <bench_timing.hpp>
#include <cli.hpp>
#include <cstdio>
#include <iostream>
#include <map>
#include <strata/core/optimizer.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <string>
#include <vector>

using namespace strata;
using strata::benchmarks::threadCpuSeconds;

namespace {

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
RunResult solveCeres(const FactorGraph& graph, const Values& init, Key anchor, int max_iterations,
                     double rel_tol, OptimizerMethod method) {
  const benchmarks::SingleThreadedOpenMP one_thread;
  const double t0 = threadCpuSeconds();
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
  // Ceres' default radius 1e4 is the LM damping 1/λ₀ = 1/1e-4 of ours; its DOGLEG is Powell's
  // (TRADITIONAL_DOGLEG), started, as ours, from a trust region of 1.
  o.trust_region_strategy_type =
      method == OptimizerMethod::kDogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  if (method == OptimizerMethod::kDogleg) o.initial_trust_region_radius = 1.0;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.num_threads = 1;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = rel_tol;
  o.gradient_tolerance = 1e-10;
  o.parameter_tolerance = 1e-9;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary s;
  ceres::Solve(o, &problem, &s);
  const double t = threadCpuSeconds() - t0;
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

struct Row {
  std::string name, start;  // what is compared, and from which start
  RunResult strata, ceres;
  double strata_extra_s;  // the chordal initialisation, when the row times it
  double ratio() const { return (strata.time_s + strata_extra_s) / ceres.time_s; }
};

void printRow(const std::string& file, const Row& r) {
  std::printf("%-16s %-22s %-12s %13.6g %8.3f %4d | %13.6g %8.3f %4d | %6.3f\n", file.c_str(), r.name.c_str(),
              r.start.c_str(), r.strata.final_error, r.strata.time_s + r.strata_extra_s, r.strata.iterations,
              r.ceres.final_error, r.ceres.time_s, r.ceres.iterations, r.ratio());
}

nlohmann::ordered_json rowJson(const Row& r) {
  nlohmann::ordered_json j;
  j["row"] = r.name;
  j["start"] = r.start;
  j["strata_error"] = r.strata.final_error;
  j["strata_s"] = r.strata.time_s + r.strata_extra_s;
  j["strata_iterations"] = r.strata.iterations;
  j["ceres_error"] = r.ceres.final_error;
  j["ceres_s"] = r.ceres.time_s;
  j["ceres_iterations"] = r.ceres.iterations;
  j["time_ratio"] = r.ratio();
  return j;
}

nlohmann::ordered_json benchFile(const std::string& path, int max_it, double rel_tol) {
  const PoseGraphFile file = readPoseGraph(path);
  const std::string name = path.substr(path.find_last_of('/') + 1);
  const FactorGraph graph = file.factors();
  const Values guess = file.initialGuess();
  const Key anchor = file.poseKeys().front();
  const double t0 = threadCpuSeconds();
  const Values chordal = chordalInitialization(file, anchor, guess);
  const double chordal_s = threadCpuSeconds() - t0;

  auto ceres = [&](const Values& init, OptimizerMethod m) {
    return file.is3d ? solveCeres<SE3>(graph, init, anchor, max_it, rel_tol, m)
                     : solveCeres<SE2>(graph, init, anchor, max_it, rel_tol, m);
  };
  auto strata = [&](const Values& init, OptimizerMethod m) {
    return solveStrata(graph, init, anchor, max_it, rel_tol, m);
  };
  const auto LM = OptimizerMethod::kLevenbergMarquardt, DL = OptimizerMethod::kDogleg;
  const RunResult ceres_lm_file = ceres(guess, LM);
  const RunResult strata_lm_chordal = strata(chordal, LM);
  const std::vector<Row> rows = {
      {"lm_same_start", "file", strata(guess, LM), ceres_lm_file, 0.0},
      {"lm_same_start", "chordal", strata_lm_chordal, ceres(chordal, LM), 0.0},
      {"dogleg_same_start", "chordal", strata(chordal, DL), ceres(chordal, DL), 0.0},
      {"end_to_end_chordal_lm", "chordal/file", strata_lm_chordal, ceres_lm_file, chordal_s},
  };
  nlohmann::ordered_json j;
  j["file"] = name;
  j["poses"] = file.poseKeys().size();
  j["factors"] = graph.size();
  j["chordal_init_s"] = chordal_s;
  j["rows"] = nlohmann::ordered_json::array();
  for (const Row& r : rows) {
    printRow(name, r);
    j["rows"].push_back(rowJson(r));
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int max_it = 100;
  double rel_tol = 1e-5;
  bool json = false;
  CLI::App app{
      "Solves each pose graph with Strata and Ceres 2.1 on identical residuals and analytic\n"
      "Jacobians, from the same starts (the file's guess, the chordal guess) and end to end;\n"
      "prints errors, thread CPU times and Strata time / Ceres time per row."};
  app.add_option("files", files,
                 "g2o / TORO files (default: sphere2500.g2o and w20000.txt of ../shared/data)")
      ->check(CLI::ExistingFile);
  app.add_option("--max-iterations", max_it, "iteration limit of both solvers (default 100)")
      ->check(CLI::PositiveNumber);
  app.add_option("--relative-tol", rel_tol, "relative error decrease that stops both (default 1e-5)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&] {
    if (files.empty())
      for (const char* f : {"pose_graphs/sphere2500.g2o", "gtsam_graphs/w20000.txt"})
        files.push_back(examples::sharedDataDir() + "/" + f);
    std::printf("%-16s %-22s %-12s %13s %8s %4s | %13s %8s %4s | %6s\n", "file", "row", "start",
                "strata_error", "strata_s", "it", "ceres_error", "ceres_s", "it", "ratio");
    nlohmann::ordered_json out;
    out["max_iterations"] = max_it;
    out["runs"] = nlohmann::ordered_json::array();
    for (const std::string& path : files) out["runs"].push_back(benchFile(path, max_it, rel_tol));
    if (json) std::cout << out.dump() << "\n";
    return 0;
  });
}
