// The pose_graph example follows the program conventions and solves the real graphs.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <run_program.hpp>
#include <test_data.hpp>

using strata::testing::runProgram;

TEST_CASE("pose_graph --help succeeds and documents the options", "[examples]") {
  const auto r = runProgram("pose_graph", "--help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--solver") != std::string::npos);
  CHECK(r.out.find("--json") != std::string::npos);
}

TEST_CASE("pose_graph reports bad input on one line with exit code 2", "[examples]") {
  auto r = runProgram("pose_graph", "/nonexistent.g2o");
  CHECK(r.exit_code == 2);
  CHECK(r.err.rfind("error: ", 0) == 0);
  CHECK(r.err.find("/nonexistent.g2o") != std::string::npos);
  r = runProgram("pose_graph", "--solver magic x.g2o");
  CHECK(r.exit_code == 2);
  CHECK(r.err.rfind("error: ", 0) == 0);
  const std::string split = strata::testing::tempPath("split.g2o");
  std::ofstream(split) << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 4 5 1 0 0 1 0 0 1 0 1\n";
  r = runProgram("pose_graph", split);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("x4, x5") != std::string::npos);
  CHECK(r.err.find("not connected") != std::string::npos);
}

TEST_CASE("pose_graph --json on w100 prints one object as the last line and writes g2o", "[examples][data]") {
  const std::string input = strata::testing::requireData("gtsam_graphs/w100.graph");
  const std::string out = strata::testing::tempPath("w100_out.g2o");
  const auto r = runProgram("pose_graph", input + " --json --output " + out);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  for (const char* key : {"initial_error", "final_error", "iterations", "time_s", "variables", "factors"})
    CHECK(j.contains(key));
  CHECK(std::filesystem::file_size(out) > 1000);
  // The output is a valid input whose error is the optimised one.
  const auto again = runProgram("pose_graph", out + " --json --init odometry --max-iterations 1");
  REQUIRE(again.exit_code == 0);
  CHECK(again.json().at("initial_error").get<double>() ==
        Approx(j.at("final_error").get<double>()).epsilon(1e-6));
}

TEST_CASE("pose_graph --incremental [--lag N] --json replays w100 one pose at a time", "[examples][data]") {
  const std::string input = strata::testing::requireData("gtsam_graphs/w100.graph");
  auto number = [](const nlohmann::json& json, const std::string& key) { return json.at(key).get<double>(); };
  const auto batch = runProgram("pose_graph", input + " --json");
  REQUIRE(batch.exit_code == 0);
  const auto inc = runProgram("pose_graph", input + " --incremental --json");
  REQUIRE(inc.exit_code == 0);
  const nlohmann::json j = inc.json();
  for (const char* key : {"final_error", "steps", "total_s", "mean_step_s", "max_step_s"})
    CHECK(number(j, key) >= 0.0);
  CHECK(number(j, "steps") == 100);
  CHECK(number(j, "final_error") <= 1.01 * number(batch.json(), "final_error"));
  CHECK(number(j, "max_step_s") <= number(j, "total_s"));
  const auto lag = runProgram("pose_graph", input + " --incremental --lag 10 --json");
  REQUIRE(lag.exit_code == 0);
  CHECK(number(lag.json(), "steps") == 100);
  CHECK(number(lag.json(), "lag") == 10);
  CHECK(std::isfinite(number(lag.json(), "final_error")));
}
