// LiDAR scan files into the one LidarScan: the PCD the simulator writes read back through PCL, the
// per-point time fields of the common drivers (Velodyne `time`, Ouster `t`, Livox / Hesai
// `timestamp`), and the stamps of a scan folder (names, KITTI times.txt, a period).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::datasets;
namespace fs = std::filesystem;

namespace {
constexpr std::int64_t kStamp = 1'600'000'000'000'000'000LL;  // a scan stamp in 2020, ns

// An ascii PCD with the given header fields (SIZE / TYPE per field) and one line per point.
std::string asciiPcd(const std::string& name, const std::string& fields, const std::string& sizes,
                     const std::string& types, const std::vector<std::string>& rows) {
  const std::size_t n_fields = static_cast<std::size_t>(std::count(fields.begin(), fields.end(), ' ') + 1);
  std::string counts = "1";
  for (std::size_t i = 1; i < n_fields; ++i) counts += " 1";
  std::string text = "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " +
                     counts + "\nWIDTH " + std::to_string(rows.size()) +
                     "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(rows.size()) +
                     "\nDATA ascii\n";
  for (const auto& r : rows) text += r + "\n";
  return testing::writeTempFile(name, text);
}

void writeKittiBin(const fs::path& path, int points) {
  std::ofstream f(path, std::ios::binary);
  for (int i = 0; i < points; ++i) {
    const float rec[4] = {1.0f + static_cast<float>(i), 2.0f, 3.0f, 0.5f};
    f.write(reinterpret_cast<const char*>(rec), sizeof(rec));
  }
}
}  // namespace

TEST_CASE("PCD written by the simulator's writer reads back with stamp, offsets, ring and intensity",
          "[datasets][scan]") {
  LidarScan s;
  s.t_ns = kStamp;
  for (int i = 0; i < 100; ++i) {
    s.points.emplace_back(0.125 * i, -1.0, 2.5);
    s.intensity.push_back(static_cast<float>(i % 7));
    s.ring.push_back(static_cast<std::uint16_t>(i % 16));
    s.t_offset_ns.push_back(static_cast<std::uint32_t>(i) * 1'000'000u);
  }
  const std::string path = testing::tempPath("scan.pcd");
  writePcd(path, s);
  const LidarScan r = readScan(LidarScanRef{kStamp, path});
  REQUIRE(r.points.size() == 100);
  CHECK(r.t_ns == kStamp);
  REQUIRE(r.t_offset_ns.size() == 100);
  REQUIRE(r.ring.size() == 100);
  REQUIRE(r.intensity.size() == 100);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    CHECK(r.points[i] == s.points[i]);  // exact in float32
    CHECK(r.ring[i] == s.ring[i]);
    CHECK(r.intensity[i] == s.intensity[i]);
    CHECK(r.t_offset_ns[i] == s.t_offset_ns[i]);
  }
  CHECK(r.endOffsetNs() == 99'000'000);
}

TEST_CASE("Velodyne 'time': float seconds after the scan stamp", "[datasets][scan]") {
  // velodyne_pointcloud's PointXYZIRT; times exact in binary so the expected ns are exact. The
  // earliest point is not the first one: it sets the stamp, the others are offsets from it.
  const std::string p = asciiPcd("velodyne.pcd", "x y z intensity ring time", "4 4 4 4 2 4", "F F F F U F",
                                 {"1 0 0 10 0 0.03125", "0 1 0 20 1 0.015625", "0 0 1 30 2 0.0625"});
  const LidarScan s = readScan(p, kStamp);
  REQUIRE(s.points.size() == 3);
  CHECK(s.t_ns == kStamp + 15'625'000);
  REQUIRE(s.t_offset_ns.size() == 3);
  CHECK(s.t_offset_ns[0] == 15'625'000u);
  CHECK(s.t_offset_ns[1] == 0u);
  CHECK(s.t_offset_ns[2] == 46'875'000u);
  CHECK(s.ring == std::vector<std::uint16_t>{0, 1, 2});
  CHECK(s.intensity[2] == 30.0f);
}

TEST_CASE("Ouster 't': uint32 ns after the scan stamp, missing returns dropped with their times",
          "[datasets][scan]") {
  const std::string p =
      asciiPcd("ouster.pcd", "x y z intensity t reflectivity ring", "4 4 4 4 4 2 2", "F F F F U U U",
               {"1 0 0 5 0 7 0", "nan nan nan 0 48828 0 1", "0 1 0 5 48828 7 1", "0 0 1 5 99999999 7 2"});
  const LidarScan s = readScan(p, kStamp);
  REQUIRE(s.points.size() == 3);
  CHECK(s.t_ns == kStamp);
  CHECK(s.t_offset_ns == std::vector<std::uint32_t>{0, 48828, 99'999'999});
  CHECK(s.ring == std::vector<std::uint16_t>{0, 1, 2});
}

TEST_CASE("Livox / Hesai 'timestamp': absolute float64 seconds keep sub-microsecond offsets",
          "[datasets][scan]") {
  // At 1.6e9 s a float resolves 128 s and a double 238 ns: the offsets are differenced in double.
  const std::string p =
      asciiPcd("hesai.pcd", "x y z intensity timestamp ring", "4 4 4 4 8 2", "F F F F F U",
               {"1 0 0 1 1600000000.100000 0", "0 1 0 1 1600000000.100050 1", "0 0 1 1 1600000000.199999 2"});
  const LidarScan s = readScan(p, /*stamp_ns=*/123);  // absolute stamps win over the given one
  REQUIRE(s.points.size() == 3);
  CHECK(std::llabs(s.t_ns - 1'600'000'000'100'000'000LL) <= 250);
  REQUIRE(s.t_offset_ns.size() == 3);
  CHECK(s.t_offset_ns[0] == 0u);
  CHECK(std::abs(static_cast<double>(s.t_offset_ns[1]) - 50'000.0) <= 500.0);
  CHECK(std::abs(static_cast<double>(s.t_offset_ns[2]) - 99'999'000.0) <= 500.0);
  // float32 absolute stamps cannot be read without losing the sweep: refused, naming the file.
  const std::string f32 =
      asciiPcd("f32.pcd", "x y z timestamp", "4 4 4 4", "F F F F", {"1 0 0 1600000000.1"});
  CHECK_THROWS_WITH(readScan(f32), Catch::Contains("float32") && Catch::Contains(f32));
}

TEST_CASE("Scan read errors name the file", "[datasets][scan]") {
  const std::string trunc = testing::writeTempFile("trunc.pcd",
                                                   "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT "
                                                   "1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\nabc");
  CHECK_THROWS_WITH(readScan(trunc), Catch::Contains(trunc));
  const std::string noxyz = asciiPcd("noxyz.pcd", "a b c", "4 4 4", "F F F", {"1 2 3"});
  CHECK_THROWS_WITH(readScan(noxyz), Catch::Contains("x, y, z") && Catch::Contains(noxyz));
  const std::string span = asciiPcd("span.pcd", "x y z time", "4 4 4 4", "F F F F", {"1 0 0 0", "0 1 0 5.0"});
  CHECK_THROWS_WITH(readScan(span), Catch::Contains("4.29 s") && Catch::Contains(span));
  const std::string bin = testing::writeTempFile("bad.bin", "12345");
  CHECK_THROWS_WITH(readScan(bin), Catch::Contains("multiple of 16") && Catch::Contains(bin));
  CHECK_THROWS_AS(readScan(testing::tempPath("missing.pcd")), InputError);
}

TEST_CASE("Scan folder stamps: stamp names, KITTI times.txt, else the period", "[datasets][scan]") {
  CHECK(isStampName("1403715273262142976"));
  CHECK(isStampName("1317357625.557814"));
  CHECK_FALSE(isStampName("000000"));
  CHECK_FALSE(isStampName("004540"));
  CHECK_FALSE(isStampName("scan_3"));
  CHECK_FALSE(isStampName("12.5"));

  // KITTI odometry: sequences/00/velodyne/000000.bin … with sequences/00/times.txt (seconds).
  const fs::path seq = testing::testTempDir() / "sequences" / "00";
  const fs::path velodyne = seq / "velodyne";
  fs::remove_all(seq);  // each SECTION starts the case over: no times.txt left from another
  fs::create_directories(velodyne);
  for (const char* name : {"000000.bin", "000001.bin", "000002.bin"}) writeKittiBin(velodyne / name, 4);
  SECTION("times.txt next to velodyne/") {
    std::ofstream(seq / "times.txt") << "0.000000e+00\n1.036224e-01\n2.072408e-01\n";
    const auto refs = scanFolder(velodyne.string() + "/", 0.5);  // times.txt wins over the period
    REQUIRE(refs.size() == 3);
    CHECK(refs[0].t_ns == 0);
    CHECK(refs[1].t_ns == 103'622'400);
    CHECK(refs[2].t_ns == 207'240'800);
    CHECK(fs::path(refs[2].scan_path).filename() == "000002.bin");
    CHECK(readScan(refs[1]).t_ns == 103'622'400);
  }
  SECTION("times.txt in the scan folder, with a line missing") {
    std::ofstream(velodyne / "times.txt") << "0.0\n0.1\n";
    CHECK_THROWS_WITH(scanFolder(velodyne.string()),
                      Catch::Contains("2 stamps for 3 scans") && Catch::Contains("times.txt"));
  }
  SECTION("no times.txt: the period, or an error when there is none") {
    const auto refs = scanFolder(velodyne.string(), 0.1);
    REQUIRE(refs.size() == 3);
    CHECK(refs[1].t_ns == 100'000'000);
    CHECK(refs[2].t_ns == 200'000'000);
    CHECK_THROWS_WITH(scanFolder(velodyne.string()),
                      Catch::Contains("frame indices") && Catch::Contains(velodyne.string()));
  }
  SECTION("stamp names are the stamps") {
    const fs::path dir = testing::testTempDir() / "stamped";
    fs::create_directories(dir);
    writeKittiBin(dir / "1600000000100000000.bin", 2);
    writeKittiBin(dir / "1600000000200000000.bin", 2);
    const auto refs = scanFolder(dir.string(), 0.5);
    REQUIRE(refs.size() == 2);
    CHECK(refs[0].t_ns == 1'600'000'000'100'000'000LL);
    CHECK(refs[1].t_ns == 1'600'000'000'200'000'000LL);
  }
}

TEST_CASE("ASCII PLY and KITTI .bin read, a truncated .bin names the file", "[datasets][scan]") {
  const std::string ply = testing::writeTempFile(
      "scan.ply",
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n1 0 0\n0 2 0\n");
  const LidarScan b = readScan(ply);
  REQUIRE(b.points.size() == 2);
  CHECK((b.points[1] - Eigen::Vector3d(0, 2, 0)).norm() < 1e-6);
  CHECK_FALSE(b.hasTimes());
  const std::string bin = testing::tempPath("scan.bin");
  {
    std::ofstream f(bin, std::ios::binary);
    const float data[8] = {1, 2, 3, 0.5f, -1, -2, -3, 0.1f};
    f.write(reinterpret_cast<const char*>(data), sizeof(data));
  }
  const LidarScan c = readScan(bin, 42);
  REQUIRE(c.points.size() == 2);
  CHECK(c.t_ns == 42);
  CHECK((c.points[1] - Eigen::Vector3d(-1, -2, -3)).norm() < 1e-6);
  CHECK(c.intensity == std::vector<float>{0.5f, 0.1f});
  std::ofstream(bin, std::ios::binary | std::ios::app).write("abc", 3);
  CHECK_THROWS_WITH(readScan(bin), Catch::Contains(bin));
  CHECK_THROWS_AS(readScan(testing::writeTempFile("scan.xyz", "1 2 3\n")), InputError);
}
