// Image sequences with known motion for the tracker tests: a virtual pinhole camera turning in
// place in front of a source image (a homography x' = K R K⁻¹ x per frame, Hartley & Zisserman
// §8.4.2), so the true position of every tracked point in every frame is known.
#pragma once

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <strata/core/so3.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/track_history.hpp>
#include <vector>

namespace strata::testing {

struct HomographySequence {
  std::vector<cv::Mat> frames;
  std::vector<cv::Matx33d> H;  ///< source pixel → frame pixel
  /// Where a point of frame a is in frame b.
  cv::Point2d map(int a, int b, const cv::Point2d& p) const {
    const cv::Matx33d M = H[static_cast<std::size_t>(b)] * H[static_cast<std::size_t>(a)].inv();
    const cv::Vec3d q = M * cv::Vec3d(p.x, p.y, 1.0);
    return {q[0] / q[2], q[1] / q[2]};
  }
};

/// The camera yaws and pitches sinusoidally: amplitude `amplitude_deg`, `period` frames; the peak
/// rate is 2π·amplitude/period per frame. Gaussian noise of `noise_dn` is added to each frame.
inline HomographySequence turningCamera(const cv::Mat& source, const cv::Matx33d& K, int frames,
                                        double amplitude_deg, int period, double noise_dn,
                                        std::uint64_t seed = 1) {
  HomographySequence s;
  cv::RNG rng(seed);
  for (int k = 0; k < frames; ++k) {
    const double a = amplitude_deg * M_PI / 180.0;
    const double yaw = a * std::sin(2.0 * M_PI * k / period),
                 pitch = 0.5 * a * std::sin(2.0 * M_PI * k / period + 1.0);
    const Matrix3 R = SO3::exp(Vector3(pitch, yaw, 0.1 * yaw)).matrix();
    cv::Matx33d Rc;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rc(i, j) = R(i, j);
    const cv::Matx33d H = K * Rc * K.inv();
    cv::Mat f, noise(source.size(), CV_32F);
    cv::warpPerspective(source, f, cv::Mat(H), source.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                        cv::Scalar(0));
    f.convertTo(f, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_dn);
    f += noise;
    f.convertTo(f, CV_8U);
    s.frames.push_back(f);
    s.H.push_back(H);
  }
  return s;
}

/// Blocky random texture (like walls with posters and tiles): random greys on a coarse grid,
/// upsampled without smoothing, a second finer octave, then a slight blur (optics).
inline cv::Mat blockTexture(int width, int height, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(height / 16 + 1, width / 16 + 1, CV_8U), fine(height / 4 + 1, width / 4 + 1, CV_8U);
  rng.fill(coarse, cv::RNG::UNIFORM, 20, 235);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 40);
  cv::Mat a, b;
  cv::resize(coarse, a, cv::Size(), 16, 16, cv::INTER_NEAREST);
  cv::resize(fine, b, cv::Size(), 4, 4, cv::INTER_NEAREST);
  cv::Mat t = a(cv::Rect(0, 0, width, height)) * 0.85 + b(cv::Rect(0, 0, width, height));
  cv::GaussianBlur(t, t, cv::Size(0, 0), 0.8);
  return t;
}

struct MotionResult {
  double rms_px = 0.0, median_length = 0.0, median_observed_length = 0.0;
  int steps = 0, ransac_outliers = 0, bad_steps = 0;
};

// Tracks a homography sequence; every step of every track is compared with the known motion.
inline MotionResult trackSequence(const HomographySequence& seq, const visual::Camera& camera) {
  visual::FeatureTracker tracker(camera);
  visual::TrackHistory hist;
  MotionResult r;
  double sum2 = 0.0;
  std::map<std::uint64_t, Vector2> prev;
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    const visual::FrameTracks& ft = tracker.track(seq.frames[k], static_cast<std::int64_t>(k) * 50'000'000);
    hist.add(static_cast<int>(k), ft);
    r.ransac_outliers += static_cast<int>(ft.ransac_outlier_px.size());
    std::map<std::uint64_t, Vector2> now;
    for (const auto& f : ft.features) {
      now[f.id] = f.px;
      const auto it = prev.find(f.id);
      if (it == prev.end()) continue;
      const cv::Point2d p =
          seq.map(static_cast<int>(k) - 1, static_cast<int>(k), {it->second.x(), it->second.y()});
      const double e2 = std::pow(p.x - f.px.x(), 2) + std::pow(p.y - f.px.y(), 2);
      if (e2 > 1.5 * 1.5) ++r.bad_steps;
      sum2 += e2;
      ++r.steps;
    }
    prev = now;
  }
  r.rms_px = std::sqrt(sum2 / std::max(1, r.steps));
  std::vector<double> lengths;
  for (int l : hist.lengths()) lengths.push_back(l);
  r.median_length = strata::quantile(lengths, 0.5);
  r.median_observed_length = strata::quantile(hist.observationLengths(), 0.5);
  return r;
}
}  // namespace strata::testing
