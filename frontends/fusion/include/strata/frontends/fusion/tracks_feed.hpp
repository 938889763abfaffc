// Feature tracks from a file (the EqVIO preprocessed EuRoC tracks, camera/eqvio_tracks.hpp) as the
// visual source's input, and the time-ordered feed of tracks + IMU into an Estimator: the same
// back end as the image frontend, without the images.
#pragma once

#include <cstdint>
#include <vector>

#include <strata/frontends/camera/eqvio_tracks.hpp>
#include <strata/frontends/fusion/estimator.hpp>

namespace strata::fusion {

/// Frames with fewer features than this are declared failed: fewer than 5 points fix no relative
/// pose (the 5-point minimal problem), so such a frame's factors cannot be checked by anything.
constexpr int kMinTrackFeatures = 5;

/// The file's pinhole camera (image size 2·(cx, cy), the file does not store it), its T_B_C and
/// pixel σ, over the defaults of VisualSourceParams.
VisualSourceParams tracksVisualParams(const camera::EqvioTracks& tracks);

/// One VisualFrame per file frame: normalised coordinates → pixels through the file's intrinsics;
/// health failed when fewer than min_features are tracked.
std::vector<VisualFrame> framesFromTracks(const camera::EqvioTracks& tracks,
                                          int min_features = kMinTrackFeatures);

struct TracksFeedResult {
  std::size_t frames = 0, imu_samples = 0;
  double estimator_s = 0.0;  ///< wall time inside addImu / addVisualFrame
};

/// Per frame, the IMU samples up to its time, then the frame; then the remaining IMU. Samples and
/// frames before `t_start_ns` (the initial state's time) are skipped.
TracksFeedResult feedTracks(const std::vector<VisualFrame>& frames, const std::vector<ImuSample>& imu,
                            Estimator& estimator, std::int64_t t_start_ns = 0);

}  // namespace strata::fusion
