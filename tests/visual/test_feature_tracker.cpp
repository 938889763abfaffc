// The tracker on synthetic textured images moved by a known homography (a turning camera): tracks
// follow the motion to a fraction of a pixel, persist, keep their ids, and RANSAC removes
// features on independently moving patches (injected outliers).
#include <catch2/catch.hpp>
#include <map>
#include <strata/frontends/visual/affine_patch.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/track_history.hpp>

#include "homography_sequence.hpp"

using namespace strata;
using namespace strata::visual;

namespace {
const cv::Matx33d kK(450, 0, 319.5, 0, 450, 239.5, 0, 0, 1);
Camera pinhole() { return Camera(PinholeCamera(PinholeIntrinsics{450, 450, 319.5, 239.5}), 640, 480); }

// Per-frame motion error of every track against the homography, and its RMS.
double trackRms(const TrackHistory& h, const testing::HomographySequence& s, int* steps = nullptr) {
  double sum2 = 0.0;
  int n = 0;
  for (const auto& [id, obs] : h.tracks())
    for (std::size_t k = 1; k < obs.size(); ++k) {
      const cv::Point2d p =
          s.map(obs[k - 1].frame, obs[k].frame, cv::Point2d(obs[k - 1].px.x(), obs[k - 1].px.y()));
      sum2 += std::pow(p.x - obs[k].px.x(), 2) + std::pow(p.y - obs[k].px.y(), 2);
      ++n;
    }
  if (steps) *steps = n;
  return std::sqrt(sum2 / std::max(1, n));
}
}  // namespace

TEST_CASE("Tracks follow a turning camera to a fraction of a pixel and persist", "[visual][tracker]") {
  const auto seq =
      testing::turningCamera(testing::blockTexture(640, 480, 7), kK, 40, 8.0, 30, 1.0);  // peak 1.7°/frame
  FeatureTracker tracker(pinhole());
  TrackHistory hist;
  int tracked_sum = 0;
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    const FrameTracks& ft = tracker.track(seq.frames[k], static_cast<std::int64_t>(k) * 50'000'000);
    hist.add(static_cast<int>(k), ft);
    if (k > 0) tracked_sum += ft.tracked;
    for (const auto& f : ft.features) {
      CHECK(std::abs(f.bearing.norm() - 1.0) < 1e-12);
      CHECK(f.track_length >= 1);
    }
  }
  int steps = 0;
  const double rms = trackRms(hist, seq, &steps);
  std::vector<double> lengths;
  for (int l : hist.lengths()) lengths.push_back(l);
  const double median = quantile(lengths, 0.5);
  INFO("frame-to-frame RMS " << rms << " px over " << steps << " steps; median track length " << median
                             << " frames; " << tracked_sum / 39.0 << " tracked per frame");
  CHECK(steps > 2000);
  CHECK(rms < 0.3);
  CHECK(median >= 10);
  // Ids persist: a track's positions, chained through the homographies, stay with the texture.
  double worst_chain = 0.0;
  for (const auto& [id, obs] : hist.tracks()) {
    if (obs.size() < 15) continue;
    const cv::Point2d p =
        seq.map(obs.front().frame, obs.back().frame, cv::Point2d(obs.front().px.x(), obs.front().px.y()));
    worst_chain = std::max(worst_chain, std::hypot(p.x - obs.back().px.x(), p.y - obs.back().px.y()));
  }
  CHECK(worst_chain < 2.0);
}

TEST_CASE("RANSAC removes features on independently moving patches", "[visual][tracker]") {
  auto seq = testing::turningCamera(testing::blockTexture(640, 480, 9), kK, 20, 6.0, 20, 1.0);
  // Six textured patches that slide 3 px per frame to the right, against the camera's motion.
  const cv::Mat patch_tex = testing::blockTexture(64, 64, 99);
  std::vector<cv::Rect> patches;
  for (int i = 0; i < 6; ++i) patches.emplace_back(60 + 90 * i, 80 + 50 * (i % 3), 48, 48);
  for (std::size_t k = 0; k < seq.frames.size(); ++k)
    for (auto r : patches) {
      r.x += 3 * static_cast<int>(k);
      patch_tex(cv::Rect(8, 8, 48, 48)).copyTo(seq.frames[k](r));
    }
  const testing::MotionResult r = testing::trackSequence(seq, pinhole());
  const int outliers = r.ransac_outliers, bad_survivors = r.bad_steps;
  INFO(outliers << " RANSAC outliers, " << bad_survivors << " surviving steps off the camera motion");
  CHECK(outliers >= 20);
  CHECK(bad_survivors <= 2);
}

TEST_CASE("The tracker refuses wrong images and stamps", "[visual][tracker]") {
  FeatureTracker tracker(pinhole());
  CHECK_THROWS_AS(tracker.track(cv::Mat(100, 100, CV_8U, cv::Scalar(0)), 0), std::invalid_argument);
  const cv::Mat img = testing::blockTexture(640, 480, 1);
  tracker.track(img, 10);
  CHECK_THROWS_WITH(tracker.track(img, 10), Catch::Contains("does not increase"));
  CHECK_THROWS_AS(FeatureTracker(pinhole(), TrackerOptions{0}), std::invalid_argument);
}

// The affine fit of a feature's first patch (affine_patch.hpp) on a known answer: the texture
// warped by x' = c + A·(x − a) (a 15 % growth with shear and rotation, what a few frames of
// forward flight do to a patch), started 1.5 px and the identity shape away.
TEST_CASE("The first patch's affine fit recovers a known warp and a flat patch is not usable",
          "[visual][tracker]") {
  const cv::Mat texture = testing::blockTexture(320, 256, 3);
  const Eigen::Vector2d a(150, 120), c(158.3, 124.6);
  Eigen::Matrix2d A;
  A << 1.14, 0.05, -0.03, 1.17;
  // warpAffine maps destination → source: x = a + A⁻¹ (x' − c).
  const Eigen::Matrix2d Ai = A.inverse();
  const Eigen::Vector2d t = a - Ai * c;
  const cv::Matx23d M(Ai(0, 0), Ai(0, 1), t.x(), Ai(1, 0), Ai(1, 1), t.y());
  cv::Mat warped;
  cv::warpAffine(texture, warped, M, texture.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  const detail::Patch T = detail::samplePatch(texture, a, 5);
  REQUIRE(T.values.size() == 121);
  const detail::AffineFit fit =
      detail::alignAffine(T, warped, c + Eigen::Vector2d(1.5, -1.0), Eigen::Matrix2d::Identity(), 30, 0.01);
  INFO("c " << fit.px.transpose() << ", A " << fit.A << ", rms " << fit.rms);
  CHECK(fit.converged);
  CHECK((fit.px - c).norm() < 0.05);
  CHECK((fit.A - A).norm() < 0.05);  // the patch's edge (5 px out) within 0.25 px
  // A patch without texture leaves the normal equations singular: not usable, no fit.
  const cv::Mat flat(256, 320, CV_8U, cv::Scalar(90));
  const detail::Patch none = detail::samplePatch(flat, a, 5);
  CHECK(!none.usable());
  CHECK(!detail::alignAffine(none, flat, a, Eigen::Matrix2d::Identity(), 30, 0.01).converged);
}
