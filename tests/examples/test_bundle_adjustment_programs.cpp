// Program conventions of the bundle-adjustment tools: --help, "error: …" with exit code 2 on bad
// input, --json as the last stdout line, and a generated problem that the solver reads back.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <run_program.hpp>
#include <test_data.hpp>

using strata::testing::runProgram;

TEST_CASE("bundle-adjustment programs answer --help and refuse bad input with exit code 2", "[examples]") {
  for (const char* program : {"bundle_adjustment", "make_synthetic_bal", "eqvio_bundle_adjustment"}) {
    INFO(program);
    CHECK(runProgram(program, "--help").exit_code == 0);
    const auto r = runProgram(program, "--no-such-option");
    CHECK(r.exit_code == 2);
    CHECK(r.err.rfind("error: ", 0) == 0);
  }
  const std::string bad = strata::testing::tempPath("bad.bal");
  std::ofstream(bad) << "2 3 1\n0 0 1.0 2.0\n";  // header promises more than the file holds
  const auto r = runProgram("bundle_adjustment", bad);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(bad) != std::string::npos);
}

TEST_CASE("A generated BAL problem is solved and reported as one JSON line", "[examples]") {
  const std::string file = strata::testing::tempPath("synthetic.bal");
  REQUIRE(runProgram("make_synthetic_bal", file + " --cameras 10 --points 60").exit_code == 0);
  const auto r = runProgram("bundle_adjustment", file + " --json");
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  for (const char* key : {"initial_cost", "final_cost", "iterations", "time_s", "observations"})
    CHECK(j.contains(key));
  CHECK(j.at("cameras") == 10);
  CHECK(j.at("points") == 60);
  CHECK(j.at("final_cost").get<double>() < j.at("initial_cost").get<double>());
}
