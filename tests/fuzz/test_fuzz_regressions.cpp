// Regression tests from fuzzing (fuzz/, scripts/fuzz.sh): each input is the reduced form of one a
// fuzz target found crashing, tripping a sanitizer or accepted with a non-finite value. Each must
// now be refused with a strata::InputError that names the file.
#include <catch2/catch.hpp>
#include <limits>
#include <string>

#include <strata/core/errors.hpp>
#include <strata/factors/bal_problem.hpp>
#include <strata/frontends/camera/eqvio_tracks.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/trajectory.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>
#include <temp_files.hpp>

using namespace strata;
using namespace strata::datasets;

namespace {
/// The InputError message of `read(path)` for `text` written to `file`; fails when it does not throw.
template <class Read>
std::string refusal(const std::string& file, const std::string& text, Read read) {
  const std::string path = testing::writeTempFile(file, text);
  try {
    read(path);
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
    return e.what();
  }
  FAIL("no InputError for " << file);
  return {};
}
}  // namespace

TEST_CASE("BAL: a header count larger than the file is an end-of-file error, not an allocation", "[fuzz]") {
  // fuzz_bal: 2^30 - 1 cameras in the header made the reader allocate 77 GB before reading one.
  const std::string e = refusal("bal.txt", "1073741823 1 1\n0 0 1 2\n", readBal);
  CHECK(e.find("unexpected end of file") != std::string::npos);
}

TEST_CASE("TUM: an 11-digit stamp is out of range, not a signed overflow", "[fuzz]") {
  // fuzz_tum (UBSan): 14140371527 s · 1e9 overflows int64 ns.
  const std::string e = refusal("t.txt", "14140371527 0 0 0 0 0 0 1\n", readTum);
  CHECK(e.find("14140371527") != std::string::npos);
  // The largest stamp int64 ns hold still reads.
  const Trajectory t = readTum(testing::writeTempFile("ok.txt", "9223372035.5 0 0 0 0 0 0 1\n"));
  CHECK(t.front().t_ns == 9223372035500000000LL);
}

TEST_CASE("estimator config: a gate that leaves before it enters is refused with the file", "[fuzz]") {
  // fuzz_estimator_config: condition_enter 250 below the default condition_leave 300 reached
  // FactorGate's std::invalid_argument when the estimator was built.
  const auto apply = [](const std::string& path) {
    fusion::EstimatorParams p;
    fusion::applyConfig(path, p);
  };
  const std::string e = refusal("gate.yaml", "gate:\n  condition_enter: 250\n", apply);
  CHECK(e.find("condition_leave") != std::string::npos);
  refusal("inf.yaml", "estimator:\n  sensor_timeout_s: .inf\n", apply);
  // A map used as a key escaped as YAML::TypedBadConversion.
  CHECK(refusal("key.yaml", "imu:\n  ? {a: 1}\n  : 2\n", apply).find("not a name") != std::string::npos);
}

TEST_CASE("simulator config: a map used as a key is refused with the file", "[fuzz]") {
  // fuzz_sim_config: YAML::TypedBadConversion escaped from the unknown-key check.
  const std::string e = refusal("sim.yaml", "imu:\n  ? {rate_hz: 1}\n  : 2\n", sim::loadSimConfig);
  CHECK(e.find("not a name") != std::string::npos);
}

TEST_CASE("KITTI .bin: a non-finite intensity on a finite point is refused", "[fuzz]") {
  // fuzz_kitti_bin: the point (1, 2, 3) with intensity NaN was accepted.
  const float record[4] = {1.0f, 2.0f, 3.0f, std::numeric_limits<float>::quiet_NaN()};
  const std::string bytes(reinterpret_cast<const char*>(record), sizeof(record));
  const std::string e = refusal("scan.bin", bytes, [](const std::string& p) { readScan(p); });
  CHECK(e.find("record 0") != std::string::npos);
}

TEST_CASE("PCD: the header is checked before PCL reads the file", "[fuzz]") {
  // fuzz_pcd: PCL 1.13's PCDReader crashed (SEGV) on an empty file.
  const auto read = [](const std::string& p) { readScan(p); };
  refusal("empty.pcd", "", read);
  // ... and on a header without its VERSION line.
  CHECK(refusal("noversion.pcd",
                "VER binary 0.7\nFIELDS x\nSIZE 4\nTYPE F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1\n", read)
            .find("unknown header line") != std::string::npos);
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";
  CHECK(refusal("short.pcd", head + "DATA binary\n" + std::string(12, '\0'), read).find("data bytes") !=
        std::string::npos);
  CHECK(refusal("sizes.pcd",
                "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
                read)
            .find("differ in length") != std::string::npos);
  // fuzz_pcd (UBSan): a float 'ring' holding NaN was cast to an integer; integer point stamps
  // far apart overflowed int64 when differenced.
  const std::string one = "COUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n";
  CHECK(refusal("ring.pcd",
                "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 8\nTYPE F F F F\n" + one + "1 2 3 nan\n1 2 3 1\n",
                read)
            .find("'ring' must be an integer") != std::string::npos);
  CHECK(refusal("span.pcd",
                "VERSION 0.7\nFIELDS x y z timestamp\nSIZE 4 4 4 8\nTYPE F F F I\n" + one +
                    "1 2 3 -9000000000000000000\n1 2 3 9000000000000000000\n",
                read)
            .find("more than a sweep") != std::string::npos);
  // fuzz_pcd: PCL went on parsing a binary payload that begins with "COLUMNS" and crashed (SEGV).
  const std::string columns(
      "\x43\x4f\x4c\x55\x4d\x4e\x53\x40\x00\x00\x40\x40\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00"
      "\x00\x00\x40\x00\x00\x40\x40\x9a\x99\x99\x99\x99\x99\xa9\x3f",
      40);
  CHECK(
      refusal("columns.pcd",
              "VERSION 0.7\nFIELDS x y z time\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n" +
                  columns,
              read)
          .find("header line") != std::string::npos);
  // fuzz_pcd: PCL skips empty lines after DATA and read the payload's "DATA3" as the header's
  // DATA line without its value (std::out_of_range): such a payload is refused too.
  CHECK(refusal("empty_line.pcd", head + "DATA binary\n\nDATA3\n" + std::string(24, 'a'), read)
            .find("binary data starts with a header line") != std::string::npos);
  // fuzz_pcd: a header line holding non-text bytes (and a VIEWPOINT running into POINTS) made PCL
  // dereference a null pointer under ASan.
  const std::string garbled(
      "\x20\x0a\x20\x0a\x20\x0a\x20\x0a\x20\x0a\x20\x0a\x20\x0a\x56\x45\x52\x53\x49\x4f\x4e\x20\x30\x2e"
      "\x37\x0a\x46\x49\x45\x4c\x44\x53\x20\x78\x57\x57\x57\x57\x57\x57\x57\x20\x79\x20\x7a\x20\x74\xff"
      "\xff\xff\xff\xff\xff\xff\x56\x49\x45\x31\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff"
      "\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\x69\x6d\x65\x0a\x53\x49\x5a\x45\x20"
      "\x34\x20\x34\x20\x34\x20\x38\x0a\x54\x59\x50\x45\x20\x46\x20\x46\x20\x46\x20\x46\x0a\x43\x4f\x55"
      "\x4e\x54\x20\x31\x20\x31\x20\x31\x20\x31\x0a\x57\x49\x44\x54\x48\x20\x32\x0a\x48\x45\x49\x47\x48"
      "\x54\x20\x31\x0a\x56\x49\x45\x57\x50\x4f\x49\x4e\x54\x20\x30\x20\x00\x00\x60\x30\x00\x06\x06\xb0"
      "\x50\x4f\x49\x4e\x54\x53\x20\xff\xff\xff\xff\xff\x32\x0a\x44\x41\x54\x41\x20\x62\x69\x6e\x61\x72"
      "\x79\x0a\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40\x00\x00\x00\x00\x00\x00\x00\x00\x00\xfc"
      "\x7f\xc0\xff\xff\xff\xbf\xff\x00\x40\x40\x9a\x99\x99\x99\x99\x99\xa9\x3f\x20\xfe\xff\xff\xf6\x0a",
      240);
  CHECK(refusal("garbled.pcd", garbled, read).find("non-text bytes") != std::string::npos);
  CHECK(refusal("viewpoint.pcd",
                "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                "VIEWPOINT 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n",
                read)
            .find("VIEWPOINT needs 7 values") != std::string::npos);
  // fuzz_pcd: an ASCII body PCL read into fewer bytes than WIDTH x HEIGHT points; fromCloud2 read
  // past the cloud's data (ASan heap-buffer-overflow). Its rows are now refused before PCL reads them.
  const std::string short_body(
      "\x23\x20\x2e\x50\x43\x44\x20\x76\x30\x2e\x37\x20\x2d\x20\x50\x6f\x69\x6e\x74\x20\x43\x6c\x6f\x75"
      "\x64\x20\x44\x61\x74\x61\x20\x66\x69\x6c\x65\x20\x66\x6f\x72\x6d\x61\x74\x0a\x56\x45\x52\x53\x49"
      "\x4f\x4e\x20\x30\x2e\x37\x0a\x46\x49\x45\x4c\x44\x53\x20\x78\x20\x79\x20\x7a\x20\x69\x7e\x74\x65"
      "\x6e\x73\x69\x74\x79\x20\x74\x0a\x53\x49\x5a\x45\x20\x34\x20\x34\x20\x34\x20\x34\x20\x31\x0a\x54"
      "\x59\x50\x45\x20\x46\x20\x46\x20\x46\x20\x46\x20\x55\x0a\x43\x4f\x55\x4e\x54\x20\x31\x20\x31\x20"
      "\x31\x20\x31\x20\x31\x0a\x57\x49\x44\x54\x48\x20\x33\x0a\x48\x45\x49\x47\x48\x54\x20\x31\x0a\x56"
      "\x49\x45\x57\x50\x4f\x49\x4e\x54\x20\x30\x20\x30\x20\x30\x20\x31\x20\x30\x20\x30\x20\x30\x0a\x50"
      "\x4f\x49\x4e\x54\x53\x20\x33\x0a\x44\x41\x54\x41\x20\x61\x73\x63\x69\x69\x20\x2d\x20\x50\x6f\x69"
      "\x6e\x74\x20\x43\x6c\x6f\x75\x64\x20\x44\x61\x74\x61\x20\x66\x69\x6c\x65\x20\x66\x6f\x72\x6d\x61"
      "\x74\x0a\x56\x45\x52\x53\x49\x4f\x4e\x20\x30\x2e\x37\x0a\x46\x49\x45\x4c\x44\x53\x20\x78\x20\x79"
      "\x20\x7a\x20\x69\x7e\x74\x65\x6e\x73\x69\x74\x79\x20\x74\x0a\x53\x49\x5a\x0a\x31\x20\x32\x20\x33"
      "\x20\x31\x30\x20\x34\x30\x0a\x20\x35\x20\x36\x20\x32\x30\x23\x20\x2e\x50\x43\x44\x20\x76\x30\x2e"
      "\x20\x35\x30\x37\x20\x30\x2d\x30\x30\x0a\x20",
      299);
  CHECK(refusal("short.pcd", short_body, read).find("2 values, expected 5") != std::string::npos);
  // fuzz_pcd: ASCII rows with non-text bytes made PCL's ASCII reader corrupt the heap (ASan CHECK
  // in the quarantine); and rows must match the points.
  const std::string ascii_head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA "
      "ascii\n";
  CHECK(
      refusal("garbage_row.pcd", ascii_head + "1 2 3\nnan nan nan \xa9\xa9\n", read).find("non-text bytes") !=
      std::string::npos);
  CHECK(refusal("one_row.pcd", ascii_head + "1 2 3\n", read).find("1 data rows for 2 points") !=
        std::string::npos);
  CHECK_NOTHROW(read(testing::writeTempFile("two_rows.pcd", ascii_head + "1 2 3\n4 5 6\n")));
  // A well-formed binary file still reads.
  const LidarScan s =
      readScan(testing::writeTempFile("ok.pcd", head + "DATA binary\n" + std::string(24, '\0')));
  CHECK(s.points.size() == 2);
}

TEST_CASE("PLY: the header lines are checked before PCL reads the file", "[fuzz]") {
  const auto read = [](const std::string& p) { readScan(p); };
  const std::string body =
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  // fuzz_ply: PCL 1.13's parser asserted (abort) on an obj_info line with a leading space.
  CHECK(refusal("space.ply", "ply\nformat ascii 1.0\n obj_info x\n" + body + "1 2 3\n", read)
            .find("does not start with a PLY keyword") != std::string::npos);
  CHECK(refusal("space.ply", "ply\nformat ascii 1.0\n obj_info x\n" + body + "1 2 3\n", read).find(":3") !=
        std::string::npos);
  // fuzz_ply: an element count of -2 made PCL allocate 90 GB (ASan out-of-memory).
  CHECK(refusal("count.ply",
                "ply\nformat binary_little_endian 1.0\nelement vertex -2\nproperty float x\nend_header\n",
                read)
            .find("element count -2 out of range") != std::string::npos);
  CHECK(refusal("count.ply", "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nend_header\n1\n",
                read)
            .find("out of range") != std::string::npos);
  CHECK(refusal("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", read).find("no end_header") !=
        std::string::npos);
  CHECK(refusal("first.ply", "format ascii 1.0\n" + body, read).find("first line must be 'ply'") !=
        std::string::npos);
  CHECK_NOTHROW(readScan(
      testing::writeTempFile("ok.ply", "ply\nformat ascii 1.0\ncomment c\nobj_info o\n" + body + "1 2 3\n")));
}

TEST_CASE("EqVIO tracks: indices, stamps, intrinsics and the extrinsic quaternion are checked", "[fuzz]") {
  // Found with fuzz_eqvio_tracks on small synthetic seeds: a frame_idx of 1e300 cast to int and a
  // t_abs of 1e300 s overflowing int64 ns (UBSan), camera_fx 0 escaping as std::invalid_argument,
  // a zero quaternion accepted.
  std::string meta =
      "row_type,t_abs,t_rel,seq,frame_idx,landmark_id,gx,gy,gz,ax,ay,az,bgx,bgy,bgz,bax,bay,baz,"
      "u_norm,v_norm,key,value\n";
  const auto row = [](const std::string& key, const std::string& value) {
    return "meta,,,,,,,,,,,,,,,,,,,," + key + "," + value + "\n";
  };
  for (const char* k :
       {"camera_fx", "camera_fy", "camera_cx", "camera_cy", "T_ci_qw", "T_ci_tx", "T_ci_ty", "T_ci_tz"})
    meta += row(k, "1");
  const std::string zero_q = row("T_ci_qx", "0") + row("T_ci_qy", "0") + row("T_ci_qz", "0");
  const auto feature = [](const std::string& t, const std::string& frame) {
    return "vision_feature," + t + ",,," + frame + ",3,,,,,,,,,,,,,0.1,0.2,,\n";
  };
  const auto read = [](const std::string& p) { camera::readEqvioTracks(p); };
  CHECK(refusal("frame.csv", meta + zero_q + feature("1.5", "1e300"), read).find("frame_idx") !=
        std::string::npos);
  CHECK(refusal("stamp.csv", meta + zero_q + feature("1e300", "1"), read).find("t_abs") != std::string::npos);
  CHECK(refusal("fx.csv", meta + zero_q + row("camera_fx", "0") + feature("1.5", "1"), read)
            .find("camera_fx") != std::string::npos);
  std::string no_rotation = meta + zero_q + feature("1.5", "1");
  no_rotation.replace(no_rotation.find("T_ci_qw,1"), 9, "T_ci_qw,0");
  CHECK(refusal("q.csv", no_rotation, read).find("quaternion") != std::string::npos);
  // The same file with a unit quaternion reads.
  CHECK(camera::readEqvioTracks(testing::writeTempFile("ok.csv", meta + zero_q + feature("1.5", "1")))
            .frames.size() == 1);
}
