#include <fstream>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/imu/imu_sensor_yaml.hpp>
#include <yaml-cpp/yaml.h>

namespace strata::frontends {

namespace {
double requireNumber(const YAML::Node& root, const char* key, const std::string& path) {
  const YAML::Node n = root[key];
  if (!n) throw InputError(std::string("missing key '") + key + "', " + path);
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(std::string("key '") + key + "' is not a number, " + path + ":" + std::to_string(n.Mark().line + 1));
  }
}
}  // namespace

ImuSensorConfig readImuSensorYaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open file, " + path);
  // OpenCV writes a "%YAML:1.0" directive that yaml-cpp rejects; drop it, keep the line count.
  std::stringstream text;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.rfind("%YAML", 0) == 0) line = "";
    first = false;
    text << line << "\n";
  }
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw InputError("invalid YAML (" + e.msg + "), " + path + ":" + std::to_string(e.mark.line + 1));
  }
  ImuSensorConfig cfg;
  ImuParams& p = cfg.params;
  p.gyro_noise_density = requireNumber(root, "gyroscope_noise_density", path);
  p.gyro_random_walk = requireNumber(root, "gyroscope_random_walk", path);
  p.accel_noise_density = requireNumber(root, "accelerometer_noise_density", path);
  p.accel_random_walk = requireNumber(root, "accelerometer_random_walk", path);
  cfg.rate_hz = root["rate_hz"] ? requireNumber(root, "rate_hz", path) : 0.0;
  if (const YAML::Node T = root["T_BS"]) {
    const YAML::Node data = T["data"];
    if (!data || !data.IsSequence() || data.size() != 16)
      throw InputError("T_BS.data must hold 16 numbers, " + path + ":" + std::to_string(T.Mark().line + 1));
    Eigen::Matrix4d M;
    try {
      for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = data[i].as<double>();
    } catch (const YAML::Exception&) {
      throw InputError("T_BS.data is not numeric, " + path + ":" + std::to_string(data.Mark().line + 1));
    }
    const Matrix3 R = M.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Matrix3::Identity()).norm() > 1e-4 || R.determinant() < 0.0)
      throw InputError("T_BS rotation is not orthonormal, " + path + ":" + std::to_string(data.Mark().line + 1));
    p.T_B_S = SE3(M);
  }
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string(e.what()) + ", " + path);
  }
  return cfg;
}

}  // namespace strata::frontends
