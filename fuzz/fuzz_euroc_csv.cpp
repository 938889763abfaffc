// The EuRoC csv readers. One target per file kind, chosen at compile time (STRATA_FUZZ_EUROC_KIND):
// 0 IMU data.csv, 1 camera data.csv, 2 LiDAR index data.csv, 3 ground truth (EuRoC / OpenVINS).
#include <strata/frontends/datasets/euroc.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  using namespace strata::datasets;
  const std::string path = fuzz::writeInput(data, size, "sensor/data.csv");
  const std::string dir = fuzz::scratchDir() / "sensor";
  fuzz::refuseCleanly([&] {
#if STRATA_FUZZ_EUROC_KIND == 0
    for (const ImuSample& s : readEurocImu(path)) {
      fuzz::requireFinite(s.gyro, "gyro sample");
      fuzz::requireFinite(s.accel, "accel sample");
    }
#elif STRATA_FUZZ_EUROC_KIND == 1
    (void)readEurocCamera(dir);
#elif STRATA_FUZZ_EUROC_KIND == 2
    (void)readEurocLidar(dir);
#else
    const GroundTruth gt = readGroundTruthCsv(path);
    for (const auto& s : gt.states) {
      fuzz::requireFinite(s.T_W_B().matrix(), "pose");
      fuzz::requireFinite(s.v_W(), "velocity");
      fuzz::requireFinite(s.bias, "bias");
    }
    (void)toTrajectory(gt.states);
#endif
  });
  return 0;
}
