// LiDAR scan files through readScan, by extension (STRATA_FUZZ_SCAN_EXT: "pcd", "ply" or "bin").
#include <strata/frontends/datasets/scan_io.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  using namespace strata::datasets;
  const std::string path = fuzz::writeInput(data, size, "scan." STRATA_FUZZ_SCAN_EXT);
  fuzz::refuseCleanly([&] {
    const LidarScan s = readScan(path, 1600000000000000000LL);
    for (const auto& p : s.points) fuzz::requireFinite(p, "point");
    const std::size_t n = s.points.size();
    if ((!s.t_offset_ns.empty() && s.t_offset_ns.size() != n) ||
        (!s.intensity.empty() && s.intensity.size() != n) || (!s.ring.empty() && s.ring.size() != n))
      fuzz::finding("per-point fields do not match the number of points");
    for (float i : s.intensity) fuzz::requireFinite(i, "intensity");
    (void)s.endOffset();
  });
  return 0;
}
