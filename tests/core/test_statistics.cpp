#include <catch2/catch.hpp>
#include <cmath>
#include <strata/core/statistics.hpp>

using strata::quantile;

TEST_CASE("quantile interpolates between order statistics, whatever the input order", "[core][statistics]") {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};  // sorted: 1 2 3 4, positions 0..3
  CHECK(quantile(v, 0.0) == 1.0);
  CHECK(quantile(v, 1.0) == 4.0);
  CHECK(quantile(v, 0.5) == Approx(2.5));    // position 1.5
  CHECK(quantile(v, 0.25) == Approx(1.75));  // position 0.75
  CHECK(quantile(v, 2.0) == 4.0);            // q clamped
  CHECK(quantile({7.0}, 0.9) == 7.0);
  CHECK(std::isnan(quantile({}, 0.5)));
}
