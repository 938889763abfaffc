// The one stamp rule of the file readers (text_parsing.hpp, StampOrder; CONVENTIONS.md "Time"):
// a repeated stamp keeps the first row and warns naming the file and line, a stamp going backwards
// is an InputError naming the file and line, and every reader that takes stamps follows it.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::datasets;
namespace fs = std::filesystem;

namespace {
// Collects the readers' warnings while alive; restores the previous sink after.
struct Warnings {
  std::vector<std::string> seen;
  InputWarningSink previous;
  Warnings() : previous(setInputWarningSink([this](const std::string& w) { seen.push_back(w); })) {}
  ~Warnings() { setInputWarningSink(previous); }
};

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

std::string frameDir(const std::string& name, const std::string& csv) {
  const std::string dir = testing::tempPath(name);
  fs::create_directories(dir);
  std::ofstream(dir + "/data.csv") << csv;
  return dir;
}
}  // namespace

TEST_CASE("StampOrder keeps the first row of a stamp, warns with the place, refuses going back",
          "[datasets]") {
  Warnings w;
  StampOrder order;
  CHECK(order.keep(10, "f:1"));
  CHECK(order.keep(20, "f:2"));
  CHECK_FALSE(order.keep(20, "f:3"));
  CHECK_FALSE(order.keep(20, "f:4"));
  CHECK(order.keep(30, "f:5"));
  CHECK(order.dropped() == 2);
  REQUIRE(w.seen.size() == 2);
  CHECK_THAT(w.seen[0], Catch::Contains("repeated timestamp 0.000000020 s") && Catch::EndsWith(", f:3"));
  CHECK_THAT(w.seen[1], Catch::EndsWith(", f:4"));
  CHECK_THAT(errorOf([&] { order.keep(25, "f:6"); }),
             Catch::Contains("goes backwards") && Catch::EndsWith("f:6"));
}

TEST_CASE("Every stamped reader keeps the first of repeated rows and names the repeat's line", "[datasets]") {
  Warnings w;
  // IMU csv: the second row of stamp 2000 differs; the first is the one kept.
  const std::string imu = testing::writeTempFile("rep_imu.csv",
                                                 "#t,wx,wy,wz,ax,ay,az\n1000,0,0,0,0,0,9.8\n2000,1,0,0,0,0,9."
                                                 "8\n2000,2,0,0,0,0,9.8\n3000,0,0,0,0,0,9.8\n");
  const auto samples = readEurocImu(imu);
  REQUIRE(samples.size() == 3);
  CHECK(samples[1].gyro.x() == 1.0);
  CHECK(samples[2].t_ns == 3000);

  // Ground truth, EuRoC 17-column and OpenVINS 8-column layouts.
  const std::string row17 = ",0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n";
  const std::string gt =
      testing::writeTempFile("rep_gt.csv", "#timestamp, p_RS_R_x [m]\n1" + row17 +
                                               "2,5,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n2" + row17 + "3" + row17);
  const GroundTruth g = readGroundTruthCsv(gt);
  REQUIRE(g.states.size() == 3);
  CHECK(g.states[1].T_W_B().translation().x() == 5.0);
  const std::string ov = testing::writeTempFile(
      "rep_ov.csv", "#time(ns),px,py,pz,qw,qx,qy,qz\n1,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n");
  CHECK(readGroundTruthCsv(ov).states.size() == 1);

  // TUM trajectory (what evaluate_trajectory reads for a TUM RGB-D ground truth).
  const std::string tum = testing::writeTempFile(
      "rep.tum", "# t x y z qx qy qz qw\n1.0 0 0 0 0 0 0 1\n1.0 9 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 1\n");
  const Trajectory t = readTrajectory(tum, TrajectoryFormat::Auto);
  REQUIRE(t.size() == 2);
  CHECK(t[0].T_W_B.translation().x() == 0.0);

  // Camera and LiDAR index files (data.csv): the repeated frame is dropped.
  const std::string cam = frameDir("rep_cam", "#t,file\n10,10.png\n10,10b.png\n20,20.png\n");
  const auto frames = readEurocCamera(cam);
  REQUIRE(frames.size() == 2);
  CHECK_THAT(frames[0].image_path, Catch::EndsWith("10.png"));
  const std::string lidar = frameDir("rep_lidar", "#t,file\n10,10.pcd\n20,20.pcd\n20,20.pcd\n");
  CHECK(readEurocLidar(lidar).size() == 2);

  // One warning per dropped row, each naming its file and line.
  const std::vector<std::string> where = {imu + ":4", gt + ":4",           ov + ":3",
                                          tum + ":3", cam + "/data.csv:3", lidar + "/data.csv:4"};
  REQUIRE(w.seen.size() == where.size());
  for (std::size_t i = 0; i < where.size(); ++i) CHECK_THAT(w.seen[i], Catch::EndsWith(", " + where[i]));
}

TEST_CASE("Every stamped reader refuses a stamp going backwards, and a repeated row it cannot read",
          "[datasets]") {
  Warnings w;
  const std::string imu = testing::writeTempFile("back_imu.csv", "1000,0,0,0,0,0,9.8\n900,0,0,0,0,0,9.8\n");
  CHECK_THAT(errorOf([&] { readEurocImu(imu); }),
             Catch::Contains("goes backwards") && Catch::EndsWith(imu + ":2"));
  const std::string gt = testing::writeTempFile("back_gt.csv", "2,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n");
  CHECK_THAT(errorOf([&] { readGroundTruthCsv(gt); }),
             Catch::Contains("goes backwards") && Catch::EndsWith(gt + ":2"));
  const std::string tum = testing::writeTempFile("back.tum", "2.0 0 0 0 0 0 0 1\n1.5 0 0 0 0 0 0 1\n");
  CHECK_THAT(errorOf([&] { readTum(tum); }),
             Catch::Contains("goes backwards") && Catch::EndsWith(tum + ":2"));
  const std::string cam = frameDir("back_cam", "20,20.png\n10,10.png\n");
  CHECK_THAT(errorOf([&] { readEurocCamera(cam); }), Catch::EndsWith(cam + "/data.csv:2"));
  // A repeat is dropped only once it has been read: a NaN in it is still an error.
  const std::string nan = testing::writeTempFile("rep_nan.csv", "1000,0,0,0,0,0,9.8\n1000,nan,0,0,0,0,9.8\n");
  CHECK_THAT(errorOf([&] { readEurocImu(nan); }), Catch::Contains("w_x") && Catch::EndsWith(nan + ":2"));
  CHECK(w.seen.empty());
}

TEST_CASE("A scan folder repeating a stamp keeps the first scan and names the one dropped", "[datasets]") {
  Warnings w;
  const auto emptyScan = [](const fs::path& p) { std::ofstream(p, std::ios::binary); };  // .bin, 0 points
  // Stamp names: "1600000000.100000000" and "1600000000100000000" are the same stamp.
  const fs::path named = testing::testTempDir() / "named";
  fs::remove_all(named);
  fs::create_directories(named);
  for (const char* f : {"1600000000.100000000.bin", "1600000000100000000.bin", "1600000000200000000.bin"})
    emptyScan(named / f);
  const auto refs = scanFolder(named.string());
  REQUIRE(refs.size() == 2);
  CHECK_THAT(refs[0].scan_path, Catch::EndsWith("1600000000.100000000.bin"));
  CHECK(refs[1].t_ns == 1'600'000'000'200'000'000LL);
  REQUIRE(w.seen.size() == 1);
  CHECK_THAT(w.seen[0], Catch::Contains("repeated timestamp 1600000000.100000000 s") &&
                            Catch::EndsWith((named / "1600000000100000000.bin").string()));

  // KITTI frame indices with times.txt: the warning names its line and the scan dropped.
  const fs::path kitti = testing::testTempDir() / "kitti";
  fs::remove_all(kitti);
  fs::create_directories(kitti);
  for (const char* f : {"000000.bin", "000001.bin", "000002.bin", "000003.bin"}) emptyScan(kitti / f);
  std::ofstream(kitti / "times.txt") << "0.0\n0.1\n0.1\n0.2\n";
  const auto k = scanFolder(kitti.string());
  REQUIRE(k.size() == 3);
  CHECK_THAT(k[1].scan_path, Catch::EndsWith("000001.bin"));
  CHECK_THAT(k[2].scan_path, Catch::EndsWith("000003.bin"));
  REQUIRE(w.seen.size() == 2);
  CHECK_THAT(w.seen[1], Catch::EndsWith((kitti / "times.txt").string() + ":3 (scan 000002.bin)"));

  // Going backwards is an error naming the line.
  std::ofstream(kitti / "times.txt") << "0.0\n0.2\n0.1\n0.3\n";
  CHECK_THAT(errorOf([&] { scanFolder(kitti.string()); }),
             Catch::Contains("goes backwards") && Catch::Contains((kitti / "times.txt").string() + ":3"));
}
