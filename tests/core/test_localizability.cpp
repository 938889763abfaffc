// The two degeneracy signals on ray-cast scans of box scenes with an analytic null space: the
// scaled Hessian's eigen-analysis (core/degeneracy) and X-ICP localizability (Tuna et al. 2023).
// Scenes have the simulator's dimensions (frontends/datasets sim_scene.cpp: room 10 × 8 × 4 m,
// corridor 2 × 3 m, shaft 2.5 × 2.5 m), with the corridor's ends and the shaft's top and bottom
// beyond the sensor's range.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <strata/core/degeneracy.hpp>
#include <strata/core/errors.hpp>
#include <strata/core/factor_gate.hpp>
#include <strata/core/se3.hpp>

using namespace strata;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFar = 1e4;  // an open end: beyond any range

struct Scan {
  std::vector<Vector3> points, normals;  // sensor frame
};

struct ScanParams {
  int beams = 16, columns = 900;  // VLP-16-like: ±15°, 0.4° azimuth
  double fov_deg = 30.0, max_range_m = 100.0;
  double range_noise_m = 0.0, normal_noise_rad = 0.0;  // normals as a plane fit estimates them
};

// Ray-casts the inside of the box [lo, hi] from the sensor pose T_W_S.
Scan scanBox(const Vector3& lo, const Vector3& hi, const SE3& T_W_S, const ScanParams& sp,
             std::mt19937& rng) {
  std::normal_distribution<double> g;
  Scan s;
  const Matrix3 R = T_W_S.rotation().matrix();
  const Vector3 o = T_W_S.translation();
  for (int b = 0; b < sp.beams; ++b)
    for (int c = 0; c < sp.columns; ++c) {
      const double el = (-0.5 + b / (sp.beams - 1.0)) * sp.fov_deg * kPi / 180.0,
                   az = 2 * kPi * c / sp.columns;
      const Vector3 d = R * Vector3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t = std::numeric_limits<double>::infinity();
      int axis = -1;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(d(k)) < 1e-12) continue;
        const double tk = ((d(k) > 0 ? hi(k) : lo(k)) - o(k)) / d(k);
        if (tk < t) t = tk, axis = k;
      }
      if (!(t <= sp.max_range_m)) continue;
      Vector3 n = Vector3::Zero();
      n(axis) = d(axis) > 0 ? -1.0 : 1.0;  // back into the free space
      if (sp.normal_noise_rad > 0) {
        Vector3 e(g(rng), g(rng), g(rng));
        n = (n + sp.normal_noise_rad * (e - e.dot(n) * n)).normalized();
      }
      const Vector3 p = o + (t + sp.range_noise_m * g(rng)) * d;
      s.points.push_back(R.transpose() * (p - o));
      s.normals.push_back(R.transpose() * n);
    }
  return s;
}

// The point-to-plane information Σ JJᵀ/σ², J = [p × n; n], σ = 5 cm, analysed like the LiDAR
// frontend does (automatic lever arm), with the localizability of the same correspondences.
DegeneracyReport analyse(const Scan& s) {
  Matrix6 H = Matrix6::Zero();
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    Vector6 J;
    J << s.points[i].cross(s.normals[i]), s.normals[i];
    H += J * J.transpose() / (0.05 * 0.05);
  }
  DegeneracyReport rep = analyzeDegeneracy(H, DegeneracyParams{0.0, 1e-6, 1000.0});
  addLocalizability(rep, s.points, s.normals);
  return rep;
}

const Vector3 kRoomLo(0, 0, 0), kRoomHi(10, 8, 4);
const Vector3 kCorridorLo(-kFar, -1, 0), kCorridorHi(kFar, 1, 3);
const Vector3 kShaftLo(-1.25, -1.25, -kFar), kShaftHi(1.25, 1.25, kFar);

SE3 sensorAt(const Vector3& t, double yaw, double tilt = 0.0) {
  return SE3(SO3::exp(Vector3(0, 0, yaw)) * SO3::exp(Vector3(tilt, 0, 0)), t);
}

// |cos| between a flagged 6-vector's translation part and a sensor-frame axis.
double translationAlignment(const Vector6& v, const Vector3& axis) {
  return std::abs(v.tail<3>().normalized().dot(axis)) * (v.tail<3>().norm() / v.norm());
}

}  // namespace

TEST_CASE("Localizability: a box room has every direction localizable", "[localizability]") {
  std::mt19937 rng(1);
  for (double yaw : {0.0, 0.7, 2.0}) {
    const DegeneracyReport rep = analyse(scanBox(kRoomLo, kRoomHi, sensorAt({2.5, 3.0, 1.5}, yaw), {}, rng));
    REQUIRE(rep.localizability);
    CHECK_FALSE(rep.localizability->degenerate());
    CHECK_FALSE(rep.degenerate());
  }
}

TEST_CASE("Localizability: a corridor leaves its axis, and only its axis, unlocalizable",
          "[localizability]") {
  std::mt19937 rng(2);
  for (double tilt : {0.0, 10.0 * kPi / 180.0}) {
    const SE3 T = sensorAt({5, 0.3, 1.4}, 0.4, tilt);
    const Vector3 axis = T.rotation().inverse() * Vector3::UnitX();  // the corridor's axis, sensor frame
    const DegeneracyReport rep = analyse(scanBox(kCorridorLo, kCorridorHi, T, {}, rng));
    const Localizability& loc = *rep.localizability;
    REQUIRE(loc.numNonLocalizable() == 1);
    CHECK(translationAlignment(loc.non_localizable_directions[0], axis) > 1 - 1e-6);
    REQUIRE(rep.numDegenerate() == 1);
    CHECK(translationAlignment(rep.degenerate_directions[0], axis) > 1 - 1e-6);
  }
}

TEST_CASE("Localizability: a shaft leaves the vertical unlocalizable, also seen by a tilted sensor",
          "[localizability]") {
  std::mt19937 rng(3);
  for (double tilt : {0.0, 10.0 * kPi / 180.0}) {
    const SE3 T = sensorAt({0.2, -0.1, 8.0}, 0.3, tilt);
    const Vector3 vertical = T.rotation().inverse() * Vector3::UnitZ();
    const DegeneracyReport rep = analyse(scanBox(kShaftLo, kShaftHi, T, {}, rng));
    const Localizability& loc = *rep.localizability;
    REQUIRE(loc.numNonLocalizable() == 1);
    CHECK(translationAlignment(loc.non_localizable_directions[0], vertical) > 1 - 1e-6);
    REQUIRE(rep.numDegenerate() == 1);
    CHECK(translationAlignment(rep.degenerate_directions[0], vertical) > 1 - 1e-6);
    if (tilt > 0) REQUIRE(std::abs(vertical.z()) < std::cos(5.0 * kPi / 180.0));  // precondition: not a body axis
  }
}

TEST_CASE("Localizability: bad correspondences are rejected with their index", "[localizability]") {
  const DegeneracyReport rep = analyzeDegeneracy(Matrix6::Identity());
  CHECK_THROWS_WITH(analyzeLocalizability(rep, {Vector3(1, 0, 0)}, {}),
                    Catch::Contains("1 points, 0 normals"));
  CHECK_THROWS_WITH(
      analyzeLocalizability(rep, {Vector3(1, 0, 0), Vector3(0, 1, 0)}, {Vector3::UnitZ(), Vector3(0, 0, 2)}),
      Catch::Contains("normal 1"));
  CHECK_THROWS_WITH(analyzeLocalizability(rep, {Vector3(1, 0, 0)}, {Vector3::UnitZ()}, {-1.0}),
                    Catch::Contains("weight 0"));
  LocalizabilityParams bad;
  bad.high_angle_deg = 85.0;
  CHECK_THROWS_AS(analyzeLocalizability(rep, {}, {}, {}, bad), std::invalid_argument);
}

namespace {
struct SignalScore {
  int frames = 0, found = 0, extra = 0;  // axis flagged; other directions flagged (or any, in the room)
  int extra_rotation = 0;                // frames with a rotation among the extra flags
};
// Scores the flagged directions of one frame against the scene's null axis (none for the room).
void score(const std::vector<Vector6>& flagged, const Vector3* axis, SignalScore& s) {
  ++s.frames;
  bool found = false, rotation = false;
  int extra = 0;
  for (const Vector6& v : flagged) {
    if (axis && !found && translationAlignment(v, *axis) > 0.95) {
      found = true;
    } else {
      ++extra;
      rotation = rotation || v.head<3>().norm() > 0.5;
    }
  }
  s.found += found;
  s.extra += extra > 0;
  s.extra_rotation += rotation;
}
}  // namespace

TEST_CASE("Localizability against the eigen-analysis on noisy scans of room, corridor and shaft",
          "[localizability]") {
  // Range noise 2 cm and plane-fit normals off by a few degrees, sensor yawed and tilted up to
  // 10° at random, dense (16 × 900) and sparse (8 × 180) scans.
  struct Scene {
    const char* name;
    Vector3 lo, hi, axis, origin, spread;
  };
  const Scene scenes[] = {
      {"room", kRoomLo, kRoomHi, Vector3::Zero(), Vector3(5, 4, 1.5), Vector3(3, 2.5, 0.5)},
      {"corridor", kCorridorLo, kCorridorHi, Vector3::UnitX(), Vector3(0, 0, 1.5), Vector3(20, 0.4, 0.4)},
      {"shaft", kShaftLo, kShaftHi, Vector3::UnitZ(), Vector3(0, 0, 10), Vector3(0.4, 0.4, 5)},
  };
  // The eigen-analysis at the default condition threshold (1000) and at 300 and 100.
  const double kappas[] = {1000.0, 300.0, 100.0};
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::printf(
      "normal  scan   scene     | eigen k=1000 found extra | k=300 found extra | k=100 found extra |"
      " x-icp found extra (rotation)\n");
  for (double normal_deg : {1.0, 2.0, 3.0})
    for (int sparse = 0; sparse < 2; ++sparse)
      for (const Scene& sc : scenes) {
        ScanParams sp;
        sp.range_noise_m = 0.02;
        sp.normal_noise_rad = normal_deg * kPi / 180.0;
        if (sparse) sp.beams = 8, sp.columns = 180;
        SignalScore eig[3], xicp;
        for (int f = 0; f < 20; ++f) {
          const Vector3 t = sc.origin + sc.spread.cwiseProduct(Vector3(u(rng), u(rng), u(rng)));
          const SE3 T(SO3::exp(Vector3(0, 0, kPi * u(rng))) *
                          SO3::exp(Vector3(u(rng), u(rng), 0) * 10.0 * kPi / 180.0),
                      t);
          const DegeneracyReport rep = analyse(scanBox(sc.lo, sc.hi, T, sp, rng));
          const Vector3 axis = T.rotation().inverse() * sc.axis;
          const Vector3* a = sc.axis.norm() > 0 ? &axis : nullptr;
          for (int k = 0; k < 3; ++k)
            score(analyzeDegeneracy(rep.information, DegeneracyParams{0.0, 1e-6, kappas[k]})
                      .degenerate_directions,
                  a, eig[k]);
          score(rep.localizability->non_localizable_directions, a, xicp);
        }
        // X-ICP's angle test holds the axis for normals a few degrees off (its margin is 10°);
        // the well-shaped room never trips the eigen-analysis at the default threshold. The rest
        // is the comparison, printed (gate-report.md).
        if (sc.axis.norm() > 0)
          CHECK(xicp.found == xicp.frames);
        else
          CHECK(eig[0].extra == 0);
        std::printf(
            "%.0f deg  %s %-9s |              %2d    %2d |       %2d    %2d |       %2d    %2d |"
            "       %2d    %2d (%2d)   of %d frames\n",
            normal_deg, sparse ? "sparse" : "dense ", sc.name, eig[0].found, eig[0].extra, eig[1].found,
            eig[1].extra, eig[2].found, eig[2].extra, xicp.found, xicp.extra, xicp.extra_rotation,
            xicp.frames);
      }
}

TEST_CASE("The gate on the localizability signal withholds the corridor's axis", "[localizability][gate]") {
  std::mt19937 rng(5);
  ScanParams sp;
  sp.normal_noise_rad = 3.0 * kPi / 180.0;  // where the eigen test no longer sees the axis
  const SE3 T = sensorAt({5, 0.3, 1.4}, 0.4, 0.1);
  const Vector3 axis = T.rotation().inverse() * Vector3::UnitX();
  GateInput in;
  in.source = "lidar";
  in.stamp_ns = 1;
  in.key = X(1);
  in.degeneracy = analyse(scanBox(kCorridorLo, kCorridorHi, T, sp, rng));
  in.pose = T;
  GatePolicy policy;
  policy.signal = GatePolicy::Signal::kLocalizability;
  FactorGate gate(policy);
  const GateDecision d = gate.submit(in);
  REQUIRE(d.outcome == GateOutcome::kPartial);
  REQUIRE(d.record.withheld.size() == 1);
  CHECK(translationAlignment(d.record.withheld[0], axis) > 1 - 1e-6);
  CHECK(d.record.directions_kept == 5);

  // Both signals on a clean scan flag the same axis: withheld twice, counted once.
  policy.signal = GatePolicy::Signal::kEither;
  GateInput clean = in;
  clean.degeneracy = analyse(scanBox(kCorridorLo, kCorridorHi, T, {}, rng));
  const GateDecision both = FactorGate(policy).submit(clean);
  CHECK(both.outcome == GateOutcome::kPartial);
  CHECK(both.record.withheld.size() == 2);
  CHECK(both.record.directions_kept == 5);

  in.degeneracy->localizability.reset();
  in.stamp_ns = 2;
  CHECK_THROWS_AS(gate.submit(in), InputError);
}
