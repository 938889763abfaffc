// The example programs end to end: lidar_registration on the real pair (JSON keys and answer) and
// lidar_odometry on a folder of synthetic KITTI .bin sweeps in a corridor (every scan after the
// first must be reported degenerate).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <run_program.hpp>
#include <strata/core/se3.hpp>
#include <temp_files.hpp>
#include <test_data.hpp>

#include "lidar_scenes.hpp"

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

// The stamps of a TUM file, in ns.
std::vector<std::int64_t> tumStamps(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::int64_t> out;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#')
      out.push_back(std::llround(1e9 * std::stod(line.substr(0, line.find(' ')))));
  return out;
}

TEST_CASE("lidar_odometry on a corridor sequence reports every registered scan degenerate",
          "[lidar][examples]") {
  // KITTI odometry layout: sequences/00/velodyne/000000.bin … and sequences/00/times.txt.
  const fs::path seq = testing::testTempDir() / "00";
  const fs::path dir = seq / "velodyne";
  fs::remove_all(seq);
  fs::create_directories(dir);
  const scenes::Scene scene = scenes::corridor();
  // The map is built from the sparse 16-beam sweeps themselves: planes fitted to single ring
  // arcs leak information into the corridor axis (voxel_map.hpp, min_spread), so this sequence
  // runs with the ring-rejecting --min-plane-spread 0.2, without the sparse refit that joins
  // arcs of far rings (--sparse-plane-radius 0, voxel_map.hpp) and with 2 mm range noise. The synthetic scene
  // tests cover detection with a dense map; this one the program's plumbing.
  datasets::sim::LidarConfig m = scenes::scanner();
  m.range_noise_sigma_m = 0.002;
  std::mt19937_64 rng(6);
  const int n = 6;
  for (int k = 0; k < n; ++k) {
    const SE3 T(SO3::exp(Eigen::Vector3d(0, 0, 0.02 * k)), Eigen::Vector3d(0.3 * k, 0.05, 0.0));
    const LidarScan s = scenes::scan(scene, T, m, rng);
    char name[16];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    std::ofstream f(dir / name, std::ios::binary);
    for (const auto& p : s.points) {
      const float rec[4] = {float(p.x()), float(p.y()), float(p.z()), 0.0f};
      f.write(reinterpret_cast<const char*>(rec), sizeof(rec));
    }
  }
  // Uneven frame times, as KITTI's are (≈ 0.1036 s apart): the stamps must be these, not the
  // frame indices read as ns.
  const std::vector<std::int64_t> times = {0,           103'622'400, 207'240'800,
                                           310'863'200, 414'485'600, 518'108'000};
  {
    std::ofstream t(seq / "times.txt");
    for (const auto ns : times) t << std::to_string(1e-9 * static_cast<double>(ns)) << "\n";
  }
  const std::string traj = testing::tempPath("traj.tum"), csv = testing::tempPath("scans.csv");
  const ProgramRun r = runProgram(
      "lidar_odometry",
      dir.string() + " --trajectory " + traj + " --csv " + csv +
          " --scan-voxel 0.25 --map-voxel 0.5 --min-plane-spread 0.2 --sparse-plane-radius 0 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json json = r.json();
  CHECK(json.at("scans").get<int>() == n);
  CHECK(json.at("degenerate_scans").get<int>() == n - 1);
  CHECK(json.at("max_ms").get<double>() >= json.at("mean_ms").get<double>());
  std::ifstream c(csv);
  int rows = 0;
  for (std::string line; std::getline(c, line);) ++rows;
  CHECK(rows == n + 1);  // header
  const std::vector<std::int64_t> stamps = tumStamps(traj);
  REQUIRE(stamps.size() == times.size());
  for (std::size_t k = 0; k < times.size(); ++k)
    CHECK(std::llabs(stamps[k] - times[k]) <= 1000);  // µs in times.txt

  // Without times.txt the frame period gives the stamps.
  fs::remove(seq / "times.txt");
  const ProgramRun by_period =
      runProgram("lidar_odometry", dir.string() + " --period 0.2 --trajectory " + traj + " --csv " + csv +
                                       " --scan-voxel 0.25 --map-voxel 0.5 --min-plane-spread 0.2");
  INFO(by_period.err);
  REQUIRE(by_period.exit_code == 0);
  const std::vector<std::int64_t> periodic = tumStamps(traj);
  REQUIRE(periodic.size() == static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) CHECK(periodic[static_cast<std::size_t>(k)] == 200'000'000LL * k);

  const ProgramRun missing = runProgram("lidar_odometry", (dir / "nothing").string());
  CHECK(missing.exit_code == 2);
}
