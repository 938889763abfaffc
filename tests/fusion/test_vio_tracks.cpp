// vio_tracks on the real EqVIO tracks of EuRoC V1_01 (30 s, ../shared/data/eqvio_v1_01_30s): the
// issue's acceptance, ATE ≤ 0.08 m after position + yaw alignment with no failure declared.
// Skipped with a message when the data is absent.
#include <catch2/catch.hpp>

#include <run_program.hpp>
#include <test_data.hpp>

using namespace strata;

TEST_CASE("vio_tracks on the real EqVIO tracks: ATE at most 8 cm, no failure",
          "[visual][data][sanitizer_slow]") {
  const std::string tracks = testing::requireData("eqvio_v1_01_30s/eqvio_processed_30s.csv");
  const std::string yaml = testing::requireData("euroc_v1_01_micro/mav0/imu0/sensor.yaml");
  const std::string gt = testing::requireData("euroc_gt/V1_01_easy.csv");
  const auto r = testing::runProgram("vio_tracks",
                                     tracks + " --imu-config " + yaml + " --groundtruth " + gt + " --json");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["ate_m"].get<double>() <= 0.08);
  CHECK(j["failures"].get<int>() == 0);
  CHECK(j["frames"].get<int>() == 601);
  CHECK(j["keyframes"].get<int>() > 30);
}
