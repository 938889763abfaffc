// sensor.yaml (imu0, cam0, lidar0): the one reader, each of its three entry points on every input.
#include <strata/frontends/datasets/euroc.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  using namespace strata::datasets;
  const std::string path = fuzz::writeInput(data, size, "sensor.yaml");
  fuzz::refuseCleanly([&] {
    const ImuCalibration c = readImuSensorYaml(path);
    c.params.validate();
    fuzz::requireFinite(c.params.T_B_S.matrix(), "T_BS");
    fuzz::requireFinite(c.rate_hz, "rate_hz");
  });
  fuzz::refuseCleanly([&] {
    const CameraCalibration c = readCameraSensorYaml(path);
    fuzz::requireFinite(c.T_B_C.matrix(), "T_BS");
    fuzz::requireFinite(c.intrinsics, "intrinsics");
    for (double d : c.distortion) fuzz::requireFinite(d, "distortion coefficient");
    fuzz::requireFinite(c.rate_hz, "rate_hz");
  });
  fuzz::refuseCleanly([&] {
    const LidarCalibration c = readLidarSensorYaml(path);
    fuzz::requireFinite(c.T_B_L.matrix(), "T_BS");
    for (double e : c.beam_elevations_deg) fuzz::requireFinite(e, "beam elevation");
    fuzz::requireFinite(
        c.rate_hz + c.horizontal_resolution_deg + c.min_range_m + c.max_range_m + c.range_noise_sigma_m,
        "LiDAR parameter");
  });
  return 0;
}
