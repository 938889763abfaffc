// A synthetic SE3 odometry stream for the fixed-lag smoother tests and benchmark.
#pragma once

#include <deque>
#include <random>

#include <strata/core/factor_graph.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/values.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/position_prior_factor.hpp>
#include <strata/factors/prior_factor.hpp>

namespace strata::testing {

// A synthetic SE3 trajectory step: new pose i with odometry from i − 1, a loop-like edge to i − 3
// every 4th step, and a position fix every 5th step. Measurements are noisy; the guess is the
// previous estimate composed with the odometry. Only the truth the next steps need is kept (the
// newest 4 poses), so that a long run's memory is the smoother's, not the stream's.
struct Se3Stream {
  static Eigen::VectorXd gaussian(std::mt19937& rng, int n, double sigma) {
    std::normal_distribution<double> g(0.0, sigma);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = g(rng);
    return v;
  }

  std::mt19937 rng{17};
  std::deque<SE3> truth;               ///< the newest kLoopSpan + 1 true poses, truth.back() is pose i
  static constexpr int kLoopSpan = 3;  ///< a loop edge reaches back this many poses
  Vector6 motion = (Vector6() << 0.02, -0.01, 0.05, 0.5, 0.1, 0.0).finished();

  void step(int i, FactorGraph& factors, Values& values, const Values& estimate) {
    if (i == 0) {
      truth.push_back(SE3());
      factors.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 1e-3));
      values.insert(X(0), SE3().retract(Vector6(gaussian(rng, 6, 0.01))));
      return;
    }
    truth.push_back(truth.back() * SE3::exp(motion + Vector6(gaussian(rng, 6, 0.01))));
    if (truth.size() > kLoopSpan + 1) truth.pop_front();
    auto at = [&](int k) -> const SE3& { return truth[truth.size() - 1 - static_cast<std::size_t>(i - k)]; };
    auto relative = [&](int a, int b) {
      return (at(a).inverse() * at(b)).retract(Vector6(gaussian(rng, 6, 0.01)));
    };
    const SE3 odom = relative(i - 1, i);
    factors.emplace<BetweenFactor<SE3>>(X(i - 1), X(i), odom, NoiseModel::isotropic(6, 0.01));
    if (i >= kLoopSpan && i % 4 == 0)
      factors.emplace<BetweenFactor<SE3>>(X(i - kLoopSpan), X(i), relative(i - kLoopSpan, i),
                                          NoiseModel::isotropic(6, 0.02));
    if (i % 5 == 0)
      factors.emplace<PositionPriorFactor>(X(i), Vector3(truth.back().translation() + gaussian(rng, 3, 0.1)),
                                           NoiseModel::isotropic(3, 0.1));
    values.insert(X(i), estimate.at<SE3>(X(i - 1)) * odom);
  }
};

}  // namespace strata::testing
