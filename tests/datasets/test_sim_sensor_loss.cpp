// Sensor loss in the simulator (LidarConfig::drop, CameraConfig::blank): only the data inside the
// windows is damaged — the rest of the dataset is byte for byte the run without the loss, so a
// run on it compares like for like — and the windows travel with the dataset's sim_config.yaml.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::datasets;
using namespace strata::datasets::sim;
namespace fs = std::filesystem;

namespace {
std::string bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
SimConfig smallConfig() {
  SimConfig c;
  c.camera.width = 64;
  c.camera.height = 48;
  c.camera.focal_px = 18;
  return c;
}
double secondsIn(const SimConfig& c, std::int64_t t_ns) {
  return 1e-9 * static_cast<double>(t_ns - c.start_time_ns);
}
}  // namespace

TEST_CASE("a camera blank and a LiDAR drop damage only their windows", "[datasets][sim]") {
  const fs::path clean_dir = testing::testTempDir() / "clean", lossy_dir = testing::testTempDir() / "lossy";
  fs::remove_all(clean_dir);
  fs::remove_all(lossy_dir);
  SimConfig c = smallConfig();
  runSimulation(makeScenario("room"), c, 1, 3.0, clean_dir.string());
  c.camera.blank = {{1.0, 2.0}};
  c.lidar.drop = {{0.95, 2.05}};
  const SimulationSummary s = runSimulation(makeScenario("room"), c, 1, 3.0, lossy_dir.string());
  const EurocDataset clean = loadEuroc(clean_dir.string()), lossy = loadEuroc(lossy_dir.string());

  // LiDAR: sweeps starting at 1.0 … 2.0 s (11 of 30) are missing; every other one is the clean file.
  CHECK(s.lidar_dropped == 11);
  CHECK(s.lidar_scans == 19);
  REQUIRE(lossy.lidar0.size() == 19);
  std::size_t j = 0;
  for (const LidarScanRef& ref : clean.lidar0) {
    if (c.lidar.drop[0].contains(secondsIn(c, ref.t_ns))) continue;
    REQUIRE(j < lossy.lidar0.size());
    CHECK(lossy.lidar0[j].t_ns == ref.t_ns);
    CHECK(bytes(lossy.lidar0[j].scan_path) == bytes(ref.scan_path));
    ++j;
  }
  CHECK(j == lossy.lidar0.size());

  // Camera: the same frames and stamps; those in [1, 2) s are black, the others the clean images.
  REQUIRE(lossy.cam0.size() == clean.cam0.size());
  std::size_t blank = 0;
  for (std::size_t k = 0; k < clean.cam0.size(); ++k) {
    CHECK(lossy.cam0[k].t_ns == clean.cam0[k].t_ns);
    const cv::Mat img = cv::imread(lossy.cam0[k].image_path, cv::IMREAD_GRAYSCALE);
    REQUIRE(!img.empty());
    if (c.camera.blank[0].contains(secondsIn(c, clean.cam0[k].t_ns))) {
      ++blank;
      CHECK(cv::countNonZero(img) == 0);
    } else {
      CHECK(bytes(lossy.cam0[k].image_path) == bytes(clean.cam0[k].image_path));
    }
  }
  CHECK(blank == 15);  // 15 Hz for 1 s
  CHECK(s.camera_blanked == blank);
  CHECK(bytes((lossy_dir / "mav0/imu0/data.csv").string()) ==
        bytes((clean_dir / "mav0/imu0/data.csv").string()));

  // The dataset records its loss: its sim_config.yaml reads back with the same windows.
  const SimConfig back = loadSimConfig((lossy_dir / "sim_config.yaml").string());
  REQUIRE(back.camera.blank.size() == 1);
  CHECK(back.camera.blank[0].begin_s == 1.0);
  CHECK(back.camera.blank[0].end_s == 2.0);
  REQUIRE(back.lidar.drop.size() == 1);
  CHECK(back.lidar.drop[0].end_s == 2.05);
  CHECK(back.camera.blank_level == 0);
}

TEST_CASE("a saturated blank writes every pixel at 255", "[datasets][sim]") {
  const fs::path dir = testing::testTempDir() / "white";
  fs::remove_all(dir);
  SimConfig c = smallConfig();
  c.lidar.enabled = false;
  c.camera.blank = {{0.0, 0.5}};
  c.camera.blank_level = 255;
  runSimulation(makeScenario("room"), c, 2, 1.0, dir.string());
  const EurocDataset d = loadEuroc(dir.string());
  REQUIRE(d.cam0.size() == 16);
  const cv::Mat first = cv::imread(d.cam0[0].image_path, cv::IMREAD_GRAYSCALE);
  const cv::Mat last = cv::imread(d.cam0.back().image_path, cv::IMREAD_GRAYSCALE);
  CHECK(cv::countNonZero(first != 255) == 0);
  CHECK(cv::countNonZero(last != 255) > 0);
}

TEST_CASE("a bad loss window in the simulator's config names the file and line", "[datasets][sim]") {
  const std::string backwards =
      testing::writeTempFile("backwards.yaml", "camera:\n  width: 64\n  blank_s: [[3, 2]]\n");
  CHECK_THROWS_WITH(loadSimConfig(backwards),
                    Catch::Contains("backwards.yaml:3") && Catch::Contains("camera.blank_s"));
  const std::string one = testing::writeTempFile("one.yaml", "lidar:\n  drop_s: [[1]]\n");
  CHECK_THROWS_WITH(loadSimConfig(one), Catch::Contains("one.yaml:2") && Catch::Contains("lidar.drop_s"));
  const std::string word = testing::writeTempFile("word.yaml", "lidar:\n  drop_s: soon\n");
  CHECK_THROWS_WITH(loadSimConfig(word), Catch::Contains("word.yaml:2") && Catch::Contains("pairs"));
  const std::string level = testing::writeTempFile("level.yaml", "camera:\n  blank_level: 256\n");
  CHECK_THROWS_WITH(loadSimConfig(level), Catch::Contains("level.yaml") && Catch::Contains("[0, 255]"));
}
