// plot_runs draws vlio_run output folders: on a short simulated run, with the optional columns of
// gate.csv / updates.csv missing or present, and refusing malformed files with file:line.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <run_program.hpp>
#include <sstream>

using strata::testing::runProgram;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A 4 s simulated room flight (no camera) and one LiDAR-inertial run of it, made once per process.
struct ShortRun {
  std::string dataset, run;
  nlohmann::json result;
};
const ShortRun& shortRun() {
  static const ShortRun r = [] {
    ShortRun s;
    const fs::path dir = fs::temp_directory_path() / "plot_runs_short";
    s.dataset = (dir / "room").string();
    s.run = (dir / "lio").string();
    const auto sim =
        runProgram("simulate", "--scenario room --seed 3 --duration 4 --no-camera --out " + s.dataset);
    REQUIRE(sim.exit_code == 0);
    const auto run = runProgram("vlio_run", s.dataset + " --out " + s.run + " --json");
    REQUIRE(run.exit_code == 0);
    s.result = run.json();
    return s;
  }();
  return r;
}

// A copy of the run folder whose gate.csv / updates.csv are replaced (empty text: file removed).
std::string editedRun(const std::string& name, const std::string& gate, const std::string& updates) {
  const fs::path dir = strata::testing::tempPath(name);
  fs::create_directories(dir);
  fs::copy_file(fs::path(shortRun().run) / "trajectory.tum", dir / "trajectory.tum",
                fs::copy_options::overwrite_existing);
  std::ofstream(dir / "gate.csv") << gate;
  if (updates.empty())
    fs::remove(dir / "updates.csv");
  else
    std::ofstream(dir / "updates.csv") << updates;
  return dir.string();
}

}  // namespace

TEST_CASE("plot_runs --help documents the options", "[examples]") {
  const auto r = runProgram("plot_runs", "--help");
  CHECK(r.exit_code == 0);
  for (const char* opt : {"--dataset", "--run", "--unavailable", "--scenario", "--out", "--json"})
    CHECK(r.out.find(opt) != std::string::npos);
}

TEST_CASE("plot_runs draws a short simulated run with the ATE vlio_run reports", "[examples][sanitizer_slow]") {
  const ShortRun& s = shortRun();
  const std::string svg = strata::testing::tempPath("short.svg");
  const auto r = runProgram("plot_runs", "--dataset " + s.dataset + " --run lio=" + s.run +
                                             " --unavailable 'vio=exit 2: no camera' --scenario room --out " +
                                             svg + " --json");
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  CHECK(j.at("runs") == 1);
  CHECK(j.at("segments") == 1);       // the whole flight is inside the room
  CHECK(j.at("timeline_rows") == 1);  // lio's LiDAR gate; no visual source
  // The same evaluation (position + yaw alignment) as vlio_run's ATE.
  CHECK(j.at("lio_ate_m").get<double>() == Approx(s.result.at("ate_m").get<double>()).epsilon(1e-6));
  const std::string text = slurp(svg);
  CHECK(text.rfind("<?xml", 0) == 0);
  CHECK(text.find("</svg>") != std::string::npos);
  for (const char* label : {"lio (ATE", "vio: not available (exit 2: no camera)", "lio lidar gate", "x [m]",
                            "z [m]", "time [s]", "condition number", "room"})
    CHECK(text.find(label) != std::string::npos);
}

TEST_CASE("plot_runs reads gate.csv and updates.csv without their optional columns", "[examples][sanitizer_slow]") {
  const ShortRun& s = shortRun();
  const std::string svg = strata::testing::tempPath("minimal.svg");
  // No health or condition number; a visual source; no updates.csv at all.
  const std::string minimal = editedRun("minimal",
                                        "stamp_ns,source,decision\n"
                                        "1600000000500000000,lidar,accept\n"
                                        "1600000000550000000,visual,reject\n"
                                        "1600000000600000000,lidar,partial\n",
                                        "");
  auto r =
      runProgram("plot_runs", "--dataset " + s.dataset + " --run m=" + minimal + " --out " + svg + " --json");
  REQUIRE(r.exit_code == 0);
  CHECK(r.json().at("timeline_rows") == 2);  // m lidar gate, m visual gate
  CHECK(slurp(svg).find("m visual gate") != std::string::npos);
  // Visual health from a column of updates.csv, extra unknown columns ignored.
  const std::string with_health = editedRun("health",
                                            "stamp_ns,source,decision,future_column\n"
                                            "1600000000500000000,lidar,accept,1\n",
                                            "t_s,visual_health,features\n1600000000.5,healthy,80\n"
                                            "1600000000.6,failed,0\n");
  r = runProgram("plot_runs",
                 "--dataset " + s.dataset + " --run h=" + with_health + " --out " + svg + " --json");
  REQUIRE(r.exit_code == 0);
  CHECK(r.json().at("timeline_rows") == 2);  // h visual health, h lidar gate
  CHECK(slurp(svg).find("h visual health") != std::string::npos);
}

TEST_CASE("plot_runs refuses malformed inputs naming file and line, exit code 2", "[examples][sanitizer_slow]") {
  const ShortRun& s = shortRun();
  const std::string svg = strata::testing::tempPath("bad.svg");
  auto expectError = [&](const std::string& args, const std::string& where) {
    const auto r = runProgram("plot_runs", "--dataset " + s.dataset + " --out " + svg + " " + args);
    CHECK(r.exit_code == 2);
    CHECK(r.err.rfind("error: ", 0) == 0);
    CHECK(r.err.find(where) != std::string::npos);
  };
  const std::string fields = editedRun("fields", "stamp_ns,source,decision\n1600000000500000000,lidar\n", "");
  expectError("--run a=" + fields, "gate.csv:2");
  const std::string decision = editedRun("decision", "stamp_ns,source,decision\n1,lidar,maybe\n", "");
  expectError("--run a=" + decision, "gate.csv:2");
  const std::string column = editedRun("column", "stamp_ns,decision\n1,accept\n", "");
  expectError("--run a=" + column, "'source'");
  const std::string stamp = editedRun("stamp", "stamp_ns,source,decision\n1,lidar,accept\n", "t_s\nsoon\n");
  expectError("--run a=" + stamp, "updates.csv:2");
  expectError("--run " + s.run, "--run");
  expectError("--run a=/nonexistent/run", "/nonexistent/run");
  expectError("--run a=" + s.run + " --scenario moon", "moon");
}
