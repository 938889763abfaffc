# Static start of a multirotor with its rotors running (EuRoC's VI-sensor on the AscTec Firefly):
# at rest, the ADIS16448 reads the frame's vibration, gyro std ≈ 0.085 rad/s and accel std ≈ 1.1 m/s²
# over the first second of V1_01 (euroc_v1_01_micro), against the simulator's 0.0017 / 0.017 that
# the defaults are a few times above. The means over 1 s of 200 Hz samples are still good to
# σ/√200: 0.006 rad/s and 0.08 m/s² (0.5° of tilt). A body that moves changes the mean, which this
# does not test: use it only for a start known to be at rest.
#   vlio_run euroc_v1_01_micro --mode vio --config frontends/fusion/config/euroc_rest.yaml
init:
  static_max_gyro_std: 0.2
  static_max_accel_std: 2.0
