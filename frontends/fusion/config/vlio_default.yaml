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
  map_sparse_plane_radius_m: 0.0  # a sparse fit (ring line) is grown over the map points this near (0: off; room: 1.5)
  map_max_distance_m: 100.0   # map trimmed around the sensor (bounds memory)
  point_sigma_m: 0.05         # point-to-plane standard deviation
  max_iterations: 30          # Gauss-Newton iterations of one registration
  max_correspondence_m: 2.0   # correspondence gate, first iteration ...
  min_correspondence_m: 0.5   # ... shrinking to this
  min_correspondences: 20     # fewer: the registration fails (the sweep is rejected)
  min_aligned_fraction: 0.005 # X-ICP: a direction with less of the inlier weight within 45 deg is not localizable
  restart_map_after_failures: 10  # consecutive failures before the map restarts at the estimate
  max_correction_m: 1.0       # a registration farther from the IMU prediction is refused
  max_correction_rad: 0.2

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
