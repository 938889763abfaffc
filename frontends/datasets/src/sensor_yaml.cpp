// sensor.yaml files of the ASL layout. They start with OpenCV's "%YAML:1.0" directive, which is not
// YAML 1.2; it is turned into a comment before yaml-cpp parses the text (line numbers are kept).
#include <yaml-cpp/yaml.h>
#include <cmath>
#include <fstream>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {
namespace {

struct YamlFile {
  std::string path;
  YAML::Node root;

  explicit YamlFile(const std::string& p) : path(p) {
    std::ifstream in(p);
    if (!in) throwInput("cannot open file", p);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    if (text.rfind("%YAML:", 0) == 0) text.insert(0, "#");
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throwInput("YAML syntax error: " + e.msg, p + ":" + std::to_string(e.mark.line + 1));
    }
    if (!root.IsMap()) throwInput("top level is not a YAML map", p);
  }

  std::string at(const YAML::Node& n) const {
    return n.Mark().line >= 0 ? path + ":" + std::to_string(n.Mark().line + 1) : path;
  }

  YAML::Node get(const std::string& key) const {
    const YAML::Node n = root[key];
    if (!n) throwInput("missing key '" + key + "'", path);
    return n;
  }

  template <typename T>
  T as(const std::string& key) const {
    const YAML::Node n = get(key);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throwInput("key '" + key + "' has the wrong type", at(n));
    }
  }

  double number(const std::string& key) const {
    const double v = as<double>(key);
    if (!std::isfinite(v)) throwInput("key '" + key + "' is not finite", at(get(key)));
    return v;
  }
  double positive(const std::string& key) const {
    const double v = number(key);
    if (!(v > 0.0)) throwInput("key '" + key + "' must be > 0, got " + std::to_string(v), at(get(key)));
    return v;
  }
  double nonNegative(const std::string& key) const {
    const double v = number(key);
    if (v < 0.0) throwInput("key '" + key + "' must be >= 0, got " + std::to_string(v), at(get(key)));
    return v;
  }

  std::vector<double> numbers(const std::string& key) const {
    const YAML::Node n = get(key);
    if (!n.IsSequence()) throwInput("key '" + key + "' is not a list", at(n));
    std::vector<double> v;
    for (const auto& e : n) {
      try {
        v.push_back(e.as<double>());
      } catch (const YAML::Exception&) {
        throwInput("key '" + key + "' has a non-numeric entry", at(e));
      }
      if (!std::isfinite(v.back())) throwInput("key '" + key + "' has a non-finite entry", at(e));
    }
    return v;
  }

  /// `T_BS: {cols: 4, rows: 4, data: [16 numbers]}`, the rotation block a proper rotation.
  SE3 transform(const std::string& key) const {
    const YAML::Node n = get(key);
    if (!n.IsMap() || !n["data"]) throwInput("key '" + key + "' needs rows, cols, data", at(n));
    std::vector<double> d;
    try {
      if ((n["rows"] && n["rows"].as<int>() != 4) || (n["cols"] && n["cols"].as<int>() != 4))
        throwInput("key '" + key + "' must be 4x4", at(n));
      for (const auto& e : n["data"]) d.push_back(e.as<double>());
    } catch (const YAML::Exception&) {
      throwInput("key '" + key + "' has non-numeric rows, cols or data", at(n));
    }
    if (d.size() != 16) throwInput("key '" + key + "' data needs 16 numbers, got " + std::to_string(d.size()), at(n));
    Eigen::Matrix4d T;
    for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = d[static_cast<std::size_t>(i)];
    return checkedRigidTransform(T, "key '" + key + "'", at(n));
  }
};

void emitTransform(std::ostream& o, const char* key, const SE3& T) {
  const Eigen::Matrix4d M = T.matrix();
  o << key << ":\n  cols: 4\n  rows: 4\n  data: [";
  for (int i = 0; i < 16; ++i) o << (i ? ", " : "") << M(i / 4, i % 4);
  o << "]\n";
}

template <typename V>
void emitList(std::ostream& o, const char* key, const V& v) {
  o << key << ": [";
  for (std::size_t i = 0; i < static_cast<std::size_t>(v.size()); ++i) o << (i ? ", " : "") << v[static_cast<Eigen::Index>(i)];
  o << "]\n";
}

}  // namespace

ImuCalibration readImuSensorYaml(const std::string& path) {
  const YamlFile y(path);
  ImuCalibration c;
  ImuParams& p = c.params;
  // The IMU usually is the body frame, and Kalibr's imu.yaml has neither key.
  if (y.root["T_BS"]) p.T_B_S = y.transform("T_BS");
  if (y.root["rate_hz"]) c.rate_hz = y.positive("rate_hz");
  p.gyro_noise_density = y.nonNegative("gyroscope_noise_density");
  p.gyro_random_walk = y.nonNegative("gyroscope_random_walk");
  p.accel_noise_density = y.nonNegative("accelerometer_noise_density");
  p.accel_random_walk = y.nonNegative("accelerometer_random_walk");
  return c;
}

CameraCalibration readCameraSensorYaml(const std::string& path) {
  const YamlFile y(path);
  CameraCalibration c;
  c.T_B_C = y.transform("T_BS");
  c.rate_hz = y.positive("rate_hz");
  const auto res = y.numbers("resolution");
  if (res.size() != 2 || res[0] < 1 || res[1] < 1) throwInput("resolution needs [width, height] > 0", y.at(y.get("resolution")));
  c.width = static_cast<int>(res[0]);
  c.height = static_cast<int>(res[1]);
  c.camera_model = y.as<std::string>("camera_model");
  if (c.camera_model != "pinhole") throwInput("camera_model '" + c.camera_model + "' is not supported (pinhole)", y.at(y.get("camera_model")));
  const auto in = y.numbers("intrinsics");
  if (in.size() != 4) throwInput("intrinsics needs 4 numbers (fu, fv, cu, cv)", y.at(y.get("intrinsics")));
  if (!(in[0] > 0 && in[1] > 0)) throwInput("focal lengths must be > 0", y.at(y.get("intrinsics")));
  c.intrinsics = Eigen::Vector4d(in[0], in[1], in[2], in[3]);
  c.distortion_model = y.as<std::string>("distortion_model");
  c.distortion = y.numbers("distortion_coefficients");
  const std::size_t need = c.distortion_model == "radial-tangential" ? 4 : c.distortion_model == "equidistant" ? 4 : 0;
  if (need == 0)
    throwInput("distortion_model '" + c.distortion_model + "' is not supported (radial-tangential, equidistant)",
               y.at(y.get("distortion_model")));
  if (c.distortion.size() != need)
    throwInput("distortion_coefficients needs " + std::to_string(need) + " numbers for " + c.distortion_model,
               y.at(y.get("distortion_coefficients")));
  return c;
}

LidarCalibration readLidarSensorYaml(const std::string& path) {
  const YamlFile y(path);
  LidarCalibration c;
  c.T_B_L = y.transform("T_BS");
  c.rate_hz = y.positive("rate_hz");
  c.beam_elevations_deg = y.numbers("beam_elevations_deg");
  if (c.beam_elevations_deg.empty()) throwInput("beam_elevations_deg is empty", y.at(y.get("beam_elevations_deg")));
  c.horizontal_resolution_deg = y.positive("horizontal_resolution_deg");
  c.min_range_m = y.nonNegative("min_range_m");
  c.max_range_m = y.positive("max_range_m");
  if (c.max_range_m <= c.min_range_m) throwInput("max_range_m must exceed min_range_m", path);
  c.range_noise_sigma_m = y.nonNegative("range_noise_sigma_m");
  return c;
}

void writeImuSensorYaml(const std::string& path, const ImuCalibration& c) {
  std::ostringstream o;
  o.precision(12);
  o << "%YAML:1.0\nsensor_type: imu\ncomment: strata simulated IMU\n";
  emitTransform(o, "T_BS", c.params.T_B_S);
  o << "rate_hz: " << c.rate_hz << "\n"
    << "gyroscope_noise_density: " << c.params.gyro_noise_density << "  # rad/s/sqrt(Hz)\n"
    << "gyroscope_random_walk: " << c.params.gyro_random_walk << "  # rad/s^2/sqrt(Hz)\n"
    << "accelerometer_noise_density: " << c.params.accel_noise_density << "  # m/s^2/sqrt(Hz)\n"
    << "accelerometer_random_walk: " << c.params.accel_random_walk << "  # m/s^3/sqrt(Hz)\n";
  writeTextFile(path, o.str());
}

void writeCameraSensorYaml(const std::string& path, const CameraCalibration& c) {
  std::ostringstream o;
  o.precision(12);
  o << "%YAML:1.0\nsensor_type: camera\ncomment: strata simulated camera\n";
  emitTransform(o, "T_BS", c.T_B_C);
  o << "rate_hz: " << c.rate_hz << "\nresolution: [" << c.width << ", " << c.height << "]\n"
    << "camera_model: " << c.camera_model << "\n";
  emitList(o, "intrinsics", c.intrinsics);
  o << "distortion_model: " << c.distortion_model << "\n";
  emitList(o, "distortion_coefficients", c.distortion);
  writeTextFile(path, o.str());
}

void writeLidarSensorYaml(const std::string& path, const LidarCalibration& c) {
  std::ostringstream o;
  o.precision(12);
  o << "%YAML:1.0\nsensor_type: lidar\ncomment: strata simulated 16-beam spinning LiDAR\n"
    << "# data/<t>.pcd: fields x y z (m, LiDAR frame at the point's own time), intensity,\n"
    << "# ring (beam index), t (uint32 ns after the scan stamp in data.csv)\n";
  emitTransform(o, "T_BS", c.T_B_L);
  o << "rate_hz: " << c.rate_hz << "\n";
  emitList(o, "beam_elevations_deg", c.beam_elevations_deg);
  o << "horizontal_resolution_deg: " << c.horizontal_resolution_deg << "\nmin_range_m: " << c.min_range_m
    << "\nmax_range_m: " << c.max_range_m << "\nrange_noise_sigma_m: " << c.range_noise_sigma_m << "\n";
  writeTextFile(path, o.str());
}

}  // namespace strata::datasets
