// The estimator's YAML configuration (fusion::applyConfig) over the default parameters, then the
// estimator built from them, as vlio_run does.
#include <strata/frontends/fusion/estimator.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  using namespace strata::fusion;
  const std::string path = fuzz::writeInput(data, size, "estimator.yaml");
  fuzz::refuseCleanly([&] {
    EstimatorParams p;
    p.on_message = [](const std::string&) {};
    applyConfig(path, p);
    p.imu.validate();
    fuzz::requireFinite(p.imu.gravity, "gravity");
    fuzz::requireFinite(p.max_state_interval_s + p.sensor_timeout_s + p.prior_rotation_sigma +
                            p.prior_position_sigma + p.prior_velocity_sigma + p.prior_gyro_bias_sigma +
                            p.prior_accel_bias_sigma,
                        "estimator parameter");
    fuzz::requireFinite(
        p.lidar.min_range_m + p.lidar.max_range_m + p.lidar.scan_voxel_m + p.lidar.min_scan_voxel_m,
        "lidar parameter");
    fuzz::requireFinite(p.static_init.duration_s + p.static_init.max_gyro_std + p.static_init.max_accel_std +
                            p.static_init.accel_bias_sigma,
                        "init parameter");
    // Throws std::invalid_argument on what applyConfig should have refused with file and line.
    Estimator estimator(p);
  });
  return 0;
}
