// FixedLagSmoother: exact on linear-Gaussian problems (marginalisation loses nothing there), equal
// to a batch solve of the window with its marginal prior on nonlinear ones, windows by count and
// by time, bad input, and bounded size over a long run.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <fstream>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/core/fixed_lag_smoother.hpp>
#include <strata/core/linearized_prior_factor.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/core/se3.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/position_prior_factor.hpp>
#include <strata/factors/prior_factor.hpp>

#include "se3_stream.hpp"

using namespace strata;

namespace {

Eigen::VectorXd randomVector(std::mt19937& rng, int n, double sigma) {
  std::normal_distribution<double> g(0.0, sigma);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = g(rng);
  return v;
}

/// Resident set size of this process (Linux /proc/self/statm), MiB.
double residentMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

}  // namespace

TEST_CASE("on a linear-Gaussian chain the fixed-lag estimate equals the full batch solution") {
  // Marginalisation is exact for linear factors, whatever the linearisation point: the window's
  // estimates must equal those of a batch solve over every factor ever added.
  std::mt19937 rng(42);
  FixedLagSmootherParams params;
  params.max_states = 5;
  params.optimizer.method = OptimizerMethod::kGaussNewton;  // one exact step on a linear problem
  FixedLagSmoother smoother(params);
  FactorGraph all;
  Values all_values;
  for (int i = 0; i < 40; ++i) {
    FactorGraph f;
    Values v;
    v.insert(L(i), Vector3(randomVector(rng, 3, 5.0)));  // a poor guess: the problem is linear
    if (i == 0 || i % 7 == 0)
      f.emplace<PriorFactor<Vector3>>(L(i), Vector3(randomVector(rng, 3, 1.0)),
                                      NoiseModel::isotropic(3, 0.5));
    if (i > 0)
      f.emplace<BetweenFactor<Vector3>>(L(i - 1), L(i), Vector3(randomVector(rng, 3, 1.0)),
                                        NoiseModel::diagonal(Eigen::Vector3d(0.1, 0.2, 0.3)));
    if (i > 2 && i % 3 == 0)
      f.emplace<BetweenFactor<Vector3>>(L(i - 3), L(i), Vector3(randomVector(rng, 3, 1.0)),
                                        NoiseModel::isotropic(3, 0.4));
    const FixedLagUpdateResult r = smoother.update(f, v);
    all.add(f);
    all_values.insert(v);
    CHECK(r.num_variables == std::min(i + 1, 5));

    OptimizerParams batch_params;
    batch_params.method = OptimizerMethod::kGaussNewton;
    const Values batch = optimize(all, all_values, batch_params).values;
    for (Key k : smoother.estimate().keys()) {
      INFO("step " << i << ", " << keyName(k));
      CHECK((smoother.estimate<Vector3>(k) - batch.at<Vector3>(k)).norm() < 1e-6);
    }
  }
}

TEST_CASE("fixed-lag SE3 estimates equal a batch solve of the window with its marginal prior") {
  FixedLagSmootherParams params;
  params.max_states = 6;
  params.optimizer.relative_error_tol = 1e-12;  // converged, to compare with the reference
  FixedLagSmoother smoother(params);
  testing::Se3Stream stream;
  FactorGraph added;  // every factor given to the smoother, to rebuild the window independently
  std::mt19937 rng(5);
  for (int i = 0; i < 30; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    const FixedLagUpdateResult r = smoother.update(f, v);
    added.add(f);
    CHECK(r.num_variables == std::min(i + 1, 6));
    if (i >= 6) CHECK(r.marginalized == std::vector<Key>{X(i - 6)});

    // Reference problem: the added factors whose variables are all in the window, plus the one
    // marginal prior, solved from a perturbed start.
    FactorGraph window;
    std::shared_ptr<const LinearizedPriorFactor> prior;
    for (const auto& fac : smoother.factors())
      if (auto p = std::dynamic_pointer_cast<const LinearizedPriorFactor>(fac)) {
        CHECK(!prior);
        prior = p;
      }
    for (const auto& fac : added)
      if (std::all_of(fac->keys().begin(), fac->keys().end(),
                      [&](Key k) { return smoother.estimate().exists(k); }))
        window.add(fac);
    if (i >= 6) {
      REQUIRE(prior);
      for (Key k : prior->keys()) CHECK(smoother.estimate().exists(k));
      window.add(std::const_pointer_cast<LinearizedPriorFactor>(prior));
    }
    CHECK(window.size() == smoother.factors().size());
    Values start = smoother.estimate();
    for (Key k : start.keys()) {
      const Eigen::VectorXd d = randomVector(rng, 6, 0.05);
      start.retractInPlace(k, d.data());
    }
    OptimizerParams batch_params;
    batch_params.relative_error_tol = 1e-12;
    const Values batch = optimize(window, start, batch_params).values;
    for (Key k : smoother.estimate().keys()) {
      INFO("step " << i << ", " << keyName(k));
      CHECK(batch.at<SE3>(k).localCoordinates(smoother.estimate<SE3>(k)).norm() < 1e-5);
    }
  }
}

// warm_start_damping only changes where each update's LM starts: both reach the same optimum, the
// warm start in fewer iterations.
TEST_CASE("a warm-started damping reaches the cold start's estimates in fewer iterations") {
  FixedLagSmootherParams cold_params;
  cold_params.max_states = 6;
  cold_params.optimizer.relative_error_tol = 1e-12;
  FixedLagSmootherParams warm_params = cold_params;
  warm_params.warm_start_damping = true;
  FixedLagSmoother cold(cold_params), warm(warm_params);
  testing::Se3Stream cold_stream, warm_stream;
  int cold_iterations = 0, warm_iterations = 0;
  for (int i = 0; i < 30; ++i) {
    FactorGraph fc, fw;
    Values vc, vw;
    cold_stream.step(i, fc, vc, cold.estimate());
    warm_stream.step(i, fw, vw, warm.estimate());
    cold_iterations += cold.update(fc, vc).iterations;
    warm_iterations += warm.update(fw, vw).iterations;
    for (Key k : cold.estimate().keys()) {
      INFO("step " << i << ", " << keyName(k));
      CHECK(cold.estimate<SE3>(k).localCoordinates(warm.estimate<SE3>(k)).norm() < 1e-5);
    }
  }
  INFO("LM iterations over 30 updates: cold " << cold_iterations << ", warm " << warm_iterations);
  CHECK(warm_iterations < cold_iterations);
}

TEST_CASE("fixed-lag window by time keeps the variables within the lag of the newest stamp") {
  FixedLagSmootherParams params;
  params.lag_ns = 450'000'000;  // 0.45 s at 10 Hz: five states
  FixedLagSmoother smoother(params);
  testing::Se3Stream stream;
  for (int i = 0; i < 25; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    const std::int64_t t = 1'000'000'000 + std::int64_t{i} * 100'000'000;
    const FixedLagUpdateResult r = smoother.update(f, v, {{X(i), t}});
    CHECK(r.num_variables == std::min(i + 1, 5));
    for (const auto& [k, stamp] : smoother.timestamps()) CHECK(stamp >= t - params.lag_ns);
    CHECK(smoother.estimate().exists(X(i)));
  }
}

TEST_CASE("a first update of priors alone (no factor coupling two variables) is solved") {
  // An estimator's start: priors on its first state's pose, velocity and bias, before any factor
  // ties them to the next state. The later factors then join them.
  FixedLagSmootherParams params;
  params.max_states = 3;
  FixedLagSmoother smoother(params);
  const SE3 x0 = SE3::exp((Vector6() << 0.1, -0.2, 0.3, 1.0, 2.0, 3.0).finished());
  const Vector3 v0(0.5, -0.5, 0.1);
  FactorGraph priors;
  priors.emplace<PriorFactor<SE3>>(X(0), x0, NoiseModel::isotropic(6, 1e-3));
  priors.emplace<PriorFactor<Vector3>>(V(0), v0, NoiseModel::isotropic(3, 1e-2));
  Values guess;
  guess.insert(X(0), x0.retract(Vector6::Constant(0.05)));
  guess.insert(V(0), Vector3::Zero());
  const FixedLagUpdateResult r = smoother.update(priors, guess);
  CHECK(r.num_variables == 2);
  // At the priors, up to where LM's default tolerances stop it (1e-4 of the σ).
  CHECK(smoother.estimate<SE3>(X(0)).localCoordinates(x0).norm() < 1e-7);
  CHECK((smoother.estimate<Vector3>(V(0)) - v0).norm() < 1e-6);
  FactorGraph next;
  const SE3 step = SE3::exp((Vector6() << 0.0, 0.0, 0.1, 1.0, 0.0, 0.0).finished());
  next.emplace<BetweenFactor<SE3>>(X(0), X(1), step, NoiseModel::isotropic(6, 1e-2));
  Values v1;
  v1.insert(X(1), x0);
  smoother.update(next, v1);
  CHECK(smoother.estimate<SE3>(X(1)).localCoordinates(x0 * step).norm() < 1e-6);
}

TEST_CASE("fixed-lag smoother rejects bad input and stays unchanged") {
  CHECK_THROWS_AS(FixedLagSmoother(FixedLagSmootherParams{}), std::invalid_argument);
  FixedLagSmootherParams params;
  params.max_states = 3;
  FixedLagSmoother smoother(params);
  testing::Se3Stream stream;
  for (int i = 0; i < 6; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    smoother.update(f, v);
  }
  const std::size_t factors_before = smoother.factors().size();
  const SE3 x5 = smoother.estimate<SE3>(X(5));

  FactorGraph stale;  // X(0) left the window
  stale.emplace<BetweenFactor<SE3>>(X(0), X(5), SE3(), NoiseModel::isotropic(6, 0.1));
  try {
    smoother.update(stale, Values{});
    FAIL("no exception");
  } catch (const ValuesError& e) {
    CHECK(std::string(e.what()).find(keyName(X(0))) != std::string::npos);
  }
  Values duplicate;
  duplicate.insert(X(5), SE3());
  CHECK_THROWS_AS(smoother.update(FactorGraph{}, duplicate), ValuesError);
  CHECK_THROWS_AS(smoother.update(FactorGraph{}, Values{}, {{X(9), 3}}), ValuesError);
  // An unconstrained new variable makes the optimiser throw; the window must be as before.
  FactorGraph loose;
  loose.emplace<BetweenFactor<SE3>>(X(7), X(8), SE3(), NoiseModel::isotropic(6, 0.1));
  Values loose_values;
  loose_values.insert(X(7), SE3());
  loose_values.insert(X(8), SE3());
  CHECK_THROWS_AS(smoother.update(loose, loose_values), UnderconstrainedError);
  CHECK(smoother.factors().size() == factors_before);
  CHECK(smoother.estimate().size() == 3);
  CHECK(smoother.estimate<SE3>(X(5)).isApprox(x5));
}

// ASan holds freed memory in a quarantine (256 MiB by default), so resident memory grows with the
// allocations made, not with what is kept: the memory bound means nothing in that build.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

TEST_CASE("a 100000-step fixed-lag run keeps the window, its factors and the memory bounded",
          "[sanitizer_slow]") {
  FixedLagSmootherParams params;
  params.max_states = 10;
  FixedLagSmoother smoother(params);
  testing::Se3Stream stream;
  int max_vars = 0, max_factors = 0, max_prior_dim = 0;
  double rss_at_10k = 0.0;
  constexpr int kSteps = 100000;
  for (int i = 0; i < kSteps; ++i) {
    FactorGraph f;
    Values v;
    stream.step(i, f, v, smoother.estimate());
    const FixedLagUpdateResult r = smoother.update(f, v);
    max_vars = std::max(max_vars, r.num_variables);
    max_factors = std::max(max_factors, r.num_factors);
    max_prior_dim = std::max(max_prior_dim, r.prior_dim);
    if (i == 10000) rss_at_10k = residentMiB();
  }
  // Memory: the smoother holds a window and the stream only its newest poses, so nothing may grow
  // per step. Keeping one SE3 (56 bytes) per step from 10 000 to 100 000 would grow resident memory
  // by 4.8 MiB; the bound is a fifth of that. (The per-update time is measured flat by the
  // fixed-lag benchmark; tests assert no timings.)
  const double growth = residentMiB() - rss_at_10k;
  const double one_se3_per_step_MiB = (kSteps - 10000) * sizeof(SE3) / (1024.0 * 1024.0);
  INFO("resident memory grew by " << growth << " MiB from step 10000 to " << kSteps);
  if (kAddressSanitizer)
    WARN("resident memory not checked under ASan: its quarantine keeps freed blocks resident");
  else
    CHECK(growth < 0.2 * one_se3_per_step_MiB);
  CHECK(max_vars == 10);
  // Per state at most odometry, one loop edge and one position fix, plus the one marginal prior.
  CHECK(max_factors <= 3 * 10 + 1);
  // The prior is on the blanket of the oldest states: at most the 3 poses a loop edge reaches.
  CHECK(max_prior_dim <= 18);
  // The estimate stays near the truth (position fixes bound the drift).
  const SE3 last = smoother.estimate<SE3>(X(kSteps - 1));
  CHECK((last.translation() - stream.truth.back().translation()).norm() < 1.0);
}
