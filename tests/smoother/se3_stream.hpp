// A synthetic SE3 odometry stream for the fixed-lag smoother tests and benchmark.
#pragma once

#include <random>
#include <vector>

#include <strata/core/factor_graph.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/values.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/position_prior_factor.hpp>
#include <strata/factors/prior_factor.hpp>

namespace strata::testing {

// A synthetic SE3 trajectory step: new pose i with odometry from i − 1, a loop-like edge to i − 3
// every 4th step, and a position fix every 5th step. Measurements are noisy; the guess is the
// previous estimate composed with the odometry.
struct Se3Stream {
  static Eigen::VectorXd gaussian(std::mt19937& rng, int n, double sigma) {
    std::normal_distribution<double> g(0.0, sigma);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = g(rng);
    return v;
  }

  std::mt19937 rng{17};
  std::vector<SE3> truth;
  Vector6 motion = (Vector6() << 0.02, -0.01, 0.05, 0.5, 0.1, 0.0).finished();

  void step(int i, FactorGraph& factors, Values& values, const Values& estimate) {
    if (i == 0) {
      truth.push_back(SE3());
      factors.emplace<PriorFactor<SE3>>(X(0), SE3(), NoiseModel::isotropic(6, 1e-3));
      values.insert(X(0), SE3().retract(Vector6(gaussian(rng, 6, 0.01))));
      return;
    }
    truth.push_back(truth.back() * SE3::exp(motion + Vector6(gaussian(rng, 6, 0.01))));
    auto relative = [&](int a, int b) {
      return (truth[a].inverse() * truth[b]).retract(Vector6(gaussian(rng, 6, 0.01)));
    };
    const SE3 odom = relative(i - 1, i);
    factors.emplace<BetweenFactor<SE3>>(X(i - 1), X(i), odom, NoiseModel::isotropic(6, 0.01));
    if (i >= 3 && i % 4 == 0)
      factors.emplace<BetweenFactor<SE3>>(X(i - 3), X(i), relative(i - 3, i), NoiseModel::isotropic(6, 0.02));
    if (i % 5 == 0)
      factors.emplace<PositionPriorFactor>(X(i), Vector3(truth[i].translation() + gaussian(rng, 3, 0.1)),
                                           NoiseModel::isotropic(3, 0.1));
    values.insert(X(i), estimate.at<SE3>(X(i - 1)) * odom);
  }
};

}  // namespace strata::testing
