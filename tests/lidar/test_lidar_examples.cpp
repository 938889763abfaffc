// The example programs end to end: lidar_registration on the real pair (JSON keys and answer) and
// lidar_odometry on a folder of synthetic KITTI .bin sweeps in a corridor (every scan after the
// first must be reported degenerate).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <run_program.hpp>
#include <strata/core/se3.hpp>
#include <test_data.hpp>

#include "synthetic_scenes.hpp"

using namespace strata;
using namespace strata::lidar;
using strata::testing::ProgramRun;
using strata::testing::runProgram;
namespace fs = std::filesystem;

TEST_CASE("lidar_registration --json on the real pair", "[lidar][examples]") {
  const std::string dir = testing::requireData("lidar_small_gicp");
  const ProgramRun r = runProgram("lidar_registration", dir + "/source.ply " + dir + "/target.ply --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json json = r.json();
  for (const char* key :
       {"T", "iterations", "time_s", "correspondences", "condition_number", "condition_number_translation",
        "condition_number_rotation", "degenerate_directions"})
    CHECK(json.contains(key));
  const std::vector<double> T = json.at("T").get<std::vector<double>>();
  REQUIRE(T.size() == 16);
  std::ifstream ref(dir + "/T_target_source.txt");
  Eigen::Matrix4d R, E;
  for (int i = 0; i < 16; ++i) ref >> R(i / 4, i % 4);
  for (int i = 0; i < 16; ++i) E(i / 4, i % 4) = T[i];
  const SE3 err = SE3(R).inverse() * SE3(E);
  CHECK(err.rotation().log().norm() * 180.0 / M_PI < 0.5);
  CHECK(err.translation().norm() < 0.05);
  CHECK(json.at("condition_number").get<double>() >= 1.0);

  const ProgramRun bad =
      runProgram("lidar_registration", dir + "/source.ply " + dir + "/target.ply --init 1,2");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.rfind("error: ", 0) == 0);
  CHECK(bad.err.find("--init") != std::string::npos);
}

TEST_CASE("lidar_odometry on a corridor sequence reports every registered scan degenerate", "[lidar][examples]") {
  const fs::path dir = fs::temp_directory_path() / "strata_lidar_corridor";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const synthetic::Scene scene = synthetic::corridor();
  // The map is built from the sparse 16-beam sweeps themselves: planes fitted to single ring
  // arcs leak information into the corridor axis (voxel_map.hpp, min_spread), so this sequence
  // runs with the ring-rejecting --min-plane-spread 0.2 and 2 mm range noise. The synthetic scene
  // tests cover detection with a dense map; this one the program's plumbing.
  synthetic::ScannerModel m;
  m.range_noise_m = 0.002;
  std::mt19937 rng(6);
  const int n = 6;
  for (int k = 0; k < n; ++k) {
    const SE3 T(SO3::exp(Eigen::Vector3d(0, 0, 0.02 * k)), Eigen::Vector3d(0.3 * k, 0.05, 0.0));
    const LidarScan s = synthetic::scan(scene, T, m, &rng);
    std::ofstream f(dir / ("scan_" + std::to_string(k) + ".bin"), std::ios::binary);
    for (const auto& p : s.points) {
      const float rec[4] = {float(p.x()), float(p.y()), float(p.z()), 0.0f};
      f.write(reinterpret_cast<const char*>(rec), sizeof(rec));
    }
  }
  const std::string traj = (dir / "traj.tum").string(), csv = (dir / "scans.csv").string();
  const ProgramRun r =
      runProgram("lidar_odometry", dir.string() + " --trajectory " + traj + " --csv " + csv +
                                       " --scan-voxel 0.25 --map-voxel 0.5 --min-plane-spread 0.2 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json json = r.json();
  CHECK(json.at("scans").get<int>() == n);
  CHECK(json.at("degenerate_scans").get<int>() == n - 1);
  CHECK(json.at("max_ms").get<double>() >= json.at("mean_ms").get<double>());
  std::ifstream t(traj), c(csv);
  int lines = 0;
  for (std::string line; std::getline(t, line);) ++lines;
  CHECK(lines == n);
  int rows = 0;
  for (std::string line; std::getline(c, line);) ++rows;
  CHECK(rows == n + 1);  // header
  if (std::getenv("STRATA_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir);

  const ProgramRun missing = runProgram("lidar_odometry", (dir / "nothing").string());
  CHECK(missing.exit_code == 2);
}
