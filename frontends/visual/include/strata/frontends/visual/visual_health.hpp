// VisualHealth: per-frame failure detection of the visual front end (the seed thesis, §1.2 item 2
// and §2.3: feature tracking status and the distribution of 3D-2D reprojection outliers; LVI-SAM
// and VINS-Mono's failureDetection(): IMU bias magnitudes and pose jumps).
// Signals, each against a documented threshold:
//  - tracked features: carried over from the previous frame through LK, the forward-backward check
//    and RANSAC. Noise that a LUT blows up into "texture" is re-drawn every frame, so its corners do
//    not survive the forward-backward check: the count, not the number detected, is what matters
//    (on the first frame, with nothing to track from, the features detected count);
//  - outliers: with landmarks and a camera pose from the estimator, the tracked features whose
//    3D-2D reprojection misses by more than reprojection_threshold_px; without them, the RANSAC
//    outliers of the frame-to-frame epipolar check (the tracker's). Their share, and how they are
//    spread over a grid of the image: outliers in a few cells are a local disturbance (a moving
//    object, a reflection: degraded); outliers in most cells mean the geometry as a whole is not
//    being explained (failed);
//  - when the estimator gives them: the IMU bias magnitudes and the pose jump since the last frame;
//  - the raw image's signal-to-noise ratio (measureImageQuality, before any LUT): a dark room's
//    few DN of texture under the read noise still yield KLT tracks, and a LUT stretches signal and
//    noise alike, so neither the feature count nor the LUT's output can tell that the image carries
//    too little signal; the SNR of the sensor's own output can.
// Verdict: failed if any failure threshold is crossed, else degraded if any degraded threshold is,
// else healthy; `reason` names every crossed threshold with its value.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>

#include <strata/core/se3.hpp>
#include <strata/frontends/visual/camera.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/image_quality.hpp>

namespace strata::visual {

enum class HealthStatus { kHealthy, kDegraded, kFailed };
const char* healthName(HealthStatus s);

struct HealthThresholds {
  int failed_min_tracked = 15;             ///< fewer tracked features: failed (too few to constrain a pose)
  int degraded_min_tracked = 40;           ///< fewer: degraded
  double failed_outlier_share = 0.5;       ///< more outliers among the tested features, spread out: failed
  double degraded_outlier_share = 0.2;     ///< more: degraded
  int grid_cols = 4, grid_rows = 4;        ///< the grid that measures the outliers' spread
  double cell_outlier_share = 0.5;         ///< a cell with more outliers than this is an "outlier cell"
  double failed_outlier_spread = 0.5;      ///< outlier cells / occupied cells above which high shares fail
  double reprojection_threshold_px = 3.0;  ///< 3D-2D outlier
  double failed_accel_bias = 2.5;          ///< m/s² (VINS-Mono failureDetection)
  double failed_gyro_bias = 1.0;           ///< rad/s (VINS-Mono)
  double failed_jump_m = 5.0;              ///< translation between consecutive frames (VINS-Mono)
  double failed_jump_deg = 50.0;           ///< rotation between consecutive frames (VINS-Mono)
  double failed_min_snr = 3.0;    ///< image signal / noise below this: failed (noise rules the gradients)
  double degraded_min_snr = 6.0;  ///< below this: degraded
};

/// What an estimator knows, when one is attached (every field optional).
struct EstimatorState {
  std::optional<SE3> T_W_C;                                                 ///< camera pose of this frame
  const std::unordered_map<std::uint64_t, Vector3>* landmarks_W = nullptr;  ///< by feature id
  std::optional<Vector3> gyro_bias, accel_bias;
  std::optional<SE3> T_W_B, T_W_B_previous;  ///< for the pose jump
};

struct VisualHealth {
  HealthStatus status = HealthStatus::kHealthy;
  std::string reason;  ///< empty when healthy
  int tracked_features = 0;
  int tested = 0, outliers = 0;  ///< features checked for outliers and those rejected
  double outlier_share = 0.0;
  int occupied_cells = 0, outlier_cells = 0;
  double outlier_spread = 0.0;      ///< outlier_cells / occupied_cells
  bool reprojection_based = false;  ///< outliers from 3D-2D reprojection (else epipolar RANSAC)
  double gyro_bias_norm = 0.0, accel_bias_norm = 0.0, jump_m = 0.0, jump_deg = 0.0;  ///< when given
  double snr = 0.0;  ///< when the image quality is given
};

/// `image`: the raw image's quality (nullptr: not judged).
VisualHealth assessHealth(const FrameTracks& frame, const Camera& camera, const ImageQuality* image = nullptr,
                          const EstimatorState& estimator = {}, const HealthThresholds& thresholds = {});

}  // namespace strata::visual
