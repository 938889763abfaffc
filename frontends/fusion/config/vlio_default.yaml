# vlio_run / strata::fusion::Estimator configuration: every key with its default.
# Precedence: these defaults < the dataset's sensor.yaml files (imu0: noise densities and T_BS;
# lidar0: T_BS) < a --config file. A --config file needs only the keys it changes; an unknown key
# is an error naming the file and line.

imu:
  # Kalibr / EuRoC sensor.yaml names, continuous-time densities. Read from imu0/sensor.yaml when
  # the dataset has one; uncomment to override.
  # gyroscope_noise_density: 1.2e-4      # rad/s/sqrt(Hz)
  # gyroscope_random_walk: 2.0e-5        # rad/s^2/sqrt(Hz)
  # accelerometer_noise_density: 1.2e-3  # m/s^2/sqrt(Hz)
  # accelerometer_random_walk: 2.0e-4    # m/s^3/sqrt(Hz)
  integration_noise_density: 0.0         # m/s/sqrt(Hz), GTSAM's integrationCovariance

lidar:
  min_range_m: 0.5            # drop the platform itself
  max_range_m: 100.0
  scan_voxel_m: 0.5           # downsampling of the registered sweep ...
  min_scan_points: 500        # ... halved while fewer points remain (a 2.5 m shaft) ...
  min_scan_voxel_m: 0.0625    # ... down to this
  map_voxel_m: 0.5            # world-frame map voxels (plane neighbourhoods up to this size)
  map_min_plane_spread: 0.05  # planes need lambda1 >= this * lambda2 of their neighbours (rejects ring lines)
  map_plane_neighbors: 8      # neighbours of a plane fit
  map_sparse_plane_radius_m: 1.0  # a sparse fit (ring line) is grown over the map points this near (0: off)
  map_max_distance_m: 100.0   # map trimmed around the sensor (bounds memory)
  point_sigma_m: 0.05         # point-to-plane standard deviation
  max_iterations: 30          # Gauss-Newton iterations of one registration
  max_correspondence_m: 2.0   # correspondence gate, first iteration ...
  min_correspondence_m: 0.5   # ... shrinking to this
  min_correspondences: 20     # fewer: the registration fails (the sweep is rejected)
  min_aligned_fraction: 0.005 # X-ICP: a direction with less of the inlier weight within 45 deg is not localizable
  restart_map_after_failures: 10  # consecutive failures before the map restarts at the estimate
  max_correction_m: 1.0       # a registration farther from the IMU prediction (in the directions kept) is refused
  max_correction_rad: 0.2
  map_relative: false         # registrations relative to the pose that last extended the map (covariance grows like odometry; nees-report.md)

gate:
  enabled: true               # false: every registration enters with its full information
  signal: either              # eigenvalues | localizability (X-ICP, lidar.min_aligned_fraction) | either
  condition_enter: 1000.0     # a direction is degenerate when lambda_max/lambda > this ...
  condition_leave: 300.0      # ... and released below this (for min_dwell sweeps)
  min_eigenvalue_enter: 100.0 # or when its information lambda < this (sigma > 0.1 m) ...
  min_eigenvalue_leave: 300.0
  min_dwell: 5                # sweeps past the leave threshold before a direction is released
  partial: true               # enter degenerate sweeps as partial factors (false: reject them)
  min_kept_directions: 1
  reference_snap_deg: 15.0    # a withheld translation this close to the world vertical is withheld exactly along it (0: off)

visual:
  # The visual source (--mode vio | fused; visual_source.hpp) and its image frontend (image_feed.hpp).
  pixel_sigma: 1.0                  # px, an observation's noise (Huber at 1.345 sigma on top): lower trusts tracks more against the IMU and LiDAR
  keyframe_parallax_px: 10.0        # a new keyframe (a state) once the median shared track moved this far: more gives better-conditioned depths and a longer window in time, but longer IMU factors between keyframes
  keyframe_min_shared_ratio: 0.5    # ... or once fewer than this share of the last keyframe's tracks is still seen
  keyframe_max_interval_s: 0.5      # ... or after this long (bounds an IMU factor's length when nothing moves)
  keyframe_min_interval_s: 0.04     # never two keyframes closer than this (an IMU factor over ms has no usable covariance)
  max_prediction_error_px: 10.0     # an observation this far from its IMU-predicted reprojection is an outlier, left out: lower refuses track jumps sooner, and good tracks after a poor prediction
  min_parallax_deg: 1.0             # a landmark is triangulated from two rays parting at least this much ...
  default_depth_m: 0.0              # ... else starts at this depth (0: such tracks wait for parallax or a LiDAR range; a fixed depth is wrong somewhere: too near down a corridor, too far in a room)
  min_depth_m: 0.1                  # landmark depths outside [min, max] are refused
  max_depth_m: 200.0
  inverse_depth_prior_sigma: 0.5    # 1/m, the weak prior on every landmark's inverse depth: keeps a low-parallax landmark from making the window singular; smaller trusts the initial depth more
  stationary_parallax_px: 0.5       # a keyframe whose shared tracks moved less than this (median) adds a zero-velocity prior (0: off) ...
  stationary_min_shared: 8          # ... when at least this many tracks are shared
  stationary_velocity_sigma: 0.01   # m/s, that prior's sigma
  max_landmarks: 120                # live landmarks at most: bounds one update's cost; fewer constrain the pose less
  failed_frames_to_declare: 10      # refused frames in a row before the visual side is declared failed (tracks dropped, restart from the fused state)
  max_features: 150                 # features the KLT tracker keeps (VINS-Mono's MAX_CNT): more costs tracking time
  tracker_window_px: 0              # KLT window side, px (0: sized to the image, 0.035 sqrt(width x height), odd: 21 on EuRoC's 752x480, 11 on the simulator's 320x256); larger follows faster motion, smaller drifts less along the flow
  lidar_depth: true                 # fused mode: a feature's LiDAR range becomes a depth factor (false: vision alone triangulates; vlio_run --lidar-depth overrides)
  lidar_depth_max_age_s: 0.05       # ... looked up in the newest sweep when it ended within this long of the image (at 1 m/s, 5 cm of motion)
  health_failed_min_tracked: 15     # fewer tracked features: the frame's health is failed (the gate rejects it) ...
  health_degraded_min_tracked: 40   # ... fewer than this: degraded (the gate rejects degraded frames too)
  health_failed_outlier_share: 0.5  # a larger share of outliers, spread over the image: failed ...
  health_degraded_outlier_share: 0.2  # ... larger than this: degraded
  health_failed_min_snr: 3.0        # raw image signal/noise below this: failed (a dark, blank or saturated image) ...
  health_degraded_min_snr: 6.0      # ... below this: degraded; higher limits refuse dim images sooner, and lose the frames they could still use
  tracker_refine_against_first: true  # true: fit each track's first patch into every frame (affine + brightness offset) so frame-to-frame LK errors do not add up along the track (4x less drift down a corridor, test_visual_sim), one small Gauss-Newton per track and frame (about the LK's cost) and tracks about half as long; false: frame-to-frame LK only

estimator:
  window_states: 20           # fixed-lag window (2 s at 10 Hz); older states are marginalised
  max_iterations: 10          # Levenberg-Marquardt iterations per update
  max_state_interval_s: 0.5   # without sweeps the IMU makes a state this often
  sensor_timeout_s: 1.0       # a silent sensor is reported after this long

init:
  static_duration_s: 1.0      # --init static: the IMU at rest this long at the start
  static_max_gyro_std: 0.02   # rad/s: larger means moving (static initialisation refused)
  static_max_accel_std: 0.2   # m/s^2
  static_accel_bias_sigma: 0.1   # m/s^2, prior after a static start (not separable from tilt)
  prior_rotation_sigma: 1.0e-3   # rad, prior on the initial state
  prior_position_sigma: 1.0e-3   # m
  prior_velocity_sigma: 1.0e-2   # m/s
  prior_gyro_bias_sigma: 1.0e-3  # rad/s
  prior_accel_bias_sigma: 1.0e-2 # m/s^2
