// KLT feature tracker (the VINS-Mono front end's design, Qin et al., T-RO 2018, §IV-A), on any
// camera model of camera.hpp:
//   1. pyramidal Lucas-Kanade (Bouguet 2000) from the previous frame, started at the position a
//      constant image velocity predicts (the feature's last flow; for a new feature the median flow
//      of the tracked ones), then back again: a track
//      whose backward result misses its start by more than fb_threshold_px is dropped (Kalal et al.,
//      "Forward-Backward Error", ICPR 2010);
//   2. tracks leaving the valid-pixel mask (a fisheye's black border) or whose pixel does not
//      unproject are dropped; then (refine_against_first) each track's patch as it was when
//      detected is fitted into the image with an affine model (affine_patch.hpp), which replaces
//      the pixel, so that frame-to-frame errors do not add up along the track;
//   3. RANSAC on the bearings of the survivors (bearing_ransac.hpp) drops those that disagree
//      with the frame-to-frame epipolar geometry;
//   4. tracks closer than min_distance_px to a longer track are dropped (long tracks win);
//   5. Shi-Tomasi corners (Shi & Tomasi, CVPR 1994) top the count up to max_features, at least
//      min_distance_px from every track and inside the mask, when min_missing_to_detect are missing;
//      a corner whose weaker gradient direction over a patch window_px / 2 wide stands less than
//      min_corner_snr above the image's noise (cornerSnr, image_quality.hpp) is noise or an edge,
//      not a corner, and is not taken. Shi-Tomasi's quality level
//      is relative to the strongest corner, so without this a dark or blank image (or a LUT that
//      stretches one) fills up with noise corners, which track for a frame or two and pass the
//      epipolar test when the camera moves along its axis (zero flow fits a pure translation).
// Each feature keeps its id while tracked; its track length counts the frames it was seen in.
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include <strata/frontends/visual/bearing_ransac.hpp>
#include <strata/frontends/visual/camera.hpp>

namespace strata::visual {

struct TrackerOptions {
  int max_features = 150;  ///< target count (VINS-Mono's MAX_CNT); more costs tracking time
  /// Spacing of features: spreads them over the image. ≤ 0: 0.6·√(image area / max_features), the
  /// spacing at which max_features tile the image (29 px for 150 on 752 × 480, VINS-Mono's 30).
  double min_distance_px = 0.0;
  double quality_level = 0.01;  ///< Shi-Tomasi: corners weaker than this × the strongest are ignored
  int block_size = 3;           ///< Shi-Tomasi structure-tensor window
  /// Detection runs only when at least this many features are missing: it scans the whole image,
  /// so topping up one or two lost tracks costs as much as a full detection (0: always top up).
  int min_missing_to_detect = 10;
  /// After a detection that stays short of the target, the next waits until half as many are lost
  /// or this many frames have passed (the view changes: new texture comes in); when nothing at all
  /// is tracked (after a black frame) the next frame detects again.
  int max_frames_between_detections = 5;
  /// cornerSnr below which a corner is noise or an edge (0: keep all corners). Higher: fewer,
  /// better-conditioned features; the dark and blank images then yield none.
  double min_corner_snr = 2.0;
  /// LK window side; larger tolerates blur, costs time, smears edges, and deforms more under
  /// motion along the view (the patch scales; the translational LK model then drifts along the
  /// flow). ≤ 0: 0.035·√(image area), odd — the share of the image VINS-Mono's 21 px is on its
  /// 752 × 480 camera (21 there; 11 on a 320 × 256 one, where 21 px spans 13° of a 90 px/rad
  /// fisheye and the tracks of a corridor flight drift ~1.3× more: test_visual_sim).
  int window_px = 0;
  int pyramid_levels = 3;  ///< LK pyramid levels above the image: motion up to ~2^levels × window/2
  int lk_iterations = 30;
  /// Start LK where the last flow predicts: fewer losses and wrong matches under fast turns, at no
  /// cost when the camera is still.
  bool predict_flow = true;
  double lk_epsilon = 0.01;
  double fb_threshold_px = 0.5;  ///< forward-backward disagreement beyond which a track is dropped
  /// After the frame-to-frame LK, fit each track's first patch (as it was when detected) into the
  /// image with an affine model (affine_patch.hpp), so that the pixel does not drift along the track
  /// as frame-to-frame errors add up; a track whose fit does not converge within window_px / 2 of
  /// the frame-to-frame pixel is dropped (tracks get shorter). Costs one small Gauss-Newton per
  /// track and frame (about as much as the LK itself). On by default: down a simulated corridor
  /// the median drift after 8-15 frames is 0.34 px against 1.31 px frame to frame (test_visual_sim).
  bool refine_against_first = true;
  /// RANSAC inlier threshold, pixels; converted to an angle with the focal length.
  double ransac_threshold_px = 1.0;
  double ransac_confidence = 0.99;
  int ransac_max_iterations = 200;
  /// The valid mask is eroded by this: more than window_px / 2, so that no LK window reaches an
  /// invalid pixel (a fisheye's black rim is a strong, static edge that would hold tracks in place).
  int mask_margin_px = 14;
};

struct Feature {
  std::uint64_t id = 0;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();  ///< unit, camera frame
  int track_length = 1;                                ///< frames seen in, this one included
  Eigen::Vector2d flow_px = Eigen::Vector2d::Zero();   ///< displacement since the previous frame
};

/// Wall time of each stage of the last track() call, milliseconds.
struct TrackerTiming {
  double pyramid_ms = 0.0, tracking_ms = 0.0, ransac_ms = 0.0, detection_ms = 0.0, total_ms = 0.0;
};

struct FrameTracks {
  std::int64_t t_ns = 0;
  std::vector<Feature> features;  ///< tracked ones first (track_length ≥ 2), then new ones
  bool first = false;             ///< no previous frame: every feature is new
  int tracked = 0;                ///< features carried over from the previous frame
  int detected = 0;               ///< new features this frame
  int lost_lk = 0, lost_fb = 0, lost_mask = 0, lost_spacing = 0;
  int lost_refine = 0;  ///< the first patch's affine fit failed (refine_against_first)
  /// RANSAC between the previous and this frame: pairs tested and pixels (this frame) of the
  /// rejected ones. ransac_tested == 0 when there were too few pairs to fit a model.
  double noise_dn = 0.0;      ///< the image's noise estimate when detection ran
  int rejected_as_noise = 0;  ///< corners refused by min_corner_snr
  int ransac_tested = 0;
  std::vector<Eigen::Vector2d> ransac_outlier_px;
  std::vector<Eigen::Vector2d> ransac_inlier_px;
  TrackerTiming timing;
};

class FeatureTracker {
 public:
  /// `valid_mask`: CV_8U, 255 where features may live; empty → validPixelMask(camera, margin).
  FeatureTracker(const Camera& camera, const TrackerOptions& options = {}, cv::Mat valid_mask = {});

  /// Tracks into `image` (CV_8UC1, the camera's size) taken at t_ns; stamps must increase.
  /// `raw`: the sensor's image before a brightness LUT, when one was applied. The corner-SNR test
  /// runs on it: a LUT's gain differs from grey to grey (highest where the histogram peaks, on flat
  /// walls), so noise measured over the LUT's output underestimates the noise there.
  const FrameTracks& track(const cv::Mat& image, std::int64_t t_ns, const cv::Mat& raw = cv::Mat());

  const FrameTracks& last() const { return out_; }
  const cv::Mat& validMask() const { return mask_; }
  const Camera& camera() const { return camera_; }
  const TrackerOptions& options() const { return options_; }  ///< min_distance_px resolved

 private:
  void trackFromPrevious(std::vector<Feature>& previous, std::vector<Feature>& current);
  void refineAgainstFirst(const cv::Mat& image, std::vector<Feature>& previous,
                          std::vector<Feature>& current);
  void rejectByRansac(const std::vector<Feature>& previous, std::vector<Feature>& current);
  void enforceSpacing(std::vector<Feature>& features, cv::Mat& free_mask);
  void detectNew(const cv::Mat& image, const cv::Mat& raw, const cv::Mat& free_mask,
                 std::vector<Feature>& features);

  Camera camera_;
  TrackerOptions options_;
  cv::Mat mask_;
  std::vector<cv::Mat> prev_pyramid_, pyramid_;
  std::vector<Feature> prev_features_;
  struct FirstPatch;  // the patch of a track when detected, and its last affine fit
  std::unordered_map<std::uint64_t, std::shared_ptr<FirstPatch>> first_patch_;
  std::uint64_t next_id_ = 0;
  int detect_below_ = 0,
      frames_since_detection_ = 0;  // detection runs while fewer features than this are tracked
  std::int64_t last_t_ns_ = 0;
  bool has_previous_ = false;
  FrameTracks out_;
};

}  // namespace strata::visual
