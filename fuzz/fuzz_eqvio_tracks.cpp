// EqVIO feature-track files (readEqvioTracks).
#include <strata/frontends/camera/eqvio_tracks.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  const std::string path = fuzz::writeInput(data, size, "tracks.csv");
  fuzz::refuseCleanly([&] {
    const camera::EqvioTracks t = camera::readEqvioTracks(path);
    const PinholeIntrinsics& k = t.intrinsics;
    fuzz::requireFinite(k.fx + k.fy + k.cx + k.cy, "intrinsics");
    fuzz::requireFinite(t.T_B_C.matrix(), "T_B_C");
    fuzz::requireFinite(t.pixel_noise_sigma, "pixel noise sigma");
    for (const auto& f : t.frames)
      for (const auto& o : f.features) fuzz::requireFinite(o.normalized, "feature");
  });
  return 0;
}
