#include <iostream>
// Real data: the two scans of koide3/small_gicp with their reference T_target_source. From the
// identity and from four guesses perturbed from the reference by up to 10° and 0.5 m, the estimate
// must agree with the reference within 0.5° and 5 cm.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/lidar/pair_registration.hpp>
#include <test_data.hpp>

using namespace strata;
using namespace strata::lidar;

namespace {
constexpr double kDeg = M_PI / 180.0;

SE3 readReference(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) in >> T(i / 4, i % 4);
  REQUIRE(in);
  return SE3(T);
}
SE3 perturbation(const Eigen::Vector3d& axis, double angle_deg, const Eigen::Vector3d& t) {
  return SE3(SO3::exp(axis.normalized() * angle_deg * kDeg), t);
}
}  // namespace

TEST_CASE("Real scan pair: registration from identity and perturbed guesses", "[lidar][real]") {
  const std::string dir = "lidar_small_gicp/";
  const SE3 reference = readReference(testing::requireData(dir + "T_target_source.txt"));
  const LidarScan source = datasets::readScan(testing::requireData(dir + "source.ply"));
  const LidarScan target = datasets::readScan(testing::requireData(dir + "target.ply"));
  REQUIRE(source.points.size() == 69792);
  REQUIRE(target.points.size() == 69088);

  // Perturbations applied on the reference (right): T_init = T_ref · ΔT.
  const std::vector<std::pair<std::string, SE3>> guesses = {
      {"identity", SE3()},
      {"yaw 10 deg, 0.5 m", reference * perturbation({0, 0, 1}, 10.0, {0.3, -0.4, 0.0})},
      {"yaw -10 deg, 0.5 m", reference * perturbation({0, 0, 1}, -10.0, {-0.35, 0.2, 0.3})},
      {"tilted axis 8 deg", reference * perturbation({1, 1, 3}, 8.0, {0.2, 0.4, -0.2})},
      {"roll/pitch 5 deg", reference * perturbation({1, -1, 0}, 5.0, {-0.4, -0.3, 0.1})},
  };
  for (const auto& [name, init] : guesses) {
    const PairRegistrationResult res = registerScans(source.points, target.points, init);
    const SE3 err = reference.inverse() * res.registration.T_map_source;
    const double rot_deg = err.rotation().log().norm() / kDeg, trans_m = err.translation().norm();
    INFO(name << ": rotation error " << rot_deg << " deg, translation error " << trans_m << " m, "
              << res.registration.iterations << " iterations, " << res.registration.correspondences << " correspondences");
    CHECK(res.registration.converged);
    CHECK(rot_deg < 0.5);
    CHECK(trans_m < 0.05);
    CHECK_FALSE(res.registration.degeneracy.degenerate());
    std::cout << name << ": " << rot_deg << " deg, " << trans_m << " m, " << res.registration.iterations << " it\n";
  }
}
