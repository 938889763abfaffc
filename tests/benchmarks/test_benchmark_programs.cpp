// The benchmark programs as programs (--json last line, bad input → "error: …" and exit code 2) and
// as comparisons: from the same start, Strata and the reference reach the same optimum, so their
// times are of the same problem. No timing is asserted.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <run_program.hpp>
#include <test_data.hpp>

using strata::testing::runProgram;

namespace {
// Both sides stop when the relative error decrease falls below 1e-5 (BA: 1e-6), so their final
// errors agree to about that; 1e-4 leaves room for the last step either side takes.
bool sameOptimum(double a, double b) { return std::abs(a - b) <= 1e-4 * std::abs(b); }
}  // namespace

TEST_CASE("bench_pose_graph: Strata and Ceres reach the same error from each common start",
          "[benchmarks][data]") {
  const std::string input = strata::testing::requireData("gtsam_graphs/w100.graph");
  const auto r = runProgram("bench_pose_graph", input + " --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = r.json();
  REQUIRE(j.at("runs").size() == 1);
  const nlohmann::json& rows = j.at("runs")[0].at("rows");
  REQUIRE(rows.size() == 4);
  for (const auto& row : rows) {
    INFO(row.dump());
    CHECK(std::isfinite(row.at("time_ratio").get<double>()));
    if (row.at("row") != "end_to_end_chordal_lm")
      CHECK(sameOptimum(row.at("strata_error").get<double>(), row.at("ceres_error").get<double>()));
  }
  const auto bad = runProgram("bench_pose_graph", "/nonexistent.g2o");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.rfind("error: ", 0) == 0);
}

TEST_CASE("bench_bundle_adjustment: Strata, Ceres analytic and Ceres autodiff reach the same cost",
          "[benchmarks]") {
  const std::string file = (std::filesystem::temp_directory_path() / "strata_bench_ba.bal").string();
  REQUIRE(runProgram("make_synthetic_bal", file + " --cameras 10 --points 60").exit_code == 0);
  const auto r = runProgram("bench_bundle_adjustment", file + " --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json p = r.json().at("problems")[0];
  const double strata = p.at("strata_final_cost").get<double>();
  CHECK(sameOptimum(strata, p.at("ceres_analytic_final_cost").get<double>()));
  CHECK(sameOptimum(strata, p.at("ceres_autodiff_final_cost").get<double>()));
  CHECK(p.at("cameras") == 10);
  CHECK(runProgram("bench_bundle_adjustment", "").exit_code == 2);  // no file
}

TEST_CASE("Google Benchmark programs: --json summary, flags passed through, unknown arguments refused",
          "[benchmarks]") {
  const auto r =
      runProgram("bench_imu", "--json --benchmark_filter=BM_ImuFactorEvaluate --benchmark_min_time=0.01");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json b = r.json().at("benchmarks");
  CHECK(b.size() == 1);
  CHECK(b.contains("BM_ImuFactorEvaluate"));
  const auto bad = runProgram("bench_imu", "--no-such-option");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.rfind("error: ", 0) == 0);
}
