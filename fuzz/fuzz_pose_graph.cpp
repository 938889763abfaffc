// g2o and TORO pose graphs (readPoseGraph), then what pose_graph does with an accepted file: the
// between factors and the initial guess (vertices or the odometry spanning tree).
#include <strata/factors/pose_graph_io.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strata;
  const std::string path = fuzz::writeInput(data, size, "graph.g2o");
  fuzz::refuseCleanly([&] {
    const PoseGraphFile f = readPoseGraph(path);
    for (const auto& e : f.edges2) {
      fuzz::requireFinite(e.measured.vector(), "SE2 edge measurement");
      fuzz::requireFinite(e.information, "SE2 edge information");
    }
    for (const auto& e : f.edges3) {
      fuzz::requireFinite(e.measured.matrix(), "SE3 edge measurement");
      fuzz::requireFinite(e.information, "SE3 edge information");
    }
    (void)f.factors();
    const Values guess = f.initialGuess();
    for (Key k : guess.keys()) {
      if (f.is3d)
        fuzz::requireFinite(guess.at<SE3>(k).matrix(), "initial SE3 pose");
      else
        fuzz::requireFinite(guess.at<SE2>(k).vector(), "initial SE2 pose");
    }
  });
  return 0;
}
