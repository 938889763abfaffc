#include <yaml-cpp/yaml.h>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets::sim {
namespace {

// One YAML map whose keys are read into fields; keys nobody asked for are errors (typos).
class Section {
 public:
  Section(const YAML::Node& n, std::string path, std::string prefix)
      : node_(n), path_(std::move(path)), prefix_(std::move(prefix)) {
    if (n && !n.IsMap()) throwInput("'" + prefix_ + "' is not a map", at(n));
  }
  template <typename T>
  void read(const std::string& key, T& value) {
    seen_.insert(key);
    if (!node_ || !node_[key]) return;
    const YAML::Node v = node_[key];
    try {
      value = v.as<T>();
    } catch (const YAML::Exception&) {
      throwInput("key '" + prefix_ + key + "' has the wrong type", at(v));
    }
  }
  void positive(const std::string& key, double& value) {
    read(key, value);
    if (!(value > 0.0)) throwInput("key '" + prefix_ + key + "' must be > 0", where(key));
  }
  void nonNegative(const std::string& key, double& value) {
    read(key, value);
    if (!(value >= 0.0)) throwInput("key '" + prefix_ + key + "' must be >= 0", where(key));
  }
  void transform(const std::string& key, SE3& T) {
    seen_.insert(key);
    if (!node_ || !node_[key]) return;
    const YAML::Node v = node_[key];
    std::vector<double> d;
    try {
      d = v.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      throwInput("key '" + prefix_ + key + "' must be a list of 16 numbers (row-major 4x4)", at(v));
    }
    if (d.size() != 16) throwInput("key '" + prefix_ + key + "' must have 16 numbers", at(v));
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = d[static_cast<std::size_t>(i)];
    T = checkedRigidTransform(M, "key '" + prefix_ + key + "'", at(v));
  }
  // A list of [begin_s, end_s] pairs with 0 <= begin < end (sensor-loss windows).
  void windows(const std::string& key, std::vector<TimeWindow>& w) {
    seen_.insert(key);
    if (!node_ || !node_[key]) return;
    const YAML::Node v = node_[key];
    std::vector<std::vector<double>> pairs;
    try {
      pairs = v.as<std::vector<std::vector<double>>>();
    } catch (const YAML::Exception&) {
      throwInput("key '" + prefix_ + key + "' must be a list of [begin_s, end_s] pairs", at(v));
    }
    w.clear();
    for (const auto& p : pairs) {
      if (p.size() != 2 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !(p[0] >= 0.0 && p[0] < p[1]))
        throwInput("key '" + prefix_ + key + "': each window is [begin_s, end_s] with 0 <= begin < end",
                   at(v));
      w.push_back({p[0], p[1]});
    }
  }
  Section sub(const std::string& key) {
    seen_.insert(key);
    return Section(node_ ? node_[key] : YAML::Node(), path_, prefix_ + key + ".");
  }
  void finish() const {
    if (!node_) return;
    for (const auto& kv : node_) {
      std::string k;
      try {
        k = kv.first.as<std::string>();
      } catch (const YAML::Exception&) {  // a map or list used as a key (fuzz_sim_config)
        throwInput("key in '" + prefix_ + "' is not a name", at(kv.first));
      }
      if (!seen_.count(k)) throwInput("unknown key '" + prefix_ + k + "'", at(kv.first));
    }
  }

 private:
  std::string at(const YAML::Node& n) const { return path_ + ":" + std::to_string(n.Mark().line + 1); }
  std::string where(const std::string& key) const { return node_ && node_[key] ? at(node_[key]) : path_; }
  YAML::Node node_;
  std::string path_, prefix_;
  std::set<std::string> seen_;
};

std::string matrixList(const SE3& T) {
  std::ostringstream o;
  o.precision(12);
  const Eigen::Matrix4d M = T.matrix();
  o << "[";
  for (int i = 0; i < 16; ++i) o << (i ? (i % 4 ? ", " : ",  ") : "") << M(i / 4, i % 4);
  return o.str() + "]";
}

std::string windowList(const std::vector<TimeWindow>& w) {
  std::ostringstream o;
  o.precision(10);
  o << "[";
  for (std::size_t i = 0; i < w.size(); ++i)
    o << (i ? ", " : "") << "[" << w[i].begin_s << ", " << w[i].end_s << "]";
  return o.str() + "]";
}
}  // namespace

std::string defaultSimConfigPath() { return STRATA_SIM_DEFAULT_CONFIG; }

namespace {
YAML::Node loadYaml(const std::string& path, const std::string& cannot_open) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throwInput(cannot_open, path);
  } catch (const YAML::Exception& e) {
    throwInput("YAML syntax error: " + e.msg, path + ":" + std::to_string(e.mark.line + 1));
  }
}
}  // namespace

SimConfig loadSimConfig(const std::string& path) {
  const YAML::Node root = loadYaml(path, "cannot open file");
  SimConfig c;
  if (root.IsNull()) return c;  // an empty file overrides nothing (as the estimator's config)
  Section top(root, path, "");
  long long start = c.start_time_ns;
  top.read("start_time_ns", start);
  c.start_time_ns = start;
  top.positive("control_spacing_m", c.control_spacing_m);
  top.nonNegative("rest_s", c.rest_s);
  {
    Section s = top.sub("imu");
    s.positive("rate_hz", c.imu.rate_hz);
    s.nonNegative("gyroscope_noise_density", c.imu.gyroscope_noise_density);
    s.nonNegative("gyroscope_random_walk", c.imu.gyroscope_random_walk);
    s.nonNegative("accelerometer_noise_density", c.imu.accelerometer_noise_density);
    s.nonNegative("accelerometer_random_walk", c.imu.accelerometer_random_walk);
    s.nonNegative("initial_gyro_bias_sigma", c.imu.initial_gyro_bias_sigma);
    s.nonNegative("initial_accel_bias_sigma", c.imu.initial_accel_bias_sigma);
    s.finish();
  }
  {
    Section s = top.sub("lidar");
    s.read("enabled", c.lidar.enabled);
    s.positive("rate_hz", c.lidar.rate_hz);
    s.read("beams", c.lidar.beams);
    if (c.lidar.beams < 1) throwInput("key 'lidar.beams' must be >= 1", path);
    s.read("min_elevation_deg", c.lidar.min_elevation_deg);
    s.read("max_elevation_deg", c.lidar.max_elevation_deg);
    s.positive("horizontal_resolution_deg", c.lidar.horizontal_resolution_deg);
    s.nonNegative("min_range_m", c.lidar.min_range_m);
    s.positive("max_range_m", c.lidar.max_range_m);
    s.nonNegative("range_noise_sigma_m", c.lidar.range_noise_sigma_m);
    s.transform("T_B_L", c.lidar.T_B_L);
    s.windows("drop_s", c.lidar.drop);
    s.finish();
  }
  {
    Section s = top.sub("camera");
    s.read("enabled", c.camera.enabled);
    s.positive("rate_hz", c.camera.rate_hz);
    s.read("width", c.camera.width);
    s.read("height", c.camera.height);
    if (c.camera.width < 1 || c.camera.height < 1) throwInput("camera width and height must be >= 1", path);
    s.positive("focal_px", c.camera.focal_px);
    s.positive("fov_deg", c.camera.fov_deg);
    s.nonNegative("exposure", c.camera.exposure);
    s.nonNegative("read_noise_dn", c.camera.read_noise_dn);
    s.transform("T_B_C", c.camera.T_B_C);
    s.windows("blank_s", c.camera.blank);
    s.read("blank_level", c.camera.blank_level);
    if (c.camera.blank_level < 0 || c.camera.blank_level > 255)
      throwInput("key 'camera.blank_level' must be in [0, 255]", path);
    s.finish();
  }
  top.finish();
  return c;
}

std::string readScenarioName(const std::string& dir) {
  const std::string path = dir + "/sim_scenario.yaml";
  const YAML::Node root = loadYaml(path, "cannot open file (not a simulated dataset?)");
  if (!root.IsMap() || !root["scenario"] || !root["scenario"].IsScalar())
    throwInput("no 'scenario' key", path);
  return root["scenario"].as<std::string>();
}

void writeSimConfig(const std::string& path, const SimConfig& c) {
  std::ostringstream o;
  o.precision(10);
  o << "# strata simulator parameters (examples/simulate --config). Every key is optional.\n"
    << "start_time_ns: " << c.start_time_ns << "\n"
    << "control_spacing_m: " << c.control_spacing_m << "   # B-spline control-point spacing along the path\n"
    << "rest_s: " << c.rest_s << "   # seconds still at the first pose before the flight\n"
    << "imu:   # Xsens MTi-class; continuous-time densities (Kalibr)\n"
    << "  rate_hz: " << c.imu.rate_hz << "\n"
    << "  gyroscope_noise_density: " << c.imu.gyroscope_noise_density << "      # rad/s/sqrt(Hz)\n"
    << "  gyroscope_random_walk: " << c.imu.gyroscope_random_walk << "        # rad/s^2/sqrt(Hz)\n"
    << "  accelerometer_noise_density: " << c.imu.accelerometer_noise_density << "  # m/s^2/sqrt(Hz)\n"
    << "  accelerometer_random_walk: " << c.imu.accelerometer_random_walk << "    # m/s^3/sqrt(Hz)\n"
    << "  initial_gyro_bias_sigma: " << c.imu.initial_gyro_bias_sigma << "      # rad/s\n"
    << "  initial_accel_bias_sigma: " << c.imu.initial_accel_bias_sigma << "     # m/s^2\n"
    << "lidar:   # Velodyne Puck Lite pattern, mounted horizontally\n"
    << "  enabled: " << (c.lidar.enabled ? "true" : "false") << "\n"
    << "  rate_hz: " << c.lidar.rate_hz << "\n  beams: " << c.lidar.beams << "\n"
    << "  min_elevation_deg: " << c.lidar.min_elevation_deg
    << "\n  max_elevation_deg: " << c.lidar.max_elevation_deg << "\n"
    << "  horizontal_resolution_deg: " << c.lidar.horizontal_resolution_deg << "\n"
    << "  min_range_m: " << c.lidar.min_range_m << "\n  max_range_m: " << c.lidar.max_range_m << "\n"
    << "  range_noise_sigma_m: " << c.lidar.range_noise_sigma_m << "\n"
    << "  T_B_L: " << matrixList(c.lidar.T_B_L) << "\n"
    << "  drop_s: " << windowList(c.lidar.drop)
    << "   # sensor loss: no sweep starting in these [begin, end) windows (s since the first sample)\n"
    << "camera:   # global shutter, equidistant fisheye r = f*theta, grey\n"
    << "  enabled: " << (c.camera.enabled ? "true" : "false") << "\n"
    << "  rate_hz: " << c.camera.rate_hz << "\n  width: " << c.camera.width
    << "\n  height: " << c.camera.height << "\n"
    << "  focal_px: " << c.camera.focal_px << "\n  fov_deg: " << c.camera.fov_deg << "\n"
    << "  exposure: " << c.camera.exposure << "\n  read_noise_dn: " << c.camera.read_noise_dn << "\n"
    << "  T_B_C: " << matrixList(c.camera.T_B_C) << "   # camera z = body x (forward)\n"
    << "  blank_s: " << windowList(c.camera.blank)
    << "   # sensor loss: frames in these [begin, end) windows (s since the first sample) are blank\n"
    << "  blank_level: " << c.camera.blank_level << "   # their pixel value: 0 black, 255 saturated\n";
  writeTextFile(path, o.str());
}

}  // namespace strata::datasets::sim
