// Each scenario's declared null space (Scenario::unobservable) against the exact point-to-plane
// information of a noise-free sweep along its own path: H = Σ JᵢᵀJᵢ, Jᵢ = [(pᵢ × nᵢ)ᵀ nᵢᵀ]
// (world-aligned tangent at the sensor, true normals from the ray caster). A declared direction
// must carry no information at all; every other direction some, except that the declaration is
// conservative (a bound on the beams' reach, not a ray cast): near the limit of that bound a
// direction the sensor does not see may be declared observable, on at most a tenth of the poses.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <strata/frontends/datasets/simulator.hpp>

using namespace strata;
using namespace strata::datasets::sim;

namespace {
// Relative eigenvalues below this are numerical zeros of H (entries up to ~10⁵·m²).
constexpr double kZero = 1e-9;

Matrix6 exactInformation(const Scene& scene, const SE3& T_W_L, const LidarConfig& c) {
  Matrix6 H = Matrix6::Zero();
  const Vector3 o = T_W_L.translation();
  for (int col = 0; col < lidarColumns(c); ++col)
    for (int b = 0; b < c.beams; ++b) {
      const RayHit h = scene.cast(o, T_W_L.rotation() * lidarRay(c, b, col), c.max_range_m);
      if (!h.hit || h.range < c.min_range_m) continue;
      Vector6 J;
      J << (h.point - o).cross(h.normal), h.normal;
      H += J * J.transpose();
    }
  return H;
}

// The declared free directions as world-aligned twists at the sensor.
std::vector<Vector6> declared(const Scenario& s, const SE3& T_W_L, const LidarConfig& c) {
  std::vector<Vector6> out;
  for (const NullDirection& n : s.unobservable(T_W_L, sensorReach(c))) {
    Vector6 u = Vector6::Zero();
    if (n.kind == NullDirection::Kind::kTranslation) {
      u.tail<3>() = n.direction;
    } else {
      u.head<3>() = n.direction;
      u.tail<3>() = (n.point - T_W_L.translation()).cross(n.direction);
    }
    out.push_back(u.normalized());
  }
  return out;
}

void checkAlongPath(const std::string& name, double tilt_deg, int poses) {
  const Scenario s = makeScenario(name);
  REQUIRE(s.unobservable);
  REQUIRE(!s.description.empty());
  LidarConfig c;
  c.range_noise_sigma_m = 0.0;
  tiltLidar(c, tilt_deg);
  const SplineTrajectory traj(s.waypoints, 40.0);
  int undeclared = 0;
  for (int i = 0; i < poses; ++i) {
    const double t = traj.duration() * i / (poses - 1);
    const SE3 T_W_L = traj.pose(t) * c.T_B_L;
    const Matrix6 H = exactInformation(s.scene, T_W_L, c);
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(H);
    const double lmax = eig.eigenvalues().maxCoeff();
    int zeros = 0;
    for (int k = 0; k < 6; ++k) zeros += eig.eigenvalues()(k) < kZero * lmax;
    const std::vector<Vector6> u = declared(s, T_W_L, c);
    INFO(name << " tilt " << tilt_deg << " deg, t = " << t << " s at " << T_W_L.translation().transpose()
              << ": eigenvalues / max " << (eig.eigenvalues() / lmax).transpose());
    CHECK(zeros >= static_cast<int>(u.size()));
    undeclared += zeros > static_cast<int>(u.size());
    for (const Vector6& d : u) CHECK(d.dot(H * d) < kZero * lmax);
  }
  INFO(name << ": " << undeclared << " of " << poses << " poses with an undeclared free direction");
  CHECK(undeclared * 10 <= poses);
}
}  // namespace

TEST_CASE("Every scenario's declared null space is the exact null space of a noise-free sweep on its path",
          "[datasets][sim]") {
  for (const auto& name : scenarioNames()) checkAlongPath(name, 0.0, name == "subt_course" ? 40 : 10);
}

TEST_CASE("With the LiDAR tilted 10 deg the shafts still leave exactly their declared directions free",
          "[datasets][sim]") {
  checkAlongPath("elevator_shaft", 10.0, 6);
  checkAlongPath("round_shaft", 10.0, 6);
}

TEST_CASE("A round shaft is a cylinder: rays from its axis hit the wall at the radius with radial normals",
          "[datasets][sim]") {
  const Scenario s = makeScenario("round_shaft");
  const Box& b = s.scene.spaces.at(0);
  REQUIRE(b.round);
  const Vector3 o(0.3, -0.2, 10.0);
  for (int k = 0; k < 12; ++k) {
    const double a = 2.0 * M_PI * k / 12;
    const Vector3 d(std::cos(a) * std::cos(0.2), std::sin(a) * std::cos(0.2), std::sin(0.2));
    const RayHit h = s.scene.cast(o, d, 100.0);
    REQUIRE(h.hit);
    CHECK(h.point.head<2>().norm() == Approx(b.radius()).epsilon(1e-9));
    CHECK((h.normal + Vector3(h.point.x(), h.point.y(), 0).normalized()).norm() < 1e-9);
  }
  // Straight up: the cap.
  const RayHit up = s.scene.cast(o, Vector3::UnitZ(), 100.0);
  REQUIRE(up.hit);
  CHECK(up.point.z() == Approx(b.hi.z()));
  CHECK(up.normal.isApprox(-Vector3::UnitZ()));
  // Surface samples lie on the wall or the caps.
  for (const Vector3& p : sampleSurfaces(s.scene, 0.25, o, 3.0))
    CHECK((std::abs(p.head<2>().norm() - b.radius()) < 1e-9 || std::abs(p.z() - b.lo.z()) < 1e-9 ||
           std::abs(p.z() - b.hi.z()) < 1e-9));
}

TEST_CASE("Door frames face along the corridor: a ray down the axis stops at the next frame",
          "[datasets][sim]") {
  const Scenario s = makeScenario("corridor_doors");
  // Beside the axis, within the jambs' reach (|y| > 0.7): the frame at x = 10 stops it.
  const RayHit h = s.scene.cast(Vector3(2.0, 0.85, 1.5), Vector3::UnitX(), 100.0);
  REQUIRE(h.hit);
  CHECK(h.point.x() == Approx(10.0 - 0.15));
  CHECK(h.normal.isApprox(-Vector3::UnitX()));
  // On the axis, through the openings: no return within range (the end wall is 158 m away).
  CHECK_FALSE(s.scene.cast(Vector3(2.0, 0.0, 1.5), Vector3::UnitX(), 100.0).hit);
}
