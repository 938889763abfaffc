// Optimises a three-pose chain through the installed package and checks the answer.
#include <cstdio>
#include <strata/core/optimizer.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/prior_factor.hpp>

int main() {
  using namespace strata;
  FactorGraph graph;
  graph.emplace<PriorFactor<SE2>>(X(0), SE2(), NoiseModel::isotropic(3, 0.01));
  graph.emplace<BetweenFactor<SE2>>(X(0), X(1), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  graph.emplace<BetweenFactor<SE2>>(X(1), X(2), SE2(1, 0, 0), NoiseModel::isotropic(3, 0.1));
  Values init;
  init.insert(X(0), SE2(0.1, 0.2, 0.1));
  init.insert(X(1), SE2(0.8, -0.3, 0.2));
  init.insert(X(2), SE2(2.3, 0.4, -0.2));
  const OptimizerResult result = optimize(graph, init);
  const SE2 x2 = result.values.at<SE2>(X(2));
  std::printf("consumer: x2 = (%.6f, %.6f, %.6f), error %.3g\n", x2.x(), x2.y(), x2.theta(), result.final_error);
  return (std::abs(x2.x() - 2.0) < 1e-6 && std::abs(x2.y()) < 1e-6) ? 0 : 1;
}
