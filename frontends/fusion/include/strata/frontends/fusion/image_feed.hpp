// Images as the visual source's input: the visual frontend (KLT tracker, VisualHealth on the raw
// image, LiDAR depth from the newest sweep) turns each cam0 image into a VisualFrame, and the feed
// gives the estimator IMU, sweeps and frames of a EuRoC-layout dataset in time order.
#pragma once

#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include <strata/frontends/fusion/dataset_feed.hpp>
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

class ImageFrontend {
 public:
  ImageFrontend(const visual::Camera& camera, const SE3& T_B_C, const ImageFrontendParams& params = {});
  /// Tracks one grey image (CV_8U) taken at t_ns: the features (track id, pixel, LiDAR range when
  /// the newest sweep gives one) and the health verdict of the raw image.
  VisualFrame process(const cv::Mat& grey, std::int64_t t_ns);
  /// The sweep's points (LiDAR frame) and end time, for the depth of the following images.
  void setSweep(const std::vector<Vector3>& points_L, std::int64_t t_end_ns, const SE3& T_B_L);
  const visual::FeatureTracker& tracker() const { return tracker_; }
  double lastMs() const { return last_ms_; }

 private:
  visual::Camera camera_;
  SE3 T_B_C_;
  ImageFrontendParams params_;
  visual::FeatureTracker tracker_;
  visual::LidarDepth depth_;
  std::int64_t sweep_end_ns_ = -1;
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
