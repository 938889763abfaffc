// bench_long_run as a program: one JSON object with a row per bin, the estimator's window constant
// once it has filled, the run-long records only growing, bad options refused. No timing is asserted.
#include <catch2/catch.hpp>
#include <run_program.hpp>

using strata::testing::runProgram;

TEST_CASE("bench_long_run: a bin per --bin seconds, a bounded window, growing records", "[benchmarks]") {
  // 4 s of room at 10 Hz: 40 sweeps in 4 bins; the 20-state window is full from the 3rd bin on.
  const auto r = runProgram("bench_long_run", "--duration 4 --bin 1 --json");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  CHECK(j.at("sweeps") == 40);
  CHECK(j.at("states") == 41);
  const nlohmann::json& bins = j.at("bins");
  REQUIRE(bins.size() == 4);
  int sweeps = 0;
  for (const auto& b : bins) sweeps += b.at("sweeps").get<int>();
  CHECK(sweeps == 40);
  CHECK(bins[2].at("window_factors") == bins[3].at("window_factors"));
  CHECK(bins[3].at("records_mib").get<double>() >= bins[0].at("records_mib").get<double>());
  CHECK(bins[3].at("median_ms").get<double>() > 0.0);
  const auto bad = runProgram("bench_long_run", "--bin 0");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.rfind("error: ", 0) == 0);
  CHECK(runProgram("bench_long_run", "--scenario nowhere").exit_code == 2);
}
