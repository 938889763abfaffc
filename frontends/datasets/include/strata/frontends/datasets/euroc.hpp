// EuRoC / ASL "mav0" layout: imu0/, cam0/, lidar0/ (our extension in the same spirit) and
// state_groundtruth_estimate0/, each with data.csv (ns stamps) and sensor.yaml.
// Ground truth csv: `t, p(3), q(w x y z), v(3), b_gyro(3), b_accel(3)` — the EuRoC file and the
// OpenVINS copies (`#time(ns),px,py,pz,qw,...`) share the column order; 8-column (t, p, q) and
// 11-column (+ v) files are accepted too. The readers take ns stamps, or decimal seconds.
// Every reader throws InputError naming the file and line. Stamps follow the one rule of StampOrder
// (text_parsing.hpp): a repeated stamp keeps the first row with a warning, a stamp going backwards
// is an error.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/factors/imu_params.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {

/// imu0/sensor.yaml: Kalibr continuous-time densities (CONVENTIONS.md, "Costs and noise") and T_BS,
/// straight into the IMU factors' parameters (gravity keeps the ImuParams default, Z up). T_BS
/// (identity) and rate_hz (0, unknown) may be absent, as in Kalibr's imu.yaml.
struct ImuCalibration {
  ImuParams params;  ///< gyro/accel noise densities and random walks, T_B_S
  double rate_hz = 0.0;
};

/// cam0/sensor.yaml. camera_model "pinhole" with distortion_model "radial-tangential" (k1 k2 p1 p2)
/// or "equidistant" (Kannala–Brandt k1..k4, r = f·θ·(1 + k1θ² + …), OpenCV's fisheye model).
struct CameraCalibration {
  SE3 T_B_C;
  double rate_hz = 0.0;
  int width = 0, height = 0;
  std::string camera_model;
  Eigen::Vector4d intrinsics = Eigen::Vector4d::Zero();  ///< fu fv cu cv
  std::string distortion_model;
  std::vector<double> distortion;
};

/// lidar0/sensor.yaml: a spinning multi-beam LiDAR.
struct LidarCalibration {
  SE3 T_B_L;
  double rate_hz = 0.0;                    ///< sweeps per second
  std::vector<double> beam_elevations_deg; ///< one per ring, ring 0 first
  double horizontal_resolution_deg = 0.0;
  double min_range_m = 0.0, max_range_m = 0.0;
  double range_noise_sigma_m = 0.0;
};

/// `#timestamp [ns], w_x, w_y, w_z [rad/s], a_x, a_y, a_z [m/s²]`: finite values, stamps in time
/// order (StampOrder), at least one sample.
std::vector<ImuSample> readEurocImu(const std::string& csv_path);
std::vector<CameraFrame> readEurocCamera(const std::string& cam_dir);   ///< reads cam_dir/data.csv
std::vector<LidarScanRef> readEurocLidar(const std::string& lidar_dir); ///< reads lidar_dir/data.csv
/// EuRoC or OpenVINS ground truth (8, 11 or 17 columns, all rows alike); quaternions normalised.
GroundTruth readGroundTruthCsv(const std::string& csv_path);
Trajectory toTrajectory(const std::vector<GroundTruthState>& states);

/// One reader for every sensor.yaml (OpenCV's %YAML:1.0 line accepted): missing keys, wrong types,
/// out-of-range values and a T_BS that is not rigid (kRotationFileTolerance) are InputErrors naming
/// the file, the line and the key.
ImuCalibration readImuSensorYaml(const std::string& path);
CameraCalibration readCameraSensorYaml(const std::string& path);
LidarCalibration readLidarSensorYaml(const std::string& path);

void writeEurocImu(const std::string& csv_path, const std::vector<ImuSample>& samples);
/// data.csv with `t,<t>.png` lines (file names are the stamps, as in EuRoC).
void writeEurocFrameList(const std::string& csv_path, const std::vector<std::int64_t>& stamps, const std::string& ext);
void writeEurocGroundTruth(const std::string& csv_path, const std::vector<GroundTruthState>& states);
void writeImuSensorYaml(const std::string& path, const ImuCalibration& c);
void writeCameraSensorYaml(const std::string& path, const CameraCalibration& c);
void writeLidarSensorYaml(const std::string& path, const LidarCalibration& c);

/// A whole mav0 folder; sensors whose folder is missing stay empty.
struct EurocDataset {
  std::vector<ImuSample> imu;
  std::optional<ImuCalibration> imu_calibration;
  std::vector<CameraFrame> cam0;
  std::optional<CameraCalibration> cam0_calibration;
  std::vector<LidarScanRef> lidar0;
  std::optional<LidarCalibration> lidar0_calibration;
  GroundTruth ground_truth;  ///< empty states when there is no state_groundtruth_estimate0/
};
/// `root` is the folder holding mav0/ (or mav0 itself).
EurocDataset loadEuroc(const std::string& root);

}  // namespace strata::datasets
