// The SubT-like sensor simulator: IMU (white noise + bias random walk), 16-beam spinning LiDAR
// (per-point time, motion during the sweep, range noise) and a global-shutter equidistant fisheye
// camera rendered by ray casting, written in the EuRoC / ASL layout. Deterministic for a seed.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/sim_scene.hpp>
#include <strata/frontends/datasets/sim_trajectory.hpp>

namespace strata::datasets::sim {

struct ImuConfig {
  double rate_hz = 200.0;
  // Xsens MTi-class figures (continuous-time densities, Kalibr convention).
  double gyroscope_noise_density = 1.2e-4;      ///< rad/s/√Hz (0.007 °/s/√Hz)
  double gyroscope_random_walk = 2.0e-5;        ///< rad/s²/√Hz
  double accelerometer_noise_density = 1.2e-3;  ///< m/s²/√Hz (120 µg/√Hz)
  double accelerometer_random_walk = 2.0e-4;    ///< m/s³/√Hz
  double initial_gyro_bias_sigma = 0.005;       ///< rad/s
  double initial_accel_bias_sigma = 0.05;       ///< m/s²
};

/// A stretch of a run, in seconds since the dataset's first sample (the rest included): [begin_s, end_s).
struct TimeWindow {
  double begin_s = 0.0, end_s = 0.0;
  bool contains(double t_s) const { return t_s >= begin_s && t_s < end_s; }
};
/// Whether `t_s` lies in any of the windows.
bool inAnyWindow(const std::vector<TimeWindow>& windows, double t_s);

struct LidarConfig {
  bool enabled = true;
  double rate_hz = 10.0;
  int beams = 16;
  double min_elevation_deg = -15.0, max_elevation_deg = 15.0;  ///< Velodyne Puck (VLP-16) pattern
  double horizontal_resolution_deg = 0.2;
  double min_range_m = 0.4, max_range_m = 100.0;
  double range_noise_sigma_m = 0.03;
  SE3 T_B_L = SE3(SO3(), Vector3(0.0, 0.0, 0.12));  ///< horizontal, on top of the IMU
  /// Sensor loss: no sweep that starts in one of these windows is written (the driver stopped
  /// publishing; lidar0/data.csv has the gap). The sweeps are still simulated, so every other
  /// sweep is the one a run without the loss writes.
  std::vector<TimeWindow> drop;
};

struct CameraConfig {
  bool enabled = true;
  double rate_hz = 15.0;
  int width = 320, height = 256;
  double focal_px = 90.0;  ///< equidistant: r = f·θ
  double fov_deg = 190.0;  ///< pixels beyond fov/2 from the axis are black
  double exposure = 1.0;
  double read_noise_dn = 1.5;
  /// Sensor loss: frames taken in these windows are written with every pixel at blank_level
  /// (0: black, a covered lens or the lights out; 255: saturated, a flash or the sun). The frames
  /// are still rendered, so every other frame is the one a run without the loss writes.
  std::vector<TimeWindow> blank;
  int blank_level = 0;
  /// Forward-looking: camera z = body x, camera x = −body y, camera y = −body z.
  SE3 T_B_C =
      SE3(SO3(Matrix3((Matrix3() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished())), Vector3(0.08, 0.0, 0.02));
};

struct SimConfig {
  ImuConfig imu;
  LidarConfig lidar;
  CameraConfig camera;
  double control_spacing_m = 2.0;  ///< B-spline control-point spacing
  /// Seconds still at the first pose before the flight (for static IMU initialisation); a run
  /// lasts rest_s + its flight duration.
  double rest_s = 0.0;
  std::int64_t start_time_ns = 1600000000000000000LL;
};

/// Tilts the LiDAR's mount: T_B_L rotated by `pitch_deg` about the body's y axis (nose down for
/// positive angles), keeping its position. A tilted sensor's scan planes are no longer level, so
/// a test of the gate must find a scene's free direction from the data, not as a sensor axis.
void tiltLidar(LidarConfig& c, double pitch_deg);
/// How far the LiDAR sees, for Scenario::unobservable.
SensorReach sensorReach(const LidarConfig& c);

/// Defaults overridden by the keys present in a YAML file (same layout as config/sim_default.yaml);
/// an unknown key is an InputError naming file and line.
SimConfig loadSimConfig(const std::string& yaml_path);
void writeSimConfig(const std::string& yaml_path, const SimConfig& c);
/// The path of config/sim_default.yaml in the source tree.
std::string defaultSimConfigPath();

struct ImuSimulation {
  std::vector<ImuSample> samples;
  std::vector<GroundTruthState> ground_truth;  ///< at every IMU sample, with the true biases
};
ImuSimulation simulateImu(const SplineTrajectory& traj, const ImuConfig& c, std::int64_t start_ns,
                          std::mt19937_64& rng, bool noise = true);

/// Unit ray of each LiDAR firing in the LiDAR frame; column-major (all beams of column 0 first).
Vector3 lidarRay(const LidarConfig& c, int beam, int column);
int lidarColumns(const LidarConfig& c);
double lidarElevationDeg(const LidarConfig& c, int beam);  ///< evenly spread, beam 0 lowest
/// One sweep of 1 / rate_hz seconds stamped `t_ns`, the LiDAR at pose T_W_L(dt) dt seconds into
/// the sweep: each column fires at its own time and pose (offset dt), points are expressed in the
/// LiDAR frame of their own firing time, with intensity and ring. c.T_B_L is not used.
LidarScan simulateLidarSweep(const Scene& scene, const std::function<SE3(double)>& T_W_L,
                             const LidarConfig& c, std::int64_t t_ns, std::mt19937_64& rng);
/// The sweep of a LiDAR on the body of `traj` starting at t_start (seconds since the trajectory
/// start), stamped t_start_ns.
LidarScan simulateLidarScan(const Scene& scene, const SplineTrajectory& traj, const LidarConfig& c,
                            double t_start, std::int64_t t_start_ns, std::mt19937_64& rng);

/// Equidistant fisheye model with k1..k4 = 0: pixel ↦ unit ray in the camera frame (false beyond fov).
bool fisheyeRay(const CameraConfig& c, double u, double v, Vector3& ray);
CameraCalibration cameraCalibration(const CameraConfig& c);
/// The calibrations the simulator writes as imu0/ and lidar0/sensor.yaml (for feeding a simulation
/// in process, without files).
ImuCalibration imuCalibration(const ImuConfig& c);
LidarCalibration lidarCalibration(const LidarConfig& c);
/// Grey image (row-major width × height) seen from camera pose T_W_C.
std::vector<std::uint8_t> renderFisheye(const Scene& scene, const CameraConfig& c, const SE3& T_W_C,
                                        std::mt19937_64& rng);

/// Writes 8-bit greyscale PNG (zlib, filter 0).
void writePngGray(const std::string& path, int width, int height, const std::vector<std::uint8_t>& pixels);

struct SimulationSummary {
  std::size_t imu_samples = 0, camera_frames = 0, lidar_scans = 0, lidar_points = 0;
  std::size_t lidar_dropped = 0,
              camera_blanked = 0;  ///< sensor loss (LidarConfig::drop, CameraConfig::blank)
  double path_length_m = 0.0, max_speed_mps = 0.0;
  double imu_s = 0.0, lidar_s = 0.0, camera_s = 0.0, write_s = 0.0;  ///< wall-clock time per stage
};

/// Writes DIR/mav0/ (covering config.rest_s of rest then `duration_s` of
/// flight){imu0,cam0,lidar0,state_groundtruth_estimate0}/, DIR/sim_config.yaml and
/// DIR/sim_scenario.yaml (the scenario's name and description, read by readScenarioName).
/// `progress(fraction)` is called now and then (may be empty).
SimulationSummary runSimulation(const Scenario& scenario, const SimConfig& config, std::uint64_t seed,
                                double duration_s, const std::string& out_dir,
                                const std::function<void(double)>& progress = {});

/// The scenario name runSimulation wrote into DIR/sim_scenario.yaml; InputError naming the file
/// when it is missing or has no name.
std::string readScenarioName(const std::string& dataset_dir);

}  // namespace strata::datasets::sim
