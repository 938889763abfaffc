// examples/imu_fusion on the first 20 s of EuRoC V1_01: the program contract (JSON last line, exit
// codes) and that fusing the IMU with 0.1 m position fixes beats the fixes themselves.
#include <sys/wait.h>
#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <test_data.hpp>

namespace {
struct Run {
  int code;
  std::string out;
};
Run runCommand(const std::string& cmd) {
  Run r{-1, ""};
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  REQUIRE(pipe);
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}
const std::string kProgram = std::string(STRATA_BIN_DIR) + "/imu_fusion";
}  // namespace

TEST_CASE("imu_fusion fuses IMU and 1 Hz fixes better than the fixes alone", "[imu][data]") {
  const std::string dir = strata::testing::requireData("euroc_v1_01_micro");
  const Run r = runCommand(kProgram + " --imu " + dir + "/mav0/imu0/data.csv --imu-config " + dir +
                           "/mav0/imu0/sensor.yaml --groundtruth " + dir +
                           "/groundtruth_V1_01_easy_openvins.csv --duration 20 --json");
  INFO(r.out);
  REQUIRE(r.code == 0);
  // Progress lines go to stderr (merged here), so the JSON object is the last line that opens one.
  const nlohmann::json last = nlohmann::json::parse(r.out.substr(r.out.rfind("\n{") + 1));
  // The raw fixes have an RMS error of σ√3 = 0.17 m.
  CHECK(last.at("ate_m").get<double>() < 0.1 * std::sqrt(3.0) * 0.8);
  CHECK(last.at("keyframes").get<double>() == 41);
  CHECK(last.at("preint_rot_err_deg_median").get<double>() <= 0.0915);
  CHECK(last.at("preint_pos_err_m_median").get<double>() <= 0.0235);
  CHECK(last.at("time_s").get<double>() > 0.0);
}

TEST_CASE("imu_fusion reports bad input on one line with exit code 2", "[imu]") {
  const Run missing = runCommand(kProgram + " --imu /nonexistent.csv --imu-config x.yaml --groundtruth gt.csv");
  CHECK(missing.code == 2);
  CHECK(missing.out.rfind("error: cannot open file, /nonexistent.csv", 0) == 0);
  const Run usage = runCommand(kProgram + " --imu a.csv");
  CHECK(usage.code == 2);
  CHECK(usage.out.rfind("error: ", 0) == 0);
  const Run help = runCommand(kProgram + " --help");
  CHECK(help.code == 0);
  CHECK(help.out.find("--imu-config") != std::string::npos);
}
