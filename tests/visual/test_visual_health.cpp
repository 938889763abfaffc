// VisualHealth verdicts as a specification: each signal against its threshold, the reason names
// it, outliers spread over the image fail while outliers in one corner only degrade.
#include <catch2/catch.hpp>
#include <strata/frontends/visual/visual_health.hpp>

using namespace strata;
using namespace strata::visual;

namespace {
const Camera kCamera(PinholeCamera(PinholeIntrinsics{400, 400, 319.5, 239.5}), 640, 480);

enum class Outliers { kNone, kSpread, kTopLeftQuarter };

// `n` tracked features on a regular grid over the image; RANSAC outliers are 3 of every 5 features
// (spread) or every feature in the top-left quarter of the image.
FrameTracks frame(int n, Outliers outliers = Outliers::kNone) {
  FrameTracks f;
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int i = 0; i < n; ++i) {
    Feature ft;
    ft.id = static_cast<std::uint64_t>(i);
    ft.px = Vector2(20 + 600.0 * (i % side) / side, 20 + 440.0 * (i / side) / side);
    ft.track_length = 5;
    const bool quarter = ft.px.x() < 320 && ft.px.y() < 240;
    if ((outliers == Outliers::kSpread && i % 5 < 3) || (outliers == Outliers::kTopLeftQuarter && quarter)) {
      f.ransac_outlier_px.push_back(ft.px);
      continue;
    }
    f.ransac_inlier_px.push_back(ft.px);
    f.features.push_back(ft);
  }
  f.tracked = static_cast<int>(f.features.size());
  f.ransac_tested = n;
  return f;
}
}  // namespace

TEST_CASE("Enough tracked features without outliers is healthy", "[visual][health]") {
  const VisualHealth h = assessHealth(frame(100), kCamera);
  CHECK(h.status == HealthStatus::kHealthy);
  CHECK(h.reason.empty());
  CHECK(h.tracked_features == 100);
  CHECK(h.occupied_cells == 16);
}

TEST_CASE("Few tracked features degrade, very few fail", "[visual][health]") {
  const HealthThresholds t;
  CHECK(assessHealth(frame(t.degraded_min_tracked), kCamera).status == HealthStatus::kHealthy);
  const VisualHealth d = assessHealth(frame(t.degraded_min_tracked - 1), kCamera);
  CHECK(d.status == HealthStatus::kDegraded);
  CHECK_THAT(d.reason, Catch::Contains("tracked features < 40"));
  const VisualHealth f = assessHealth(frame(t.failed_min_tracked - 1), kCamera);
  CHECK(f.status == HealthStatus::kFailed);
  CHECK_THAT(f.reason, Catch::Contains("14 tracked features < 15"));
}

TEST_CASE("Outliers spread over the image fail, the same share in one corner degrades", "[visual][health]") {
  // 60 % outliers everywhere: the frame-to-frame geometry is not being explained.
  const VisualHealth spread = assessHealth(frame(400, Outliers::kSpread), kCamera);
  CHECK(spread.outlier_share == Approx(0.6));
  CHECK(spread.outlier_spread > 0.5);
  CHECK(spread.status == HealthStatus::kFailed);
  CHECK_THAT(spread.reason, Catch::Contains("epipolar outliers spread"));
  // A quarter of the image wrong (a moving object): degraded, with the share named.
  const VisualHealth corner = assessHealth(frame(400, Outliers::kTopLeftQuarter), kCamera);
  CHECK(corner.outlier_share == Approx(0.25));
  CHECK(corner.outlier_cells == 4);
  CHECK(corner.outlier_spread == Approx(0.25));
  CHECK(corner.status == HealthStatus::kDegraded);
  CHECK_THAT(corner.reason, Catch::Contains("0.25 epipolar outliers > 0.20"));
}

TEST_CASE("With landmarks and a pose, outliers are 3D-2D reprojection errors", "[visual][health]") {
  FrameTracks f = frame(100);
  // Landmarks 5 m in front of a camera at the origin, exactly on their rays, except 2 in 3 of them
  // displaced by 10 px-equivalent.
  std::unordered_map<std::uint64_t, Vector3> landmarks;
  for (std::size_t i = 0; i < f.features.size(); ++i) {
    const Vector3 b = *kCamera.unproject(f.features[i].px);
    Vector3 p = 5.0 / b.z() * b;
    if (i % 3 != 0) p.x() += 5.0 * 10.0 / 400.0;
    landmarks[f.features[i].id] = p;
  }
  EstimatorState est;
  est.T_W_C = SE3();
  est.landmarks_W = &landmarks;
  const VisualHealth h = assessHealth(f, kCamera, nullptr, est);
  CHECK(h.reprojection_based);
  CHECK(h.tested == 100);
  CHECK(h.outliers == 66);
  CHECK(h.status == HealthStatus::kFailed);
  CHECK_THAT(h.reason, Catch::Contains("reprojection outliers"));
}

TEST_CASE("Large IMU biases and pose jumps from the estimator fail", "[visual][health]") {
  const FrameTracks f = frame(100);
  EstimatorState est;
  est.gyro_bias = Vector3(0.0, 0.0, 0.5);
  est.accel_bias = Vector3(0.0, 0.3, 0.0);
  est.T_W_B_previous = SE3();
  est.T_W_B = SE3(SO3::exp(Vector3(0, 0, 0.2)), Vector3(1.0, 0, 0));
  CHECK(assessHealth(f, kCamera, nullptr, est).status == HealthStatus::kHealthy);
  est.accel_bias = Vector3(0.0, 3.0, 0.0);
  VisualHealth h = assessHealth(f, kCamera, nullptr, est);
  CHECK(h.status == HealthStatus::kFailed);
  CHECK_THAT(h.reason, Catch::Contains("accel bias 3.000"));
  est.accel_bias.reset();
  est.T_W_B = SE3(SO3::exp(Vector3(0, 0, 1.0)), Vector3(6.0, 0, 0));
  h = assessHealth(f, kCamera, nullptr, est);
  CHECK(h.status == HealthStatus::kFailed);
  CHECK_THAT(h.reason, Catch::Contains("pose jump 6.00 m") && Catch::Contains("57.3 deg"));
}
