#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets {
namespace fs = std::filesystem;

namespace {
Vector3 parse3(const std::vector<std::string>& f, std::size_t first, const char* name, const std::string& where) {
  Vector3 v;
  for (int k = 0; k < 3; ++k)
    v(k) = parseDouble(f[first + static_cast<std::size_t>(k)], std::string(name) + "xyz"[k], where);
  return v;
}

// EuRoC files separate by ", " or ","; exports of the same columns by blanks.
std::vector<std::string> splitCsvOrBlanks(const std::string& line) {
  return splitFields(line, line.find(',') != std::string::npos);
}

// data.csv of a frame-like sensor: `t,filename`; the path is resolved against dir/data/.
std::vector<std::pair<std::int64_t, std::string>> readFrameList(const std::string& dir) {
  const std::string csv = (fs::path(dir) / "data.csv").string();
  LineReader reader(csv);
  std::vector<std::pair<std::int64_t, std::string>> out;
  StampOrder order;
  std::string line;
  while (reader.next(line)) {
    const auto f = splitFields(line, true);
    const std::string where = reader.where();
    if (f.size() != 2) throwInput("expected 2 fields (timestamp, filename), got " + std::to_string(f.size()), where);
    const std::int64_t t = parseInt64(f[0], "timestamp", where);
    if (f[1].empty()) throwInput("empty file name", where);
    if (order.keep(t, where)) out.emplace_back(t, (fs::path(dir) / "data" / f[1]).string());
  }
  return out;
}
}  // namespace

std::vector<ImuSample> readEurocImu(const std::string& csv_path) {
  LineReader reader(csv_path);
  std::vector<ImuSample> out;
  StampOrder order;
  std::string line;
  while (reader.next(line)) {
    const auto f = splitCsvOrBlanks(line);
    const std::string where = reader.where();
    if (f.size() != 7) throwInput("IMU line needs 7 fields (t, w_xyz, a_xyz), got " + std::to_string(f.size()), where);
    ImuSample s;
    s.t_ns = parseStampNs(f[0], where);
    s.gyro = parse3(f, 1, "w_", where);
    s.accel = parse3(f, 4, "a_", where);
    if (order.keep(s.t_ns, where)) out.push_back(s);
  }
  if (out.empty()) throwInput("no IMU samples", csv_path);
  return out;
}

std::vector<CameraFrame> readEurocCamera(const std::string& cam_dir) {
  std::vector<CameraFrame> out;
  for (auto& [t, p] : readFrameList(cam_dir)) out.push_back({t, p});
  return out;
}

std::vector<LidarScanRef> readEurocLidar(const std::string& lidar_dir) {
  std::vector<LidarScanRef> out;
  for (auto& [t, p] : readFrameList(lidar_dir)) out.push_back({t, p});
  return out;
}

GroundTruth readGroundTruthCsv(const std::string& csv_path) {
  // Comment lines are skipped by LineReader; the header names the layout. A header without '#'
  // (a first line with letters) is skipped too.
  GroundTruth gt;
  gt.layout = "plain";
  {
    std::ifstream in(csv_path);
    std::string first;
    if (in && std::getline(in, first)) {
      if (first.find("p_RS_R_x") != std::string::npos)
        gt.layout = "euroc";
      else if (first.find("px") != std::string::npos)
        gt.layout = "openvins";
    }
  }
  LineReader reader(csv_path);
  std::string line;
  std::size_t columns = 0;
  StampOrder order;
  while (reader.next(line)) {
    const auto f = splitCsvOrBlanks(line);
    const std::string where = reader.where();
    if (columns == 0 && std::isalpha(static_cast<unsigned char>(line[line.find_first_not_of(" \t")])))
      continue;
    if (columns == 0) {
      columns = f.size();
      if (columns != 8 && columns != 11 && columns != 17)
        throwInput(
            "ground-truth line needs 17 fields (t, p, q_wxyz, v, b_w, b_a), 11 (t, p, q_wxyz, v) or 8 (t, p, "
            "q_wxyz), got " +
                std::to_string(columns),
            where);
    } else if (f.size() != columns) {
      throwInput("expected " + std::to_string(columns) + " fields like the first row, got " +
                     std::to_string(f.size()),
                 where);
    }
    GroundTruthState s;
    s.t_ns = parseStampNs(f[0], where);
    const Vector3 p = parse3(f, 1, "p_", where);
    const auto q = checkedQuaternion(parseDouble(f[4], "qw", where), parseDouble(f[5], "qx", where),
                                     parseDouble(f[6], "qy", where), parseDouble(f[7], "qz", where), where);
    s.state.pose = SE3(q, p);
    if (columns >= 11) s.state.velocity = parse3(f, 8, "v_", where);
    if (columns == 17) s.bias = makeImuBias(parse3(f, 11, "b_w_", where), parse3(f, 14, "b_a_", where));
    if (order.keep(s.t_ns, where)) gt.states.push_back(s);
  }
  if (gt.states.empty()) throwInput("no ground-truth states", csv_path);
  gt.has_velocity = columns >= 11;
  gt.has_bias = columns == 17;
  return gt;
}

Trajectory toTrajectory(const std::vector<GroundTruthState>& states) {
  Trajectory t;
  t.reserve(states.size());
  for (const auto& s : states) t.push_back({s.t_ns, s.T_W_B()});
  return t;
}

void writeEurocImu(const std::string& csv_path, const std::vector<ImuSample>& samples) {
  std::FILE* f = openForWrite(csv_path);
  std::fprintf(f, "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                  "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n");
  for (const auto& s : samples)
    std::fprintf(f, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(s.t_ns), s.gyro.x(), s.gyro.y(),
                 s.gyro.z(), s.accel.x(), s.accel.y(), s.accel.z());
  closeWritten(f, csv_path);
}

void writeEurocFrameList(const std::string& csv_path, const std::vector<std::int64_t>& stamps, const std::string& ext) {
  std::FILE* f = openForWrite(csv_path);
  std::fprintf(f, "#timestamp [ns],filename\n");
  for (auto t : stamps) std::fprintf(f, "%lld,%lld.%s\n", static_cast<long long>(t), static_cast<long long>(t), ext.c_str());
  closeWritten(f, csv_path);
}

void writeEurocGroundTruth(const std::string& csv_path, const std::vector<GroundTruthState>& states) {
  std::FILE* f = openForWrite(csv_path);
  std::fprintf(f, "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
                  "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
                  "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n");
  for (const auto& s : states) {
    const auto& p = s.T_W_B().translation();
    const auto q = s.T_W_B().quaternion();
    const Vector3 bg = gyroBias(s.bias), ba = accelBias(s.bias);
    std::fprintf(f,
                 "%lld,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%."
                 "12g,%.12g\n",
                 static_cast<long long>(s.t_ns), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), s.v_W().x(),
                 s.v_W().y(), s.v_W().z(), bg.x(), bg.y(), bg.z(), ba.x(), ba.y(), ba.z());
  }
  closeWritten(f, csv_path);
}

EurocDataset loadEuroc(const std::string& root) {
  if (!fs::is_directory(root)) throwInput("dataset folder not found", root);
  fs::path mav0 = fs::path(root) / "mav0";
  if (!fs::is_directory(mav0)) mav0 = fs::path(root);
  if (!fs::exists(mav0 / "imu0") && !fs::exists(mav0 / "cam0") && !fs::exists(mav0 / "lidar0"))
    throwInput("no imu0/, cam0/ or lidar0/ folder (not an EuRoC mav0 layout)", root);
  EurocDataset d;
  if (fs::exists(mav0 / "imu0" / "data.csv")) d.imu = readEurocImu((mav0 / "imu0" / "data.csv").string());
  if (fs::exists(mav0 / "imu0" / "sensor.yaml")) d.imu_calibration = readImuSensorYaml((mav0 / "imu0" / "sensor.yaml").string());
  if (fs::exists(mav0 / "cam0" / "data.csv")) d.cam0 = readEurocCamera((mav0 / "cam0").string());
  if (fs::exists(mav0 / "cam0" / "sensor.yaml"))
    d.cam0_calibration = readCameraSensorYaml((mav0 / "cam0" / "sensor.yaml").string());
  if (fs::exists(mav0 / "lidar0" / "data.csv")) d.lidar0 = readEurocLidar((mav0 / "lidar0").string());
  if (fs::exists(mav0 / "lidar0" / "sensor.yaml"))
    d.lidar0_calibration = readLidarSensorYaml((mav0 / "lidar0" / "sensor.yaml").string());
  const fs::path gt = mav0 / "state_groundtruth_estimate0" / "data.csv";
  if (fs::exists(gt)) d.ground_truth = readGroundTruthCsv(gt.string());
  return d;
}

}  // namespace strata::datasets
