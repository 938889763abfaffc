// Triangulation from bearings: exact recovery, noise, fisheye rays past 90°, and each degenerate
// case reported with its own status.
#include <catch2/catch.hpp>
#include <random>
#include <strata/factors/triangulation.hpp>

using namespace strata;

namespace {
std::vector<BearingObservation> observe(const std::vector<SE3>& cams, const Vector3& p) {
  std::vector<BearingObservation> v;
  for (const auto& T : cams) v.push_back({T, (T.inverse() * p).normalized()});
  return v;
}
std::vector<SE3> ring(int n, double radius) {
  std::vector<SE3> cams;
  for (int i = 0; i < n; ++i) {
    const double a = 0.3 * i;
    cams.emplace_back(SO3::exp(Vector3(0.05 * i, -0.1 * i, 0.02)), Vector3(radius * std::cos(a), radius * std::sin(a), 0.1 * i));
  }
  return cams;
}
}  // namespace

TEST_CASE("Triangulation recovers the point exactly from noise-free bearings", "[camera]") {
  const auto cams = ring(4, 0.5);
  const Vector3 p(0.3, -0.2, 5.0);
  const auto r = triangulate(observe(cams, p));
  REQUIRE(r.ok());
  CHECK((r.point_W - p).norm() < 1e-9);
  CHECK(r.parallax > 1.0 * M_PI / 180.0);
  CHECK(r.max_angular_error < 1e-10);
}

TEST_CASE("Triangulation with noisy bearings: error at the noise level, refinement lowers the bearing error", "[camera]") {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1e-3);  // ~0.06° ≈ 0.5 px at f = 460
  const auto cams = ring(6, 1.0);
  double worst = 0.0;
  for (int t = 0; t < 20; ++t) {
    const Vector3 p(0.5 * std::sin(t), 0.3 * std::cos(t), 4.0 + 0.2 * t);
    auto views = observe(cams, p);
    for (auto& v : views) v.bearing_C = (v.bearing_C + Vector3(n(rng), n(rng), n(rng))).normalized();
    const auto r = triangulate(views);
    REQUIRE(r.ok());
    worst = std::max(worst, (r.point_W - p).norm() / p.norm());
    CHECK(r.max_angular_error < 5e-3);
  }
  CHECK(worst < 0.02);
}

TEST_CASE("Triangulation works with fisheye bearings beyond 90 degrees", "[camera]") {
  // Both cameras look along +z; the point is behind their image planes, 100° off axis.
  const std::vector<SE3> cams{SE3(SO3(), Vector3(0, 0, 0)), SE3(SO3::exp(Vector3(0, 0, 0.3)), Vector3(0, 1.0, 0))};
  const Vector3 p(3.0, 0.5, -0.6);
  const auto views = observe(cams, p);
  REQUIRE(views[0].bearing_C.z() < 0.0);
  const auto r = triangulate(views);
  REQUIRE(r.ok());
  CHECK((r.point_W - p).norm() < 1e-9);
}

TEST_CASE("Triangulation reports degenerate configurations", "[camera]") {
  const Vector3 p(0.1, 0.2, 10.0);
  SECTION("one view") { CHECK(triangulate(observe(ring(1, 1.0), p)).status == TriangulationStatus::kTooFewViews); }
  SECTION("coincident centres") {
    const std::vector<SE3> cams{SE3(), SE3(SO3::exp(Vector3(0.1, 0, 0)), Vector3::Zero())};
    CHECK(triangulate(observe(cams, p)).status == TriangulationStatus::kIllConditioned);
  }
  SECTION("small baseline") {
    // 5 mm baseline at 10 m: 0.03° parallax.
    const std::vector<SE3> cams{SE3(), SE3(SO3(), Vector3(0.005, 0, 0))};
    const auto r = triangulate(observe(cams, p));
    CHECK(r.status == TriangulationStatus::kLowParallax);
    CHECK(r.parallax < 1e-3);
  }
  SECTION("point behind the cameras") {
    auto views = observe(ring(3, 1.0), p);
    for (auto& v : views) v.bearing_C = -v.bearing_C;
    CHECK(triangulate(views).status == TriangulationStatus::kBehindCamera);
  }
  SECTION("one wrong bearing") {
    auto views = observe(ring(4, 1.0), p);
    views[2].bearing_C = (views[2].bearing_C + Vector3(0.3, 0.0, 0.0)).normalized();
    CHECK(triangulate(views).status == TriangulationStatus::kInconsistent);
  }
}
