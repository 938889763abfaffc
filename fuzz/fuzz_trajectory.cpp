// Trajectory files: TUM (STRATA_FUZZ_TRAJECTORY_KITTI 0) or KITTI poses (1).
#include <strata/frontends/datasets/trajectory.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  using namespace strata::datasets;
  const std::string path = fuzz::writeInput(data, size, "trajectory.txt");
  fuzz::refuseCleanly([&] {
    const Trajectory t = STRATA_FUZZ_TRAJECTORY_KITTI ? readKitti(path) : readTum(path);
    for (const auto& p : t) fuzz::requireFinite(p.T_W_B.matrix(), "pose");
  });
  return 0;
}
