#include "bad_input_table.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace strata::testing {
namespace fs = std::filesystem;

namespace {
using Make = std::function<void(const std::string&)>;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("bad-input table: cannot read " + p.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::string joined(const std::vector<std::string>& ls) {
  std::string out;
  for (const auto& l : ls) out += l + "\n";
  return out;
}
// Replaces the file (never writing through a hard link into the fixture it was copied from).
void rewrite(const fs::path& p, const std::string& text) {
  fs::remove(p);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// ---- Makers: each writes the row's files into its folder d.

Make nothing() { return {}; }
Make file(const std::string& name, const std::string& text) {
  return [=](const std::string& d) { rewrite(fs::path(d) / name, text); };
}
// A copy of a shared-data file, changed by `edit` (on its lines), as d/name.
Make sharedCopy(const std::string& relative, const std::string& name,
                const std::function<void(std::vector<std::string>&)>& edit) {
  return [=](const std::string& d) {
    auto ls = lines(slurp(fs::path(STRATA_DATA_DIR) / relative));
    edit(ls);
    rewrite(fs::path(d) / name, joined(ls));
  };
}

// ---- Edits of a file's lines (1-based line numbers, as the errors print them).

using Edit = std::function<void(std::vector<std::string>&)>;
Edit emptied() {
  return [](std::vector<std::string>& ls) { ls.clear(); };
}
// Keeps the lines before `line` and the first 40 % of it: a file cut off in the middle of a row.
Edit cutAt(int line) {
  return [=](std::vector<std::string>& ls) {
    ls.resize(static_cast<std::size_t>(line));
    ls.back() = ls.back().substr(0, ls.back().size() * 2 / 5);
  };
}
// Sets comma-separated field `field` (0-based) of `line`.
Edit fieldSet(int line, int field, const std::string& value) {
  return [=](std::vector<std::string>& ls) {
    std::string& l = ls.at(static_cast<std::size_t>(line - 1));
    std::size_t b = 0;
    for (int k = 0; k < field; ++k) b = l.find(',', b) + 1;
    const std::size_t e = l.find(',', b);
    l = l.substr(0, b) + value + (e == std::string::npos ? "" : l.substr(e));
  };
}
// Swaps `line` with the line before it: `line` then goes back in time.
Edit swappedBack(int line) {
  return [=](std::vector<std::string>& ls) {
    std::swap(ls.at(static_cast<std::size_t>(line - 1)), ls.at(static_cast<std::size_t>(line - 2)));
  };
}

// The simulated dataset copied to d/ds (hard links: cheap), then `relative` edited.
Make dataset(const std::string& relative, const Edit& edit) {
  return [=](const std::string& d) {
    const fs::path ds = fs::path(d) / "ds";
    fs::copy(simulatedDataset(), ds, fs::copy_options::recursive | fs::copy_options::create_hard_links);
    if (!relative.empty()) {
      auto ls = lines(slurp(ds / relative));
      edit(ls);
      rewrite(ds / relative, joined(ls));
    }
  };
}
// The dataset with one file's bytes cut to `keep` (a scan written half-way).
Make datasetCutBytes(const std::string& relative, std::size_t keep) {
  return [=](const std::string& d) {
    dataset("", {})(d);
    const fs::path p = fs::path(d) / "ds" / relative;
    rewrite(p, slurp(p).substr(0, keep));
  };
}

const std::string kImu = "mav0/imu0/data.csv", kLidar = "mav0/lidar0/data.csv", kCam = "mav0/cam0/data.csv",
                  kTruth = "mav0/state_groundtruth_estimate0/data.csv";
const std::string kTracks = "eqvio_v1_01_30s/eqvio_processed_30s.csv";
const std::string kOpenVins = "euroc_v1_01_micro/groundtruth_V1_01_easy_openvins.csv";
const std::string kEurocGt = "euroc_gt/V1_01_easy.csv";

BadInputCase row(std::string program, std::string kind, std::string input, std::string args,
                 std::string error, std::string where, Make make = {}, bool shared = false) {
  return {std::move(program), std::move(kind),  std::move(input), std::move(args),
          std::move(error),   std::move(where), std::move(make),  shared};
}
}  // namespace

std::vector<BadInputCase> datasetCases(const std::string& program, const std::string& extra) {
  const std::string run = " " + extra;
  return {
      row(program, "missing file", "dataset folder that does not exist", "{d}/nowhere" + run,
          "folder not found", "{d}/nowhere"),
      row(program, "empty file", "imu0/data.csv empty", "{ds}" + run, "no IMU samples", "{ds}/" + kImu,
          dataset(kImu, emptied())),
      row(program, "truncated file", "imu0/data.csv cut off inside row 120", "{ds}" + run, "7 fields",
          "{ds}/" + kImu + ":120", dataset(kImu, cutAt(120))),
      row(program, "NaN or Inf value", "imu0/data.csv: gyro x of row 50 is nan", "{ds}" + run,
          "'w_x' is not a finite number", "{ds}/" + kImu + ":50", dataset(kImu, fieldSet(50, 1, "nan"))),
      row(program, "NaN or Inf value", "ground truth: p_z of row 30 is inf", "{ds}" + run,
          "'p_z' is not a finite number", "{ds}/" + kTruth + ":30", dataset(kTruth, fieldSet(30, 3, "inf"))),
      row(program, "wrong format", "lidar0/data.csv holds IMU rows", "{ds}" + run, "expected 2 fields",
          "{ds}/" + kLidar + ":2",
          [](const std::string& d) {
            dataset("", {})(d);
            rewrite(fs::path(d) / "ds" / kLidar, slurp(fs::path(d) / "ds" / kImu));
          }),
      row(program, "backwards timestamp", "imu0/data.csv rows 99 and 100 swapped", "{ds}" + run,
          "goes backwards", "{ds}/" + kImu + ":100", dataset(kImu, swappedBack(100))),
  };
}

std::vector<BadInputCase> badInputCases() {
  std::vector<BadInputCase> t;
  auto add = [&](std::vector<BadInputCase> rows) {
    for (auto& r : rows) t.push_back(std::move(r));
  };
  const std::string bal_ok = "1 1 1\n0 0 1.0 2.0\n";  // header + one observation; camera, point follow

  // bundle_adjustment FILE
  add({
      row("bundle_adjustment", "missing file", "BAL file that does not exist", "{d}/nowhere.txt",
          "cannot open BAL file", "{d}/nowhere.txt"),
      row("bundle_adjustment", "empty file", "empty BAL file", "{d}/empty.txt", "empty BAL file",
          "{d}/empty.txt", file("empty.txt", "")),
      row("bundle_adjustment", "truncated file", "BAL file ending after its observations", "{d}/cut.txt",
          "end of file reading camera parameter", "{d}/cut.txt:2", file("cut.txt", bal_ok)),
      row("bundle_adjustment", "NaN or Inf value", "observation u is nan", "{d}/nan.txt", "non-finite u",
          "{d}/nan.txt:2", file("nan.txt", "1 1 1\n0 0 nan 2.0\n")),
      row("bundle_adjustment", "wrong format", "a g2o file", "{d}/graph.g2o", "not a number 'VERTEX_SE2'",
          "{d}/graph.g2o:1", file("graph.g2o", "VERTEX_SE2 0 0 0 0\n")),
      row("bundle_adjustment", "out-of-range option", "--max-iterations 0", "{d}/x.txt --max-iterations 0",
          "--max-iterations", "command line"),
  });

  // make_synthetic_bal OUT (no input files)
  add({
      row("make_synthetic_bal", "out-of-range option", "--cameras 2", "{d}/out.txt --cameras 2", "--cameras",
          "command line"),
      row("make_synthetic_bal", "out-of-range option", "--min-views above --max-views",
          "{d}/out.txt --min-views 5 --max-views 3", "exceeds --max-views", "--min-views"),
  });

  // eqvio_bundle_adjustment --tracks FILE --ground-truth FILE (defaults: the shared data)
  const std::string gt_arg = " --ground-truth {data}/" + kOpenVins;
  add({
      row("eqvio_bundle_adjustment", "missing file", "tracks file that does not exist",
          "--tracks {d}/nowhere.csv" + gt_arg, "cannot open", "{d}/nowhere.csv", nothing(), true),
      row("eqvio_bundle_adjustment", "empty file", "empty tracks file", "--tracks {d}/empty.csv" + gt_arg,
          "missing", "{d}/empty.csv", file("empty.csv", ""), true),
      row("eqvio_bundle_adjustment", "truncated file", "tracks file cut off inside row 4000",
          "--tracks {d}/cut.csv" + gt_arg, "fields, expected 22", "{d}/cut.csv:4000",
          sharedCopy(kTracks, "cut.csv", cutAt(4000)), true),
      row("eqvio_bundle_adjustment", "NaN or Inf value", "tracks: u_norm of row 100 is nan",
          "--tracks {d}/nan.csv" + gt_arg, "bad u_norm 'nan'", "{d}/nan.csv:100",
          sharedCopy(kTracks, "nan.csv", fieldSet(100, 18, "nan")), true),
      row("eqvio_bundle_adjustment", "wrong format", "a ground-truth csv given as tracks",
          "--tracks {data}/" + kOpenVins + gt_arg, "fields, expected 22", "{data}/" + kOpenVins, nothing(),
          true),
      row("eqvio_bundle_adjustment", "backwards timestamp", "ground truth rows 9 and 10 swapped",
          "--tracks {data}/" + kTracks + " --ground-truth {d}/gt.csv", "goes backwards", "{d}/gt.csv:10",
          sharedCopy(kOpenVins, "gt.csv", swappedBack(10)), true),
      row("eqvio_bundle_adjustment", "out-of-range option", "--gate-px 0", "--gate-px 0", "--gate-px",
          "command line"),
  });

  // evaluate_trajectory GT EST
  const std::string tum = "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n3.0 2 0 0 0 0 0 1\n4.0 3 1 0 0 0 0 1\n";
  auto withTum = [&](const std::string& name, const std::string& text) {
    return [=](const std::string& d) {
      file("est.tum", tum)(d);
      file(name, text)(d);
    };
  };
  add({
      row("evaluate_trajectory", "missing file", "ground truth that does not exist",
          "{d}/nowhere.tum {d}/est.tum", "cannot open file", "{d}/nowhere.tum", file("est.tum", tum)),
      row("evaluate_trajectory", "empty file", "empty ground truth", "{d}/gt.tum {d}/est.tum",
          "no data lines", "{d}/gt.tum", withTum("gt.tum", "")),
      row("evaluate_trajectory", "truncated file", "TUM ground truth cut off inside line 2",
          "{d}/gt.tum {d}/est.tum", "8 fields", "{d}/gt.tum:2",
          withTum("gt.tum", "1.0 0 0 0 0 0 0 1\n2.0 1 0 0\n")),
      row("evaluate_trajectory", "NaN or Inf value", "TUM ground truth: y of line 2 is nan",
          "{d}/gt.tum {d}/est.tum", "'y' is not a finite number", "{d}/gt.tum:2",
          withTum("gt.tum", "1.0 0 0 0 0 0 0 1\n2.0 1 nan 0 0 0 0 1\n")),
      row("evaluate_trajectory", "wrong format", "a g2o file as ground truth", "{d}/gt.g2o {d}/est.tum",
          "no known trajectory format", "{d}/gt.g2o:1",
          withTum("gt.g2o", "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n")),
      row("evaluate_trajectory", "wrong format", "--format kitti on a TUM file",
          "{d}/est.tum {d}/est.tum --format kitti", "12 numbers", "{d}/est.tum:1", file("est.tum", tum)),
      row("evaluate_trajectory", "backwards timestamp", "TUM ground truth: line 3 before line 2",
          "{d}/gt.tum {d}/est.tum", "goes backwards", "{d}/gt.tum:3",
          withTum("gt.tum", "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n1.5 2 0 0 0 0 0 1\n")),
      row("evaluate_trajectory", "out-of-range option", "--max-dt 0", "{d}/est.tum {d}/est.tum --max-dt 0",
          "--max-dt", "command line", file("est.tum", tum)),
      row("evaluate_trajectory", "out-of-range option", "--align foo", "{d}/est.tum {d}/est.tum --align foo",
          "unknown alignment", "--align", file("est.tum", tum)),
  });

  // imu_fusion --imu CSV --imu-config YAML --groundtruth CSV
  const std::string imu_args = " --imu-config {ds}/mav0/imu0/sensor.yaml --groundtruth {ds}/" + kTruth;
  add({
      row("imu_fusion", "missing file", "IMU csv that does not exist", "--imu {d}/nowhere.csv" + imu_args,
          "cannot open file", "{d}/nowhere.csv", dataset("", {})),
      row("imu_fusion", "empty file", "empty IMU csv", "--imu {ds}/" + kImu + imu_args, "no IMU samples",
          "{ds}/" + kImu, dataset(kImu, emptied())),
      row("imu_fusion", "truncated file", "IMU csv cut off inside row 120", "--imu {ds}/" + kImu + imu_args,
          "7 fields", "{ds}/" + kImu + ":120", dataset(kImu, cutAt(120))),
      row("imu_fusion", "NaN or Inf value", "IMU csv: accel z of row 60 is inf",
          "--imu {ds}/" + kImu + imu_args, "'a_z' is not a finite number", "{ds}/" + kImu + ":60",
          dataset(kImu, fieldSet(60, 6, "inf"))),
      row("imu_fusion", "wrong format", "IMU csv given as --imu-config",
          "--imu {ds}/" + kImu + " --imu-config {ds}/" + kImu + " --groundtruth {ds}/" + kTruth,
          "not a YAML map", "{ds}/" + kImu, dataset("", {})),
      row("imu_fusion", "backwards timestamp", "ground truth rows 39 and 40 swapped",
          "--imu {ds}/" + kImu + imu_args, "goes backwards", "{ds}/" + kTruth + ":40",
          dataset(kTruth, swappedBack(40))),
      row("imu_fusion", "out-of-range option", "--keyframe-interval 0",
          "--imu {ds}/" + kImu + imu_args + " --keyframe-interval 0", "--keyframe-interval", "command line",
          dataset("", {})),
  });

  // lidar_registration SOURCE TARGET
  const std::string scan = "{ds}/mav0/lidar0/data/1600000000000000000.pcd";
  add({
      row("lidar_registration", "missing file", "source scan that does not exist", "{d}/nowhere.pcd " + scan,
          "scan file not found", "{d}/nowhere.pcd", dataset("", {})),
      row("lidar_registration", "empty file", "empty .pcd", "{d}/empty.pcd " + scan, "no DATA line",
          "{d}/empty.pcd",
          [](const std::string& d) {
            dataset("", {})(d);
            file("empty.pcd", "")(d);
          }),
      row("lidar_registration", "truncated file", ".pcd cut off after 3000 bytes",
          "{ds}/mav0/lidar0/data/1600000000100000000.pcd " + scan, "data bytes for",
          "{ds}/mav0/lidar0/data/1600000000100000000.pcd",
          datasetCutBytes("mav0/lidar0/data/1600000000100000000.pcd", 3000)),
      row("lidar_registration", "NaN or Inf value", "--init with a nan",
          scan + " " + scan + " --init 0,0,0,0,0,0,nan", "non-finite", "--init", dataset("", {})),
      row("lidar_registration", "wrong format", "a scan with an unknown extension", "{d}/scan.txt " + scan,
          "unknown scan extension", "{d}/scan.txt",
          [=](const std::string& d) {
            dataset("", {})(d);
            file("scan.txt", "1 2 3\n")(d);
          }),
      row("lidar_registration", "out-of-range option", "--voxel -1", scan + " " + scan + " --voxel -1",
          "voxel size must be positive", "--voxel", dataset("", {})),
  });

  // lidar_odometry INPUT: a dataset folder, or a folder of scans
  add(datasetCases("lidar_odometry", "--trajectory {d}/t.tum --csv {d}/s.csv"));
  add({
      row("lidar_odometry", "empty file", "folder without scans", "{d}/scans", "no .pcd, .ply or .bin scans",
          "{d}/scans", [](const std::string& d) { fs::create_directories(fs::path(d) / "scans"); }),
      row("lidar_odometry", "truncated file", "lidar0 sweep 2 cut off after 3000 bytes",
          "{ds} --trajectory {d}/t.tum --csv {d}/s.csv", "data bytes for",
          "{ds}/mav0/lidar0/data/1600000000100000000.pcd",
          datasetCutBytes("mav0/lidar0/data/1600000000100000000.pcd", 3000)),
      row("lidar_odometry", "backwards timestamp", "lidar0/data.csv rows 5 and 6 swapped",
          "{ds} --trajectory {d}/t.tum --csv {d}/s.csv", "goes backwards", "{ds}/" + kLidar + ":6",
          dataset(kLidar, swappedBack(6))),
      row("lidar_odometry", "out-of-range option", "--scan-voxel -1", "{ds} --scan-voxel -1",
          "voxel size must be positive", "--scan-voxel", dataset("", {})),
  });

  // pose_graph INPUT
  const std::string se2 = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n";
  add({
      row("pose_graph", "missing file", "graph that does not exist", "{d}/nowhere.g2o", "cannot open file",
          "{d}/nowhere.g2o"),
      row("pose_graph", "empty file", "empty g2o file", "{d}/empty.g2o", "no edges", "{d}/empty.g2o",
          file("empty.g2o", "")),
      row("pose_graph", "truncated file", "EDGE_SE2 cut off before its information", "{d}/cut.g2o",
          "missing information entry", "{d}/cut.g2o:3", file("cut.g2o", se2 + "EDGE_SE2 0 1 1 0 0 1 0\n")),
      row("pose_graph", "NaN or Inf value", "EDGE_SE2 y is nan", "{d}/nan.g2o", "'nan'", "{d}/nan.g2o:3",
          file("nan.g2o", se2 + "EDGE_SE2 0 1 1 nan 0 1 0 0 1 0 1\n")),
      row("pose_graph", "wrong format", "a TUM trajectory", "{d}/traj.tum", "unsupported record",
          "{d}/traj.tum:1", file("traj.tum", tum)),
      row("pose_graph", "out-of-range option", "--max-iterations 0", "{d}/x.g2o --max-iterations 0",
          "--max-iterations", "command line"),
  });

  // simulate --scenario NAME --out DIR [--config YAML]
  const std::string sim = "--scenario room --duration 0.2 --no-camera --out {d}/out";
  add({
      row("simulate", "missing file", "--config that does not exist", sim + " --config {d}/nowhere.yaml",
          "cannot open file", "{d}/nowhere.yaml"),
      row("simulate", "truncated file", "--config cut off inside a list", sim + " --config {d}/cut.yaml",
          "YAML syntax error", "{d}/cut.yaml:3", file("cut.yaml", "imu:\n  rate_hz: [1, 2\n")),
      row("simulate", "NaN or Inf value", "--config imu.rate_hz: .nan", sim + " --config {d}/nan.yaml",
          "imu.rate_hz", "{d}/nan.yaml:2", file("nan.yaml", "imu:\n  rate_hz: .nan\n")),
      row("simulate", "wrong format", "--config with a number where a section goes",
          sim + " --config {d}/w.yaml", "is not a map", "{d}/w.yaml:1", file("w.yaml", "imu: 3\n")),
      row("simulate", "out-of-range option", "--duration 0", "--scenario room --duration 0 --out {d}/out",
          "duration must be in", "--duration"),
      row("simulate", "out-of-range option", "--scenario nope", "--scenario nope --out {d}/out",
          "unknown scenario", "--scenario"),
      row("simulate", "out-of-range option", "--camera-blank 5:3 (ends before it begins)",
          sim + " --camera-blank 5:3", "is not T0:T1 seconds", "--camera-blank"),
      row("simulate", "out-of-range option", "--config camera.blank_s: [[3, 2]]",
          sim + " --config {d}/b.yaml", "each window is [begin_s, end_s]", "{d}/b.yaml:2",
          file("b.yaml", "camera:\n  blank_s: [[3, 2]]\n")),
  });

  // track_features DATASET_DIR
  add(datasetCases("track_features", ""));
  add({
      row("track_features", "backwards timestamp", "cam0/data.csv rows 5 and 6 swapped", "{ds}",
          "goes backwards", "{ds}/" + kCam + ":6", dataset(kCam, swappedBack(6))),
      row("track_features", "out-of-range option", "--max-features 0", "{ds} --max-features 0",
          "max_features must be >= 1", "command line", dataset("", {})),
  });

  // vio_tracks TRACKS --imu-config YAML --groundtruth GT (the shared data's real tracks)
  const std::string vio_args =
      " --imu-config {data}/euroc_v1_01_micro/mav0/imu0/sensor.yaml --groundtruth {data}/" + kEurocGt;
  add({
      row("vio_tracks", "missing file", "tracks file that does not exist", "{d}/nowhere.csv" + vio_args,
          "cannot open", "{d}/nowhere.csv", nothing(), true),
      row("vio_tracks", "truncated file", "tracks file cut off inside row 4000", "{d}/cut.csv" + vio_args,
          "fields, expected 22", "{d}/cut.csv:4000", sharedCopy(kTracks, "cut.csv", cutAt(4000)), true),
      row("vio_tracks", "NaN or Inf value", "tracks: u_norm of row 100 is nan", "{d}/nan.csv" + vio_args,
          "bad u_norm 'nan'", "{d}/nan.csv:100", sharedCopy(kTracks, "nan.csv", fieldSet(100, 18, "nan")),
          true),
      row("vio_tracks", "backwards timestamp", "ground truth rows 9 and 10 swapped",
          "{data}/" + kTracks +
              " --imu-config {data}/euroc_v1_01_micro/mav0/imu0/sensor.yaml --groundtruth {d}/gt.csv",
          "goes backwards", "{d}/gt.csv:10", sharedCopy(kEurocGt, "gt.csv", swappedBack(10)), true),
      row("vio_tracks", "out-of-range option", "--window 1", "{data}/" + kTracks + vio_args + " --window 1",
          "window_states must be at least 2", "command line", nothing(), true),
  });

  // gate_confusion DATASET_DIR (a simulated dataset: it reads sim_scenario.yaml)
  add({
      row("gate_confusion", "missing file", "dataset folder without sim_scenario.yaml", "{d}/nowhere",
          "not a simulated dataset", "{d}/nowhere/sim_scenario.yaml"),
      row("gate_confusion", "out-of-range option", "--match-deg -1", "{ds} --match-deg -1",
          "must be in (0, 90) deg", "--match-deg", dataset("", {})),
  });

  // nees_eval DATASET_DIR (needs a ground truth)
  add(datasetCases("nees_eval", ""));
  add({
      row("nees_eval", "out-of-range option", "--every 0", "{ds} --every 0", "must be >= 1", "--every",
          dataset("", {})),
  });

  // plot_runs --dataset DIR --run NAME=DIR --out SVG
  const std::string svg = " --out {d}/plot.svg";
  add({
      row("plot_runs", "missing file", "run folder that does not exist",
          "--dataset {ds} --run lio={d}/nowhere" + svg, "run folder not found", "{d}/nowhere",
          dataset("", {})),
      row("plot_runs", "empty file", "run folder with empty files", "--dataset {ds} --run lio={d}/run" + svg,
          "no poses", "{d}/run/trajectory.tum",
          [](const std::string& d) {
            dataset("", {})(d);
            for (const char* f : {"run/trajectory.tum", "run/gate.csv", "run/updates.csv"}) file(f, "")(d);
          }),
      row("plot_runs", "NaN or Inf value", "trajectory.tum: x of row 2 is nan",
          "--dataset {ds} --run lio={d}/run" + svg, "'x' is not a finite number", "{d}/run/trajectory.tum:2",
          [](const std::string& d) {
            dataset("", {})(d);
            file("run/trajectory.tum", "1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n")(d);
            file("run/gate.csv", "")(d);
            file("run/updates.csv", "")(d);
          }),
      row("plot_runs", "wrong format", "--run without NAME=", "--dataset {ds} --run lio" + svg,
          "expected NAME=VALUE", "--run", dataset("", {})),
  });

  // vlio_run DATASET_DIR
  add(datasetCases("vlio_run", "--out {d}/out"));
  add({
      row("vlio_run", "truncated file", "lidar0 sweep 2 cut off after 3000 bytes", "{ds} --out {d}/out",
          "data bytes for", "{ds}/mav0/lidar0/data/1600000000100000000.pcd",
          datasetCutBytes("mav0/lidar0/data/1600000000100000000.pcd", 3000)),
      row("vlio_run", "backwards timestamp", "lidar0/data.csv rows 5 and 6 swapped", "{ds} --out {d}/out",
          "goes backwards", "{ds}/" + kLidar + ":6", dataset(kLidar, swappedBack(6))),
      row("vlio_run", "out-of-range option", "--mode both", "{ds} --mode both --out {d}/out", "unknown mode",
          "--mode", dataset("", {})),
      row("vlio_run", "out-of-range option", "--gate maybe", "{ds} --gate maybe --out {d}/out",
          "must be on or off", "--gate", dataset("", {})),
      row("vlio_run", "out-of-range option", "--config: lidar.scan_voxel_m -1",
          "{ds} --config {d}/c.yaml --out {d}/out", "must be at least", "{d}/c.yaml:2",
          [](const std::string& d) {
            dataset("", {})(d);
            file("c.yaml", "lidar:\n  scan_voxel_m: -1\n")(d);
          }),
      row("vlio_run", "out-of-range option", "--config: visual.keyframe_min_shared_ratio 2",
          "{ds} --config {d}/c.yaml --out {d}/out", "must be in [0", "{d}/c.yaml:2",
          [](const std::string& d) {
            dataset("", {})(d);
            file("c.yaml", "visual:\n  keyframe_min_shared_ratio: 2\n")(d);
          }),
      row("vlio_run", "out-of-range option", "--config: visual.max_depth_m below visual.min_depth_m",
          "{ds} --config {d}/c.yaml --out {d}/out", "inconsistent settings", "{d}/c.yaml",
          [](const std::string& d) {
            dataset("", {})(d);
            file("c.yaml", "visual:\n  min_depth_m: 10\n  max_depth_m: 1\n")(d);
          }),
  });
  return t;
}

std::string badInputMarkdown(const std::vector<BadInputCase>& cases) {
  auto cell = [](std::string s) {
    for (std::size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
    return s;
  };
  std::string md =
      "# Bad input: what every program says\n\n"
      "Generated from the table of `tests/programs/bad_input_table.cpp` by\n"
      "`build/tests/test_bad_input \"[.write-doc]\"`; `test_bad_input` checks that this file is current and\n"
      "runs every row: exit code 2, the last line of stderr `error: <what>, <where>` containing the\n"
      "expected text and place, no crash, no hang (60 s limit), no NaN / Inf in stdout.\n\n"
      "Placeholders: `{d}` the row's own folder, `{ds}` a copy of a 2 s simulated room dataset\n"
      "(`simulate --scenario room --duration 2`), `{data}` the shared data folder.\n\n"
      "| program | case | input | command line | error contains | names |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& c : cases)
    md += "| " + c.program + " | " + c.kind + " | " + cell(c.input) + " | `" + cell(c.args) + "` | " +
          (c.error.empty() ? "" : "`" + cell(c.error) + "`") + " | `" + cell(c.where) + "` |\n";
  return md;
}

}  // namespace strata::testing
