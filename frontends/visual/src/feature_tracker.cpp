#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/image_quality.hpp>

#include <strata/frontends/visual/affine_patch.hpp>

namespace strata::visual {

struct FeatureTracker::FirstPatch {
  detail::Patch patch;
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
};

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool inMask(const cv::Mat& mask, const Eigen::Vector2d& px) {
  const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
  return u >= 0 && v >= 0 && u < mask.cols && v < mask.rows && mask.at<std::uint8_t>(v, u) != 0;
}
}  // namespace

FeatureTracker::FeatureTracker(const Camera& camera, const TrackerOptions& options, cv::Mat valid_mask)
    : camera_(camera), options_(options), detect_below_(options.max_features) {
  if (options.max_features < 1) throw std::invalid_argument("FeatureTracker: max_features must be >= 1");
  if (options_.window_px <= 0) {
    // The share of the image VINS-Mono's 21 px window is of its 752 × 480 camera, made odd.
    const long w = std::lround(0.035 * std::sqrt(static_cast<double>(camera.width()) * camera.height()));
    options_.window_px = static_cast<int>(w % 2 == 0 ? w + 1 : w);
  }
  if (options_.window_px < 3 || options.pyramid_levels < 0)
    throw std::invalid_argument(
        "FeatureTracker: window_px must be >= 3 (or <= 0: automatic) and pyramid_levels >= 0");
  if (!(options.fb_threshold_px > 0.0 && options.ransac_threshold_px > 0.0))
    throw std::invalid_argument("FeatureTracker: thresholds must be positive");
  if (!(options_.min_distance_px > 0.0))
    options_.min_distance_px =
        0.6 * std::sqrt(static_cast<double>(camera.width()) * camera.height() / options.max_features);
  if (valid_mask.empty()) {
    mask_ = validPixelMask(camera, options.mask_margin_px);
  } else {
    if (valid_mask.type() != CV_8UC1 || valid_mask.cols != camera.width() ||
        valid_mask.rows != camera.height())
      throw std::invalid_argument("FeatureTracker: valid_mask must be CV_8UC1 of the camera's size");
    mask_ = valid_mask.clone();
  }
}

const FrameTracks& FeatureTracker::track(const cv::Mat& image, std::int64_t t_ns, const cv::Mat& raw) {
  if (image.type() != CV_8UC1 || image.cols != camera_.width() || image.rows != camera_.height())
    throw std::invalid_argument("FeatureTracker::track: image must be CV_8UC1 of " +
                                std::to_string(camera_.width()) + " x " + std::to_string(camera_.height()) +
                                " (frame " + std::to_string(t_ns) + " ns)");
  if (!raw.empty() && (raw.type() != CV_8UC1 || raw.size() != image.size()))
    throw std::invalid_argument("FeatureTracker::track: the raw image must be CV_8UC1 of the image's size");
  if (has_previous_ && t_ns <= last_t_ns_)
    throw std::invalid_argument("FeatureTracker::track: stamp " + std::to_string(t_ns) +
                                " ns does not increase (previous " + std::to_string(last_t_ns_) + " ns)");
  const auto t_start = Clock::now();
  out_ = FrameTracks{};
  out_.t_ns = t_ns;
  out_.first = !has_previous_;

  auto t0 = Clock::now();
  const cv::Size win(options_.window_px, options_.window_px);
  std::swap(prev_pyramid_, pyramid_);
  cv::buildOpticalFlowPyramid(image, pyramid_, win, options_.pyramid_levels, true);
  out_.timing.pyramid_ms = msSince(t0);

  std::vector<Feature> features;
  if (has_previous_ && !prev_features_.empty()) {
    t0 = Clock::now();
    std::vector<Feature> previous = std::move(prev_features_);
    trackFromPrevious(previous, features);
    if (options_.refine_against_first) refineAgainstFirst(image, previous, features);
    out_.timing.tracking_ms = msSince(t0);
    t0 = Clock::now();
    rejectByRansac(previous, features);
    out_.timing.ransac_ms = msSince(t0);
  }
  t0 = Clock::now();
  cv::Mat free_mask = mask_.clone();
  enforceSpacing(features, free_mask);
  out_.tracked = static_cast<int>(features.size());
  detectNew(image, raw.empty() ? image : raw, free_mask, features);
  out_.timing.detection_ms = msSince(t0);

  if (options_.refine_against_first) {
    // The first patches of the tracks still alive (the others ended this frame).
    std::unordered_map<std::uint64_t, std::shared_ptr<FirstPatch>> alive;
    for (const Feature& f : features) {
      auto it = first_patch_.find(f.id);
      if (it != first_patch_.end()) alive.emplace(f.id, it->second);
    }
    first_patch_ = std::move(alive);
  }
  out_.features = features;
  prev_features_ = std::move(features);
  has_previous_ = true;
  last_t_ns_ = t_ns;
  out_.timing.total_ms = msSince(t_start);
  return out_;
}

// Steps 1-2: forward LK, backward LK, mask and unprojection checks. `previous` keeps, in step with
// `current`, the features as they were in the previous frame.
void FeatureTracker::trackFromPrevious(std::vector<Feature>& previous, std::vector<Feature>& current) {
  std::vector<cv::Point2f> p0, p1, p0_back;
  // The median flow of the tracked features predicts the new ones (component-wise median).
  std::vector<double> fx, fy;
  for (const auto& f : previous)
    if (f.track_length >= 2) fx.push_back(f.flow_px.x()), fy.push_back(f.flow_px.y());
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const Eigen::Vector2d global_flow(median(fx), median(fy));
  for (const auto& f : previous) {
    p0.emplace_back(static_cast<float>(f.px.x()), static_cast<float>(f.px.y()));
    const Eigen::Vector2d guess = f.px + (!options_.predict_flow ? Eigen::Vector2d::Zero()
                                          : f.track_length >= 2  ? f.flow_px
                                                                 : global_flow);
    p1.emplace_back(static_cast<float>(guess.x()), static_cast<float>(guess.y()));
  }
  std::vector<unsigned char> status, status_back;
  std::vector<float> err;
  const cv::Size win(options_.window_px, options_.window_px);
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.lk_iterations,
                              options_.lk_epsilon);
  cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid_, p0, p1, status, err, win, options_.pyramid_levels, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(pyramid_, prev_pyramid_, p1, p0_back, status_back, err, win,
                           options_.pyramid_levels, term);
  std::vector<Feature> kept_previous;
  for (std::size_t i = 0; i < p0.size(); ++i) {
    if (!status[i] || !status_back[i]) {
      ++out_.lost_lk;
      continue;
    }
    const double fb = std::hypot(p0_back[i].x - p0[i].x, p0_back[i].y - p0[i].y);
    if (!(fb <= options_.fb_threshold_px)) {
      ++out_.lost_fb;
      continue;
    }
    Feature f = previous[i];
    f.px = Eigen::Vector2d(p1[i].x, p1[i].y);
    f.flow_px = f.px - previous[i].px;
    const auto b = inMask(mask_, f.px) ? camera_.unproject(f.px) : std::nullopt;
    if (!b) {
      ++out_.lost_mask;
      continue;
    }
    f.bearing = *b;
    ++f.track_length;
    kept_previous.push_back(previous[i]);
    current.push_back(f);
  }
  previous = std::move(kept_previous);
}

// Step 2b: each track's first patch fitted into this image (affine + brightness offset), started
// at the frame-to-frame pixel and the track's last affine shape. The fit replaces the pixel; a fit
// that fails or lands farther than half a window from it (another texture) drops the track (keeping
// it with a new first patch instead doubles the track lengths but lets drift in: 0.51 against
// 0.34 px in test_visual_sim's corridor).
void FeatureTracker::refineAgainstFirst(const cv::Mat& image, std::vector<Feature>& previous,
                                        std::vector<Feature>& current) {
  const double reach = 0.5 * options_.window_px;
  std::vector<Feature> kept, kept_previous;
  for (std::size_t i = 0; i < current.size(); ++i) {
    Feature f = current[i];
    auto it = first_patch_.find(f.id);
    if (it != first_patch_.end()) {
      FirstPatch& fp = *it->second;
      const detail::AffineFit fit =
          detail::alignAffine(fp.patch, image, f.px, fp.A, options_.lk_iterations, options_.lk_epsilon);
      const auto b = fit.converged && (fit.px - f.px).norm() <= reach && inMask(mask_, fit.px)
                         ? camera_.unproject(fit.px)
                         : std::nullopt;
      if (!b) {
        ++out_.lost_refine;
        continue;
      }
      f.px = fit.px;
      f.flow_px = f.px - previous[i].px;
      f.bearing = *b;
      fp.A = fit.A;
    }
    kept.push_back(f);
    kept_previous.push_back(previous[i]);
  }
  current = std::move(kept);
  previous = std::move(kept_previous);
}

// Step 3: epipolar RANSAC between the two frames' bearings.
void FeatureTracker::rejectByRansac(const std::vector<Feature>& previous, std::vector<Feature>& current) {
  std::vector<Eigen::Vector3d> b0, b1;
  for (std::size_t i = 0; i < current.size(); ++i) {
    b0.push_back(previous[i].bearing);
    b1.push_back(current[i].bearing);
  }
  BearingRansacOptions ro;
  ro.threshold_rad = options_.ransac_threshold_px / camera_.focalLength();
  ro.confidence = options_.ransac_confidence;
  ro.max_iterations = options_.ransac_max_iterations;
  ro.seed = static_cast<std::uint64_t>(out_.t_ns);
  const BearingRansacResult r = ransacEssential(b0, b1, ro);
  if (!r.estimated) return;
  out_.ransac_tested = static_cast<int>(current.size());
  std::vector<Feature> kept;
  for (std::size_t i = 0; i < current.size(); ++i) {
    if (r.inlier[i]) {
      out_.ransac_inlier_px.push_back(current[i].px);
      kept.push_back(current[i]);
    } else {
      out_.ransac_outlier_px.push_back(current[i].px);
    }
  }
  current = std::move(kept);
}

// Step 4: longest tracks first; each one claims a disc of radius min_distance_px.
void FeatureTracker::enforceSpacing(std::vector<Feature>& features, cv::Mat& free_mask) {
  std::stable_sort(features.begin(), features.end(),
                   [](const Feature& a, const Feature& b) { return a.track_length > b.track_length; });
  const int radius = static_cast<int>(std::lround(options_.min_distance_px));
  std::vector<Feature> kept;
  for (const auto& f : features) {
    if (!inMask(free_mask, f.px)) {
      ++out_.lost_spacing;
      continue;
    }
    if (radius > 0)
      cv::circle(free_mask,
                 cv::Point(static_cast<int>(std::lround(f.px.x())), static_cast<int>(std::lround(f.px.y()))),
                 radius, cv::Scalar(0), cv::FILLED);
    kept.push_back(f);
  }
  features = std::move(kept);
}

// Step 5: Shi-Tomasi corners in the free part of the mask, up to the target count.
void FeatureTracker::detectNew(const cv::Mat& image, const cv::Mat& raw, const cv::Mat& free_mask,
                               std::vector<Feature>& features) {
  const int wanted = options_.max_features - static_cast<int>(features.size());
  // Detect when min_missing_to_detect are missing, and, after a detection that could not reach the
  // target (the image has no room or no texture for more), only once some of its tracks are lost.
  const int count = static_cast<int>(features.size());
  ++frames_since_detection_;
  if (wanted <= 0 || (!out_.first && (wanted < options_.min_missing_to_detect ||
                                      (count >= detect_below_ &&
                                       frames_since_detection_ < options_.max_frames_between_detections))))
    return;
  frames_since_detection_ = 0;
  // Shi-Tomasi's quality level is relative to the strongest corner in the free mask, so a few
  // strong corners (a checkerboard) hide the weaker ones: on the first frame up to three rounds,
  // each with the corners found so far masked out. Twice as many candidates as wanted, strongest first: those
  // the SNR test refuses are replaced in the same round.
  if (options_.min_corner_snr > 0.0) out_.noise_dn = measureImageQuality(raw, mask_, 8).noise_dn;
  const int side = std::max(3, options_.window_px / 2);
  const int radius = static_cast<int>(std::lround(options_.min_distance_px));
  cv::Mat free = free_mask.clone();
  const int rounds = out_.first ? 3 : 1;  // later frames accumulate the weaker corners over time
  for (int round = 0; round < rounds && out_.detected < wanted; ++round) {
    const int need = wanted - out_.detected;
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(image, corners, options_.min_corner_snr > 0.0 ? 2 * need : need,
                            options_.quality_level, std::max(1.0, options_.min_distance_px), free,
                            options_.block_size);
    const int before = out_.detected;
    for (const auto& c : corners) {
      if (out_.detected == wanted) break;
      const cv::Point pc(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y)));
      cv::circle(free, pc, radius, cv::Scalar(0), cv::FILLED);  // refused ones too: not found again
      if (options_.min_corner_snr > 0.0 &&
          cornerSnr(raw, pc.x, pc.y, side, out_.noise_dn) < options_.min_corner_snr) {
        ++out_.rejected_as_noise;
        continue;
      }
      Feature f;
      f.px = Eigen::Vector2d(c.x, c.y);
      const auto b = camera_.unproject(f.px);
      if (!b) continue;
      f.bearing = *b;
      f.id = next_id_++;
      if (options_.refine_against_first) {
        // A patch with too little texture for an affine fit keeps the frame-to-frame track alone.
        detail::Patch patch = detail::samplePatch(image, f.px, options_.window_px / 2);
        if (patch.usable())
          first_patch_[f.id] =
              std::make_shared<FirstPatch>(FirstPatch{std::move(patch), Eigen::Matrix2d::Identity()});
      }
      features.push_back(f);
      ++out_.detected;
    }
    if (out_.detected == before) break;
  }
  // A detection that leaves nothing to track (a black or blank frame) waits for nothing: the next
  // frame detects again, so that one bad frame costs the tracks of one frame, not
  // max_frames_between_detections of them.
  const int after = static_cast<int>(features.size());
  detect_below_ = after >= options_.max_features - options_.min_missing_to_detect
                      ? options_.max_features
                      : std::max(1, after - std::max(1, options_.min_missing_to_detect / 2) + 1);
}

}  // namespace strata::visual
