// track_features end to end: the program conventions (--help, errors with exit code 2, --json last
// line), a real EuRoC run, and a short simulator run with ground truth and overlays.
#include <catch2/catch.hpp>
#include <filesystem>
#include <run_program.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <test_data.hpp>

using namespace strata;
namespace fs = std::filesystem;

TEST_CASE("track_features follows the program conventions", "[visual][program]") {
  const auto help = testing::runProgram("track_features", "--help");
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.out,
             Catch::Contains("--groundtruth") && Catch::Contains("--overlay") && Catch::Contains("--lut"));
  const auto missing = testing::runProgram("track_features", "/nonexistent/folder");
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Catch::StartsWith("error: ") && Catch::Contains("/nonexistent/folder"));
  const auto lut =
      testing::runProgram("track_features", testing::dataPath("euroc_v1_01_micro") + " --lut auto");
  CHECK(lut.exit_code == 2);
  CHECK_THAT(lut.err, Catch::Contains("unknown LUT mode 'auto'"));
}

TEST_CASE("track_features on real EuRoC prints the JSON summary",
          "[visual][program][euroc][sanitizer_slow]") {
  const std::string dir = testing::requireData("euroc_v1_01_micro");
  const auto r = testing::runProgram("track_features", dir + " --lut fixed --json");
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  for (const char* key : {"frames", "mean_features", "median_track_length", "reprojection_rms_px", "mean_ms",
                          "max_ms", "failed_frames", "first_failed_s"})
    CHECK(j.contains(key));
  CHECK(j.at("frames").get<int>() == 95);
  CHECK(j.at("failed_frames").get<int>() == 0);
  CHECK(j.at("reprojection_rms_px").is_null());  // at rest: no baseline to triangulate from
  CHECK(j.at("first_failed_s").is_null());
}

TEST_CASE("track_features on a simulator folder: reprojection from ground truth and overlays",
          "[visual][program][sim][sanitizer_slow]") {
  const fs::path dir = testing::testTempDir() / "sim";
  fs::remove_all(dir);
  datasets::sim::SimConfig cfg;
  cfg.lidar.enabled = false;
  datasets::sim::runSimulation(datasets::sim::makeScenario("room"), cfg, 2, 3.0, dir.string());
  const std::string gt = (dir / "mav0/state_groundtruth_estimate0/data.csv").string();
  const auto r =
      testing::runProgram("track_features", dir.string() + " --fov-deg 190 --groundtruth " + gt +
                                                " --overlay " + (dir / "overlay").string() + " --json");
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  CHECK(j.at("frames").get<int>() == 46);
  CHECK(j.at("reprojection_rms_px").is_number());
  std::size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "overlay")) pngs += e.path().extension() == ".png";
  CHECK(pngs == 46);
  fs::remove_all(dir);
}
