// Sensor loss (issue 22): the camera blanked for 5 s in the corridor, the LiDAR gone for 5 s in the
// room, written into the data by the simulator (camera.blank_s, lidar.drop_s: everything outside
// the window is the intact dataset). Specifications, for the fused estimator:
//   - the run carries on to the end, and the logs say why the lost sensor gave nothing: every
//     blank frame's record is health failed → reject (visual.csv, gate.csv), the visual side is
//     declared failed once and re-initialised from the fused state after; the LiDAR's silence is
//     reported, its gate records stop for the window, and the first sweep after it says so;
//   - the error stays bounded: its largest value over the outage (T0 to T1 + the 1 s the lost
//     source is given to be accepted again) is at most the intact run's largest over the same span
//     plus what the IMU alone drifts over it from the estimator's own state at T0 (measured on the
//     same data: the estimator's state at T0, IMU only to T1 + 1 s). The remaining sensors can only
//     do better than the IMU alone; the bound is computed per run, not fitted. After the outage
//     the offset it left stays (no loop closure) and the run's own drift adds to it: the largest
//     error after it is at most the largest over the outage plus the intact run's largest after.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>
#include <limits>

#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/image_feed.hpp>

using namespace strata;
using namespace strata::fusion;
namespace sim = strata::datasets::sim;

namespace {
const std::int64_t kSecond = 1'000'000'000;
// 30 s flights (corridor 1.9 m/s, room 1.3 m/s); the loss from 6 to 11 s; runs to 14 s.
const double kFlightS = 30.0, kLossBeginS = 6.0, kLossEndS = 11.0, kRunS = 14.0;
// The lost source is accepted again within this long after the loss ends.
const double kRecoveryS = 1.0;

struct Dataset {
  std::string root;
  datasets::EurocDataset data;
};
Dataset simulate(const std::string& scene, const std::string& name, const sim::SimConfig& c) {
  Dataset d;
  d.root = (std::filesystem::temp_directory_path() / ("sensor_loss_" + name)).string();
  sim::runSimulation(sim::makeScenario(scene), c, 0, kFlightS, d.root);
  d.data = datasets::loadEuroc(d.root);
  return d;
}

struct Run {
  datasets::Trajectory trajectory;
  std::vector<VisualRecord> visual;
  std::vector<GateRecord> gate;
  std::vector<LidarRecord> lidar;
  std::vector<std::string> messages;
  int visual_failures = 0;
  bool said(const std::string& s) const {
    for (const auto& m : messages)
      if (m.find(s) != std::string::npos) return true;
    return false;
  }
};

std::int64_t at(const Dataset& d, double s) {
  return d.data.imu.front().t_ns + static_cast<std::int64_t>(s * 1e9);
}

// vlio_run --mode fused, up to `stop_s`; with `state` the estimate at the stop.
Run runFused(const Dataset& d, double stop_s, EstimatorState* state = nullptr) {
  Run r;
  EstimatorParams p = datasetParams(d.data, d.root);
  p.visual = datasetVisualParams(d.data, d.root);
  p.on_message = [&r](const std::string& m) { r.messages.push_back(m); };
  Estimator est(p);
  est.initialize(groundTruthStart(d.data));
  ImageFrontend frontend(*p.visual.camera, p.visual.T_B_C);
  ImageFeedOptions o;
  o.feed.t_stop_ns = at(d, stop_s);
  feedDatasetWithImages(d.data, d.root, est, &frontend, o);
  r.trajectory = est.trajectory();
  r.visual = est.visualLog();
  r.gate = est.gate().log();
  r.lidar = est.lidarLog();
  r.visual_failures = est.visualFailures();
  if (state) *state = est.estimate();
  return r;
}

double positionError(const Dataset& d, const datasets::StampedPose& p) {
  return (p.T_W_B.translation() - nearestTruth(d.data.ground_truth, p.t_ns)->T_W_B().translation()).norm();
}
double largestErrorWithin(const Dataset& d, const datasets::Trajectory& t, std::int64_t from_ns,
                          std::int64_t to_ns) {
  double worst = 0.0;
  for (const auto& p : t)
    if (p.t_ns >= from_ns && p.t_ns <= to_ns) worst = std::max(worst, positionError(d, p));
  return worst;
}

// What the IMU alone adds to the error over [T0, T1 + kRecoveryS] from the estimator's own state at T0 (pose,
// velocity, biases of the intact run stopped there): its largest error minus the one at the start.
double imuOnlyDrift(const Dataset& d) {
  EstimatorState s;
  runFused(d, kLossBeginS, &s);
  EstimatorParams p = datasetParams(d.data, d.root);
  p.on_message = [](const std::string&) {};
  Estimator imu_only(p);
  imu_only.initialize(s);
  for (const ImuSample& x : d.data.imu)
    if (x.t_ns > s.t_ns && x.t_ns <= at(d, kLossEndS + kRecoveryS)) imu_only.addImu(x);
  const double start = positionError(d, imu_only.trajectory().front());
  return largestErrorWithin(d, imu_only.trajectory(), s.t_ns, at(d, kLossEndS + kRecoveryS)) - start;
}

void checkBounded(const Dataset& intact, const Run& clean, const Run& lossy) {
  const std::int64_t t0 = at(intact, kLossBeginS), t1 = at(intact, kLossEndS + kRecoveryS);
  const double drift = imuOnlyDrift(intact);
  const double e_clean = largestErrorWithin(intact, clean.trajectory, t0, t1);
  const double e_lossy = largestErrorWithin(intact, lossy.trajectory, t0, t1);
  INFO("largest error over the outage: intact " << e_clean << " m, with the loss " << e_lossy
                                                << " m; IMU alone over the outage drifts " << drift << " m");
  CHECK(drift > 0.0);
  CHECK(e_lossy <= e_clean + drift);
  // After it, the offset the outage left stays and the run's drift adds to it: at most the
  // largest error over the outage plus the intact run's largest error after it.
  const std::int64_t end = std::numeric_limits<std::int64_t>::max();
  const double after_clean = largestErrorWithin(intact, clean.trajectory, t1, end);
  const double after_lossy = largestErrorWithin(intact, lossy.trajectory, t1, end);
  INFO("after the outage: intact " << after_clean << " m, with the loss " << after_lossy << " m");
  CHECK(after_lossy <= e_lossy + after_clean);
  // The run carries on to the end, and states keep coming through the window (none > 0.5 s apart).
  REQUIRE(!lossy.trajectory.empty());
  CHECK(lossy.trajectory.back().t_ns >= at(intact, kRunS) - kSecond / 2);
  for (std::size_t i = 1; i < lossy.trajectory.size(); ++i)
    CHECK(lossy.trajectory[i].t_ns - lossy.trajectory[i - 1].t_ns <= kSecond / 2 + kSecond / 100);
}
// The scene simulated intact and with the loss `damage` writes into its config, each run fused.
struct WithAndWithout {
  Dataset intact, lossy;
  Run clean, damaged;
  std::int64_t t0 = 0, t1 = 0;  ///< the loss window
};
WithAndWithout withAndWithout(const std::string& scene, const std::function<void(sim::SimConfig&)>& damage) {
  WithAndWithout w;
  sim::SimConfig c;
  w.intact = simulate(scene, scene, c);
  damage(c);
  w.lossy = simulate(scene, scene + "_loss", c);
  w.clean = runFused(w.intact, kRunS);
  w.damaged = runFused(w.lossy, kRunS);
  w.t0 = at(w.intact, kLossBeginS);
  w.t1 = at(w.intact, kLossEndS);
  return w;
}
}  // namespace

TEST_CASE("camera blank 5 s in the corridor: frames failed and rejected, the fused run carries on, bounded",
          "[fusion][sensor_loss][sanitizer_slow]") {
  const WithAndWithout w = withAndWithout("corridor", [](sim::SimConfig& c) {
    c.camera.blank = {{kLossBeginS, kLossEndS}};
  });
  const Run &clean = w.clean, &lossy = w.damaged;
  const std::int64_t t0 = w.t0, t1 = w.t1;
  // Every blank frame: health failed, refused by the gate, the frontend's reason in the note.
  int blank_frames = 0;
  for (const VisualRecord& v : lossy.visual) {
    if (v.t_ns < t0 || v.t_ns >= t1) continue;
    ++blank_frames;
    CHECK(v.health == Health::kFailed);
    CHECK(v.outcome == GateOutcome::kReject);
    CHECK(v.state == -1);
    CHECK_FALSE(v.note.empty());
  }
  CHECK(blank_frames == 75);  // 5 s at 15 Hz
  for (const GateRecord& g : lossy.gate)
    if (g.source == "visual" && g.stamp_ns >= t0 && g.stamp_ns < t1) {
      CHECK(g.outcome == GateOutcome::kReject);
      CHECK((g.health && *g.health == Health::kFailed));
    }
  // Declared failed once, and back from the fused state within 1 s of the light coming back.
  CHECK(clean.visual_failures == 0);
  CHECK(lossy.visual_failures == 1);
  CHECK(lossy.said("visual: declared failed"));
  CHECK(lossy.said("re-initialised from the fused state"));
  bool back = false;
  for (const VisualRecord& v : lossy.visual)
    back = back || (v.t_ns >= t1 && v.t_ns < at(w.intact, kLossEndS + kRecoveryS) &&
                    v.outcome == GateOutcome::kAccept);
  CHECK(back);
  checkBounded(w.intact, clean, lossy);
}

TEST_CASE(
    "LiDAR gone 5 s in the room: reported, no LiDAR record in the gap, the fused run carries on, bounded",
    "[fusion][sensor_loss][sanitizer_slow]") {
  const WithAndWithout w = withAndWithout("room", [](sim::SimConfig& c) {
    c.lidar.drop = {{kLossBeginS, kLossEndS}};
  });
  const Run &clean = w.clean, &lossy = w.damaged;
  const std::int64_t t0 = w.t0, t1 = w.t1;
  // The last sweep before the gap ends at t0 (it started 0.1 s before); the next starts at t1.
  for (const GateRecord& g : lossy.gate)
    if (g.source == "lidar") CHECK((g.stamp_ns <= t0 || g.stamp_ns > t1));
  for (const LidarRecord& l : lossy.lidar) CHECK((l.t_ns <= t0 || l.t_ns > t1));
  CHECK(lossy.said("lidar: no sweep since"));
  CHECK(lossy.said("lidar: sweeps again"));
  CHECK_FALSE(clean.said("lidar: no sweep since"));
  const auto first_after =
      std::find_if(lossy.lidar.begin(), lossy.lidar.end(), [&](const LidarRecord& l) { return l.t_ns > t1; });
  REQUIRE(first_after != lossy.lidar.end());
  // From the end of the last sweep before (t0) to the end of the first after (t1 + 0.1 s).
  CHECK_THAT(first_after->note, Catch::StartsWith("first sweep after 5.1"));
  // The camera carries the states through the gap, and the LiDAR is let in again after it.
  int keyframes_in_gap = 0, lidar_in_after = 0;
  for (const VisualRecord& v : lossy.visual) keyframes_in_gap += v.t_ns > t0 && v.t_ns < t1 && v.state >= 0;
  bool back = false;
  for (const LidarRecord& l : lossy.lidar) {
    lidar_in_after += l.t_ns > t1 && l.outcome != GateOutcome::kReject;
    back = back || (l.t_ns > t1 && l.t_ns <= at(w.intact, kLossEndS + kRecoveryS) && l.gated &&
                    l.outcome != GateOutcome::kReject);
  }
  CHECK(back);
  CHECK(keyframes_in_gap >= 10);  // at least one per keyframe_max_interval_s (0.5 s)
  CHECK(lidar_in_after >= 20);    // of the 30 sweeps between 11 and 14 s
  checkBounded(w.intact, clean, lossy);
}
