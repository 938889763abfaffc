#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <strata/frontends/visual/bearing_ransac.hpp>

namespace strata::visual {

double epipolarAngle(const Eigen::Matrix3d& E, const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  // sin(angle to a plane) = |bᵀ n| / (|b| |n|); a zero normal (b₀ at the epipole) constrains nothing.
  const Eigen::Vector3d n1 = E * b0, n0 = E.transpose() * b1;
  const double e = b1.dot(n1);
  const double s1 = n1.norm() > 1e-12 ? std::abs(e) / (n1.norm() * b1.norm()) : 0.0;
  const double s0 = n0.norm() > 1e-12 ? std::abs(e) / (n0.norm() * b0.norm()) : 0.0;
  return std::asin(std::min(1.0, std::max(s0, s1)));
}

Eigen::Matrix3d essentialFromBearings(const std::vector<Eigen::Vector3d>& b0,
                                      const std::vector<Eigen::Vector3d>& b1,
                                      const std::vector<int>& indices) {
  if (indices.size() < 8) throw std::invalid_argument("essentialFromBearings: needs at least 8 pairs");
  // Each pair gives one row of A vec(E) = 0 with vec(E) row-major: b₁ᵢ b₀ⱼ multiplies E(i, j).
  Eigen::Matrix<double, Eigen::Dynamic, 9> A(static_cast<Eigen::Index>(indices.size()), 9);
  for (std::size_t r = 0; r < indices.size(); ++r) {
    const auto& p = b0[static_cast<std::size_t>(indices[r])];
    const auto& q = b1[static_cast<std::size_t>(indices[r])];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A(static_cast<Eigen::Index>(r), 3 * i + j) = q(i) * p(j);
  }
  // The right singular vector of the smallest singular value (of AᵀA: 9 × 9, cheap for many rows).
  const Eigen::Matrix<double, 9, 9> AtA = A.transpose() * A;
  Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd_a(AtA, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 1> e = svd_a.matrixV().col(8);
  Eigen::Matrix3d E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  // The closest essential matrix in Frobenius norm: singular values (s, s, 0) (H&Z §11.1.1).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double s = 0.5 * (svd.singularValues()(0) + svd.singularValues()(1));
  E = svd.matrixU() * Eigen::Vector3d(s, s, 0.0).asDiagonal() * svd.matrixV().transpose();
  const double n = E.norm();
  return n > 0.0 ? Eigen::Matrix3d(E / n) : E;
}

Eigen::Matrix3d rotationFromBearings(const std::vector<Eigen::Vector3d>& b0,
                                     const std::vector<Eigen::Vector3d>& b1,
                                     const std::vector<int>& indices) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (int i : indices) M += b1[static_cast<std::size_t>(i)] * b0[static_cast<std::size_t>(i)].transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0
                ? -1.0
                : 1.0;  // a rotation, not a reflection
  return svd.matrixU() * D * svd.matrixV().transpose();
}

namespace {
double rotationAngle(const Eigen::Matrix3d& R, const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  return std::atan2((R * b0).cross(b1).norm(), (R * b0).dot(b1));
}

// The rotation with the most pairs within the threshold, among 2-point samples of E's inliers, and
// its inlier mask over all pairs.
int bestRotation(const std::vector<Eigen::Vector3d>& b0, const std::vector<Eigen::Vector3d>& b1,
                 const std::vector<int>& candidates, const BearingRansacOptions& o, std::mt19937_64& rng,
                 Eigen::Matrix3d& R_best, std::vector<char>& mask_best) {
  int best = -1;
  const int m = static_cast<int>(candidates.size());
  std::vector<char> mask(b0.size());
  std::uniform_int_distribution<int> pick(0, m - 1);
  for (int it = 0, needed = o.max_iterations; it < needed && it < o.max_iterations; ++it) {
    const int a = candidates[static_cast<std::size_t>(pick(rng))],
              b = candidates[static_cast<std::size_t>(pick(rng))];
    if (a == b) continue;
    const Eigen::Matrix3d R = rotationFromBearings(b0, b1, {a, b});
    int count = 0;
    for (std::size_t i = 0; i < b0.size(); ++i)
      count += mask[i] = rotationAngle(R, b0[i], b1[i]) < o.threshold_rad;
    if (count > best) {
      best = count;
      R_best = R;
      mask_best = mask;
      const double w2 = std::pow(static_cast<double>(count) / static_cast<double>(b0.size()), 2.0);
      if (w2 >= 1.0 - 1e-12) break;
      if (w2 > 0.0)
        needed = static_cast<int>(
            std::min<double>(o.max_iterations, std::ceil(std::log(1.0 - o.confidence) / std::log1p(-w2))));
    }
  }
  return best;
}
}  // namespace

BearingRansacResult ransacEssential(const std::vector<Eigen::Vector3d>& b0,
                                    const std::vector<Eigen::Vector3d>& b1, const BearingRansacOptions& o) {
  if (b0.size() != b1.size()) throw std::invalid_argument("ransacEssential: bearing lists differ in size");
  BearingRansacResult best;
  const int n = static_cast<int>(b0.size());
  best.inlier.assign(b0.size(), 1);
  best.inliers = n;
  if (n < 8) return best;
  std::mt19937_64 rng(o.seed);
  std::vector<int> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> sample(8);
  std::vector<char> mask(b0.size());
  best.inliers = -1;
  int needed = o.max_iterations;
  for (int it = 0; it < needed && it < o.max_iterations; ++it) {
    // Step 1: a minimal sample of 8 distinct pairs (partial Fisher-Yates).
    for (int k = 0; k < 8; ++k) {
      std::uniform_int_distribution<int> pick(k, n - 1);
      std::swap(all[static_cast<std::size_t>(k)], all[static_cast<std::size_t>(pick(rng))]);
      sample[static_cast<std::size_t>(k)] = all[static_cast<std::size_t>(k)];
    }
    // Step 2: its model, and the consensus.
    const Eigen::Matrix3d E = essentialFromBearings(b0, b1, sample);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      mask[u] = epipolarAngle(E, b0[u], b1[u]) < o.threshold_rad;
      count += mask[u];
    }
    best.iterations = it + 1;
    if (count > best.inliers) {
      best.inliers = count;
      best.E = E;
      best.inlier = mask;
      // Step 3: adaptive stop, N = log(1 − p) / log(1 − w⁸).
      const double w8 = std::pow(static_cast<double>(count) / n, 8.0);
      if (w8 >= 1.0 - 1e-12) break;
      if (w8 > 0.0)
        needed = static_cast<int>(
            std::min<double>(o.max_iterations, std::ceil(std::log(1.0 - o.confidence) / std::log1p(-w8))));
    }
  }
  // Step 4: refit on the consensus and re-classify with the refined model.
  std::vector<int> in;
  for (int i = 0; i < n; ++i)
    if (best.inlier[static_cast<std::size_t>(i)]) in.push_back(i);
  if (in.size() >= 8) {
    const Eigen::Matrix3d E = essentialFromBearings(b0, b1, in);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      mask[u] = epipolarAngle(E, b0[u], b1[u]) < o.threshold_rad;
      count += mask[u];
    }
    if (count >= best.inliers) {
      best.E = E;
      best.inlier = mask;
      best.inliers = count;
    }
  }
  // Step 5: is it a rotation? Then the rotation model, refitted on its inliers, classifies.
  std::vector<int> e_inliers;
  for (int i = 0; i < n; ++i)
    if (best.inlier[static_cast<std::size_t>(i)]) e_inliers.push_back(i);
  Eigen::Matrix3d R;
  std::vector<char> rmask;
  if (e_inliers.size() >= 2 && bestRotation(b0, b1, e_inliers, o, rng, R, rmask) >=
                                   o.rotation_share * static_cast<double>(best.inliers)) {
    std::vector<int> r_in;
    for (int i = 0; i < n; ++i)
      if (rmask[static_cast<std::size_t>(i)]) r_in.push_back(i);
    best.R = rotationFromBearings(b0, b1, r_in);
    best.inliers = 0;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      best.inlier[u] = rotationAngle(best.R, b0[u], b1[u]) < o.threshold_rad;
      best.inliers += best.inlier[u];
    }
    best.rotation_only = true;
  }
  best.estimated = true;
  return best;
}

}  // namespace strata::visual
