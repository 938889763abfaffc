#include <catch2/catch.hpp>
#include <strata/core/se2.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/values.hpp>

using namespace strata;

TEST_CASE("Keys print as their symbol and index", "[values]") {
  CHECK(keyName(X(12)) == "x12");
  CHECK(keyName(L(305)) == "l305");
  CHECK(keyName(V(0)) == "v0");
  CHECK(keySymbol(B(7)) == 'b');
  CHECK(keyIndex(B(7)) == 7);
  CHECK(keyName(42) == "42");
}

TEST_CASE("Values hold variables of several types with retract and local", "[values]") {
  Values v;
  v.insert(X(0), SE3::exp((Vector6() << 0.1, 0.2, 0.3, 1, 2, 3).finished()));
  v.insert(V(0), Eigen::Vector3d(1, 2, 3));
  v.insert(D(4), 0.5);
  v.insert(X(1), SE2(1, 2, 0.3));
  CHECK(v.size() == 4);
  CHECK(v.totalDim() == 6 + 3 + 1 + 3);
  CHECK(v.dim(X(0)) == 6);

  Values w = v;  // deep copy
  const double d6[6] = {0.01, -0.02, 0.03, 0.1, 0.2, -0.3};
  w.retractInPlace(X(0), d6);
  const double d1[1] = {0.25};
  w.retractInPlace(D(4), d1);
  CHECK(v.at<double>(D(4)) == 0.5);
  CHECK(w.at<double>(D(4)) == 0.75);
  double out[6];
  v.local(X(0), w, out);
  for (int i = 0; i < 6; ++i) CHECK(out[i] == Approx(d6[i]).margin(1e-12));
}

TEST_CASE("Values errors name the key and the types", "[values]") {
  Values v;
  v.insert(X(3), SE3());
  CHECK_THROWS_WITH(v.at<SE3>(X(4)), Catch::Contains("x4"));
  CHECK_THROWS_WITH(v.at<SE2>(X(3)), Catch::Contains("x3") && Catch::Contains("SE3") && Catch::Contains("SE2"));
  CHECK_THROWS_WITH(v.insert(X(3), SE3()), Catch::Contains("exists"));
  CHECK_THROWS_AS(v.update(X(9), SE3()), ValuesError);
  CHECK_THROWS_WITH(v.at<Eigen::Vector3d>(X(3)), Catch::Contains("Vector3"));
}
