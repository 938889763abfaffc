// The tracker on real EuRoC V1_01 images (752 × 480, radial-tangential): on the 95 frames at rest,
// enough features, healthy every frame, tracks that agree with one camera rotation to a fraction of
// a pixel; and on sequences made from a real frame by turning a virtual camera (a homography on the
// undistorted image), tracks follow the known motion, persist, and RANSAC removes injected outliers.
#include <catch2/catch.hpp>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <strata/frontends/visual/bearing_ransac.hpp>
#include <strata/frontends/visual/track_history.hpp>
#include <strata/frontends/visual/visual_health.hpp>
#include <test_data.hpp>

#include "homography_sequence.hpp"

using namespace strata;
using namespace strata::visual;

namespace {
const std::string kDir = "euroc_v1_01_micro/mav0/cam0/";

cv::Mat undistortedFrame(const datasets::CameraCalibration& c, const cv::Mat& raw, cv::Matx33d& K) {
  K = cv::Matx33d(c.intrinsics(0), 0, c.intrinsics(2), 0, c.intrinsics(1), c.intrinsics(3), 0, 0, 1);
  const cv::Mat D(c.distortion);
  cv::Mat out;
  cv::undistort(raw, out, cv::Mat(K), D, cv::Mat(K));
  return out;
}

}  // namespace

TEST_CASE("EuRoC V1_01 at rest: 120+ features, healthy every frame, no wandering tracks", "[visual][euroc]") {
  const auto data = datasets::loadEuroc(testing::requireData("euroc_v1_01_micro"));
  REQUIRE(data.cam0.size() == 95);
  const Camera camera = cameraFromCalibration(*data.cam0_calibration);
  FeatureTracker tracker(camera);
  TrackHistory hist;
  double features = 0.0;
  int healthy = 0;
  for (std::size_t k = 0; k < data.cam0.size(); ++k) {
    const cv::Mat img = cv::imread(data.cam0[k].image_path, cv::IMREAD_GRAYSCALE);
    const FrameTracks& ft = tracker.track(img, data.cam0[k].t_ns);
    const ImageQuality q = measureImageQuality(img, tracker.validMask());
    healthy += assessHealth(ft, camera, &q).status == HealthStatus::kHealthy;
    hist.add(static_cast<int>(k), ft);
    features += static_cast<double>(ft.features.size()) / data.cam0.size();
  }
  // Wander: the tracks spanning the whole run against the one rotation that fits them best (the
  // drone moves 1.7 cm, so what is left is wander plus a little parallax).
  std::vector<Vector3> b0, b1;
  std::vector<Vector2> px;
  for (const auto& [id, obs] : hist.tracks())
    if (obs.size() == data.cam0.size())
      b0.push_back(obs.front().bearing), b1.push_back(obs.back().bearing), px.push_back(obs.back().px);
  std::vector<int> all(b0.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  REQUIRE(b0.size() >= 50);
  const Eigen::Matrix3d R = rotationFromBearings(b0, b1, all);
  std::vector<double> wander;
  for (std::size_t i = 0; i < b0.size(); ++i) {
    Vector2 uv;
    REQUIRE(camera.project(R * b0[i], uv));
    wander.push_back((uv - px[i]).norm());
  }
  std::cout << "EuRoC at rest: " << features << " features per frame, " << healthy << " / 95 healthy, "
            << b0.size() << " full-length tracks, wander median " << quantile(wander, 0.5) << " px, 95% "
            << quantile(wander, 0.95) << " px\n";
  CHECK(features >= 120);
  CHECK(healthy == 95);
  CHECK(quantile(wander, 0.5) < 0.5);
}

TEST_CASE("EuRoC texture under a turning virtual camera: sub-0.3 px tracks, 10+ frames, outliers removed",
          "[visual][euroc][sanitizer_slow]") {
  const auto calib = datasets::readCameraSensorYaml(testing::requireData(kDir + "sensor.yaml"));
  const auto frames = datasets::readEurocCamera(testing::requireData(kDir));
  cv::Matx33d K;
  const cv::Mat src = undistortedFrame(calib, cv::imread(frames[10].image_path, cv::IMREAD_GRAYSCALE), K);
  const Camera pinhole(PinholeCamera(PinholeIntrinsics{K(0, 0), K(1, 1), K(0, 2), K(1, 2)}), src.cols,
                       src.rows);
  for (const auto& [amplitude, period] : {std::pair<double, int>{8.0, 30}, std::pair<double, int>{8.0, 20}}) {
    const auto seq = testing::turningCamera(src, K, 40, amplitude, period, 1.0);
    const testing::MotionResult r = testing::trackSequence(seq, pinhole);
    const double peak = 2.0 * M_PI * amplitude / period;
    std::cout << "EuRoC texture, turning up to " << peak << " deg/frame: RMS " << r.rms_px << " px over "
              << r.steps << " steps, median track length " << r.median_observed_length
              << " frames per observation (" << r.median_length << " over tracks)\n";
    CHECK(r.rms_px < 0.3);
    CHECK(r.median_observed_length >= 10);
  }
  // Injected outliers: patches of the image pasted back sliding 3 px per frame against the motion.
  auto seq = testing::turningCamera(src, K, 20, 6.0, 20, 1.0);
  const cv::Mat patch = src(cv::Rect(300, 200, 48, 48)).clone();
  for (std::size_t k = 0; k < seq.frames.size(); ++k)
    for (int i = 0; i < 6; ++i)
      patch.copyTo(
          seq.frames[k](cv::Rect(80 + 100 * i + 3 * static_cast<int>(k), 100 + 60 * (i % 3), 48, 48)));
  const testing::MotionResult r = testing::trackSequence(seq, pinhole);
  std::cout << "EuRoC texture with 6 sliding patches: " << r.ransac_outliers << " RANSAC outliers, "
            << r.bad_steps << " of " << r.steps << " surviving steps off the camera motion by > 1.5 px\n";
  // LK windows straddling a patch border see two motions: a few such steps stay within the
  // RANSAC threshold of the camera's motion at one frame and beyond 1.5 px at the next.
  CHECK(r.ransac_outliers >= 20);
  CHECK(r.bad_steps <= 0.03 * r.steps);
}
