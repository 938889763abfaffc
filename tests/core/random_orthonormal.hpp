// A reproducible random 6×6 orthonormal matrix: eigenbases of constructed information matrices.
#pragma once

#include <Eigen/QR>
#include <random>
#include <strata/core/se3.hpp>

namespace strata::testing {

inline Matrix6 randomOrthonormal(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Matrix6 A;
  for (int i = 0; i < 36; ++i) A(i) = g(rng);
  Eigen::HouseholderQR<Matrix6> qr(A);
  return qr.householderQ();
}

}  // namespace strata::testing
