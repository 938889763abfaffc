// BAL bundle-adjustment problems (readBal), then the graph and values bundle_adjustment builds.
#include <strata/factors/bal_problem.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  const std::string path = fuzz::writeInput(data, size, "problem.txt");
  fuzz::refuseCleanly([&] {
    const BalProblem p = readBal(path);
    for (const auto& c : p.cameras) fuzz::requireFinite(c, "camera");
    for (const auto& x : p.points) fuzz::requireFinite(x, "point");
    for (const auto& o : p.observations) fuzz::requireFinite(o.uv, "observation");
    (void)balGraph(p);
    (void)balValues(p);
  });
  return 0;
}
