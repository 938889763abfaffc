// MapRelativeFactor: the registration's partial information on the pose relative to the map's
// anchor; Jacobians checked numerically.
#include <catch2/catch.hpp>

#include <jacobian_check.hpp>
#include <strata/core/key.hpp>
#include <strata/frontends/fusion/map_relative_factor.hpp>

using namespace strata;

namespace {
SE3 pose(double a, double b, double c, double x, double y, double z) {
  return SE3::exp((Vector6() << a, b, c, x, y, z).finished());
}
}  // namespace

TEST_CASE("MapRelativeFactor: analytic Jacobians match numerical ones on both poses") {
  Matrix6 H = Matrix6::Identity() * 400.0;
  H(5, 5) = 0.0;  // the vertical withheld (singular information)
  H(0, 3) = H(3, 0) = 50.0;
  const SE3 T_a = pose(0.1, -0.2, 0.3, 1.0, 2.0, 3.0), T_reg = pose(0.15, -0.1, 0.35, 1.4, 2.2, 3.5);
  const PartialPoseFactor registered(X(5), T_reg, H);
  const fusion::MapRelativeFactor f(X(4), T_a, registered);
  Values v;
  v.insert(X(4), T_a.retract((Vector6() << 0.01, 0.02, -0.01, 0.05, -0.02, 0.1).finished()));
  v.insert(X(5), T_reg.retract((Vector6() << -0.02, 0.01, 0.03, 0.1, 0.05, -0.2).finished()));
  const testing::JacobianCheck c = testing::checkFactorJacobians(f, v);
  INFO(c.report);
  CHECK(c.ok);
}

TEST_CASE(
    "MapRelativeFactor: with the anchor at its estimate it is the registration's factor, and moving both "
    "poses together costs nothing") {
  Matrix6 H = Matrix6::Identity() * 400.0;
  H(5, 5) = 0.0;
  const SE3 T_a = pose(0.1, -0.2, 0.3, 1.0, 2.0, 3.0), T_reg = pose(0.15, -0.1, 0.35, 1.4, 2.2, 3.5);
  const PartialPoseFactor registered(X(5), T_reg, H);
  const fusion::MapRelativeFactor f(X(4), T_a, registered);
  const SE3 T_k = T_reg.retract((Vector6() << -0.02, 0.01, 0.03, 0.1, 0.05, -0.2).finished());
  Values v;
  v.insert(X(4), T_a);
  v.insert(X(5), T_k);
  CHECK(f.error(v) == Approx(registered.error(v)).epsilon(1e-9));
  CHECK(f.error(v) > 0.1);  // not trivially zero
  // The map's drift: anchor and pose moved by the same world transform — nothing changes.
  const SE3 D = pose(0.05, 0.02, -0.3, 0.5, -0.4, 2.0);
  Values moved;
  moved.insert(X(4), D * T_a);
  moved.insert(X(5), D * T_k);
  CHECK(f.error(moved) == Approx(f.error(v)).epsilon(1e-9));
}
