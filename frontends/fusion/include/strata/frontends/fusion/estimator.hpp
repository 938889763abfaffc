// The IMU-centric estimator (in the spirit of Super Odometry, Zhao et al., IROS 2021): the IMU
// is the backbone, every other sensor a source of constraints on it.
//
// States X(k) (T_W_B), V(k) (v_W) and B(k) (IMU bias) at the measurement times, chained by an
// ImuFactor and a BiasRandomWalkFactor between consecutive states, on the FixedLagSmoother: states
// older than the window are marginalised, so per-update time and memory stay bounded over any run.
// Why not the IncrementalSmoother: it keeps every variable it was given (it cannot marginalise),
// so its memory and the tree it updates grow with the run; the fixed-lag window holds
// window_states states and one marginal prior on the oldest one's blanket, whatever the run's
// length, and an odometry-type estimator needs no more (no loop closures reach back past the
// window). Measured over a 3600 s simulated room (benchmarks/fusion/bench_long_run): the window's
// factors stay constant, the per-update time shows no trend, and the heap grows only by the
// run-long records below (trajectory(), lidarLog(), gate().log(), a few hundred bytes per sweep)
// and by the map until it covers the scene.
//
// Sources push measurements, the estimator owns time: a LiDAR sweep makes a state at its end time
// once the IMU covers it (sweeps wait in a queue until then), and while no sweep comes the IMU alone
// makes a state every max_state_interval_s. Per sweep (LiDAR source):
//   1. predict: propagate the newest state through the IMU samples (the pose at every sample time);
//   2. deskew: each point moved to the sweep end with the IMU-propagated pose of its own time;
//   3. register the sweep to the world-frame map starting from the prediction through T_B_L;
//   4. gate: the registration's information, moved to the body (H_B = Adᵀ H_L Ad, Ad = Adj(T_L_B)),
//      and the registered body pose go through the FactorGate (accept / partial / reject);
//      a partial decision adds a PartialPoseFactor that says nothing along the withheld directions;
//   5. smooth: the new state, its IMU factors and the gate's factors enter the fixed-lag smoother;
//   6. map: the sweep is inserted at the optimised pose, only when its factor was accepted or
//      partial (the map is extended only with poses the estimator trusts).
// A sensor that dies (empty sweeps, no sweep for a while, an IMU gap) gets one message and the
// estimator carries on with what is left; bad input (non-finite values, stamps going backwards)
// is refused with an InputError naming the stream and stamp, and leaves the estimator unchanged.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <strata/core/factor_gate.hpp>
#include <strata/core/fixed_lag_smoother.hpp>
#include <strata/factors/imu_params.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>
#include <strata/frontends/fusion/imu_propagation.hpp>
#include <strata/frontends/fusion/visual_source.hpp>
#include <strata/frontends/lidar/scan_registration.hpp>
#include <strata/frontends/lidar/voxel_map.hpp>

namespace strata::fusion {

inline lidar::RegistrationParams withInliers() {
  lidar::RegistrationParams p;
  p.keep_correspondences = true;
  return p;
}

/// GatePolicy's defaults with Signal::kEither: the eigenvalue tests or X-ICP localizability
/// (with LidarSourceParams::min_aligned_fraction). Why: along a 2.5 m shaft's vertical a 16-beam
/// sweep's eigen-analysis is as well conditioned as in a room (κ ≈ 100, fusion-report.md), yet
/// the registration holds the height to the map and the vertical runs away; almost no inlier
/// normal lies within 45° of it (≤ 0.1 % of the weight in 90 % of the sweeps, against ≥ 0.9 % in
/// 90 % of the room's). reference_translation = world Z (gravity's axis, which the IMU observes):
/// a withheld translation within reference_snap_deg (15°) of the vertical is withheld exactly
/// along it (shaft: vertical drift 32 m in 60 s without, fusion-report.md).
GatePolicy lidarGatePolicy();

struct LidarSourceParams {
  /// Pose of the LiDAR in the body (IMU) frame (lidar0/sensor.yaml T_BS).
  SE3 T_B_L;
  /// Points nearer than this (the platform itself) or farther are dropped before registration.
  double min_range_m = 0.5;
  double max_range_m = 100.0;
  /// Voxel size of the registered sweep: registration time is linear in its points ...
  double scan_voxel_m = 0.5;
  /// ... halved (down to min_scan_voxel_m) while fewer than min_scan_points remain
  /// (lidar::prepareScan): 500 points keep a shaft's sweep registrable and its localizability
  /// counts meaningful (X-ICP's thresholds are 150–300 aligned points).
  std::size_t min_scan_points = 500;
  double min_scan_voxel_m = 0.0625;
  /// The world-frame local map (voxel_map.hpp): 0.5 m voxels, at most 20 points each, spaced
  /// 0.1 m, kept within 100 m of the sensor; plane checks as LidarOdometry's; a sparse ring arc
  /// (a line within one voxel) grown into the plane of the map points within 1 m
  /// (VoxelMapParams::sparse_plane_radius_m). Room, 60 s, sweeps with a false flag: 18.5 % /
  /// 7.2 % / 6.2 % / 16.4 % with 0 / 1.0 / 1.5 / 2.0 m; the shortest reach that joins a 16-beam
  /// sensor's neighbouring floor rings (1–2 m apart), since a longer one also reaches across a
  /// 2.5 m shaft's corners (a 6 s shaft flight: 53 of 59 sweeps partial with 1 m, 43 with 1.5 m).
  lidar::VoxelMapParams map{0.5, 20, 0.1, 100.0, 8, 5, 0.1, 0.1, 0.05, 1.0};
  /// X-ICP localizability (core/degeneracy.hpp) relative to the sweep: a direction is not
  /// localizable when less than this share of the inliers' weight has its normal (or p × n) within
  /// 45° of it. 0.005 lies between the simulated shaft's vertical (≤ 0.001 in 90 % of sweeps) and
  /// the room's weakest direction (≥ 0.009 in 90 %); it is chosen on those scenes (report).
  double min_aligned_fraction = 0.005;
  /// keep_correspondences is on: the inliers feed the gate's localizability signal.
  lidar::RegistrationParams registration = withInliers();
  /// Consecutive failed registrations (too few correspondences) after which the map is cleared
  /// and restarted from the sweep at the estimated pose (the old map no longer overlaps).
  int restart_map_after_failures = 10;
  /// A registration that ends farther than this from the IMU prediction is refused (it converged
  /// elsewhere: one sweep of IMU drift is centimetres). Measured in the directions that enter the
  /// graph: all six with the gate off, the kept ones of a partial factor (along a withheld one a
  /// degenerate registration slides freely, a shaft's vertical by metres, and enters nothing).
  double max_correction_m = 1.0;
  double max_correction_rad = 0.2;
  /// true: a registration enters relative to the anchor, the newest state whose sweep extended
  /// the map (MapRelativeFactor), while that state is in the window; the map's drift is then in
  /// the covariance, which grows like an odometry's. false: absolute (PartialPoseFactor), the
  /// map's error in no covariance. Measured in nees-report.md (NEES and ATE, both settings).
  bool map_relative = false;
};

struct StaticInitParams {
  /// The IMU must be at rest for this long at the start: gravity direction from the mean specific
  /// force, gyro bias from the mean rate (Forster / VINS-Mono style static initialisation).
  double duration_s = 1.0;
  /// At rest when the standard deviations over that window stay below these (a few times the
  /// noise of a MEMS IMU at 200 Hz: 0.0017 rad/s and 0.017 m/s² for the simulator's densities).
  double max_gyro_std = 0.02;  // rad/s
  double max_accel_std = 0.2;  // m/s²
  /// Prior σ of the accelerometer bias (m/s²) after a static start: at rest it is not separable
  /// from the tilt, so it is left to the motion (the simulator draws it with σ = 0.05).
  double accel_bias_sigma = 0.1;
};

struct EstimatorParams {
  /// Gravity, noise densities and random walks (imu0/sensor.yaml, Kalibr names), T_B_S.
  ImuParams imu;
  /// States in the fixed-lag window; older ones are marginalised. 20 = 2 s of a 10 Hz LiDAR: long
  /// enough for the IMU to carry a degenerate direction between informative sweeps, short enough
  /// that one update stays a few ms.
  int window_states = 20;
  /// Levenberg-Marquardt iterations per update (the window starts at the previous solution).
  int max_iterations = 10;
  /// false: every successful registration enters with its full information (the gate only logs).
  bool gate_enabled = true;
  GatePolicy gate = lidarGatePolicy();
  LidarSourceParams lidar;
  /// The visual source (visual_source.hpp); used once frames are added (needs its camera).
  VisualSourceParams visual;
  StaticInitParams static_init;
  /// Without a sweep the IMU alone makes a state this often (bounds the IMU factors' length).
  double max_state_interval_s = 0.5;
  /// A sensor silent for this long is reported once (and again when it comes back).
  double sensor_timeout_s = 1.0;
  /// Prior on the initial state (standard deviations): rad, m, m/s, rad/s, m/s².
  double prior_rotation_sigma = 1e-3, prior_position_sigma = 1e-3, prior_velocity_sigma = 1e-2;
  double prior_gyro_bias_sigma = 1e-3, prior_accel_bias_sigma = 1e-2;
  /// Receives the estimator's messages (sensor outages, initialisation); default: stderr.
  std::function<void(const std::string&)> on_message;
  /// Evaluation only, never in a deployed estimator: when set, every sweep enters the LiDAR map
  /// at the body pose this returns for the sweep's end time (a simulator's true T_W_B) instead
  /// of the estimate, so the map carries no drift of the estimator's own. What it separates: an
  /// estimator that is consistent with this map and not with its own has correct factors, noise
  /// models and covariances, and an error budget that lacks the map (nees-report.md).
  std::function<SE3(std::int64_t t_ns)> evaluation_map_pose;
};

/// A full state at a time.
struct EstimatorState {
  std::int64_t t_ns = 0;
  NavState nav;
  ImuBias bias = ImuBias::Zero();
};

/// What happened to one sweep.
struct LidarRecord {
  std::int64_t t_ns = 0;  ///< sweep end = the state's time
  std::uint64_t state = 0;
  /// As entered: accept / partial / reject (with the gate off, accept for every registration).
  GateOutcome outcome = GateOutcome::kReject;
  bool gated = false;       ///< a decision was asked of the gate (not the first or an empty sweep)
  bool registered = false;  ///< registration succeeded and stayed near the prediction
  int points = 0, correspondences = 0, iterations = 0;
  int withheld = 0;  ///< directions the gate withheld (0 unless partial)
  double registration_ms = 0.0, update_ms = 0.0;
  std::string note;  ///< why there is no factor, when there is none
  /// The registration's pose relative to the prediction, log(T_pred⁻¹·T_registered) in the body
  /// tangent [ω; ρ] (zero when registration threw); LidarSourceParams::max_correction_m bounds it.
  Vector6 correction = Vector6::Zero();
};

class Estimator {
 public:
  /// Throws std::invalid_argument on inconsistent parameters (ImuParams::validate, window < 2).
  explicit Estimator(EstimatorParams params);

  /// Starts from a given state (e.g. the dataset's ground truth); without it, the estimator
  /// initialises itself from the first static_init.duration_s of IMU (then the start must be at
  /// rest: std::runtime_error otherwise). Call before the first measurement.
  void initialize(const EstimatorState& state);

  /// Adds one IMU sample (sensor frame). InputError naming "imu" and the stamp when a value is
  /// not finite or the stamp does not increase; the estimator is unchanged then.
  void addImu(const ImuSample& sample);
  /// Adds one sweep (sensor frame, per-point times); processed as soon as the IMU covers its end.
  /// InputError naming "lidar" and the stamp on a non-finite point or a sweep that does not end
  /// after the previous one; the estimator is unchanged then.
  void addLidarScan(datasets::LidarScan scan);
  /// Adds one camera frame's features (visual_source.hpp); processed in time order with the
  /// sweeps once the IMU covers it. InputError naming "visual" and the stamp on a non-finite pixel
  /// or depth or a frame not after the previous one; std::logic_error without params.visual.camera.
  void addVisualFrame(VisualFrame frame);

  bool initialized() const { return initialized_; }
  /// The newest state (throws std::logic_error before initialisation).
  EstimatorState estimate() const;
  /// Every state so far: the smoothed estimate of those in the window, the estimate at
  /// marginalisation of the others.
  const datasets::Trajectory& trajectory() const { return trajectory_; }
  const FactorGate& gate() const { return gate_; }
  const std::vector<LidarRecord>& lidarLog() const { return lidar_log_; }
  const lidar::VoxelMap& map() const { return map_; }
  /// One record per camera frame; how often the visual side was declared failed.
  const std::vector<VisualRecord>& visualLog() const { return visual_log_; }
  int visualFailures() const { return visual_failures_; }
  /// Keyframes the visual source made states at (accepted or not).
  int visualKeyframes() const { return visual_keyframes_; }
  const FixedLagSmoother& smoother() const { return smoother_; }
  int numStates() const { return static_cast<int>(next_state_); }
  /// Sweeps still waiting for IMU coverage.
  std::size_t pendingScans() const { return pending_.size(); }

 private:
  // Step by step (estimator.cpp).
  void tryInitializeStatic();
  void startAt(const EstimatorState& state, double accel_bias_sigma);
  void processReady();
  void bridgeImuGap(const ImuSample& next);
  void processScan(const datasets::LidarScan& scan);
  void processFrame(const VisualFrame& frame);
  void afterVisualVerdict(bool accepted, VisualRecord& rec);
  void addImuOnlyState(std::int64_t t_ns);
  struct Prediction {  // the IMU's prediction of a new state X(k) at t_ns
    std::int64_t t_ns;
    std::uint64_t k;
    ImuPreintegrator pim;
    ImuTrack track;
  };
  Prediction predict(std::int64_t t_ns);
  FactorGraph gateRegistration(const lidar::PointCloud& source, const Prediction& p, LidarRecord& rec);
  FactorPtr relativeToMap(const FactorPtr& f) const;
  void commit(const Prediction& p, const FactorGraph& source_factors, const Values& source_values = {},
              const std::map<Key, std::int64_t>& source_stamps = {});
  void recordWindow();
  void trimImu();
  void message(const std::string& text) const;

  EstimatorParams params_;
  FixedLagSmoother smoother_;
  FactorGate gate_;
  lidar::VoxelMap map_;
  std::vector<ImuSample> imu_;  // from (at or before) the newest state on
  std::deque<datasets::LidarScan> pending_;
  bool initialized_ = false;
  std::uint64_t next_state_ = 0;  // index of the next state
  EstimatorState last_;           // the newest state as last optimised
  datasets::Trajectory trajectory_;
  std::vector<LidarRecord> lidar_log_;
  std::int64_t last_scan_end_ns_ = -1;
  std::int64_t last_imu_ns_ = -1;
  bool lidar_silent_ = false;
  int failed_registrations_ = 0;
  std::optional<std::uint64_t> map_anchor_;  // the newest state whose sweep extended the map
  // The visual source (processFrame, estimator.cpp).
  std::optional<VisualSource> visual_;
  std::deque<VisualFrame> pending_frames_;
  std::vector<VisualRecord> visual_log_;
  std::int64_t last_frame_ns_ = -1;
  int visual_refused_ = 0, visual_failures_ = 0, visual_keyframes_ = 0;
  bool visual_failed_ = false;
};

}  // namespace strata::fusion
