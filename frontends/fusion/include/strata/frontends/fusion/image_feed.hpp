// Images as the visual source's input: the visual frontend (KLT tracker, VisualHealth on the raw
// image, LiDAR depth from the newest sweep) turns each cam0 image into a VisualFrame, and the feed
// gives the estimator IMU, sweeps and frames of a EuRoC-layout dataset in time order.
#pragma once

#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/lidar/deskew.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/lidar_depth.hpp>
#include <strata/frontends/visual/visual_health.hpp>

namespace strata::fusion {

struct ImageFrontendParams {
  visual::TrackerOptions tracker;
  visual::HealthThresholds health;
  visual::LidarDepthOptions depth;
  /// LiDAR depth is looked up in the newest sweep only when it ended within this long of the image
  /// (the sweep is used as it was taken, through the static T_C_L: at 1 m/s, 0.05 s is 5 cm).
  /// Negative: no LiDAR depth.
  double max_depth_age_s = 0.05;
};

/// The sweep's points in the LiDAR frame at t_ns (an image's time): each point moved through the
/// world with the body pose at its own time, p = T_W_L(t)⁻¹·T_W_L(τ)·p_τ (lidar::deskew to the
/// sweep's end, then the motion from the end to t). A sweep used as it was taken puts each point
/// where the LiDAR was when it fired: at 1.8 m/s, up to 18 cm along the motion over a 0.1 s sweep,
/// one side of the image too far and the other too near, which scales and skews the visual motion.
datasets::PointCloud sweepAtTime(const datasets::LidarScan& scan, const SE3& T_B_L,
                                 const lidar::PoseAtTime& T_W_B_at, std::int64_t t_ns);

/// The body's motion as the estimator has it, T_W_B(t): geodesic interpolation between its states
/// up to the newest; beyond it (a sweep still being taken, an image before its state exists) the
/// twist of the last two states held constant (LOAM's model: at 1 m/s² and 0.1 s, 5 mm). Refers to
/// the estimator's trajectory: valid until the next measurement is added. Empty before it has a
/// state.
lidar::PoseAtTime estimatorMotion(const Estimator& estimator);

class ImageFrontend {
 public:
  ImageFrontend(const visual::Camera& camera, const SE3& T_B_C, const ImageFrontendParams& params = {});
  /// Tracks one grey image (CV_8U) taken at t_ns: the features (track id, pixel, LiDAR range when
  /// the newest sweep gives one) and the health verdict of the raw image. With `T_W_B_at` (the
  /// body's motion, e.g. estimatorMotion()) the sweep is moved to the image's time first
  /// (sweepAtTime); without, it is used as it was taken.
  VisualFrame process(const cv::Mat& grey, std::int64_t t_ns, const lidar::PoseAtTime& T_W_B_at = {});
  /// The sweep (LiDAR frame, per-point times) for the depth of the following images.
  void setSweep(const datasets::LidarScan& scan, const SE3& T_B_L);
  const visual::FeatureTracker& tracker() const { return tracker_; }
  double lastMs() const { return last_ms_; }

 private:
  visual::Camera camera_;
  SE3 T_B_C_;
  ImageFrontendParams params_;
  visual::FeatureTracker tracker_;
  visual::LidarDepth depth_;
  datasets::LidarScan sweep_;
  SE3 T_B_L_;
  std::int64_t sweep_end_ns_ = -1;
  std::int64_t cloud_ns_ = -1;  // the time depth_'s cloud refers to (-1: the sweep as taken)
  double last_ms_ = 0.0;
};

/// Which streams feedDatasetWithImages gives the estimator.
struct ImageFeedOptions {
  FeedOptions feed;    ///< t_stop_ns (images and sweeps), after_sweep (also called per image)
  bool lidar = true;   ///< sweeps (LiDAR source, and depth for the frontend)
  bool camera = true;  ///< cam0 images through `frontend`
};

/// IMU, sweeps and cam0 images in time order, the IMU up to the last sweep or image (InputErrors
/// get the file appended). The frontend's
/// time is counted in estimator_s (it is part of the visual source's work); reading is not.
FeedResult feedDatasetWithImages(const datasets::EurocDataset& data, const std::string& root,
                                 Estimator& estimator, ImageFrontend* frontend,
                                 const ImageFeedOptions& options);

/// EstimatorParams::visual from the dataset's cam0/sensor.yaml (camera model, T_B_C).
VisualSourceParams datasetVisualParams(const datasets::EurocDataset& data, const std::string& root);

}  // namespace strata::fusion
