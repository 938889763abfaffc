// LinearizedPriorFactor (Jacobians, square root of the information) and marginalize() (Schur
// complement against an independent sparse-Cholesky marginal, exactness on linear problems).
#include <catch2/catch.hpp>
#include <random>
#include <set>
#include <strata/core/errors.hpp>
#include <strata/core/marginalization.hpp>
#include <strata/core/marginals.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/se2.hpp>
#include <strata/core/se3.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/prior_factor.hpp>

#include "jacobian_check.hpp"

using namespace strata;

namespace {

Eigen::VectorXd randomVector(std::mt19937& rng, int n, double sigma) {
  std::normal_distribution<double> g(0.0, sigma);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = g(rng);
  return v;
}

Eigen::MatrixXd randomInformation(std::mt19937& rng, int n, int rank) {
  Eigen::MatrixXd J(rank, n);
  for (int i = 0; i < rank; ++i) J.row(i) = randomVector(rng, n, 1.0).transpose();
  return J.transpose() * J;
}

// One variable of each chart the factor knows: SE3, SO3, SE2, Vector3, double (dimension 16).
Values mixedValues(std::mt19937& rng) {
  Values v;
  v.insert(X(0), SE3::exp(Vector6(randomVector(rng, 6, 0.8))));
  v.insert(X(1), SO3::exp(Vector3(randomVector(rng, 3, 0.8))));
  v.insert(X(2), SE2::exp(Eigen::Vector3d(randomVector(rng, 3, 0.8))));
  v.insert(V(0), Vector3(randomVector(rng, 3, 1.0)));
  v.insert(D(0), 0.7);
  return v;
}
const std::vector<Key> kMixedKeys = {X(0), X(1), X(2), V(0), D(0)};

Values perturbed(const Values& v, std::mt19937& rng, double sigma) {
  Values out = v;
  for (Key k : out.keys()) {
    const Eigen::VectorXd d = randomVector(rng, out.dim(k), sigma);
    out.retractInPlace(k, d.data());
  }
  return out;
}

// A small random SE3 pose graph: a chain, random extra edges and a prior on every pose, so that
// any subset of poses together with its blanket has a positive-definite information.
struct PoseProblem {
  FactorGraph graph;
  Values values;
};
PoseProblem randomPoseProblem(std::mt19937& rng, int n) {
  PoseProblem p;
  std::vector<SE3> truth;
  for (int i = 0; i < n; ++i) truth.push_back(SE3::exp(Vector6(randomVector(rng, 6, 1.0))));
  for (int i = 0; i < n; ++i) {
    p.graph.emplace<PriorFactor<SE3>>(X(i), truth[i], NoiseModel::isotropic(6, 0.5));
    p.values.insert(X(i), truth[i].retract(Vector6(randomVector(rng, 6, 0.1))));
  }
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::set<std::pair<int, int>> edges;
  for (int i = 0; i + 1 < n; ++i) edges.insert({i, i + 1});
  for (int e = 0; e < n; ++e) {
    const int a = pick(rng), b = pick(rng);
    if (a != b) edges.insert({std::min(a, b), std::max(a, b)});
  }
  for (auto [a, b] : edges) {
    const SE3 z = (truth[a].inverse() * truth[b]).retract(Vector6(randomVector(rng, 6, 0.05)));
    p.graph.emplace<BetweenFactor<SE3>>(
        X(a), X(b), z, NoiseModel::diagonal(randomVector(rng, 6, 0.1).cwiseAbs().array() + 0.05));
  }
  return p;
}

FactorGraph factorsTouching(const FactorGraph& graph, const std::set<Key>& keys) {
  FactorGraph out;
  for (const auto& f : graph)
    if (std::any_of(f->keys().begin(), f->keys().end(), [&](Key k) { return keys.count(k) > 0; })) out.add(f);
  return out;
}

// The variables `graph` touches (the solvers make every variable of the values an unknown).
Values restrictedTo(const FactorGraph& graph, const Values& values) {
  Values out = values;
  const std::vector<Key> used = graph.keys();
  for (Key k : values.keys())
    if (!std::binary_search(used.begin(), used.end(), k)) out.erase(k);
  return out;
}

double relativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

}  // namespace

TEST_CASE("LinearizedPriorFactor Jacobians match numerical differences on every chart") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Values xbar = mixedValues(rng);
    const Eigen::MatrixXd H = randomInformation(rng, 16, 20);
    const Eigen::VectorXd g = randomVector(rng, 16, 1.0);
    const LinearizedPriorFactor f(kMixedKeys, xbar, H, g);
    // Far from the linearisation point, where the chart Jacobians are far from identity.
    const Values x = perturbed(xbar, rng, 0.6);
    const auto check = testing::checkFactorJacobians(f, x);
    INFO(check.report);
    CHECK(check.ok);
    LinearizedFactor lin;
    const double cost = f.linearize(x, lin);
    CHECK(cost == Approx(f.error(x)).epsilon(1e-12));
  }
}

TEST_CASE("LinearizedPriorFactor is the quadratic model H, g at its linearisation point") {
  std::mt19937 rng(11);
  const Values xbar = mixedValues(rng);
  const Eigen::MatrixXd H = randomInformation(rng, 16, 20);
  const Eigen::VectorXd g = randomVector(rng, 16, 1.0);
  const LinearizedPriorFactor f(kMixedKeys, xbar, H, g);
  LinearizedFactor lin;
  f.linearize(xbar, lin);
  CHECK(f.dim() == 16);
  CHECK(relativeDifference(lin.A.transpose() * lin.A, H) < 1e-10);
  CHECK(relativeDifference(lin.A.transpose() * lin.b, g) < 1e-10);
  // Cost along a small step δ: ½δᵀHδ + gᵀδ + ½‖r₀‖², to second order in the chart.
  const Eigen::VectorXd delta = randomVector(rng, 16, 1e-4);
  Values x = xbar;
  int o = 0;
  for (Key k : kMixedKeys) x.retractInPlace(k, delta.data() + o), o += x.dim(k);
  const double model = 0.5 * delta.dot(H * delta) + g.dot(delta) + 0.5 * lin.b.squaredNorm();
  CHECK(f.error(x) == Approx(model).epsilon(1e-7));
}

TEST_CASE("LinearizedPriorFactor drops the null space of a rank-deficient information") {
  std::mt19937 rng(3);
  Values xbar;
  xbar.insert(X(0), SE3::exp(Vector6(randomVector(rng, 6, 1.0))));
  xbar.insert(X(1), SE3::exp(Vector6(randomVector(rng, 6, 1.0))));
  const Eigen::MatrixXd H = randomInformation(rng, 12, 6);   // a gauge: rank 6 of 12
  const Eigen::VectorXd g = H * randomVector(rng, 12, 1.0);  // g in the range of H
  const LinearizedPriorFactor f({X(0), X(1)}, xbar, H, g);
  CHECK(f.dim() == 6);
  CHECK(relativeDifference(f.information(), H) < 1e-9);
  CHECK(relativeDifference(f.gradient(), g) < 1e-9);
  CHECK(testing::checkFactorJacobians(f, perturbed(xbar, rng, 0.3)).ok);
}

TEST_CASE("LinearizedPriorFactor rejects bad sizes and missing variables") {
  std::mt19937 rng(5);
  const Values xbar = mixedValues(rng);
  const Eigen::MatrixXd H = randomInformation(rng, 16, 20);
  CHECK_THROWS_AS(LinearizedPriorFactor(kMixedKeys, xbar, H.topLeftCorner(15, 15), Eigen::VectorXd::Zero(15)),
                  std::invalid_argument);
  CHECK_THROWS_AS(
      LinearizedPriorFactor({X(0), X(7)}, xbar, Eigen::MatrixXd::Identity(12, 12), Eigen::VectorXd::Zero(12)),
      ValuesError);
  Eigen::MatrixXd nan = H;
  nan(2, 3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(LinearizedPriorFactor(kMixedKeys, xbar, nan, Eigen::VectorXd::Zero(16)),
                  std::invalid_argument);
}

TEST_CASE("marginal prior equals the Schur complement of the dense information, any variables") {
  std::mt19937 rng(2026);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 8;
    PoseProblem p = randomPoseProblem(rng, n);
    // Random subsets: interior poses of the chain and loop members, not only leaves.
    std::vector<Key> removed;
    for (int i = 0; i < n; ++i)
      if (rng() % 3 == 0) removed.push_back(X(i));
    if (removed.empty()) removed.push_back(X(n / 2));
    if (static_cast<int>(removed.size()) == n) removed.pop_back();
    const MarginalizationResult m = marginalize(p.graph, p.values, removed);
    REQUIRE(m.prior);

    // Reference: the marginal information of the blanket under the factors touching the removed
    // variables, from Marginals (sparse Cholesky, inverse of the joint covariance): by the block
    // inverse formula it is H_bb − H_bm H_mm⁻¹ H_mb.
    const FactorGraph involved = factorsTouching(p.graph, std::set<Key>(removed.begin(), removed.end()));
    const Values involved_values = restrictedTo(involved, p.values);
    const Marginals marginals(involved, involved_values);
    const Eigen::MatrixXd expected = marginals.information(m.blanket);
    INFO("trial " << trial << ", removed " << removed.size() << ", blanket " << m.blanket.size());
    CHECK(relativeDifference(m.prior->information(), expected) < 1e-8);
    CHECK(m.factors_removed == static_cast<int>(involved.size()));
    CHECK(m.graph.size() == p.graph.size() - involved.size() + 1);
    for (const auto& f : m.graph)
      for (Key k : f->keys()) CHECK(std::find(removed.begin(), removed.end(), k) == removed.end());
  }
}

TEST_CASE("on a linear problem the marginal prior is the cost minimised over the removed variables") {
  // f*(B) = min_M f(M, B) is exactly quadratic here, so f*(B₁) − f*(B₂) = prior(B₁) − prior(B₂).
  std::mt19937 rng(99);
  const int n = 7;
  FactorGraph graph;
  Values values;
  for (int i = 0; i < n; ++i) {
    values.insert(L(i), Vector3(randomVector(rng, 3, 1.0)));
    if (i % 3 == 0)
      graph.emplace<PriorFactor<Vector3>>(L(i), Vector3(randomVector(rng, 3, 1.0)),
                                          NoiseModel::isotropic(3, 0.7));
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (j == i + 1 || rng() % 4 == 0)
        graph.emplace<BetweenFactor<Vector3>>(
            L(i), L(j), Vector3(randomVector(rng, 3, 1.0)),
            NoiseModel::diagonal(randomVector(rng, 3, 0.3).cwiseAbs().array() + 0.1));
  const std::vector<Key> removed = {L(2), L(3), L(5)};
  const MarginalizationResult m = marginalize(graph, values, removed);
  REQUIRE(m.prior);
  const FactorGraph involved = factorsTouching(graph, {removed.begin(), removed.end()});

  auto minimisedCost = [&](const Values& at) {
    OptimizerParams params;
    params.method = OptimizerMethod::kGaussNewton;
    params.fixed.insert(m.blanket.begin(), m.blanket.end());
    return optimize(involved, restrictedTo(involved, at), params).final_error;
  };
  const Values b1 = perturbed(values, rng, 0.5), b2 = perturbed(values, rng, 0.5);
  const double expected = minimisedCost(b1) - minimisedCost(b2);
  CHECK(m.prior->error(b1) - m.prior->error(b2) == Approx(expected).epsilon(1e-8).margin(1e-9));
}

TEST_CASE("marginalize names a variable that is absent or unconstrained") {
  std::mt19937 rng(1);
  PoseProblem p = randomPoseProblem(rng, 4);
  try {
    marginalize(p.graph, p.values, {X(1), X(42)});
    FAIL("no exception");
  } catch (const ValuesError& e) {
    CHECK(std::string(e.what()).find(keyName(X(42))) != std::string::npos);
  }
  p.values.insert(L(0), Vector3(0, 0, 0));  // a variable no factor touches
  try {
    marginalize(p.graph, p.values, {L(0)});
    FAIL("no exception");
  } catch (const ValuesError& e) {
    CHECK(std::string(e.what()).find(keyName(L(0))) != std::string::npos);
  }
}

TEST_CASE("marginalising a whole connected component leaves no prior") {
  std::mt19937 rng(4);
  PoseProblem p = randomPoseProblem(rng, 3);
  const MarginalizationResult m = marginalize(p.graph, p.values, {X(0), X(1), X(2)});
  CHECK(!m.prior);
  CHECK(m.blanket.empty());
  CHECK(m.graph.empty());
}
