# Default parameters of the strata simulator (examples/simulate --config FILE overrides any subset).
# These equal the built-in defaults of sim::SimConfig; test_simulator checks that they stay equal.
start_time_ns: 1600000000000000000
control_spacing_m: 2   # B-spline control-point spacing along the path
rest_s: 0   # seconds still at the first pose before the flight (static IMU initialisation)
imu:   # Xsens MTi-class; continuous-time densities (Kalibr)
  rate_hz: 200
  gyroscope_noise_density: 0.00012      # rad/s/sqrt(Hz)
  gyroscope_random_walk: 2e-05        # rad/s^2/sqrt(Hz)
  accelerometer_noise_density: 0.0012  # m/s^2/sqrt(Hz)
  accelerometer_random_walk: 0.0002    # m/s^3/sqrt(Hz)
  initial_gyro_bias_sigma: 0.005      # rad/s
  initial_accel_bias_sigma: 0.05     # m/s^2
lidar:   # Velodyne Puck Lite pattern, mounted horizontally
  enabled: true
  rate_hz: 10
  beams: 16
  min_elevation_deg: -15
  max_elevation_deg: 15
  horizontal_resolution_deg: 0.2
  min_range_m: 0.4
  max_range_m: 100
  range_noise_sigma_m: 0.03
  T_B_L: [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0.12,  0, 0, 0, 1]
  drop_s: []   # sensor loss: no sweep starting in these [begin, end) windows (s since the first sample)
camera:   # global shutter, equidistant fisheye r = f*theta, grey
  enabled: true
  rate_hz: 15
  width: 320
  height: 256
  focal_px: 90
  fov_deg: 190
  exposure: 1
  read_noise_dn: 1.5
  T_B_C: [0, 0, 1, 0.08,  -1, 0, 0, 0,  0, -1, 0, 0.02,  0, 0, 0, 1]   # camera z = body x (forward)
  blank_s: []   # sensor loss: frames in these [begin, end) windows (s since the first sample) are blank
  blank_level: 0   # their pixel value: 0 black (lens covered, lights out), 255 saturated
