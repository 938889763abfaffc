// Fault injection (issue 23): a 10 s simulated room flight, fed to the estimator with one fault
// at a time: an IMU gap, sweeps without points, every measurement sent twice, a stream that ends
// early, a black and a saturated camera frame (fused). The run goes on (or stops) with a message,
// and stays near the clean run: within three times the LiDAR's range noise (lidar0/sensor.yaml),
// the tolerance of test_estimator_sim.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/image_feed.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::fusion;

namespace {
const std::int64_t kSecond = 1'000'000'000;

struct Fixture {
  std::string root;
  datasets::EurocDataset data;
  double range_sigma_m = 0.0;
};
const Fixture& room() {
  static const Fixture f = [] {
    Fixture x;
    x.root = (std::filesystem::temp_directory_path() / "faults_room").string();
    datasets::sim::SimConfig c;
    c.camera.enabled = false;
    datasets::sim::runSimulation(datasets::sim::makeScenario("room"), c, 0, 10.0, x.root);
    x.data = datasets::loadEuroc(x.root);
    x.range_sigma_m = x.data.lidar0_calibration->range_noise_sigma_m;
    return x;
  }();
  return f;
}

struct Run {
  datasets::Trajectory trajectory;
  std::vector<std::string> messages;
  FeedResult fed;
  std::size_t pending = 0;
  bool contains(const std::string& s) const {
    for (const auto& m : messages)
      if (m.find(s) != std::string::npos) return true;
    return false;
  }
};
Run run(const datasets::EurocDataset& data) {
  Run r;
  EstimatorParams p = datasetParams(data, room().root);
  p.on_message = [&r](const std::string& m) { r.messages.push_back(m); };
  Estimator est(p);
  est.initialize(groundTruthStart(data));
  r.fed = feedDataset(data, room().root, est);
  r.trajectory = est.trajectory();
  r.pending = est.pendingScans();
  return r;
}
const Run& clean() {
  static const Run r = run(room().data);
  return r;
}

// The largest position difference to a reference run over the states both have (same stamp), and
// how many there were.
std::pair<double, std::size_t> deviation(const datasets::Trajectory& reference,
                                         const datasets::Trajectory& t) {
  std::map<std::int64_t, Vector3> c;
  for (const auto& p : reference) c[p.t_ns] = p.T_W_B.translation();
  double worst = 0.0;
  std::size_t matched = 0;
  for (const auto& p : t) {
    const auto it = c.find(p.t_ns);
    if (it == c.end()) continue;
    worst = std::max(worst, (p.T_W_B.translation() - it->second).norm());
    ++matched;
  }
  return {worst, matched};
}
std::pair<double, std::size_t> deviationFromClean(const datasets::Trajectory& t) {
  return deviation(clean().trajectory, t);
}

void eraseImu(datasets::EurocDataset& d, std::int64_t from, std::int64_t to) {
  auto& s = d.imu;
  s.erase(
      std::remove_if(s.begin(), s.end(), [&](const ImuSample& x) { return x.t_ns >= from && x.t_ns < to; }),
      s.end());
}
}  // namespace

TEST_CASE("an IMU gap of 0.2 s in a fast turn is reported, bridged, and the run stays near the clean one",
          "[sanitizer_slow]") {
  // The room flight swings the gyro by ±3 rad/s at 1.6 Hz: holding the last sample across this
  // gap left the run 13 m off (ATE); the samples interpolated across it keep it at the noise level.
  datasets::EurocDataset d = room().data;
  const std::int64_t t0 = d.imu.front().t_ns;
  eraseImu(d, t0 + 4 * kSecond, t0 + 4 * kSecond + 200'000'000);
  const Run r = run(d);
  CHECK(r.contains("imu: no sample for 0.20"));
  CHECK(r.trajectory.size() == clean().trajectory.size());
  const auto [worst, matched] = deviationFromClean(r.trajectory);
  CHECK(matched == clean().trajectory.size());
  CHECK(worst < 3.0 * room().range_sigma_m);
}

TEST_CASE("a 0.3 s IMU gap in the same turn diverges (the prediction is beyond the registration's reach)",
          "[.known_failure]") {
  datasets::EurocDataset d = room().data;
  const std::int64_t t0 = d.imu.front().t_ns;
  eraseImu(d, t0 + 4 * kSecond, t0 + 4 * kSecond + 300'000'000);
  const auto [worst, matched] = deviationFromClean(run(d).trajectory);
  CHECK(worst < 3.0 * room().range_sigma_m);
}

TEST_CASE(
    "five sweeps without points are reported, the states go on on the IMU, the run stays near the clean "
    "one") {
  datasets::EurocDataset d = room().data;
  const std::string empty = testing::tempPath("empty.pcd");
  datasets::writePcd(empty, datasets::LidarScan{});
  for (std::size_t k = 30; k < 35; ++k) d.lidar0[k].scan_path = empty;
  const Run r = run(d);
  int reported = 0;
  for (const auto& m : r.messages) reported += m.find("lidar: empty sweep") != std::string::npos;
  CHECK(reported == 5);
  CHECK(r.trajectory.size() == clean().trajectory.size());
  CHECK(deviationFromClean(r.trajectory).first < 3.0 * room().range_sigma_m);
}

TEST_CASE("every measurement sent twice: each repeat is refused with its stamp, the run equals the clean one",
          "[sanitizer_slow]") {
  const Fixture& f = room();
  EstimatorParams p = datasetParams(f.data, f.root);
  p.on_message = [](const std::string&) {};
  Estimator est(p);
  est.initialize(groundTruthStart(f.data));
  std::size_t next = 0, refused = 0;
  auto twice = [&](const auto& add) {
    add();
    try {
      add();
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains("not after") || Catch::Contains("does not end after"));
      ++refused;
    }
  };
  for (const auto& ref : f.data.lidar0) {
    const datasets::LidarScan scan = datasets::readScan(ref);
    for (; next < f.data.imu.size() && f.data.imu[next].t_ns <= scan.t_ns + scan.endOffsetNs(); ++next)
      twice([&] { est.addImu(f.data.imu[next]); });
    twice([&] { est.addLidarScan(scan); });
  }
  for (; next < f.data.imu.size(); ++next) twice([&] { est.addImu(f.data.imu[next]); });
  CHECK(refused == f.data.imu.size() + f.data.lidar0.size());
  REQUIRE(est.trajectory().size() == clean().trajectory.size());
  CHECK(deviationFromClean(est.trajectory()).first == 0.0);
}

TEST_CASE("an IMU stream that ends early: the sweeps after it are counted and left, the rest is estimated",
          "[sanitizer_slow]") {
  datasets::EurocDataset d = room().data;
  const std::int64_t t_end = d.imu.front().t_ns + 6 * kSecond;
  eraseImu(d, t_end, std::numeric_limits<std::int64_t>::max());
  const Run r = run(d);
  std::size_t after = 0;
  for (const auto& ref : d.lidar0) after += ref.t_ns > d.imu.back().t_ns;
  CHECK(r.fed.sweeps_after_imu == after);
  CHECK(r.pending <= 1);  // the sweep that straddles the end
  CHECK(after + r.fed.sweeps == d.lidar0.size());
  CHECK(r.trajectory.back().t_ns <= t_end);
  CHECK(r.trajectory.back().t_ns > t_end - kSecond / 5);
  const auto [worst, matched] = deviationFromClean(r.trajectory);
  CHECK(matched == r.trajectory.size());
  // The clean run's last window was smoothed again by the sweeps that followed: not bit-equal.
  CHECK(worst < 3.0 * room().range_sigma_m);
}

TEST_CASE("a LiDAR stream that ends early is reported once, and IMU-only states carry on to the end",
          "[sanitizer_slow]") {
  datasets::EurocDataset d = room().data;
  const std::int64_t t_end = d.imu.front().t_ns + 6 * kSecond;
  d.lidar0.erase(std::remove_if(d.lidar0.begin(), d.lidar0.end(),
                                [&](const datasets::LidarScanRef& s) { return s.t_ns >= t_end; }),
                 d.lidar0.end());
  const Run r = run(d);
  CHECK(r.contains("lidar: no sweep since"));
  // States every max_state_interval_s (0.5 s) until the IMU ends at 10 s.
  CHECK(r.trajectory.back().t_ns > d.imu.back().t_ns - kSecond / 2 - 1);
  for (const auto& p : r.trajectory) CHECK(p.T_W_B.translation().allFinite());
}

namespace {
// The room flown in 20 s (2 m/s: at 10 s the camera's tracks break up in the turns), with the
// camera; runs fused (IMU + LiDAR + images) over its first 8 s.
const std::int64_t kFusedSeconds = 8;
const Fixture& roomWithCamera() {
  static const Fixture f = [] {
    Fixture x;
    x.root = (std::filesystem::temp_directory_path() / "faults_room_camera").string();
    datasets::sim::runSimulation(datasets::sim::makeScenario("room"), datasets::sim::SimConfig{}, 0, 20.0,
                                 x.root);
    x.data = datasets::loadEuroc(x.root);
    x.range_sigma_m = x.data.lidar0_calibration->range_noise_sigma_m;
    return x;
  }();
  return f;
}
struct FusedRun {
  Run run;
  std::vector<VisualRecord> visual;
  std::vector<GateRecord> gate;
  int failures = 0;
};
FusedRun runFused(const datasets::EurocDataset& data) {
  const Fixture& f = roomWithCamera();
  FusedRun r;
  EstimatorParams p = datasetParams(data, f.root);
  p.visual = datasetVisualParams(data, f.root);
  p.on_message = [&r](const std::string& m) { r.run.messages.push_back(m); };
  Estimator est(p);
  est.initialize(groundTruthStart(data));
  ImageFrontend frontend(*p.visual.camera, p.visual.T_B_C);
  ImageFeedOptions options;
  options.feed.t_stop_ns = data.imu.front().t_ns + kFusedSeconds * kSecond;
  r.run.fed = feedDatasetWithImages(data, f.root, est, &frontend, options);
  r.run.trajectory = est.trajectory();
  r.visual = est.visualLog();
  r.gate = est.gate().log();
  r.failures = est.visualFailures();
  return r;
}

// The room run with frame 45 (3 s) black and frame 75 (5 s) saturated, and the intact run.
const std::size_t kBlack = 45, kWhite = 75;
struct BlankFrames {
  FusedRun clean, damaged;
};
const BlankFrames& blankFrames() {
  static const BlankFrames b = [] {
    const Fixture& f = roomWithCamera();
    datasets::EurocDataset d = f.data;
    const int w = f.data.cam0_calibration->width, h = f.data.cam0_calibration->height;
    const std::string black = testing::tempPath("black.png"), white = testing::tempPath("white.png");
    datasets::sim::writePngGray(black, w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h), 0));
    datasets::sim::writePngGray(white, w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h), 255));
    d.cam0[kBlack].image_path = black;
    d.cam0[kWhite].image_path = white;
    return BlankFrames{runFused(f.data), runFused(d)};
  }();
  return b;
}
// The first frame after k the gate accepted again.
std::size_t acceptedAgain(const FusedRun& r, std::size_t k) {
  std::size_t again = k + 1;
  while (again < r.visual.size() && r.visual[again].outcome != GateOutcome::kAccept) ++again;
  return again;
}
}  // namespace

TEST_CASE(
    "a black and a saturated frame: the frontend reports each failed, the gate rejects it, the run goes "
    "on",
    "[sanitizer_slow]") {
  const Fixture& f = roomWithCamera();
  const FusedRun& clean = blankFrames().clean;
  const FusedRun& r = blankFrames().damaged;
  REQUIRE(r.visual.size() == clean.visual.size());
  // The intact run's frames are healthy and accepted there (what the faults are measured against).
  for (const std::size_t k : {kBlack, kWhite}) REQUIRE(clean.visual[k].outcome == GateOutcome::kAccept);
  const int dwell = EstimatorParams{}.gate.min_dwell;
  for (const std::size_t k : {kBlack, kWhite}) {
    const std::int64_t t = f.data.cam0[k].t_ns;
    INFO("frame " << k);
    const VisualRecord& v = r.visual[k];
    REQUIRE(v.t_ns == t);
    CHECK(v.health == Health::kFailed);
    CHECK(v.outcome == GateOutcome::kReject);
    CHECK(v.state == -1);                                     // no state, no factor from it
    CHECK_THAT(v.note, Catch::Contains("tracked features"));  // the frontend's reason
    // The gate's own log says the same: one visual record at the frame's stamp, failed, rejected.
    int gated = 0;
    for (const GateRecord& g : r.gate)
      if (g.source == "visual" && g.stamp_ns == t) {
        ++gated;
        CHECK(g.outcome == GateOutcome::kReject);
        CHECK((g.health && *g.health == Health::kFailed));
      }
    CHECK(gated == 1);
    // Refused until min_dwell healthy verdicts, accepted again within 1 s (15 frames).
    const std::size_t again = acceptedAgain(r, k);
    CHECK(again >= k + static_cast<std::size_t>(dwell));
    CHECK(again <= k + 15);
  }
  // The run goes on to the end, near the intact run.
  REQUIRE(!r.run.trajectory.empty());
  CHECK(r.run.trajectory.back().t_ns >= clean.run.trajectory.back().t_ns - kSecond / 10);
  const auto [worst, matched] = deviation(clean.run.trajectory, r.run.trajectory);
  CHECK(matched > 0.5 * static_cast<double>(clean.run.trajectory.size()));  // the sweeps' states at least
  CHECK(worst < 3.0 * f.range_sigma_m);
}

TEST_CASE("one black frame is not a failure of the visual side: back after min_dwell frames",
          "[sanitizer_slow]") {
  // The black frame fails (nothing to track), the next one too (its features are all new: none
  // carried over), then min_dwell healthy verdicts: far from the failed_frames_to_declare refused
  // frames that declare the visual side failed. (The tracker used to wait
  // max_frames_between_detections frames before detecting again after the black frame: 6 failed
  // frames + 4 recovering = 10, declared failed.)
  const FusedRun& r = blankFrames().damaged;
  const int dwell = EstimatorParams{}.gate.min_dwell;
  CHECK(r.failures == 0);
  for (const std::size_t k : {kBlack, kWhite})
    CHECK(acceptedAgain(r, k) <= k + static_cast<std::size_t>(dwell) + 2);
}
