// Epipolar RANSAC on unit bearings: exact on clean pairs, through a fisheye's rays beyond 90°,
// under pure rotation, and it finds injected outliers.
#include <catch2/catch.hpp>
#include <random>
#include <strata/core/se3.hpp>
#include <strata/frontends/visual/bearing_ransac.hpp>

using namespace strata;
using namespace strata::visual;

namespace {
struct Pairs {
  std::vector<Vector3> b0, b1;
  std::vector<char> outlier;
};

// Points all around camera 0 (a 190° lens sees behind its image plane), seen again from T_1_0.
Pairs makePairs(const SE3& T_1_0, int n, double outlier_share, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(1.0, 8.0), unit(0.0, 1.0);
  Pairs p;
  while (static_cast<int>(p.b0.size()) < n) {
    Vector3 d(u(rng), u(rng), u(rng));
    if (d.norm() < 0.1 || d.normalized().z() < std::cos(95.0 * M_PI / 180.0)) continue;
    const Vector3 X0 = d.normalized() * depth(rng);
    Vector3 b1 = (T_1_0 * X0).normalized();
    const bool out = unit(rng) < outlier_share;
    if (out) {
      // Rotate the bearing by 1-5° about a random axis: a wrong match.
      const Vector3 axis = Vector3(u(rng), u(rng), u(rng)).normalized();
      b1 = SO3::exp(axis * (1.0 + 4.0 * unit(rng)) * M_PI / 180.0) * b1;
    }
    p.b0.push_back(X0.normalized());
    p.b1.push_back(b1);
    p.outlier.push_back(out);
  }
  return p;
}
}  // namespace

TEST_CASE("The 8-point essential matrix on bearings is exact for clean pairs, fisheye rays included",
          "[visual][ransac]") {
  const SE3 T_1_0(SO3::exp(Vector3(0.05, -0.2, 0.1)), Vector3(0.3, -0.1, 0.05));
  const Pairs p = makePairs(T_1_0, 60, 0.0, 3);
  std::vector<int> all(60);
  for (int i = 0; i < 60; ++i) all[static_cast<std::size_t>(i)] = i;
  const Eigen::Matrix3d E = essentialFromBearings(p.b0, p.b1, all);
  Eigen::Matrix3d expected = hat3(T_1_0.translation()) * T_1_0.rotation().matrix();
  expected /= expected.norm();
  CHECK(std::min((E - expected).norm(), (E + expected).norm()) < 1e-9);
  int behind = 0;
  for (std::size_t i = 0; i < p.b0.size(); ++i) {
    behind += p.b0[i].z() < 0.0;
    CHECK(epipolarAngle(E, p.b0[i], p.b1[i]) < 1e-9);
  }
  CHECK(behind > 0);  // the set does include rays beyond 90°
}

TEST_CASE("RANSAC on bearings rejects injected outliers, with translation and under pure rotation",
          "[visual][ransac]") {
  const double threshold = 1.0 / 460.0;  // 1 px at f = 460
  for (const SE3& T : {SE3(SO3::exp(Vector3(0.02, 0.1, -0.05)), Vector3(0.2, 0.05, -0.1)),
                       SE3(SO3::exp(Vector3(0.0, 0.05, 0.0)), Vector3::Zero())}) {
    const Pairs p = makePairs(T, 200, 0.3, 11);
    BearingRansacOptions o;
    o.threshold_rad = threshold;
    o.max_iterations = 500;
    const BearingRansacResult r = ransacEssential(p.b0, p.b1, o);
    REQUIRE(r.estimated);
    int outliers = 0, caught = 0, inliers_lost = 0;
    for (std::size_t i = 0; i < p.b0.size(); ++i) {
      outliers += p.outlier[i];
      caught += p.outlier[i] && !r.inlier[i];
      inliers_lost += !p.outlier[i] && !r.inlier[i];
    }
    INFO("translation " << T.translation().norm() << ": " << caught << " of " << outliers
                        << " outliers caught, " << inliers_lost << " inliers lost, " << r.iterations
                        << " iterations");
    // An outlier displaced along its epipolar line is invisible to any two-view test: a few slip by
    // with translation. Under pure rotation the rotation model takes over and sees them.
    const bool rotation = T.translation().norm() == 0.0;
    CHECK(r.rotation_only == rotation);
    CHECK(caught >= (rotation ? 1.0 : 0.9) * outliers);
    CHECK(inliers_lost == 0);
  }
}

TEST_CASE("Fewer than 8 pairs keep every pair and report no model", "[visual][ransac]") {
  const Pairs p = makePairs(SE3(), 7, 0.0, 1);
  const auto r = ransacEssential(p.b0, p.b1);
  CHECK_FALSE(r.estimated);
  CHECK(r.inliers == 7);
  CHECK_THROWS_AS(ransacEssential(p.b0, {}), std::invalid_argument);
}
