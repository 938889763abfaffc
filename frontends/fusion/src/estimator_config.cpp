#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include <strata/core/errors.hpp>
#include <strata/core/factor_gate.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>
#include <strata/frontends/lidar/voxel_map.hpp>

namespace strata::fusion {

namespace {
using Setter = std::function<void(const YAML::Node&)>;

template <class T>
Setter set(T& field, T min_value) {
  return [&field, min_value](const YAML::Node& n) {
    const T v = n.as<T>();
    if (!(v >= min_value)) throw std::out_of_range("must be at least " + std::to_string(min_value));
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(v)) throw std::out_of_range("must be finite");
    field = v;
  };
}
Setter setFlag(bool& field) {
  return [&field](const YAML::Node& n) { field = n.as<bool>(); };
}
Setter setSignal(GatePolicy::Signal& field) {
  return [&field](const YAML::Node& n) {
    const std::string s = n.as<std::string>();
    if (s == "eigenvalues")
      field = GatePolicy::Signal::kEigenvalues;
    else if (s == "localizability")
      field = GatePolicy::Signal::kLocalizability;
    else if (s == "either")
      field = GatePolicy::Signal::kEither;
    else
      throw std::out_of_range("must be eigenvalues, localizability or either");
  };
}

std::map<std::string, std::map<std::string, Setter>> schema(EstimatorParams& p) {
  ImuParams& i = p.imu;
  LidarSourceParams& l = p.lidar;
  GatePolicy& g = p.gate;
  return {
      {"imu",
       {{"gyroscope_noise_density", set(i.gyro_noise_density, 0.0)},
        {"gyroscope_random_walk", set(i.gyro_random_walk, 0.0)},
        {"accelerometer_noise_density", set(i.accel_noise_density, 0.0)},
        {"accelerometer_random_walk", set(i.accel_random_walk, 0.0)},
        {"integration_noise_density", set(i.integration_noise_density, 0.0)}}},
      {"lidar",
       {{"min_range_m", set(l.min_range_m, 0.0)},
        {"max_range_m", set(l.max_range_m, 0.0)},
        {"scan_voxel_m", set(l.scan_voxel_m, 1e-3)},
        {"min_scan_points", set(l.min_scan_points, std::size_t{0})},
        {"min_scan_voxel_m", set(l.min_scan_voxel_m, 1e-3)},
        {"map_voxel_m", set(l.map.voxel_m, 1e-3)},
        {"map_min_plane_spread", set(l.map.min_spread, 0.0)},
        {"map_plane_neighbors", set(l.map.plane_neighbors, 3)},
        {"map_sparse_plane_radius_m", set(l.map.sparse_plane_radius_m, 0.0)},
        {"map_max_distance_m", set(l.map.max_distance_m, 1.0)},
        {"point_sigma_m", set(l.registration.sigma_m, 1e-6)},
        {"max_iterations", set(l.registration.max_iterations, 1)},
        {"max_correspondence_m", set(l.registration.max_correspondence_m, 1e-3)},
        {"min_correspondence_m", set(l.registration.min_correspondence_m, 1e-3)},
        {"min_correspondences", set(l.registration.min_correspondences, 6)},
        {"min_aligned_fraction", set(l.min_aligned_fraction, 0.0)},
        {"restart_map_after_failures", set(l.restart_map_after_failures, 1)},
        {"max_correction_m", set(l.max_correction_m, 0.0)},
        {"max_correction_rad", set(l.max_correction_rad, 0.0)}}},
      {"gate",
       {{"enabled", setFlag(p.gate_enabled)},
        {"signal", setSignal(g.signal)},
        {"condition_enter", set(g.condition_enter, 0.0)},
        {"condition_leave", set(g.condition_leave, 0.0)},
        {"min_eigenvalue_enter", set(g.min_eigenvalue_enter, 0.0)},
        {"min_eigenvalue_leave", set(g.min_eigenvalue_leave, 0.0)},
        {"min_dwell", set(g.min_dwell, 0)},
        {"partial", setFlag(g.partial)},
        {"min_kept_directions", set(g.min_kept_directions, 1)},
        {"reference_snap_deg", set(g.reference_snap_deg, 0.0)}}},
      {"estimator",
       {{"window_states", set(p.window_states, 2)},
        {"max_iterations", set(p.max_iterations, 1)},
        {"max_state_interval_s", set(p.max_state_interval_s, 1e-3)},
        {"sensor_timeout_s", set(p.sensor_timeout_s, 1e-3)}}},
      {"init",
       {{"static_duration_s", set(p.static_init.duration_s, 0.05)},
        {"static_max_gyro_std", set(p.static_init.max_gyro_std, 0.0)},
        {"static_max_accel_std", set(p.static_init.max_accel_std, 0.0)},
        {"static_accel_bias_sigma", set(p.static_init.accel_bias_sigma, 1e-9)},
        {"prior_rotation_sigma", set(p.prior_rotation_sigma, 1e-9)},
        {"prior_position_sigma", set(p.prior_position_sigma, 1e-9)},
        {"prior_velocity_sigma", set(p.prior_velocity_sigma, 1e-9)},
        {"prior_gyro_bias_sigma", set(p.prior_gyro_bias_sigma, 1e-9)},
        {"prior_accel_bias_sigma", set(p.prior_accel_bias_sigma, 1e-9)}}},
  };
}

std::string where(const std::string& path, const YAML::Node& n, const std::string& key) {
  return path + ":" + std::to_string(n.Mark().line + 1) + ", key " + key;
}

// The rules between keys (the gate's enter/leave order, the map's plane point counts) are the
// ones the estimator's parts check when built (fuzz_estimator_config); checked here so that the
// error names the file.
void checkConsistent(const EstimatorParams& p, const std::string& path) {
  try {
    const FactorGate gate(p.gate);
    const lidar::VoxelMap map(p.lidar.map);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("inconsistent settings (") + e.what() + "), " + path);
  }
}
}  // namespace

void applyConfig(const std::string& yaml_path, EstimatorParams& params) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    throw InputError("cannot read the configuration (" + e.msg + "), " + yaml_path + ":" +
                     std::to_string(e.mark.line + 1));
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) throw InputError("the configuration is not a YAML map, " + yaml_path);
  auto sections = schema(params);
  // A key that is not a scalar (a YAML map or list used as a key, fuzz_estimator_config).
  const auto name_of = [&](const YAML::Node& key, const std::string& context) {
    try {
      return key.as<std::string>();
    } catch (const YAML::Exception&) {
      throw InputError("a key is not a name, " + where(yaml_path, key, context));
    }
  };
  for (const auto& section : root) {
    const std::string name = name_of(section.first, "(section)");
    auto s = sections.find(name);
    if (s == sections.end()) throw InputError("unknown section, " + where(yaml_path, section.first, name));
    if (section.second.IsNull()) continue;
    if (!section.second.IsMap())
      throw InputError("section is not a map, " + where(yaml_path, section.first, name));
    for (const auto& kv : section.second) {
      const std::string key = name_of(kv.first, name + ".(key)");
      auto k = s->second.find(key);
      if (k == s->second.end())
        throw InputError("unknown key, " + where(yaml_path, kv.first, name + "." + key));
      try {
        k->second(kv.second);
      } catch (const YAML::Exception&) {
        throw InputError("value of the wrong type, " + where(yaml_path, kv.second, name + "." + key));
      } catch (const std::out_of_range& e) {
        throw InputError(std::string("value ") + e.what() + ", " +
                         where(yaml_path, kv.second, name + "." + key));
      }
    }
  }
  checkConsistent(params, yaml_path);
}

std::string defaultConfigPath() { return STRATA_VLIO_DEFAULT_CONFIG; }

}  // namespace strata::fusion
