// Degeneracy of scan-to-map registration in synthetic scenes with a known answer: a box room
// constrains everything; a corridor leaves translation along its axis free; an elevator shaft seen
// by a horizontal 16-beam LiDAR leaves vertical translation free; a single plane leaves the two
// in-plane translations and the rotation about its normal free. Registration from a known offset
// must recover the constrained directions and keep the initial value along the free ones.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <strata/frontends/lidar/scan_registration.hpp>
#include <strata/frontends/lidar/voxel_downsample.hpp>

#include "lidar_scenes.hpp"

using namespace strata;
using namespace strata::lidar;

namespace {
constexpr double kDeg = M_PI / 180.0;

struct SceneCase {
  scenes::Scene scene;
  datasets::sim::LidarConfig scanner = scenes::scanner();
  SE3 truth, initial;
  double map_spacing = 0.1, map_radius = 40.0;
  double scan_voxel = 0.25;
};

RegistrationResult run(const SceneCase& c) {
  VoxelMapParams mp;
  mp.voxel_m = 0.5;
  mp.max_points_per_voxel = 30;
  VoxelMap map(mp);
  map.insert(datasets::sim::sampleSurfaces(c.scene, c.map_spacing, c.truth.translation(), c.map_radius));
  std::mt19937_64 rng(42);
  const LidarScan s = scenes::scan(c.scene, c.truth, c.scanner, rng);
  const PointCloud source = voxelDownsample(s.points, c.scan_voxel);
  return registerToMap(source, map, c.initial, RegistrationParams{});
}

SE3 pose(double roll, double pitch, double yaw, const Eigen::Vector3d& t) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return SE3(q, t);
}
// The initial guess: truth rotated by (2°, −1.5°, 3°) about the world axes at its own position,
// and shifted by (0.3, −0.2, 0.15) m in the world.
SE3 offsetFrom(const SE3& truth) {
  const SE3 d = pose(2 * kDeg, -1.5 * kDeg, 3 * kDeg, Eigen::Vector3d::Zero());
  return SE3(d.rotation() * truth.rotation(), truth.translation() + Eigen::Vector3d(0.3, -0.2, 0.15));
}
double rotationErrorDeg(const SE3& a, const SE3& b) { return (a.rotation().inverse() * b.rotation()).log().norm() / kDeg; }
double heading(const SE3& T) {
  const Eigen::Vector3d x = T.rotation().matrix().col(0);
  return std::atan2(x.y(), x.x());
}
// Fraction of v (unit) inside span(basis columns, orthonormal).
double inSpan(const Vector6& v, const Eigen::Matrix<double, 6, Eigen::Dynamic>& basis) {
  return (basis.transpose() * v.normalized()).norm();
}
Vector6 translationDir(const SE3& T, const Eigen::Vector3d& world_axis) {
  Vector6 v = Vector6::Zero();
  v.tail<3>() = T.rotation().inverse() * world_axis;
  return v;
}
}  // namespace

TEST_CASE("Box room: nothing degenerate, the full pose is recovered", "[lidar][degeneracy]") {
  SceneCase c;
  c.scene = scenes::boxRoom();
  c.scanner.beams = 32;
  c.scanner.min_elevation_deg = -30;
  c.scanner.max_elevation_deg = 30;
  c.scanner.range_noise_sigma_m = 0.01;
  c.truth = pose(0.02, -0.03, 0.4, {0.5, -0.3, 0.1});
  c.initial = offsetFrom(c.truth);
  const RegistrationResult r = run(c);
  INFO("condition " << r.degeneracy.condition_number << " eigenvalues " << r.degeneracy.eigenvalues.transpose());
  CHECK(r.converged);
  CHECK_FALSE(r.degeneracy.degenerate());
  CHECK_FALSE(r.remapped);
  CHECK(rotationErrorDeg(r.T_map_source, c.truth) < 0.05);
  CHECK((r.T_map_source.translation() - c.truth.translation()).norm() < 0.005);
}

TEST_CASE("Corridor: translation along the axis is the one degenerate direction and is not moved",
          "[lidar][degeneracy]") {
  SceneCase c;
  c.scene = scenes::corridor();
  c.scanner.range_noise_sigma_m = 0.01;
  c.truth = pose(0.03, 0.01, 0.2, {2.0, 0.1, 0.05});
  c.initial = offsetFrom(c.truth);
  const RegistrationResult r = run(c);
  INFO("scaled eigenvalues " << r.degeneracy.eigenvalues.transpose() << "\n" << r.degeneracy.eigenvectors);
  CHECK(r.converged);
  REQUIRE(r.degeneracy.numDegenerate() == 1);
  CHECK(std::abs(r.degeneracy.degenerate_directions[0].dot(translationDir(r.T_map_source, Eigen::Vector3d::UnitX()))) >
        0.999);
  CHECK(r.remapped);
  // Constrained: rotation, y, z. Free: x stays at the initial guess (0.3 m from the truth).
  CHECK(rotationErrorDeg(r.T_map_source, c.truth) < 0.05);
  CHECK(std::abs(r.T_map_source.translation().y() - c.truth.translation().y()) < 0.005);
  CHECK(std::abs(r.T_map_source.translation().z() - c.truth.translation().z()) < 0.005);
  CHECK(std::abs(r.T_map_source.translation().x() - c.initial.translation().x()) < 0.02);
}

TEST_CASE("Elevator shaft with a horizontal 16-beam LiDAR: vertical translation is degenerate",
          "[lidar][degeneracy]") {
  SceneCase c;
  c.scene = scenes::elevatorShaft();
  c.scanner.range_noise_sigma_m = 0.005;
  c.truth = pose(0.01, -0.02, 0.3, {0.05, 0.1, 3.0});
  c.initial = offsetFrom(c.truth);
  c.map_spacing = 0.05;
  c.map_radius = 8.0;
  c.scan_voxel = 0.05;  // the shaft is small: keep enough points to pin roll and pitch
  const RegistrationResult r = run(c);
  INFO("scaled eigenvalues " << r.degeneracy.eigenvalues.transpose());
  CHECK(r.converged);
  REQUIRE(r.degeneracy.numDegenerate() == 1);
  CHECK(std::abs(r.degeneracy.degenerate_directions[0].dot(translationDir(r.T_map_source, Eigen::Vector3d::UnitZ()))) >
        0.999);
  CHECK(rotationErrorDeg(r.T_map_source, c.truth) < 0.1);
  CHECK(std::abs(r.T_map_source.translation().x() - c.truth.translation().x()) < 0.005);
  CHECK(std::abs(r.T_map_source.translation().y() - c.truth.translation().y()) < 0.005);
  CHECK(std::abs(r.T_map_source.translation().z() - c.initial.translation().z()) < 0.02);
}

TEST_CASE("Single plane: in-plane translations and the rotation about the normal are degenerate",
          "[lidar][degeneracy]") {
  SceneCase c;
  c.scene = scenes::groundPlane();
  c.scanner.max_range_m = 30.0;
  c.scanner.range_noise_sigma_m = 0.01;
  c.truth = pose(0.02, 0.03, 0.5, {1.0, -2.0, 0.0});
  c.initial = offsetFrom(c.truth);
  c.map_spacing = 0.2;
  c.map_radius = 32.0;
  const RegistrationResult r = run(c);
  INFO("scaled eigenvalues " << r.degeneracy.eigenvalues.transpose());
  CHECK(r.converged);
  REQUIRE(r.degeneracy.numDegenerate() == 3);
  // The free subspace, in the body tangent: rotation about the normal (Rᵀẑ, 0), translations
  // along Rᵀx̂ and Rᵀŷ.
  const SE3& T = r.T_map_source;
  Eigen::Matrix<double, 6, 3> free = Eigen::Matrix<double, 6, 3>::Zero();
  free.block<3, 1>(0, 0) = T.rotation().inverse() * Eigen::Vector3d::UnitZ();
  free.col(1) = translationDir(T, Eigen::Vector3d::UnitX());
  free.col(2) = translationDir(T, Eigen::Vector3d::UnitY());
  for (const Vector6& d : r.degeneracy.degenerate_directions) CHECK(inSpan(d, free) > 0.999);
  // Constrained: height and tilt. Free: x, y and heading keep their initial values.
  const Eigen::Vector3d up_est = T.rotation().inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = c.truth.rotation().inverse() * Eigen::Vector3d::UnitZ();
  CHECK(std::acos(std::min(1.0, up_est.dot(up_true))) / kDeg < 0.05);
  CHECK(std::abs(T.translation().z() - c.truth.translation().z()) < 0.005);
  CHECK((T.translation().head<2>() - c.initial.translation().head<2>()).norm() < 0.02);
  CHECK(std::abs(heading(T) - heading(c.initial)) / kDeg < 0.1);
  CHECK(std::abs(heading(T) - heading(c.truth)) / kDeg > 2.0);  // it really started off
}
