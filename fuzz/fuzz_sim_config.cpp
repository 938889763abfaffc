// The simulator's YAML configuration (loadSimConfig).
#include <strata/frontends/datasets/simulator.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  using namespace strata::datasets::sim;
  const std::string path = fuzz::writeInput(data, size, "sim_config.yaml");
  fuzz::refuseCleanly([&] {
    const SimConfig c = loadSimConfig(path);
    const ImuConfig& i = c.imu;
    fuzz::requireFinite(i.rate_hz + i.gyroscope_noise_density + i.gyroscope_random_walk +
                            i.accelerometer_noise_density + i.accelerometer_random_walk +
                            i.initial_gyro_bias_sigma + i.initial_accel_bias_sigma,
                        "IMU parameter");
    const LidarConfig& l = c.lidar;
    fuzz::requireFinite(l.rate_hz + l.min_elevation_deg + l.max_elevation_deg + l.horizontal_resolution_deg +
                            l.min_range_m + l.max_range_m + l.range_noise_sigma_m,
                        "LiDAR parameter");
    fuzz::requireFinite(l.T_B_L.matrix(), "T_B_L");
    const CameraConfig& k = c.camera;
    fuzz::requireFinite(k.rate_hz + k.focal_px + k.fov_deg + k.exposure + k.read_noise_dn,
                        "camera parameter");
    fuzz::requireFinite(k.T_B_C.matrix(), "T_B_C");
    fuzz::requireFinite(c.control_spacing_m + c.rest_s, "control_spacing_m or rest_s");
    // What the simulator derives from an accepted LiDAR configuration first.
    if (l.enabled) {
      (void)lidarColumns(l);
      (void)lidarElevationDeg(l, l.beams - 1);
    }
  });
  return 0;
}
