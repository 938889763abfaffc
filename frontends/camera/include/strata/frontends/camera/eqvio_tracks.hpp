// Readers for the EqVIO preprocessed EuRoC file (gtsam examples/Data/eqvio_processed_30s.csv:
// meta rows with intrinsics and the camera-IMU extrinsic, vision_feature rows with normalised image
// coordinates per landmark and frame) and for OpenVINS ground-truth csv files
// (`#time(ns),px,py,pz,qw,qx,qy,qz,...`).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/factors/camera/pinhole_camera.hpp>

namespace strata::frontends {

struct FeatureObservation {
  int landmark;
  Eigen::Vector2d normalized;  ///< (x/z, y/z) in the camera
};

struct TrackFrame {
  int index;
  std::int64_t stamp_ns;
  std::vector<FeatureObservation> features;
};

struct EqvioTracks {
  PinholeIntrinsics intrinsics;  ///< camera_fx, camera_fy, camera_cx, camera_cy
  SE3 T_B_C;                     ///< T_ci_* of the meta rows: the camera in the IMU (body) frame
  double pixel_noise_sigma = 1.0;  ///< √ eqf.measurement_noise_variance_px
  std::vector<TrackFrame> frames;  ///< by increasing frame index
};

/// Throws InputError naming file and line on malformed rows, missing meta keys or frames out of
/// time order.
EqvioTracks readEqvioTracks(const std::string& path);

struct StampedPose {
  std::int64_t stamp_ns;
  SE3 T_W_B;
};

/// OpenVINS ground truth: poses T_W_B (IMU in world), strictly increasing stamps.
std::vector<StampedPose> readOpenVinsGroundTruth(const std::string& path);

/// The pose at `stamp_ns` by interpolation on SE(3) (strata::interpolate, the geodesic) between the two neighbours;
/// false outside the trajectory or across a gap longer than `max_gap_ns`.
bool interpolatePose(const std::vector<StampedPose>& trajectory, std::int64_t stamp_ns, SE3& out,
                     std::int64_t max_gap_ns = 100'000'000);

}  // namespace strata::frontends
