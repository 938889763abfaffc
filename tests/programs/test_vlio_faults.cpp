// vlio_run on damaged copies of a 10 s simulated room (`simulate --scenario room --duration 10
// --no-camera`): it goes on through what it can bridge, stops with exit code 2 on what it cannot
// read, and in both cases writes everything estimated so far.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <run_program.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

using namespace strata;
namespace fs = std::filesystem;

namespace {
const int kTimeoutS = 300;  // a 10 s flight runs in a few seconds; this only catches a hang

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// Replaces a file of a hard-linked copy without writing through to the original.
void rewrite(const fs::path& p, const std::string& text) {
  fs::remove(p);
  std::ofstream(p, std::ios::binary) << text;
}

const fs::path& room() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "vlio_faults_room";
    const auto r =
        testing::runProgram("simulate", "--scenario room --duration 10 --no-camera --out " + d.string());
    if (r.exit_code != 0) throw std::runtime_error("simulate failed: " + r.err);
    return d;
  }();
  return dir;
}
fs::path copyOfRoom(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::copy(room(), d, fs::copy_options::recursive | fs::copy_options::create_hard_links);
  return d;
}
testing::ProgramRun vlio(const fs::path& data, const fs::path& out) {
  return testing::runProgram("vlio_run", data.string() + " --out " + out.string(), kTimeoutS);
}
}  // namespace

TEST_CASE("vlio_run stopping on a sweep it cannot read writes the states so far, then exits 2",
          "[sanitizer_slow]") {
  const fs::path d = copyOfRoom("cut_sweep");
  const auto sweeps = datasets::readEurocLidar((d / "mav0" / "lidar0").string());
  const std::string cut = sweeps[50].scan_path;
  rewrite(cut, slurp(cut).substr(0, 3000));
  const fs::path out = d / "out";
  const auto r = vlio(d, out);
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.lastErrorLine(), Catch::StartsWith("error: ") && Catch::Contains(cut));
  CHECK_THAT(r.err, Catch::Contains("states estimated so far are in"));
  const datasets::Trajectory t = datasets::readTum((out / "trajectory.tum").string());
  // The start and one state per sweep before the one that failed.
  CHECK(t.size() == 50);
  CHECK(t.back().t_ns < sweeps[50].t_ns);
  CHECK(fs::file_size(out / "gate.csv") > 0);
  CHECK(fs::exists(out / "updates.csv"));
}

TEST_CASE(
    "vlio_run takes files that repeat rows, warning with each line, and estimates what the clean files "
    "give",
    "[sanitizer_slow]") {
  const fs::path clean_out = fs::temp_directory_path() / "clean_out";
  REQUIRE(vlio(room(), clean_out).exit_code == 0);
  const fs::path d = copyOfRoom("repeated_rows");
  // Row 100 of the IMU csv, row 20 of the LiDAR index and row 50 of the ground truth sent twice.
  const std::vector<std::pair<std::string, int>> files = {{"mav0/imu0/data.csv", 100},
                                                          {"mav0/lidar0/data.csv", 20},
                                                          {"mav0/state_groundtruth_estimate0/data.csv", 50}};
  for (const auto& [file, line] : files) {
    std::istringstream in(slurp(d / file));
    std::string text, l;
    for (int k = 1; std::getline(in, l); ++k) text += l + "\n" + (k == line ? l + "\n" : "");
    rewrite(d / file, text);
  }
  const auto r = vlio(d, d / "out");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  for (const auto& [file, line] : files)
    CHECK_THAT(r.err, Catch::Contains("warning: repeated timestamp") &&
                          Catch::Contains((d / file).string() + ":" + std::to_string(line + 1)));
  CHECK(slurp(d / "out" / "trajectory.tum") == slurp(clean_out / "trajectory.tum"));
}

TEST_CASE("vlio_run on an IMU stream that ends early warns about the sweeps it leaves and writes the rest",
          "[sanitizer_slow]") {
  const fs::path d = copyOfRoom("imu_ends");
  const fs::path imu = d / "mav0" / "imu0" / "data.csv";
  std::istringstream in(slurp(imu));
  std::string text, l;
  for (int k = 0; k <= 6 * 200 && std::getline(in, l); ++k) text += l + "\n";  // header + 6 s at 200 Hz
  rewrite(imu, text);
  const auto r = vlio(d, d / "out");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains("warning: the IMU ends at") && Catch::Contains("sweeps end"));
  const datasets::Trajectory t = datasets::readTum((d / "out" / "trajectory.tum").string());
  const auto samples = datasets::readEurocImu(imu.string());
  CHECK(t.back().t_ns <= samples.back().t_ns);
  CHECK(t.size() > 55);  // a state per sweep up to there (the sweeps are 0.1 s apart)
}
