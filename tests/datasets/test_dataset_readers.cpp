// Dataset readers and writers: the real EuRoC micro slice and all eight EuRoC ground truths, round
// trips of the writers, and an InputError naming file and line for every kind of malformed input.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/sensor_stream.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <temp_files.hpp>
#include <test_data.hpp>

using namespace strata;
using namespace strata::datasets;
namespace fs = std::filesystem;

namespace {
std::string tempFile(const std::string& name, const std::string& text) {
  return testing::writeTempFile(name, text);
}

// Runs f, which must throw InputError whose message contains every one of `parts`.
template <typename F>
void requireInputError(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL("no InputError thrown");
  } catch (const InputError& e) {
    const std::string msg = e.what();
    INFO(msg);
    for (const auto& p : parts) CHECK(msg.find(p) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("EuRoC micro slice: IMU, camera list, sensor.yaml files", "[datasets][data]") {
  const std::string root = testing::requireData("euroc_v1_01_micro");
  const EurocDataset d = loadEuroc(root);
  // Counts and first stamp as documented in the data folder's SOURCE.md.
  REQUIRE(d.imu.size() == 29120);
  REQUIRE(d.cam0.size() == 95);
  CHECK(d.imu.front().t_ns == 1403715273262142976LL);
  CHECK(d.imu.back().t_ns == 1403715418857143040LL);
  CHECK(d.cam0.front().t_ns == 1403715273262142976LL);
  CHECK(d.cam0.back().t_ns == 1403715277962142976LL);
  CHECK(d.imu.front().gyro.x() == Approx(-0.0020943951023931952));
  CHECK(d.imu.front().accel.x() == Approx(9.0874956666666655));
  // A hovering MAV: mean specific force magnitude is gravity.
  double fsum = 0.0;
  for (const auto& s : d.imu) fsum += s.accel.norm();
  CHECK(fsum / static_cast<double>(d.imu.size()) == Approx(9.81).epsilon(0.02));
  for (const auto& f : d.cam0) CHECK(fs::exists(f.image_path));

  REQUIRE(d.cam0_calibration);
  const auto& c = *d.cam0_calibration;
  CHECK(c.width == 752);
  CHECK(c.height == 480);
  CHECK(c.rate_hz == 20.0);
  CHECK(c.intrinsics(0) == Approx(458.654));
  CHECK(c.intrinsics(3) == Approx(248.375));
  CHECK(c.distortion_model == "radial-tangential");
  REQUIRE(c.distortion.size() == 4);
  CHECK(c.distortion[0] == Approx(-0.28340811));
  CHECK(c.T_B_C.matrix()(0, 0) == Approx(0.0148655429818));
  CHECK(c.T_B_C.translation().x() == Approx(-0.0216401454975));

  REQUIRE(d.imu_calibration);
  CHECK(d.imu_calibration->rate_hz == 200.0);
  CHECK(d.imu_calibration->params.gyro_noise_density == Approx(1.6968e-04));
  CHECK(d.imu_calibration->params.accel_random_walk == Approx(3.0e-3));
  CHECK(d.imu_calibration->params.T_B_S.isApprox(SE3::identity()));
}

TEST_CASE("EuRoC micro slice merges into one time-ordered event stream", "[datasets][data]") {
  const EurocDataset d = loadEuroc(testing::requireData("euroc_v1_01_micro"));
  const auto events = mergedEvents(d);
  REQUIRE(events.size() == d.imu.size() + d.cam0.size());
  std::size_t cams = 0;
  for (std::size_t i = 1; i < events.size(); ++i) {
    CHECK(events[i].t_ns >= events[i - 1].t_ns);
    // EuRoC stamps frames on IMU samples: the IMU sample comes first.
    if (events[i].t_ns == events[i - 1].t_ns) CHECK(events[i - 1].kind < events[i].kind);
  }
  for (const auto& e : events) cams += e.kind == SensorKind::Camera;
  CHECK(cams == 95);
  CHECK(events[0].kind == SensorKind::Imu);
  CHECK(events[1].kind == SensorKind::Camera);
  CHECK(events[1].index == 0);
}

TEST_CASE("All eight EuRoC ground truths read with consistent columns", "[datasets][data]") {
  struct Seq {
    const char* name;
    std::size_t states;
    std::int64_t first, last;
  };
  // States and time spans from euroc_gt/SOURCE.md.
  const std::vector<Seq> seqs = {
      {"MH_04_difficult", 19753, 1403638128940097024LL, 1403638227700097024LL},
      {"MH_05_difficult", 22212, 1403638519492829440LL, 1403638630547829504LL},
      {"V1_01_easy", 2895, 1403715273262142976LL, 1403715417962142976LL},
      {"V1_02_medium", 16702, 1403715524907143168LL, 1403715608412143104LL},
      {"V1_03_difficult", 20932, 1403715888379057920LL, 1403715993034057984LL},
      {"V2_01_easy", 22401, 1413393213480760576LL, 1413393325480760576LL},
      {"V2_02_medium", 23091, 1413393887225760512LL, 1413394002675760384LL},
      {"V2_03_difficult", 22970, 1413394882790760448LL, 1413394997635760640LL},
  };
  for (const auto& s : seqs) {
    const std::string path = testing::requireData(std::string("euroc_gt/") + s.name + ".csv");
    INFO(path);
    CHECK(detectTrajectoryFormat(path) == TrajectoryFormat::Euroc);
    const GroundTruth file = readGroundTruthCsv(path);
    CHECK((file.layout == "euroc" || file.layout == "openvins"));  // euroc_gt has files of both layouts
    CHECK(file.has_velocity);
    CHECK(file.has_bias);
    const auto& gt = file.states;
    REQUIRE(gt.size() == s.states);
    CHECK(gt.front().t_ns == s.first);
    CHECK(gt.back().t_ns == s.last);
    // Column order check: the velocity columns agree with the differentiated position columns, and
    // the gyro bias z (ADIS16448 of the same sensor head) sits near 0.077 rad/s in every sequence.
    std::vector<double> dv;
    for (std::size_t i = 1; i + 1 < gt.size(); ++i) {
      const double dt = 1e-9 * static_cast<double>(gt[i + 1].t_ns - gt[i - 1].t_ns);
      const Vector3 fd = (gt[i + 1].T_W_B().translation() - gt[i - 1].T_W_B().translation()) / dt;
      dv.push_back((fd - gt[i].v_W()).norm());
    }
    std::nth_element(dv.begin(), dv.begin() + static_cast<long>(dv.size() / 2), dv.end());
    CHECK(dv[dv.size() / 2] < 0.05);
    CHECK(std::abs(gyroBias(gt.front().bias).z() - 0.077) < 0.01);
    for (const auto& g : gt) REQUIRE(std::abs(g.T_W_B().quaternion().norm() - 1.0) < 1e-12);
  }
  // The OpenVINS copy in the micro slice is the same file as euroc_gt/V1_01_easy.csv.
  const auto a = readTrajectory(testing::requireData("euroc_v1_01_micro/groundtruth_V1_01_easy_openvins.csv"));
  const auto b = readTrajectory(testing::requireData("euroc_gt/V1_01_easy.csv"));
  REQUIRE(a.size() == b.size());
  CHECK(a[100].T_W_B.isApprox(b[100].T_W_B, 1e-12));
}

TEST_CASE("TUM and KITTI writers round-trip, TUM keeps nanosecond stamps exactly", "[datasets]") {
  Trajectory t;
  for (int i = 0; i < 20; ++i) {
    Vector6 xi;
    xi << 0.1 * i, -0.05 * i, 0.3, i, 2.0 - i, 0.5 * i;
    t.push_back({1403715273262142976LL + i * 50000001LL, SE3::exp(xi)});
  }
  const std::string tum = tempFile("rt.tum", ""), kitti = tempFile("rt.kitti", "");
  writeTum(tum, t);
  writeKitti(kitti, t);
  CHECK(detectTrajectoryFormat(tum) == TrajectoryFormat::Tum);
  CHECK(detectTrajectoryFormat(kitti) == TrajectoryFormat::Kitti);
  const auto a = readTum(tum), b = readKitti(kitti);
  REQUIRE(a.size() == t.size());
  REQUIRE(b.size() == t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    CHECK(a[i].t_ns == t[i].t_ns);
    CHECK(a[i].T_W_B.isApprox(t[i].T_W_B, 1e-7));
    CHECK(b[i].t_ns == static_cast<std::int64_t>(i));
    CHECK(b[i].T_W_B.isApprox(t[i].T_W_B, 1e-7));
  }
}

TEST_CASE("lidar0 and camera sensor.yaml writers round-trip", "[datasets]") {
  LidarCalibration l;
  l.T_B_L = SE3(SO3::exp(Vector3(0, 0, 0.3)), Vector3(0.1, 0, 0.2));
  l.rate_hz = 10;
  for (int k = 0; k < 16; ++k) l.beam_elevations_deg.push_back(-15.0 + 2.0 * k);
  l.horizontal_resolution_deg = 0.2;
  l.min_range_m = 0.5;
  l.max_range_m = 100;
  l.range_noise_sigma_m = 0.03;
  const std::string lp = tempFile("lidar.yaml", "");
  writeLidarSensorYaml(lp, l);
  const auto l2 = readLidarSensorYaml(lp);
  CHECK(l2.T_B_L.isApprox(l.T_B_L, 1e-12));
  CHECK(l2.beam_elevations_deg == l.beam_elevations_deg);
  CHECK(l2.range_noise_sigma_m == Approx(0.03));
  CameraCalibration c;
  c.rate_hz = 15;
  c.width = 320;
  c.height = 240;
  c.camera_model = "pinhole";
  c.intrinsics = Eigen::Vector4d(100, 100, 160, 120);
  c.distortion_model = "equidistant";
  c.distortion = {0, 0, 0, 0};
  const std::string cp = tempFile("cam.yaml", "");
  writeCameraSensorYaml(cp, c);
  const auto c2 = readCameraSensorYaml(cp);
  CHECK(c2.distortion_model == "equidistant");
  CHECK(c2.intrinsics == c.intrinsics);
  CHECK(c2.width == 320);
}

TEST_CASE("Malformed input gives an InputError naming file and line", "[datasets]") {
  const std::string h = "#timestamp,wx,wy,wz,ax,ay,az\n";
  const std::string ok = "1000,0,0,0,0,0,9.81\n";
  auto imu = [&](const std::string& name, const std::string& body) {
    const std::string p = tempFile(name, h + ok + body);
    requireInputError([&] { readEurocImu(p); }, {p + ":3"});
  };
  imu("imu_fields.csv", "2000,0,0,0,0,9.81\n");
  imu("imu_nan.csv", "2000,0,nan,0,0,0,9.81\n");
  imu("imu_text.csv", "2000,0,0,x,0,0,9.81\n");
  imu("imu_back.csv", "999,0,0,0,0,0,9.81\n");
  imu("imu_stamp.csv", "20.5x,0,0,0,0,0,9.81\n");
  imu("imu_stamp_s.csv", "1e-7,0,0,0,0,0,9.81\n");  // 100 ns: before the first sample

  const std::string gt = tempFile("gt_badq.csv", "#t,px,py,pz,qw,qx,qy,qz\n1,0,0,0,1,0,0,0\n2,0,0,0,0.5,0,0,0\n");
  requireInputError([&] { readGroundTruthCsv(gt); }, {gt + ":3", "quaternion"});
  const std::string gt2 = tempFile("gt_cols.csv", "1,0,0,0,1,0,0,0,1\n");
  requireInputError([&] { readGroundTruthCsv(gt2); }, {gt2 + ":1", "17"});
  const std::string gt3 = tempFile("gt_ragged.csv", "1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0,0,0,0,0\n");
  requireInputError([&] { readGroundTruthCsv(gt3); }, {gt3 + ":2", "like the first row"});

  const std::string tum = tempFile("bad.tum", "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  requireInputError([&] { readTum(tum); }, {tum + ":3", "8 fields"});
  const std::string tum2 = tempFile("bad2.tum", "1.0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  requireInputError([&] { readTum(tum2); }, {tum2 + ":2", "goes backwards"});
  const std::string kitti = tempFile("bad.kitti", "2 0 0 0 0 1 0 0 0 0 1 0\n");
  requireInputError([&] { readKitti(kitti); }, {kitti + ":1", "rotation"});
  const std::string unknown = tempFile("bad.traj", "1 2 3 4 5\n");
  requireInputError([&] { detectTrajectoryFormat(unknown); }, {unknown + ":1"});

  const std::string cam = testing::tempPath("cam_bad");
  fs::create_directories(cam);
  std::ofstream(cam + "/data.csv") << "#t,file\n10,10.png\n20\n";
  requireInputError([&] { readEurocCamera(cam); }, {cam + "/data.csv:3"});

  const std::string y = tempFile("cam_missing.yaml", "%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\nrate_hz: 20\n");
  requireInputError([&] { readCameraSensorYaml(y); }, {y, "resolution"});
  const std::string y2 = tempFile("imu_badrate.yaml",
                                  "%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n"
                                  "rate_hz: fast\ngyroscope_noise_density: 1\ngyroscope_random_walk: 1\n"
                                  "accelerometer_noise_density: 1\naccelerometer_random_walk: 1\n");
  requireInputError([&] { readImuSensorYaml(y2); }, {y2 + ":6", "rate_hz"});
  const std::string y3 = tempFile("imu_badT.yaml", "T_BS:\n  cols: 4\n  rows: 4\n  data: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n");
  requireInputError([&] { readImuSensorYaml(y3); }, {y3 + ":2", "rigid"});

  const std::string y4 = tempFile("imu_textT.yaml", "T_BS:\n  cols: four\n  rows: 4\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n");
  requireInputError([&] { readImuSensorYaml(y4); }, {y4 + ":2", "T_BS"});
  const std::string tum3 = tempFile("ns.tum", "1403715273262142976 0 0 0 0 0 0 1\n");
  requireInputError([&] { readTum(tum3); }, {tum3 + ":1", "nanoseconds?"});
}

TEST_CASE("The stream merger rejects duplicate and out-of-order stamps naming stream and stamp", "[datasets]") {
  SensorStreamMerger m;
  m.add("imu0", SensorKind::Imu, {0, 5, 10, 15});
  m.add("cam0", SensorKind::Camera, {5, 15});
  m.add("lidar0", SensorKind::Lidar, {1, 11});
  const auto e = m.merged();
  REQUIRE(e.size() == 8);
  const std::vector<std::int64_t> t = {0, 1, 5, 5, 10, 11, 15, 15};
  for (std::size_t i = 0; i < e.size(); ++i) CHECK(e[i].t_ns == t[i]);
  CHECK(e[2].kind == SensorKind::Imu);
  CHECK(e[3].kind == SensorKind::Camera);
  requireInputError([&] { m.add("cam1", SensorKind::Camera, {5, 10, 10}); }, {"cam1", "duplicate", "10 ns", "sample 2"});
  requireInputError([&] { m.add("lidar1", SensorKind::Lidar, {5, 20, 15}); }, {"lidar1", "out-of-order", "15 ns"});
}

TEST_CASE("Every reader of a transform applies the one rotation tolerance", "[datasets]") {
  // |RᵀR − I| ≈ 2ε for R = diag(1 + ε, 1, 1): 5e-4 is inside kRotationFileTolerance, 5e-3 outside.
  for (const double eps : {2.5e-4, 2.5e-3}) {
    INFO("eps = " << eps);
    const bool ok = 2.0 * eps < kRotationFileTolerance;
    const std::string r00 = std::to_string(1.0 + eps);
    const std::string rows = r00 + ",0,0,0, 0,1,0,0, 0,0,1,0.1, 0,0,0,1";
    const std::string imu =
        tempFile("imu.yaml", "T_BS:\n  cols: 4\n  rows: 4\n  data: [" + rows +
                                 "]\ngyroscope_noise_density: 1\ngyroscope_random_walk: 1\n"
                                 "accelerometer_noise_density: 1\naccelerometer_random_walk: 1\n");
    const std::string kitti = tempFile("poses.txt", r00 + " 0 0 0 0 1 0 0 0 0 1 0.1\n");
    const std::string sim = tempFile("sim.yaml", "camera:\n  T_B_C: [" + rows + "]\n");
    const std::vector<std::function<void()>> readers = {
        [&] { readImuSensorYaml(imu); }, [&] { readKitti(kitti); }, [&] { sim::loadSimConfig(sim); }};
    for (const auto& read : readers) {
      if (ok)
        CHECK_NOTHROW(read());
      else
        requireInputError(read, {"rigid transform"});
    }
  }
}

TEST_CASE("Writers report a failed write as an error naming the file", "[datasets]") {
  // /dev/full accepts the open and fails every write with ENOSPC: a full disk.
  REQUIRE(fs::exists("/dev/full"));
  const std::string full = "/dev/full", missing = testing::tempPath("no_such_dir/out.txt");
  Trajectory t = {{0, SE3()}, {1000, SE3()}};
  std::vector<ImuSample> imu(1000);
  for (std::size_t i = 0; i < imu.size(); ++i) imu[i].t_ns = static_cast<std::int64_t>(i);
  LidarScan scan;
  scan.points.assign(100, Vector3(1, 2, 3));
  const std::vector<std::uint8_t> pixels(64 * 48, 7);
  for (const std::string& path : {full, missing}) {
    INFO(path);
    const std::vector<std::function<void()>> writers = {[&] { writeTum(path, t); },
                                                        [&] { writeKitti(path, t); },
                                                        [&] { writeEurocImu(path, imu); },
                                                        [&] {
                                                          writeEurocFrameList(path, {1, 2, 3}, "png");
                                                        },
                                                        [&] { writePcd(path, scan); },
                                                        [&] { sim::writePngGray(path, 64, 48, pixels); },
                                                        [&] { writeImuSensorYaml(path, {}); },
                                                        [&] { sim::writeSimConfig(path, {}); }};
    for (const auto& write : writers) CHECK_THROWS_WITH(write(), Catch::Contains(path));
  }
  // A good write still succeeds and reads back.
  const std::string ok = testing::tempPath("ok.tum");
  writeTum(ok, t);
  CHECK(readTum(ok).size() == 2);
}
