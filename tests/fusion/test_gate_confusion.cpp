// The gate scored against the simulated scenes' analytic null space (issue 21): short flights
// through the estimator with its defaults and the map it builds itself, every LiDAR decision
// compared with the directions the scene leaves free at the true pose (gate_scoring.hpp).
// The targets are the issue's: shaft vertical found on ≥ 80 % of decisions, corridor axis on
// ≥ 80 %, room flagged on ≤ 10 %; none is tuned here.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>

#include <strata/core/statistics.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/gate_scoring.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::fusion;
namespace sim = strata::datasets::sim;

namespace {
struct Flight {
  sim::Scenario scenario = sim::makeScenario("room");
  datasets::EurocDataset data;
  GateScore score;
  double condition_flag_rate = 0.0;  ///< LiDAR decisions with κ > the gate's condition_enter
  double median_min_eigenvalue = 0.0;
};

// Simulates `duration_s` of the scenario (seed 0, no camera), runs the estimator with the
// dataset's defaults from the ground-truth start and scores its gate.
Flight fly(const std::string& scenario, double duration_s,
           const std::function<void(sim::SimConfig&)>& edit = {}) {
  Flight f;
  f.scenario = sim::makeScenario(scenario);
  sim::SimConfig c;
  c.camera.enabled = false;
  if (edit) edit(c);
  const std::string root = (testing::testTempDir() / scenario).string();
  sim::runSimulation(f.scenario, c, 0, duration_s, root);
  f.data = datasets::loadEuroc(root);
  EstimatorParams p = datasetParams(f.data, root);
  p.on_message = [](const std::string&) {};
  Estimator est(p);
  est.initialize(groundTruthStart(f.data));
  feedDataset(f.data, root, est);
  std::vector<double> lmin;
  int over = 0;
  for (const GateRecord& r : est.gate().log())
    if (r.source == "lidar" && std::isfinite(r.min_eigenvalue)) {
      lmin.push_back(r.min_eigenvalue);
      over += !(r.condition_number <= p.gate.condition_enter);
    }
  f.condition_flag_rate = lmin.empty() ? 0.0 : static_cast<double>(over) / static_cast<double>(lmin.size());
  f.median_min_eigenvalue = lmin.empty() ? 0.0 : quantile(lmin, 0.5);
  f.score =
      scoreGate(est.gate().log(), f.data.ground_truth, c.lidar.T_B_L, f.scenario, sim::sensorReach(c.lidar));
  const auto& s = f.score;
  std::cout << scenario << ": " << s.scored.size() << " decisions (" << s.skipped
            << " skipped); decisions TP " << s.decisions.tp << " FN " << s.decisions.fn << " FP "
            << s.decisions.fp << " TN " << s.decisions.tn;
  for (int k = 0; k < kDirectionClasses; ++k) {
    const Confusion& m = s.per_class[static_cast<std::size_t>(k)];
    std::cout << "; " << toString(static_cast<DirectionClass>(k)) << " " << m.tp << "/" << m.fn << "/" << m.fp
              << "/" << m.tn;
  }
  std::cout << " (TP/FN/FP/TN)\n";
  return f;
}

}  // namespace

TEST_CASE("shaft: the gate withholds the vertical on at least 80 % of the decisions",
          "[gate][confusion][sanitizer_slow]") {
  const Flight f = fly("elevator_shaft", 10.0);
  const Confusion& v = f.score.of(DirectionClass::kVertical);
  REQUIRE(v.positives() == static_cast<int>(f.score.scored.size()));  // the scene leaves it free all along
  CHECK(v.recall() >= 0.8);
}

// The ±15° beams meet floor and ceiling only as rings 1–2 m apart, each a line to a 0.5 m plane
// fit: the estimator's map grows such fits over 1 m (lidar.map_sparse_plane_radius_m), or the
// vertical looks free (14 % of these decisions without growth).
TEST_CASE("room: at most 10 % of the decisions withhold anything", "[gate][confusion][sanitizer_slow]") {
  const Flight f = fly("room", 10.0);
  const Confusion& d = f.score.decisions;
  REQUIRE(d.positives() == 0);  // nothing is free in the room
  CHECK(d.falsePositiveRate() <= 0.1);
}

TEST_CASE("corridor: the gate withholds the axis on at least 80 % of the decisions",
          "[gate][confusion][sanitizer_slow]") {
  const Flight f = fly("corridor", 10.0);
  const Confusion& h = f.score.of(DirectionClass::kHorizontal);
  REQUIRE(h.positives() == static_cast<int>(f.score.scored.size()));
  CHECK(h.recall() >= 0.8);
}

// With the LiDAR pitched 10° its z axis is 10° off the shaft's: the withheld translation must be
// the world vertical (the scene's free direction), not the sensor's axis.
TEST_CASE("tilted LiDAR in the shaft: the withheld direction is the world vertical, not the sensor's axis",
          "[gate][confusion][sanitizer_slow]") {
  const Flight f = fly("elevator_shaft", 10.0, [](sim::SimConfig& c) { sim::tiltLidar(c.lidar, 10.0); });
  const Confusion& v = f.score.of(DirectionClass::kVertical);
  CHECK(v.recall() >= 0.8);
  std::vector<double> to_vertical, to_lidar_z;
  for (const ScoredDecision& d : f.score.scored)
    if (std::isfinite(d.vertical_angle_deg)) {
      to_vertical.push_back(d.vertical_angle_deg);
      to_lidar_z.push_back(d.lidar_axis_angle_deg);
    }
  REQUIRE(to_vertical.size() * 10 >= f.score.scored.size() * 8);
  const double median_vertical = quantile(to_vertical, 0.5), median_lidar = quantile(to_lidar_z, 0.5);
  std::cout << "tilted shaft: withheld translation to the world vertical, median " << median_vertical
            << " deg; to the LiDAR's z axis " << median_lidar << " deg\n";
  CHECK(median_vertical < 5.0);                 // half the tilt: a sensor-axis answer would be 10° off
  CHECK(median_lidar > median_vertical + 5.0);  // and it is not the sensor's axis
}

// The door frames (every 10 m) hold the axis near them; passing one may flip the axis flag
// twice (on, off) but not more: more transitions than that is flapping.
TEST_CASE("corridor with door frames: the axis decision changes at most twice per frame passed",
          "[gate][confusion][sanitizer_slow]") {
  const Flight f = fly("corridor_doors", 15.0);
  double x_min = 1e9, x_max = -1e9;
  for (const auto& g : f.data.ground_truth.states) {
    x_min = std::min(x_min, g.T_W_B().translation().x());
    x_max = std::max(x_max, g.T_W_B().translation().x());
  }
  int frames = 0;
  for (const sim::Box& o : f.scenario.scene.obstacles)
    if (o.name.find("lintel") != std::string::npos && o.center().x() > x_min && o.center().x() < x_max)
      ++frames;
  REQUIRE(frames == 5);
  const int transitions = f.score.transitions[static_cast<std::size_t>(DirectionClass::kHorizontal)];
  std::cout << "door frames passed " << frames << ", axis-flag transitions " << transitions
            << ", axis flagged on " << f.score.of(DirectionClass::kHorizontal).fp << " of "
            << f.score.scored.size() << "\n";
  CHECK(transitions <= 2 * frames);
}

// Reduced point-count / range-noise sweep (the full table: scripts/gate_sweep.sh): the room seen
// by a sparse, precise LiDAR (16 × 900, 1 cm) and a dense, noisy one (32 × 1800, 3 cm). The
// condition-number test is scale-free, so its flag rate must not move with the point count or
// the noise (the smallest eigenvalue and the gate's decisions are printed, for the report).
TEST_CASE("room, 14 400 points at 1 cm and 57 600 at 3 cm: the condition-number flags stay put",
          "[gate][confusion][sweep][sanitizer_slow]") {
  const Flight sparse = fly("room", 8.0, [](sim::SimConfig& c) {
    c.lidar.horizontal_resolution_deg = 0.4;
    c.lidar.range_noise_sigma_m = 0.01;
  });
  const Flight dense = fly("room", 8.0, [](sim::SimConfig& c) {
    c.lidar.beams = 32;
    c.lidar.range_noise_sigma_m = 0.03;
  });
  std::cout << "room sweep: condition flags " << sparse.condition_flag_rate << " (sparse, 1 cm) vs "
            << dense.condition_flag_rate << " (dense, 3 cm); median smallest eigenvalue "
            << sparse.median_min_eigenvalue << " vs " << dense.median_min_eigenvalue << "\n";
  CHECK(std::abs(sparse.condition_flag_rate - dense.condition_flag_rate) <= 0.05);
}

// Known failure (hidden; run with "[known_failure]"): in a round shaft the rotation about the
// axis is free too, but neither signal flags it (condition numbers 37–92) and the registrations
// slide, up to 1.5 m / 0.8 rad from the prediction, until the prediction check refuses them:
// about half the sweeps fail (nullspace-report.md).
TEST_CASE("round shaft: the gate withholds the yaw about the shaft's axis too", "[.][known_failure]") {
  const Flight f = fly("round_shaft", 10.0);
  CHECK(f.score.of(DirectionClass::kVertical).recall() >= 0.8);
  CHECK(f.score.of(DirectionClass::kYaw).recall() >= 0.8);
}

TEST_CASE("scoreGate: a withheld direction is scored against the free one in the world frame",
          "[gate][confusion]") {
  const sim::Scenario corridor = sim::makeScenario("corridor");
  // The body yawed 90°: the corridor's axis (world x) is the body's −y.
  datasets::GroundTruth gt;
  datasets::GroundTruthState g;
  g.t_ns = 1000;
  g.state = NavState{SE3(SO3::exp(Vector3(0, 0, M_PI / 2)), Vector3(10, 0, 1.5)), Vector3::Zero()};
  gt.states = {g};
  const auto record = [](std::vector<Vector6> withheld) {
    GateRecord r;
    r.stamp_ns = 1000;
    r.source = "lidar";
    r.outcome = withheld.empty() ? GateOutcome::kAccept : GateOutcome::kPartial;
    r.withheld = std::move(withheld);
    return r;
  };
  const Vector6 body_y = (Vector6() << 0, 0, 0, 0, 1, 0).finished();
  const Vector6 body_x = (Vector6() << 0, 0, 0, 1, 0, 0).finished();
  const Vector6 roll = (Vector6() << 0, 1, 0, 0, 0, 0).finished();  // about body y = world −x
  const GateScore s = scoreGate({record({body_y}), record({body_x}), record({}), record({body_y, roll})}, gt,
                                SE3(), corridor, sim::SensorReach{});
  REQUIRE(s.scored.size() == 4);
  const Confusion& h = s.of(DirectionClass::kHorizontal);
  CHECK(h.tp == 2);  // body y is the axis (twice)
  CHECK(h.fn == 2);  // body x is the lateral direction, and nothing withheld misses the axis
  CHECK(s.of(DirectionClass::kTilt).fp == 1);
  CHECK(s.of(DirectionClass::kTilt).tn == 3);
  CHECK(s.transitions[static_cast<std::size_t>(DirectionClass::kHorizontal)] == 2);  // on, on, off, on
  CHECK(s.decisions.tp == 3);
  CHECK(s.decisions.fn == 1);
}

// Known failure (hidden; run with "[known_failure]"): in the shaft the condition number moves
// with the range noise: the noise adds information along the free vertical (likely through the
// map's plane normals; not verified), so κ p50 ≈ 1600 at 1 cm and ≈ 110 at 3 cm
// (scripts/gate_sweep.sh: flagged on 76–88 % of the decisions at 1 cm, none at 3 cm).
TEST_CASE("shaft, 1 cm and 3 cm range noise: the condition-number flags stay put", "[.][known_failure]") {
  const Flight precise =
      fly("elevator_shaft", 8.0, [](sim::SimConfig& c) { c.lidar.range_noise_sigma_m = 0.01; });
  const Flight noisy =
      fly("elevator_shaft", 8.0, [](sim::SimConfig& c) { c.lidar.range_noise_sigma_m = 0.03; });
  std::cout << "shaft sweep: condition flags " << precise.condition_flag_rate << " (1 cm) vs "
            << noisy.condition_flag_rate << " (3 cm)\n";
  CHECK(std::abs(precise.condition_flag_rate - noisy.condition_flag_rate) <= 0.05);
}
