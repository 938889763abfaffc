// IncrementalSmoother: exact on linear-Gaussian problems whatever the order of the updates, the
// batch optimum on nonlinear ones, marginal covariances equal to the dense inverse of the
// Hessian, factor removal, robustness to a poor guess, errors that name the variable (and leave
// the smoother as it was), and the one-pose-at-a-time replay of the real pose graphs within 1 %
// of the batch optimiser.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/core/incremental_smoother.hpp>
#include <strata/core/marginals.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/se3.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <strata/frontends/datasets/pose_graph_replay.hpp>
#include <strata/factors/position_prior_factor.hpp>
#include <strata/factors/prior_factor.hpp>

#include "se3_stream.hpp"
#include "test_data.hpp"

using namespace strata;

namespace {

Eigen::VectorXd randomVector(std::mt19937& rng, int n, double sigma) {
  return testing::Se3Stream::gaussian(rng, n, sigma);
}

OptimizerResult batchSolve(const FactorGraph& graph, const Values& initial) {
  OptimizerParams p;
  p.relative_error_tol = 1e-12;
  p.absolute_error_tol = 0.0;
  p.step_tol = 1e-12;
  p.gradient_tol = 1e-12;
  return optimize(graph, initial, p);
}

/// Largest tangent difference between two estimates over the keys of `a`.
double maxDifference(const Values& a, const Values& b) {
  double m = 0.0;
  for (Key k : a.keys()) {
    Eigen::VectorXd d(a.dim(k));
    a.local(k, b, d.data());
    m = std::max(m, d.cwiseAbs().maxCoeff());
  }
  return m;
}

/// A random linear-Gaussian problem on Vector3 landmarks: a prior on the first, a chain, and
/// random extra edges (loops) to earlier variables, fed one variable per update.
struct LinearProblem {
  std::vector<FactorGraph> steps;
  std::vector<Values> values;
  FactorGraph all;
  Values all_values;
  LinearProblem(int n, unsigned seed) {
    std::mt19937 rng(seed);
    for (int i = 0; i < n; ++i) {
      FactorGraph f;
      Values v;
      v.insert(L(i), Vector3(randomVector(rng, 3, 10.0)));  // far from the solution: linear anyway
      if (i == 0) f.emplace<PriorFactor<Vector3>>(L(0), Vector3::Zero(), NoiseModel::isotropic(3, 0.1));
      if (i > 0)
        f.emplace<BetweenFactor<Vector3>>(L(i - 1), L(i), Vector3(randomVector(rng, 3, 1.0)),
                                          NoiseModel::diagonal(Eigen::Vector3d(0.1, 0.2, 0.3)));
      if (i > 3 && rng() % 3 == 0) {
        const int j = static_cast<int>(rng() % static_cast<unsigned>(i - 1));
        f.emplace<BetweenFactor<Vector3>>(L(j), L(i), Vector3(randomVector(rng, 3, 3.0)),
                                          NoiseModel::isotropic(3, 0.5));
      }
      steps.push_back(f);
      values.push_back(v);
      all.add(f);
      all_values.insert(v);
    }
  }
};

}  // namespace

TEST_CASE("on a linear-Gaussian problem every incremental estimate equals the batch solution") {
  // A linear problem is solved exactly by one Gauss-Newton step from any linearisation point, so
  // after each update the estimate must be the batch optimum of the factors so far, to round-off,
  // whichever variables were relinearised and however little of the tree was re-eliminated.
  const LinearProblem problem(60, 7);
  IncrementalSmootherParams params;
  params.wildfire_threshold = 0.0;  // full back-substitution: exact
  params.ordering = GENERATE(IncrementalSmootherParams::Ordering::kConstrainedAmd,
                             IncrementalSmootherParams::Ordering::kConstrainedColamd);
  IncrementalSmoother smoother(params);
  FactorGraph so_far;
  Values so_far_values;
  for (std::size_t i = 0; i < problem.steps.size(); ++i) {
    const IncrementalUpdateResult r = smoother.update(problem.steps[i], problem.values[i]);
    so_far.add(problem.steps[i]);
    so_far_values.insert(problem.values[i]);
    CHECK(r.new_factor_indices.size() == problem.steps[i].size());
    if (i % 10 == 9 || i + 1 == problem.steps.size()) {
      INFO("after update " << i);
      const Values batch = batchSolve(so_far, so_far_values).values;
      CHECK(maxDifference(batch, smoother.estimate()) < 1e-6);  // values up to ~30: round-off
    }
  }
  // Incremental: late updates re-eliminate a small part of the tree, not all of it.
  FactorGraph odometry;
  Values next;
  next.insert(L(60), Vector3(0.0, 0.0, 0.0));
  odometry.emplace<BetweenFactor<Vector3>>(L(59), L(60), Vector3(1.0, 0.0, 0.0),
                                           NoiseModel::isotropic(3, 0.1));
  const IncrementalUpdateResult r = smoother.update(odometry, next);
  CHECK(r.variables_reeliminated < 20);
  CHECK(r.variables_reeliminated >= 2);
}

TEST_CASE("the partial back-substitution stays within its threshold of the exact solution") {
  const LinearProblem problem(80, 11);
  IncrementalSmootherParams params;
  params.wildfire_threshold = 1e-3;
  IncrementalSmoother smoother(params);
  long solved = 0, total = 0;
  for (std::size_t i = 0; i < problem.steps.size(); ++i) {
    const IncrementalUpdateResult r = smoother.update(problem.steps[i], problem.values[i]);
    solved += r.variables_solved;
    total += static_cast<long>(smoother.numVariables());
  }
  const Values batch = batchSolve(problem.all, problem.all_values).values;
  // Skipped subtrees each lag by less than the threshold per update; the errors do not grow
  // without bound because every later solve of a clique is exact given its separator.
  CHECK(maxDifference(batch, smoother.estimate()) < 0.05);
  CHECK(solved < total);  // some back-substitution was skipped
}

TEST_CASE("on a nonlinear SE3 problem the incremental smoother reaches the batch optimum") {
  // With the a threshold a variable whose delta stays below it keeps its linearisation
  // point, so the estimate is near the optimum, not at it; relinearising every variable that moved
  // and solving for every change (thresholds 0) makes updates without new factors Gauss-Newton
  // iterations that converge to it.
  const double threshold = GENERATE(0.01, 0.0);
  testing::Se3Stream stream;
  IncrementalSmootherParams params;
  params.relinearize_threshold = threshold;
  params.relinearize_skip = 1;                            // the threshold alone decides
  if (threshold == 0.0) params.wildfire_threshold = 0.0;  // every change is solved for and applied
  IncrementalSmoother smoother(params);
  FactorGraph all;
  Values initial;
  for (int i = 0; i < 150; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    smoother.update(f, v);
    all.add(f);
    initial.insert(v);
  }
  const OptimizerResult batch = batchSolve(all, initial);
  INFO("threshold " << threshold << ": incremental " << smoother.error() << ", batch " << batch.final_error);
  CHECK(smoother.error() <= 1.005 * batch.final_error);
  CHECK(smoother.factors().size() == all.size());
  if (threshold == 0.0) {
    for (int k = 0; k < 10; ++k) smoother.update();
    INFO("after 10 updates without factors: " << smoother.error());
    CHECK(smoother.error() <= batch.final_error * (1.0 + 1e-9));
    CHECK(maxDifference(batch.values, smoother.estimate()) < 1e-6);
  }
}

TEST_CASE("reading the estimate one variable at a time gives the values the whole estimate holds") {
  // The estimate θ ⊕ δ is retracted on demand: a smoother read one pose per update must hold
  // exactly (bit for bit) what one read in full after every update holds, and that is θ ⊕ δ.
  testing::Se3Stream stream;
  IncrementalSmoother whole, lazy;
  std::vector<Key> keys;
  auto thetaPlusDelta = [](const IncrementalSmoother& s, Key k) {
    return s.linearizationPoint().at<SE3>(k).retract(s.delta(k));
  };
  for (int i = 0; i < 120; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, whole.estimate());
    whole.update(f, v);
    lazy.update(f, v);
    for (const auto& kv : v) keys.push_back(kv.first);
    (void)lazy.estimate<SE3>(keys.back());
    if (i % 40 == 39) {
      Values one_by_one;
      Values reference;
      for (Key k : keys) {
        one_by_one.insert(k, lazy.estimate<SE3>(k));
        reference.insert(k, thetaPlusDelta(lazy, k));
      }
      INFO("after update " << i);
      CHECK(maxDifference(one_by_one, whole.estimate()) == 0.0);
      // (Against θ ⊕ δ recomputed here, to round-off: a variable just relinearised holds θ
      // itself, and θ ⊕ 0 may differ from it in the last bit.)
      CHECK(maxDifference(one_by_one, reference) < 1e-12);
    }
  }
  CHECK(lazy.error() == whole.error());
  CHECK(maxDifference(lazy.estimate(), whole.estimate()) == 0.0);
  CHECK(lazy.contains(keys.front()));
  CHECK_FALSE(lazy.contains(X(100000)));
  CHECK_THROWS_AS(lazy.delta(X(100000)), ValuesError);
}

TEST_CASE("marginal covariances from the Bayes tree equal the dense inverse of the Hessian") {
  testing::Se3Stream stream;
  IncrementalSmoother smoother;
  FactorGraph all;
  for (int i = 0; i < 40; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    smoother.update(f, v);
    all.add(f);
  }
  // Both at the linearisation point the Bayes tree holds (each variable's own θ).
  const Marginals batch(all, smoother.linearizationPoint());
  for (int i : {0, 7, 20, 33, 39}) {
    INFO("x" << i);
    const Eigen::MatrixXd expected = batch.covariance(X(i));
    const Eigen::MatrixXd actual = smoother.marginalCovariance(X(i));
    CHECK((actual - expected).norm() <= 1e-8 * expected.norm());
  }
  CHECK_THROWS_AS(smoother.marginalCovariance(X(40)), ValuesError);
}

TEST_CASE("removing a factor gives the estimate without it") {
  const LinearProblem problem(30, 3);
  IncrementalSmootherParams params;
  params.wildfire_threshold = 0.0;
  IncrementalSmoother smoother(params);
  for (std::size_t i = 0; i < problem.steps.size(); ++i) smoother.update(problem.steps[i], problem.values[i]);
  // A wrong, confident loop edge pulls the chain; removing it must undo that exactly.
  FactorGraph wrong;
  wrong.emplace<BetweenFactor<Vector3>>(L(2), L(25), Vector3(50.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.01));
  const IncrementalUpdateResult added = smoother.update(wrong);
  REQUIRE(added.new_factor_indices.size() == 1);
  CHECK(maxDifference(batchSolve(problem.all, problem.all_values).values, smoother.estimate()) > 1.0);
  smoother.update({}, {}, added.new_factor_indices);
  CHECK(smoother.factors().size() == problem.all.size());
  CHECK(maxDifference(batchSolve(problem.all, problem.all_values).values, smoother.estimate()) < 1e-8);
  // A removed index cannot be removed again.
  CHECK_THROWS_WITH(smoother.update({}, {}, added.new_factor_indices),
                    Catch::Contains("not an active factor"));
}

TEST_CASE("from a poor initial guess on a well-posed problem the smoother does not fail") {
  // Noise-free measurements, so the optimum has zero error; every new pose's guess is off by up to
  // 1.5 rad and 3 m. Undamped Gauss-Newton on such a start can diverge; the dogleg step may not
  // make the error grow, and the carried-over rest of the step reaches the optimum.
  // With the default threshold the variables whose delta stays below 0.1 keep their linearisation
  // point, so the error ends small, not zero; relinearising all that moved reaches zero.
  const double threshold = GENERATE(0.1, 0.0);
  IncrementalSmootherParams params;
  params.relinearize_threshold = threshold;
  params.relinearize_skip = 1;  // the threshold alone decides
  if (threshold == 0.0) params.wildfire_threshold = 0.0;
  std::mt19937 rng(5);
  IncrementalSmoother smoother(params);
  std::vector<SE3> truth{SE3()};
  const Vector6 motion = (Vector6() << 0.0, 0.0, 0.3, 1.0, 0.0, 0.0).finished();
  FactorGraph first;
  first.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 1e-2));
  Values v0;
  v0.insert(X(0), SE3::exp(Vector6(randomVector(rng, 6, 0.5))));
  smoother.update(first, v0);
  for (int i = 1; i < 40; ++i) {
    truth.push_back(truth.back() * SE3::exp(motion));
    FactorGraph f;
    f.emplace<BetweenFactor<SE3>>(X(i - 1), X(i), truth[i - 1].inverse() * truth[i],
                                  NoiseModel::isotropic(6, 0.05));
    if (i >= 5 && i % 5 == 0)
      f.emplace<BetweenFactor<SE3>>(X(i - 5), X(i), truth[i - 5].inverse() * truth[i],
                                    NoiseModel::isotropic(6, 0.05));
    Vector6 wrong = randomVector(rng, 6, 1.0);
    wrong.head<3>() = wrong.head<3>().cwiseMax(-1.5).cwiseMin(1.5);
    wrong.tail<3>() *= 3.0;
    Values v;
    v.insert(X(i), truth[i] * SE3::exp(wrong));
    // The step may not make the error grow: afterwards it is at most the error before plus the
    // new factors' error at their initial guess.
    Values with_guess = smoother.estimate();
    with_guess.insert(v);
    const double bound = smoother.error() + f.error(with_guess);
    smoother.update(f, v);
    CHECK(smoother.error() <= bound * (1.0 + 1e-9) + 1e-12);
  }
  for (int k = 0; k < 30; ++k) smoother.update();
  INFO("relinearisation threshold " << threshold << ": error " << smoother.error());
  CHECK(std::isfinite(smoother.error()));
  CHECK(smoother.error() < (threshold > 0.0 ? 1e-3 : 1e-9));
}

/// x³ = 8 on the first coordinate of a point: from x = 0.3 the Gauss-Newton step overshoots to
/// x ≈ 30, where the error is far larger than at the start.
class CubeFactor : public NoiseModelFactor<1, Vector3> {
 public:
  explicit CubeFactor(Key k) : NoiseModelFactor(NoiseModel::isotropic(1, 1.0), {k}) {}
  Residual evaluate(const Vector3& p, Jacobian<Vector3>* H) const override {
    if (H) *H << 3.0 * p.x() * p.x(), 0.0, 0.0;
    return Residual(p.x() * p.x() * p.x() - 8.0);
  }
};

TEST_CASE("the dogleg evaluates the factors on large steps, however small the rest of the step") {
  // A chain of 20 converged points, then a point tied to the last by a loose edge, with a cube
  // factor whose linear model at the guess is far off. Under exact_error_step the dogleg
  // evaluates the factors on the new point (it steps by metres) and takes the model's word for
  // the old points, which step by little: it refuses the step, as when it evaluates every factor.
  // At 3 the first two steps (10 and 5) are evaluated and refused, and the third (2.5, to
  // x = 2.8, where the error is 97) is below the bound but must be evaluated all the same.
  // Taking the model's word for all factors (a bound above every step) accepts the first step.
  const double exact_error_step = GENERATE(0.0, 0.05, 3.0, 1e9);
  IncrementalSmootherParams params;
  params.exact_error_step = exact_error_step;
  params.trust_region_initial = 10.0;
  IncrementalSmoother smoother(params);
  FactorGraph first;
  first.emplace<PriorFactor<Vector3>>(L(0), Vector3::Zero(), NoiseModel::isotropic(3, 0.1));
  Values v0;
  v0.insert(L(0), Vector3(Vector3::Zero()));
  smoother.update(first, v0);
  for (int i = 1; i < 20; ++i) {
    FactorGraph f;
    f.emplace<BetweenFactor<Vector3>>(L(i - 1), L(i), Vector3(0.1, 0.0, 0.0), NoiseModel::isotropic(3, 0.1));
    Values v;
    v.insert(L(i), Vector3(0.1 * i, 0.0, 0.0));
    smoother.update(f, v);
  }
  FactorGraph f;
  f.emplace<BetweenFactor<Vector3>>(L(19), L(20), Vector3(0.0, 0.0, 0.0), NoiseModel::isotropic(3, 100.0));
  f.emplace<CubeFactor>(L(20));
  Values v;
  v.insert(L(20), Vector3(0.3, 0.0, 0.0));
  const double before = smoother.error() + f.error([&] {
    Values all = smoother.estimate();
    all.insert(v);
    return all;
  }());
  const IncrementalUpdateResult r = smoother.update(f, v);
  INFO("exact_error_step " << exact_error_step << ": " << r.trust_region_tries << " tries, radius "
                           << r.trust_region_radius << ", error " << before << " -> " << smoother.error());
  const bool evaluates = exact_error_step < 1e6;
  CHECK((r.trust_region_tries > 1) == evaluates);
  CHECK((smoother.error() <= before) == evaluates);
  // Either way the later updates reach the root, up to the linearisation kept within
  // relinearize_threshold.
  for (int k = 0; k < 60; ++k) smoother.update();
  CHECK(smoother.estimate().at<Vector3>(L(20)).x() == Approx(2.0).epsilon(1e-3));
}

TEST_CASE("a variable far past its threshold is relinearised at once, whatever relinearize_skip says") {
  // relinearize_skip 1000: no scheduled relinearisation here. x1's guess is `offset` metres from
  // where its factor puts it; the first update's step moves it by min(offset, 1 m, the initial
  // trust region). 1 m is ten times the threshold: relinearised in the next update, unless
  // relinearize_now_multiple is 0; 0.3 m is past the threshold but not far: it waits.
  struct Case {
    double offset, multiple;
    int relinearized;
  };
  const Case c = GENERATE(Case{3.0, 7.0, 1}, Case{3.0, 0.0, 0}, Case{0.3, 7.0, 0});
  IncrementalSmootherParams params;
  params.relinearize_skip = 1000;
  params.relinearize_now_multiple = c.multiple;
  IncrementalSmoother smoother(params);
  FactorGraph f;
  f.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 0.01));
  f.emplace<BetweenFactor<SE3>>(X(0), X(1), SE3(SO3(), Vector3(1.0, 0.0, 0.0)),
                                NoiseModel::isotropic(6, 0.1));
  Values v;
  v.insert(X(0), SE3());
  v.insert(X(1), SE3(SO3(), Vector3(1.0 + c.offset, 0.0, 0.0)));
  const IncrementalUpdateResult first = smoother.update(f, v);
  CHECK(first.variables_relinearized == 0);
  const double moved_to = smoother.estimate<SE3>(X(1)).translation().x();
  INFO("offset " << c.offset << " m, multiple " << c.multiple << ": first step to x = " << moved_to);
  CHECK(1.0 + c.offset - moved_to == Approx(std::min(c.offset, 1.0)));
  const IncrementalUpdateResult second = smoother.update();
  CHECK(second.variables_relinearized == c.relinearized);
  // Relinearised: the linearisation point is where the first step left the estimate.
  CHECK(smoother.linearizationPoint().at<SE3>(X(1)).translation().x() ==
        Approx(c.relinearized ? moved_to : 1.0 + c.offset));
}

TEST_CASE("a relinearisation budget bounds each update's re-elimination, and the sweeps still converge") {
  // Threshold 0: every variable that moved waits for the next sweep (every 5th update), so a
  // sweep has up to 150 variables to relinearise, and a path from an old pose to the root is
  // 20-100 variables long; a budget of 0.05 Mflop of re-elimination (the dense Cholesky flops of
  // the cliques it replaces) spreads the sweep over the following updates. Whenever more than the
  // one variable always allowed is relinearised, the cliques replaced stay within the budget.
  // Without new factors, the updates converge to the batch optimum as without a budget, only in
  // more updates (each relinearises a part of what moved).
  const double max_mflop = 0.05;
  testing::Se3Stream stream;
  IncrementalSmootherParams params;
  params.relinearize_threshold = 0.0;
  params.relinearize_skip = 5;
  params.relinearize_max_mflop = max_mflop;
  params.wildfire_threshold = 0.0;
  IncrementalSmoother smoother(params);
  FactorGraph all;
  Values initial;
  int updates = 0, continued = 0;
  double largest = 0.0;  // of the work replaced, as a fraction of the budget
  auto check = [&](const IncrementalUpdateResult& r) {
    ++updates;
    if (r.variables_relinearized > 0 && updates % params.relinearize_skip != 0) ++continued;
    if (r.variables_relinearized > 1) {
      INFO("update " << updates << ": relinearised " << r.variables_relinearized);
      CHECK(r.work_estimate_mflop <= max_mflop);
      largest = std::max(largest, r.work_estimate_mflop / max_mflop);
    }
  };
  for (int i = 0; i < 150; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    check(smoother.update(f, v));
    all.add(f);
    initial.insert(v);
  }
  // The budget did cut sweeps short (they went on between the scheduled updates) and was used.
  CHECK(continued > 50);
  CHECK(largest > 0.5);
  for (int k = 0; k < 400; ++k) check(smoother.update());
  const OptimizerResult batch = batchSolve(all, initial);
  INFO("after 400 updates without factors: " << smoother.error() << ", batch " << batch.final_error);
  CHECK(smoother.error() <= batch.final_error * (1.0 + 1e-9));
  CHECK(maxDifference(batch.values, smoother.estimate()) < 1e-6);
}

TEST_CASE("the work the budget bounds is the dense Cholesky flops of the cliques an update replaces") {
  // One pose x0 with a prior: one clique of 6 frontal dimensions and no separator. A second prior
  // on x0 replaces that clique, whose work is its Cholesky flops 6³/3 (nothing else is counted).
  // The first update replaces nothing.
  IncrementalSmoother smoother;
  FactorGraph f;
  f.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 0.1));
  Values v;
  v.insert(X(0), SE3());
  CHECK(smoother.update(f, v).work_estimate_mflop == 0.0);
  REQUIRE(smoother.numCliques() == 1);
  FactorGraph g;
  g.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 0.2));
  CHECK(smoother.update(g).work_estimate_mflop == Approx(72e-6).epsilon(1e-12));
}

TEST_CASE("the Bayes tree's stored entries and widest clique are reported") {
  // A prior on l0 and edges l0–l1, l0–l2 (3-vectors). A fill-reducing ordering eliminates a leaf
  // before the hub l0, and then the factor stores 36 entries: a clique per variable (the root
  // {l0}: 6; l1 and l2 with separator l0: 6 + 9 each), or l0 merged with the leaf eliminated last
  // (21) above the other leaf (15); no clique spans more than two variables. (The hub first would
  // make one dense clique of all three: 45.)
  IncrementalSmoother smoother;
  FactorGraph f;
  f.emplace<PriorFactor<Vector3>>(L(0), Vector3::Zero(), NoiseModel::isotropic(3, 0.1));
  f.emplace<BetweenFactor<Vector3>>(L(0), L(1), Vector3(1.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.1));
  f.emplace<BetweenFactor<Vector3>>(L(0), L(2), Vector3(0.0, 1.0, 0.0), NoiseModel::isotropic(3, 0.1));
  Values v;
  for (int i = 0; i < 3; ++i) v.insert(L(i), Vector3::Zero());
  smoother.update(f, v);
  CHECK(smoother.maxCliqueDim() == 6);
  CHECK(smoother.factorNonzeros() == 36);
}

TEST_CASE("an under-constrained update names the variable and leaves the smoother unchanged") {
  IncrementalSmoother smoother;
  FactorGraph start;
  start.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 0.1));
  Values v0;
  v0.insert(X(0), SE3());
  smoother.update(start, v0);
  const std::size_t factors_before = smoother.factors().size();

  SECTION("a position fix leaves the rotation of a new pose free") {
    FactorGraph f;
    f.emplace<PositionPriorFactor>(X(1), Vector3(1.0, 0.0, 0.0), NoiseModel::isotropic(3, 0.1));
    Values v;
    v.insert(X(1), SE3());
    try {
      smoother.update(f, v);
      FAIL("expected UnderconstrainedError");
    } catch (const UnderconstrainedError& e) {
      CHECK_THAT(e.what(), Catch::Contains("x1"));
      CHECK(e.keys() == std::vector<Key>{X(1)});
    }
  }
  SECTION("two new poses tied to each other but to nothing else: the part without a prior is named") {
    FactorGraph f;
    f.emplace<BetweenFactor<SE3>>(X(5), X(6), SE3(), NoiseModel::isotropic(6, 0.1));
    Values v;
    v.insert(X(5), SE3());
    v.insert(X(6), SE3());
    try {
      smoother.update(f, v);
      FAIL("expected UnderconstrainedError");
    } catch (const UnderconstrainedError& e) {
      CHECK_THAT(e.what(), Catch::Contains("x5") && Catch::Contains("x6") && Catch::Contains("no prior"));
    }
  }
  SECTION("a new variable without any factor") {
    Values v;
    v.insert(X(3), SE3());
    CHECK_THROWS_WITH(smoother.update({}, v), Catch::Contains("x3") && Catch::Contains("no factor"));
  }
  CHECK(smoother.numVariables() == 1);
  CHECK(smoother.factors().size() == factors_before);
  CHECK(smoother.estimate().size() == 1);
  CHECK(smoother.linearizationPoint().size() == 1);
  // And it goes on working.
  FactorGraph good;
  good.emplace<BetweenFactor<SE3>>(X(0), X(1), SE3::exp((Vector6() << 0, 0, 0, 1, 0, 0).finished()),
                                   NoiseModel::isotropic(6, 0.1));
  Values v1;
  v1.insert(X(1), SE3());
  smoother.update(good, v1);
  CHECK(smoother.estimate<SE3>(X(1)).translation().isApprox(Vector3(1.0, 0.0, 0.0), 1e-6));
}

TEST_CASE("a failed update with relinearisation and removal due restores the smoother exactly") {
  // Twin smoothers see the same updates; one also sees an update that relinearises, removes a
  // factor and then fails. Afterwards both must be identical, and stay so. (With a budget, the
  // failed update also cut a sweep short: what was left of it must be restored too.)
  IncrementalSmootherParams params;
  params.relinearize_skip = 1;
  params.relinearize_threshold = 0.0;  // every moved variable is due for relinearisation
  params.relinearize_max_mflop = GENERATE(0.0, 0.01);
  IncrementalSmoother a(params), b(params);
  testing::Se3Stream stream_a, stream_b;
  std::vector<std::size_t> odometry_indices;
  for (int i = 0; i < 25; ++i) {
    FactorGraph fa, fb;
    Values va, vb;
    stream_a.step(i, fa, va, a.estimate());
    stream_b.step(i, fb, vb, b.estimate());
    const IncrementalUpdateResult r = a.update(fa, va);
    b.update(fb, vb);
    if (i > 0) odometry_indices.push_back(r.new_factor_indices.front());
  }
  const Values estimate = a.estimate(), theta = a.linearizationPoint();
  const std::size_t cliques = a.numCliques(), factors = a.factors().size();
  FactorGraph bad;
  bad.emplace<PositionPriorFactor>(X(30), Vector3::Zero(), NoiseModel::isotropic(3, 0.1));  // rotation free
  Values v30;
  v30.insert(X(30), SE3());
  REQUIRE_THROWS_AS(a.update(bad, v30, {odometry_indices[10]}), UnderconstrainedError);
  CHECK(maxDifference(estimate, a.estimate()) == 0.0);
  CHECK(maxDifference(theta, a.linearizationPoint()) == 0.0);
  CHECK(a.numCliques() == cliques);
  CHECK(a.factors().size() == factors);
  CHECK(a.numVariables() == 25);
  for (int i = 25; i < 35; ++i) {
    FactorGraph fa, fb;
    Values va, vb;
    stream_a.step(i, fa, va, a.estimate());
    stream_b.step(i, fb, vb, b.estimate());
    a.update(fa, va);
    b.update(fb, vb);
  }
  a.update({}, {}, {odometry_indices[3]});
  b.update({}, {}, {odometry_indices[3]});
  CHECK(maxDifference(a.estimate(), b.estimate()) < 1e-12);
  CHECK(a.error() == Approx(b.error()).epsilon(1e-12));
}

TEST_CASE("bad updates are refused with the offending key, index or factor named") {
  IncrementalSmoother smoother;
  FactorGraph start;
  start.emplace<PriorFactor<Vector3>>(L(0), Vector3::Zero(), NoiseModel::isotropic(3, 1.0));
  Values v0;
  v0.insert(L(0), Vector3::Zero());
  smoother.update(start, v0);

  CHECK_THROWS_WITH(smoother.update(start, v0), Catch::Contains("l0") && Catch::Contains("exists already"));
  FactorGraph unknown;
  unknown.emplace<BetweenFactor<Vector3>>(L(0), L(9), Vector3::Zero(), NoiseModel::isotropic(3, 1.0));
  CHECK_THROWS_WITH(smoother.update(unknown), Catch::Contains("l9"));
  CHECK_THROWS_WITH(smoother.update({}, {}, {7}), Catch::Contains("7"));
  FactorGraph nan;
  nan.emplace<PriorFactor<Vector3>>(L(0), Vector3(std::nan(""), 0.0, 0.0), NoiseModel::isotropic(3, 1.0));
  CHECK_THROWS_WITH(smoother.update(nan), Catch::Contains("non-finite"));
  // A user factor whose linearisation does not match its variables is named, not read past.
  struct MisshapenFactor : Factor {
    MisshapenFactor() : Factor({L(0)}) {}
    int dim() const override { return 3; }
    double error(const Values&) const override { return 0.0; }
    double linearize(const Values&, LinearizedFactor& out) const override {
      out.A = Eigen::MatrixXd::Identity(3, 2);  // a Vector3 needs 3 columns
      out.b = Eigen::VectorXd::Zero(3);
      return 0.0;
    }
    std::string name() const override { return "MisshapenFactor"; }
  };
  FactorGraph misshapen;
  misshapen.add(std::make_shared<MisshapenFactor>());
  CHECK_THROWS_WITH(smoother.update(misshapen), Catch::Contains("MisshapenFactor") && Catch::Contains("3×2"));
  CHECK(smoother.factors().size() == 1);
  CHECK(smoother.estimate<Vector3>(L(0)).isZero());
  IncrementalSmootherParams bad;
  bad.relinearize_skip = 0;
  CHECK_THROWS_AS(IncrementalSmoother(bad), std::invalid_argument);
  IncrementalSmootherParams negative_budget;
  negative_budget.relinearize_max_mflop = -1.0;
  CHECK_THROWS_WITH(IncrementalSmoother(negative_budget), Catch::Contains("relinearize_max_mflop ≥ 0"));
  IncrementalSmootherParams nan_work;
  nan_work.relinearize_max_mflop = std::nan("");
  CHECK_THROWS_WITH(IncrementalSmoother(nan_work), Catch::Contains("relinearize_max_mflop ≥ 0"));
  IncrementalSmootherParams nan_step;
  nan_step.exact_error_step = std::nan("");
  CHECK_THROWS_WITH(IncrementalSmoother(nan_step), Catch::Contains("exact_error_step must be ≥ 0"));
}

namespace {

/// Replays a pose-graph file one pose at a time and returns the final error on the file's edges,
/// next to the batch optimiser's (chordal guess, LM, smallest id fixed: the pose_graph example).
/// The smoother runs with its default parameters.
std::pair<double, double> replayAndBatch(const std::string& path) {
  const PoseGraphFile file = readPoseGraph(path);
  datasets::PoseGraphReplay replay(file);
  IncrementalSmoother smoother;
  for (std::size_t i = 0; i < replay.numSteps(); ++i) {
    datasets::PoseGraphReplay::Step step = replay.step(i, smoother.estimate());
    smoother.update(step.factors, step.values);
  }
  const double incremental = replay.fileFactors().error(smoother.estimate());

  const Key anchor = file.poseKeys().front();
  const Values initial = chordalInitialization(file, anchor, file.initialGuess());
  OptimizerParams p;
  p.fixed = file.fixed;
  p.fixed.insert(anchor);
  const double batch = optimize(file.factors(), initial, p).final_error;
  return {incremental, batch};
}

}  // namespace

// The two replays carry [sanitizer_slow]: minutes under ASan (w20000 about 15), left out of CI's
// sanitizer run, whose other cases here cover the same code; the Release suite runs them.
TEST_CASE("sphere2500 fed one pose at a time ends within 0.5 % of the batch optimum", "[sanitizer_slow]") {
  // The issue asks for 1 %. At relinearize_skip 10 without relinearize_now_multiple it ended
  // 0.8 % above (a pose oscillated between relinearisations); the defaults end at the batch
  // optimum or below it (1134.3 against 1136.2 from the chordal guess).
  const std::string path = testing::requireData("pose_graphs/sphere2500.g2o");
  const auto [incremental, batch] = replayAndBatch(path);
  INFO("incremental " << incremental << ", batch " << batch);
  CHECK(incremental <= 1.005 * batch);
}

TEST_CASE("w20000 fed one pose at a time completes within 1 % of the batch optimum", "[sanitizer_slow]") {
  const std::string path = testing::requireData("pose_graphs/w20000.g2o");
  const auto [incremental, batch] = replayAndBatch(path);
  INFO("incremental " << incremental << ", batch " << batch);
  CHECK(incremental <= 1.01 * batch);
}

TEST_CASE("loop closures to successive earlier poses re-eliminate a short path from the root") {
  // A helix of rings: each variable is tied to the one before and to its neighbour one ring
  // earlier, as a robot circling a shaft closes a loop at every pose (sphere2500 does the same).
  // The ordering puts the variables of the new factors last and their neighbours just before
  // them, so the variable the next loop closure reaches is already near the root: over the
  // second half of 16 rings an update re-eliminates about one ring's worth of variables (30 on
  // average with CAMD, 26 with CCOLAMD; 41 when only the new factors' variables are
  // constrained, as in iSAM2). (On 50 rings of 50, CAMD's tree is the smaller: 469 k entries
  // against 497 k, 68 variables re-eliminated per late update against 77.)
  const int ring = 25, n = 16 * ring;
  IncrementalSmootherParams params;
  params.relinearize_threshold = 1e9;  // linear factors: only the structure matters here
  params.wildfire_threshold = 0.0;     // and the estimate is then exact
  params.ordering = GENERATE(IncrementalSmootherParams::Ordering::kConstrainedAmd,
                             IncrementalSmootherParams::Ordering::kConstrainedColamd);
  IncrementalSmoother smoother(params);
  std::mt19937 rng(11);
  FactorGraph all;
  Values all_values;
  double late = 0.0;
  int late_updates = 0, late_max = 0;
  for (int i = 0; i < n; ++i) {
    FactorGraph f;
    Values v;
    v.insert(L(i), Vector3(randomVector(rng, 3, 1.0)));
    if (i == 0) f.emplace<PriorFactor<Vector3>>(L(0), Vector3::Zero(), NoiseModel::isotropic(3, 0.1));
    if (i > 0)
      f.emplace<BetweenFactor<Vector3>>(L(i - 1), L(i), Vector3(1.0, 0.0, 0.0),
                                        NoiseModel::isotropic(3, 0.1));
    if (i >= ring)
      f.emplace<BetweenFactor<Vector3>>(L(i - ring), L(i), Vector3(0.0, 0.0, 1.0),
                                        NoiseModel::isotropic(3, 0.1));
    const IncrementalUpdateResult r = smoother.update(f, v);
    all.add(f);
    all_values.insert(v);
    if (i >= n / 2) {
      late += r.variables_reeliminated;
      ++late_updates;
      late_max = std::max(late_max, r.variables_reeliminated);
    }
  }
  late /= late_updates;
  INFO("re-eliminated per update over the second half: mean " << late << ", max " << late_max);
  CHECK(late <= 1.25 * ring);
  CHECK(maxDifference(batchSolve(all, all_values).values, smoother.estimate()) < 1e-6);
}
