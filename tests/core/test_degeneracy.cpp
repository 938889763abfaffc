// Degeneracy analysis on constructed information matrices with known spectra.
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <strata/core/degeneracy.hpp>

#include "random_orthonormal.hpp"

using namespace strata;

namespace {
using testing::randomOrthonormal;
// |cos| of the angle between two directions.
double alignment(const Vector6& a, const Vector6& b) { return std::abs(a.normalized().dot(b.normalized())); }
}  // namespace

TEST_CASE("Diagonal information: figures per block and no degeneracy", "[degeneracy]") {
  Vector6 d;
  d << 100, 200, 300, 400, 500, 600;
  const DegeneracyReport rep = analyzeDegeneracy(Matrix6(d.asDiagonal()));
  CHECK_FALSE(rep.degenerate());
  CHECK(rep.condition_number == Approx(6.0));
  CHECK(rep.condition_number_rotation == Approx(3.0));
  CHECK(rep.condition_number_translation == Approx(1.5));
  CHECK((rep.eigenvalues - d).norm() < 1e-9);
  CHECK(rep.projector.isApprox(Matrix6::Identity(), 1e-12));
}

TEST_CASE("An exact null direction is found, projected out, and skipped by the solve", "[degeneracy]") {
  const Matrix6 Q = randomOrthonormal(7);
  Vector6 spectrum;
  spectrum << 0.0, 50, 80, 100, 300, 1000;
  const Matrix6 H = Q * spectrum.asDiagonal() * Q.transpose();
  const DegeneracyReport rep = analyzeDegeneracy(H);
  REQUIRE(rep.numDegenerate() == 1);
  const Vector6 null_dir = Q.col(0);
  CHECK(alignment(rep.degenerate_directions[0], null_dir) > 1 - 1e-9);
  CHECK(rep.condition_number > 1e10);  // λmin is a rounding-level number, possibly ≤ 0
  // P kills the null direction and keeps its orthogonal complement.
  CHECK((rep.projector * null_dir).norm() < 1e-9);
  for (int i = 1; i < 6; ++i) CHECK((rep.projector * Q.col(i) - Q.col(i)).norm() < 1e-9);
  // The restricted step equals the pseudo-inverse solution −H⁺g.
  Vector6 g;
  g << 1, -2, 3, 0.5, -1, 2;
  Vector6 pinv_diag = Vector6::Zero();
  for (int i = 1; i < 6; ++i) pinv_diag(i) = 1.0 / spectrum(i);
  const Vector6 expected = -Q * pinv_diag.asDiagonal() * Q.transpose() * g;
  CHECK((rep.solveWellConstrained(g) - expected).norm() < 1e-9);
  CHECK(std::abs(rep.solveWellConstrained(g).dot(null_dir)) < 1e-9);
}

TEST_CASE("The relative threshold flags weak but non-zero directions", "[degeneracy]") {
  const Matrix6 Q = randomOrthonormal(11);
  Vector6 spectrum;
  spectrum << 0.5, 3.0, 20, 100, 200, 400;  // ratios 800 and 133 exceed 100; 20 is within
  const Matrix6 H = Q * spectrum.asDiagonal() * Q.transpose();
  DegeneracyParams strict;
  strict.max_condition = 100.0;
  CHECK_FALSE(analyzeDegeneracy(H).degenerate());  // the default, 1000, lets both pass
  const DegeneracyReport rep = analyzeDegeneracy(H, strict);
  REQUIRE(rep.numDegenerate() == 2);
  CHECK(alignment(rep.degenerate_directions[0], Q.col(0)) > 1 - 1e-9);
  CHECK(alignment(rep.degenerate_directions[1], Q.col(1)) > 1 - 1e-9);
  CHECK(rep.condition_number == Approx(800.0));
  DegeneracyParams loose;
  loose.max_condition = 900.0;
  CHECK(analyzeDegeneracy(H, loose).numDegenerate() == 0);
  DegeneracyParams absolute;
  absolute.max_condition = 1e12;
  absolute.min_eigenvalue = 10.0;
  CHECK(analyzeDegeneracy(H, absolute).numDegenerate() == 2);
}

TEST_CASE("Invertible information: the restricted solve is the Gauss-Newton step", "[degeneracy]") {
  const Matrix6 Q = randomOrthonormal(3);
  Vector6 spectrum;
  spectrum << 10, 20, 30, 40, 50, 60;
  const Matrix6 H = Q * spectrum.asDiagonal() * Q.transpose();
  Vector6 g;
  g << 0.3, 0.1, -0.2, 1, 2, -3;
  const DegeneracyReport rep = analyzeDegeneracy(H);
  CHECK((rep.solveWellConstrained(g) + H.ldlt().solve(g)).norm() < 1e-10);
}

TEST_CASE("Rotation scaling converts rad to metres before comparing directions", "[degeneracy]") {
  // Rotation information from points at ~40 m is ~1600× the translation information: unscaled
  // the translation looks degenerate relative to rotation; scaled by L = 40 m it does not.
  const double L = 40.0;
  Vector6 d;
  d << L * L, L * L, L * L, 1.0, 1.0, 1.0;
  const Matrix6 H = d.asDiagonal();
  CHECK(analyzeDegeneracy(H).numDegenerate() == 3);
  DegeneracyParams p;
  p.rotation_scale_m = L;
  const DegeneracyReport scaled = analyzeDegeneracy(H, p);
  CHECK_FALSE(scaled.degenerate());
  CHECK(scaled.condition_number == Approx(1.0));
  CHECK((scaled.eigenvalues_rotation - Eigen::Vector3d::Ones()).norm() < 1e-9);

  // A coupled null direction in scaled coordinates, v_s = (1,0,0,1,0,0)/√2, is the tangent
  // (1/L, 0, 0, 1, 0, 0) in [ω; ρ] — a rotation about x with the matching translation.
  Vector6 vs;
  vs << 1, 0, 0, 1, 0, 0;
  vs.normalize();
  Matrix6 Q = Matrix6::Identity();
  Q.col(0) = vs;
  Q.col(3) << -1, 0, 0, 1, 0, 0;
  Q.col(3).normalize();
  Vector6 spec;
  spec << 0, 5, 5, 5, 5, 5;
  Vector6 dd;
  dd << L, L, L, 1, 1, 1;
  const Matrix6 Hc = dd.asDiagonal() * (Q * spec.asDiagonal() * Q.transpose()) * dd.asDiagonal();
  const DegeneracyReport rc = analyzeDegeneracy(Hc, p);
  REQUIRE(rc.numDegenerate() == 1);
  Vector6 tangent;
  tangent << 1.0 / L, 0, 0, 1, 0, 0;
  CHECK(alignment(rc.degenerate_directions[0], tangent) > 1 - 1e-9);
  CHECK((rc.projector * tangent).norm() < 1e-9);
  CHECK((Hc * tangent).norm() < 1e-9);  // it really is a null direction of the unscaled H
}

TEST_CASE("Non-finite information and a bad scale are rejected", "[degeneracy]") {
  Matrix6 H = Matrix6::Identity();
  H(2, 1) = std::nan("");
  CHECK_THROWS_AS(analyzeDegeneracy(H), std::invalid_argument);
  DegeneracyParams p;
  p.rotation_scale_m = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(analyzeDegeneracy(Matrix6::Identity(), p), std::invalid_argument);
}

TEST_CASE("Automatic scaling balances the rotation and translation traces", "[degeneracy]") {
  Vector6 d;
  d << 400, 900, 200, 3, 1, 2;  // traces 1500 and 6: L = √250
  DegeneracyParams p;
  p.rotation_scale_m = 0.0;
  const DegeneracyReport rep = analyzeDegeneracy(Matrix6(d.asDiagonal()), p);
  CHECK(rep.params.rotation_scale_m == Approx(std::sqrt(250.0)));
  CHECK(rep.eigenvalues_rotation(2) == Approx(900.0 / 250.0));
  CHECK(rep.eigenvalues(0) == Approx(200.0 / 250.0));
  CHECK(rep.condition_number == Approx(3.6 / 0.8));  // λmax = 900/250, λmin = 200/250
}
