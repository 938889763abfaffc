// EuRoC / ASL "mav0" layout: imu0/, cam0/, lidar0/ (our extension in the same spirit) and
// state_groundtruth_estimate0/, each with data.csv (ns stamps) and sensor.yaml.
// Ground truth csv: `t, p(3), q(w x y z), v(3), b_gyro(3), b_accel(3)` — the EuRoC file and the
// OpenVINS copies (`#time(ns),px,py,pz,qw,...`) share the column order; 8-column files (t, p, q)
// are accepted too (velocity and biases are then unknown).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {

struct ImuSample {
  std::int64_t t_ns = 0;
  Vector3 gyro = Vector3::Zero();   ///< rad/s, in the IMU frame
  Vector3 accel = Vector3::Zero();  ///< m/s², specific force in the IMU frame
};

struct CameraFrame {
  std::int64_t t_ns = 0;
  std::string image_path;  ///< absolute path of the image file
};

struct LidarScanRef {
  std::int64_t t_ns = 0;   ///< start of the sweep; point times are offsets from it
  std::string scan_path;   ///< absolute path of the .pcd file
};

struct GroundTruthState {
  std::int64_t t_ns = 0;
  SE3 T_W_B;
  Vector3 v_W = Vector3::Zero();
  Vector3 bias_gyro = Vector3::Zero();
  Vector3 bias_accel = Vector3::Zero();
  bool has_velocity_and_bias = false;
};

/// imu0/sensor.yaml: Kalibr continuous-time densities (CONVENTIONS.md, "Costs and noise").
struct ImuCalibration {
  SE3 T_B_S;
  double rate_hz = 0.0;
  double gyroscope_noise_density = 0.0;
  double gyroscope_random_walk = 0.0;
  double accelerometer_noise_density = 0.0;
  double accelerometer_random_walk = 0.0;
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

std::vector<ImuSample> readEurocImu(const std::string& csv_path);
std::vector<CameraFrame> readEurocCamera(const std::string& cam_dir);   ///< reads cam_dir/data.csv
std::vector<LidarScanRef> readEurocLidar(const std::string& lidar_dir); ///< reads lidar_dir/data.csv
std::vector<GroundTruthState> readEurocGroundTruth(const std::string& csv_path);
Trajectory toTrajectory(const std::vector<GroundTruthState>& states);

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
  std::vector<GroundTruthState> ground_truth;
};
/// `root` is the folder holding mav0/ (or mav0 itself).
EurocDataset loadEuroc(const std::string& root);

}  // namespace strata::datasets
