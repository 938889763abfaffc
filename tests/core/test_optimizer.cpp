// Batch solvers on problems with a known optimum, and under-constrained detection.
#include <catch2/catch.hpp>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/prior_factor.hpp>

using namespace strata;
using Vec3 = Eigen::Vector3d;

namespace {

const OptimizerMethod kMethods[] = {OptimizerMethod::kGaussNewton, OptimizerMethod::kLevenbergMarquardt,
                                    OptimizerMethod::kDogleg};

// A linear least-squares problem on points: priors and noisy differences. Its optimum is the
// solution of the dense normal equations, computed here independently.
struct LinearProblem {
  FactorGraph graph;
  Values init;
  Eigen::VectorXd solution;
};
LinearProblem makeLinearProblem(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  LinearProblem p;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(0, 3 * n);
  Eigen::VectorXd b(0);
  auto addRow = [&](const Eigen::MatrixXd& Ai, const Eigen::VectorXd& bi) {
    A.conservativeResize(A.rows() + Ai.rows(), Eigen::NoChange);
    A.bottomRows(Ai.rows()) = Ai;
    b.conservativeResize(b.size() + bi.size());
    b.tail(bi.size()) = bi;
  };
  const Vec3 z0(g(rng), g(rng), g(rng));
  p.graph.emplace<PriorFactor<Vec3>>(L(0), z0, NoiseModel::isotropic(3, 0.5));
  Eigen::MatrixXd Ap = Eigen::MatrixXd::Zero(3, 3 * n);
  Ap.leftCols(3) = Eigen::Matrix3d::Identity() / 0.5;
  addRow(Ap, z0 / 0.5);
  for (int i = 0; i + 1 < n; ++i)
    for (int j = i + 1; j < n && j <= i + 2; ++j) {
      const Vec3 z(g(rng), g(rng), g(rng));
      const Vec3 s(0.1 + 0.1 * i, 0.2, 0.3);
      p.graph.emplace<BetweenFactor<Vec3>>(L(i), L(j), z, NoiseModel::diagonal(s));
      Eigen::MatrixXd Ab = Eigen::MatrixXd::Zero(3, 3 * n);
      Ab.block(0, 3 * i, 3, 3) = -Eigen::Matrix3d(s.cwiseInverse().asDiagonal());
      Ab.block(0, 3 * j, 3, 3) = s.cwiseInverse().asDiagonal();
      addRow(Ab, s.cwiseInverse().cwiseProduct(z));
    }
  for (int i = 0; i < n; ++i) p.init.insert(L(i), Vec3(g(rng), g(rng), g(rng)) * 10.0);
  p.solution = (A.transpose() * A).ldlt().solve(A.transpose() * b);
  return p;
}

}  // namespace

TEST_CASE("Every method reaches the closed-form optimum of a linear problem", "[optimizer]") {
  for (int n : {5, 120}) {  // dense path and CHOLMOD path
    const LinearProblem lp = makeLinearProblem(n, 7);
    for (OptimizerMethod m : kMethods) {
      OptimizerParams params;
      params.method = m;
      params.max_iterations = 200;
      params.relative_error_tol = 1e-14;  // an ill-conditioned chain: stop only at the optimum
      const OptimizerResult r = optimize(lp.graph, lp.init, params);
      INFO(toString(m) << " n=" << n << " " << r.termination << " " << r.linear_solver);
      CHECK(r.converged);
      for (int i = 0; i < n; ++i) CHECK((r.values.at<Vec3>(L(i)) - lp.solution.segment<3>(3 * i)).norm() < 1e-6);
      if (m == OptimizerMethod::kGaussNewton) CHECK(r.iterations <= 2);  // exact in one step
    }
  }
}

TEST_CASE("Orderings and linear solvers agree", "[optimizer]") {
  const LinearProblem lp = makeLinearProblem(60, 3);
  for (auto ordering : {OrderingMethod::kAmd, OrderingMethod::kColamd, OrderingMethod::kMetis, OrderingMethod::kNatural})
    for (auto type : {LinearSolverType::kCholmodSupernodal, LinearSolverType::kCholmodSimplicial, LinearSolverType::kDense}) {
      OptimizerParams params;
      params.method = OptimizerMethod::kGaussNewton;
      params.linear_solver.ordering = ordering;
      params.linear_solver.type = type;
      const OptimizerResult r = optimize(lp.graph, lp.init, params);
      for (int i = 0; i < 60; ++i) CHECK((r.values.at<Vec3>(L(i)) - lp.solution.segment<3>(3 * i)).norm() < 1e-6);
    }
}

TEST_CASE("A graph of unary factors only is solved with every ordering and solver", "[optimizer]") {
  // No factor couples two variables: the variable graph has no edge, the normal equations are
  // block diagonal and every ordering is fill-free. 5 variables take the dense path, 150 CHOLMOD's.
  for (int n : {5, 150}) {
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 1.0);
    FactorGraph graph;
    Values init;
    std::vector<Vec3> z;
    for (int i = 0; i < n; ++i) {
      z.emplace_back(g(rng), g(rng), g(rng));
      graph.emplace<PriorFactor<Vec3>>(L(i), z.back(), NoiseModel::isotropic(3, 0.1 + 0.01 * i));
      init.insert(L(i), Vec3(g(rng), g(rng), g(rng)));
    }
    for (auto ordering :
         {OrderingMethod::kAmd, OrderingMethod::kColamd, OrderingMethod::kMetis, OrderingMethod::kNatural})
      for (auto type :
           {LinearSolverType::kAuto, LinearSolverType::kCholmodSupernodal, LinearSolverType::kDense}) {
        OptimizerParams params;
        params.method = OptimizerMethod::kGaussNewton;
        params.linear_solver.ordering = ordering;
        params.linear_solver.type = type;
        const OptimizerResult r = optimize(graph, init, params);
        INFO("n=" << n << " ordering " << static_cast<int>(ordering) << " " << r.linear_solver);
        for (int i = 0; i < n; ++i) CHECK((r.values.at<Vec3>(L(i)) - z[i]).norm() < 1e-9);
      }
  }
}

TEST_CASE("A noise-free SE3 pose loop is recovered exactly from a perturbed guess", "[optimizer]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<SE3> truth;
  for (int i = 0; i < 40; ++i) {
    const double a = 2 * M_PI * i / 40.0;
    truth.emplace_back(SO3::exp(Vector3(0.1 * std::sin(a), 0.2, a)), Vector3(5 * std::cos(a), 5 * std::sin(a), 0.3 * i));
  }
  FactorGraph graph;
  const NoiseModel noise = NoiseModel::diagonal((Vector6() << 0.01, 0.01, 0.01, 0.1, 0.1, 0.1).finished());
  for (int i = 0; i < 40; ++i)
    for (int j : {i + 1, i + 5})
      if (j < 40) graph.emplace<BetweenFactor<SE3>>(X(i), X(j), truth[i].inverse() * truth[j], noise);
  Values init;
  for (int i = 0; i < 40; ++i) {
    Vector6 d;
    for (int k = 0; k < 6; ++k) d(k) = 0.1 * g(rng);
    init.insert(X(i), i == 0 ? truth[0] : truth[i].retract(d));
  }
  for (OptimizerMethod m : kMethods) {
    OptimizerParams params;
    params.method = m;
    params.fixed = {X(0)};
    const OptimizerResult r = optimize(graph, init, params);
    INFO(toString(m) << ": " << r.termination);
    CHECK(r.final_error < 1e-12);
    CHECK(r.final_error < r.initial_error);
    for (int i = 0; i < 40; ++i) CHECK(r.values.at<SE3>(X(i)).isApprox(truth[i], 1e-6));
  }
}

TEST_CASE("Robust kernels downweight an outlier loop closure", "[optimizer]") {
  FactorGraph graph;
  graph.emplace<PriorFactor<SE2>>(X(0), SE2(), NoiseModel::isotropic(3, 0.01));
  for (int i = 0; i < 10; ++i)
    graph.emplace<BetweenFactor<SE2>>(X(i), X(i + 1), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.05));
  // A wrong loop closure, robustified.
  graph.emplace<BetweenFactor<SE2>>(X(0), X(10), SE2(2, 3, 1),
                                    NoiseModel::isotropic(3, 0.05).robust(RobustKernel::cauchy(1.0)));
  Values init;
  for (int i = 0; i <= 10; ++i) init.insert(X(i), SE2(i * 1.0, 0.0, 0.0));
  const OptimizerResult r = optimize(graph, init);
  CHECK(r.values.at<SE2>(X(10)).x() == Approx(10.0).margin(0.05));
}

TEST_CASE("Under-constrained problems name the unconstrained variables", "[optimizer]") {
  FactorGraph graph;
  graph.emplace<PriorFactor<SE2>>(X(0), SE2(), NoiseModel::isotropic(3, 0.1));
  graph.emplace<BetweenFactor<SE2>>(X(0), X(1), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  // x7–x8–x9 hang together but nothing ties them to x0.
  graph.emplace<BetweenFactor<SE2>>(X(7), X(8), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  graph.emplace<BetweenFactor<SE2>>(X(8), X(9), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  Values init;
  for (int i : {0, 1, 7, 8, 9}) init.insert(X(i), SE2(i, 0, 0));
  for (OptimizerMethod m : kMethods) {
    OptimizerParams params;
    params.method = m;
    try {
      optimize(graph, init, params);
      FAIL("expected UnderconstrainedError");
    } catch (const UnderconstrainedError& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find("x7") != std::string::npos);
      CHECK(what.find("x9") != std::string::npos);
      CHECK(what.find("x1,") == std::string::npos);
      CHECK(e.keys() == std::vector<Key>{X(7), X(8), X(9)});
    }
  }
  // A variable no factor touches.
  init.insert(L(3), Vec3(0, 0, 0));
  FactorGraph anchored;
  anchored.emplace<PriorFactor<SE2>>(X(0), SE2(), NoiseModel::isotropic(3, 0.1));
  Values two;
  two.insert(X(0), SE2());
  two.insert(L(3), Vec3(0, 0, 0));
  CHECK_THROWS_WITH(optimize(anchored, two), Catch::Contains("l3"));
  // A factor on a variable without a value.
  anchored.emplace<PriorFactor<SE2>>(X(5), SE2(), NoiseModel::isotropic(3, 0.1));
  CHECK_THROWS_WITH(optimize(anchored, two), Catch::Contains("x5") && Catch::Contains("no value"));
}

TEST_CASE("A rank-deficient variable with factors is named", "[optimizer]") {
  // A point constrained only along x: y and z are free.
  struct AlongX final : NoiseModelFactor<1, Vec3> {
    AlongX() : NoiseModelFactor(NoiseModel::unit(1), {L(4)}) {}
    Residual evaluate(const Vec3& p, Jacobian<Vec3>* H) const override {
      if (H) *H << 1, 0, 0;
      return Residual(p.x() - 1.0);
    }
  };
  FactorGraph graph;
  graph.emplace<AlongX>();
  Values v;
  v.insert(L(4), Vec3(0, 0, 0));
  CHECK_THROWS_WITH(optimize(graph, v), Catch::Contains("l4"));
}

#include <strata/core/marginals.hpp>

TEST_CASE("Marginal covariances equal the blocks of the dense inverse Hessian", "[marginals]") {
  for (int n : {6, 90}) {  // dense path and CHOLMOD path
    const LinearProblem lp = makeLinearProblem(n, 21);
    Values at = lp.init;
    const Marginals m(lp.graph, at);
    // Dense H from the stacked whitened Jacobian.
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(0, 3 * n);
    for (const auto& f : lp.graph) {
      LinearizedFactor lin;
      f->linearize(at, lin);
      Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(lin.A.rows(), 3 * n);
      int col = 0;
      for (Key k : f->keys()) {
        rows.middleCols(3 * keyIndex(k), 3) = lin.A.middleCols(col, 3);
        col += 3;
      }
      J.conservativeResize(J.rows() + rows.rows(), Eigen::NoChange);
      J.bottomRows(rows.rows()) = rows;
    }
    const Eigen::MatrixXd cov = (J.transpose() * J).inverse();
    const int a = 1, b = n - 2;
    CHECK((m.covariance(L(a)) - cov.block(3 * a, 3 * a, 3, 3)).norm() < 1e-9 * cov.norm());
    const Eigen::MatrixXd joint = m.jointCovariance({L(b), L(a)});
    CHECK((joint.block(0, 3, 3, 3) - cov.block(3 * b, 3 * a, 3, 3)).norm() < 1e-9 * cov.norm());
    CHECK((m.information({L(a)}) * m.covariance(L(a)) - Eigen::Matrix3d::Identity()).norm() < 1e-8);
  }
}

TEST_CASE("A prior alone gives its own covariance; an unconstrained graph is refused", "[marginals]") {
  FactorGraph graph;
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity() * 0.04;
  S(0, 1) = S(1, 0) = 0.01;
  graph.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::covariance(S));
  Values v;
  v.insert(X(0), SE3());
  CHECK((Marginals(graph, v).covariance(X(0)) - S).norm() < 1e-12);
  FactorGraph loose;
  loose.emplace<BetweenFactor<SE3>>(X(0), X(1), SE3(), NoiseModel::isotropic(6, 0.1));
  v.insert(X(1), SE3());
  CHECK_THROWS_AS(Marginals(loose, v), UnderconstrainedError);
  // Asking for a fixed variable's marginal names it.
  FactorGraph two = graph;
  two.emplace<BetweenFactor<SE3>>(X(0), X(1), SE3(), NoiseModel::isotropic(6, 0.1));
  CHECK_THROWS_WITH(Marginals(two, v, {X(0)}).covariance(X(0)), Catch::Contains("x0"));
}
