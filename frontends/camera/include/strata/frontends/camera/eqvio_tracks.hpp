// Reader for the EqVIO preprocessed EuRoC file (gtsam examples/Data/eqvio_processed_30s.csv:
// meta rows with intrinsics and the camera-IMU extrinsic, vision_feature rows with normalised image
// coordinates per landmark and frame, imu rows with the raw samples). Ground truth (OpenVINS csv) is datasets::readGroundTruthCsv.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/factors/camera/pinhole_camera.hpp>
#include <strata/factors/imu_preintegrator.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>

namespace strata::camera {

struct FeatureObservation {
  int landmark;
  Eigen::Vector2d normalized;  ///< (x/z, y/z) in the camera
};

struct TrackFrame {
  int index;
  std::int64_t t_ns;
  std::vector<FeatureObservation> features;
};

struct EqvioTracks {
  PinholeIntrinsics intrinsics;  ///< camera_fx, camera_fy, camera_cx, camera_cy
  SE3 T_B_C;                     ///< T_ci_* of the meta rows: the camera in the IMU (body) frame
  double pixel_noise_sigma = 1.0;  ///< √ eqf.measurement_noise_variance_px
  std::vector<TrackFrame> frames;  ///< by increasing frame index
  std::vector<ImuSample> imu;      ///< the imu rows (sensor frame), by increasing time
};

/// Throws InputError naming file and line on malformed rows, missing meta keys, frames or imu rows
/// out of time order (a repeated imu stamp is kept once, with a warning on stderr).
EqvioTracks readEqvioTracks(const std::string& path);

/// The pose at `t_ns` by interpolation on SE(3) (strata::interpolate, the geodesic) between the two neighbours;
/// false outside the trajectory or across a gap longer than `max_gap_ns`.
bool interpolatePose(const datasets::Trajectory& trajectory, std::int64_t t_ns, SE3& out,
                     std::int64_t max_gap_ns = 100'000'000);

}  // namespace strata::camera
