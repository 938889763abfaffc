// Fault injection (issue 23): a 10 s simulated room flight, fed to the estimator with one fault
// at a time: an IMU gap, sweeps without points, every measurement sent twice, a stream that ends
// early. The run goes on (or stops) with a message, and stays near the clean run: within three
// times the LiDAR's range noise (lidar0/sensor.yaml), the tolerance of test_estimator_sim.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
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

// The largest position difference to the clean run over the states both have (same stamp), and
// how many there were.
std::pair<double, std::size_t> deviationFromClean(const datasets::Trajectory& t) {
  std::map<std::int64_t, Vector3> c;
  for (const auto& p : clean().trajectory) c[p.t_ns] = p.T_W_B.translation();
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

void eraseImu(datasets::EurocDataset& d, std::int64_t from, std::int64_t to) {
  auto& s = d.imu;
  s.erase(
      std::remove_if(s.begin(), s.end(), [&](const ImuSample& x) { return x.t_ns >= from && x.t_ns < to; }),
      s.end());
}
}  // namespace

TEST_CASE("an IMU gap of 0.2 s in a fast turn is reported, bridged, and the run stays near the clean one") {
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

TEST_CASE(
    "every measurement sent twice: each repeat is refused with its stamp, the run equals the clean one") {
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

TEST_CASE("an IMU stream that ends early: the sweeps after it are counted and left, the rest is estimated") {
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

TEST_CASE("a LiDAR stream that ends early is reported once, and IMU-only states carry on to the end") {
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
