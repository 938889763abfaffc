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
template <class T>
Setter setIn(T& field, T min_value, T max_value) {
  return [&field, min_value, max_value](const YAML::Node& n) {
    const T v = n.as<T>();
    if (!(v >= min_value && v <= max_value))
      throw std::out_of_range("must be in [" + std::to_string(min_value) + ", " + std::to_string(max_value) +
                              "]");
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

// The frontend's LiDAR depth as two keys (on/off, and how old a sweep may be), one field.
struct LidarDepthKeys {
  bool on;
  double max_age_s;
  explicit LidarDepthKeys(const ImageFrontendParams& f)
      : on(f.max_depth_age_s >= 0.0),
        max_age_s(on ? f.max_depth_age_s : ImageFrontendParams{}.max_depth_age_s) {}
  void applyTo(ImageFrontendParams& f) const { f.max_depth_age_s = on ? max_age_s : -1.0; }
};

std::map<std::string, std::map<std::string, Setter>> schema(EstimatorParams& p, ImageFrontendParams& f,
                                                            LidarDepthKeys& depth) {
  ImuParams& i = p.imu;
  LidarSourceParams& l = p.lidar;
  GatePolicy& g = p.gate;
  VisualSourceParams& v = p.visual;
  visual::HealthThresholds& h = f.health;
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
        {"max_correction_rad", set(l.max_correction_rad, 0.0)},
        {"map_relative", setFlag(l.map_relative)}}},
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
      {"visual",
       {{"pixel_sigma", set(v.pixel_sigma, 1e-6)},
        {"keyframe_parallax_px", set(v.keyframe_parallax_px, 0.0)},
        {"keyframe_min_shared_ratio", setIn(v.keyframe_min_shared_ratio, 0.0, 1.0)},
        {"keyframe_max_interval_s", set(v.keyframe_max_interval_s, 1e-3)},
        {"keyframe_min_interval_s", set(v.keyframe_min_interval_s, 0.0)},
        {"max_prediction_error_px", set(v.max_prediction_error_px, 1e-3)},
        {"min_parallax_deg", set(v.min_parallax_deg, 0.0)},
        {"default_depth_m", set(v.default_depth_m, 0.0)},
        {"min_depth_m", set(v.min_depth_m, 1e-6)},
        {"max_depth_m", set(v.max_depth_m, 1e-6)},
        {"inverse_depth_prior_sigma", set(v.inverse_depth_prior_sigma, 1e-9)},
        {"stationary_parallax_px", set(v.stationary_parallax_px, 0.0)},
        {"stationary_min_shared", set(v.stationary_min_shared, 1)},
        {"stationary_velocity_sigma", set(v.stationary_velocity_sigma, 1e-9)},
        {"max_landmarks", set(v.max_landmarks, 1)},
        {"failed_frames_to_declare", set(v.failed_frames_to_declare, 1)},
        {"max_features", set(f.tracker.max_features, 1)},
        {"tracker_window_px", set(f.tracker.window_px, 0)},
        {"lidar_depth", setFlag(depth.on)},
        {"lidar_depth_max_age_s", set(depth.max_age_s, 0.0)},
        {"health_failed_min_tracked", set(h.failed_min_tracked, 0)},
        {"health_degraded_min_tracked", set(h.degraded_min_tracked, 0)},
        {"health_failed_outlier_share", setIn(h.failed_outlier_share, 0.0, 1.0)},
        {"health_degraded_outlier_share", setIn(h.degraded_outlier_share, 0.0, 1.0)},
        {"health_failed_min_snr", set(h.failed_min_snr, 0.0)},
        {"health_degraded_min_snr", set(h.degraded_min_snr, 0.0)},
        {"tracker_refine_against_first", setFlag(f.tracker.refine_against_first)}}},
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
void checkConsistent(const EstimatorParams& p, const ImageFrontendParams& f, const std::string& path) {
  try {
    const FactorGate gate(p.gate);
    const lidar::VoxelMap map(p.lidar.map);
    const VisualSource visual(p.visual);
    const visual::HealthThresholds& h = f.health;
    if (h.degraded_min_tracked < h.failed_min_tracked || h.degraded_outlier_share > h.failed_outlier_share ||
        h.degraded_min_snr < h.failed_min_snr)
      throw std::invalid_argument(
          "visual health: each degraded limit must lie on the healthy side of its failed limit "
          "(degraded_min_tracked >= failed_min_tracked, degraded_outlier_share <= failed_outlier_share, "
          "degraded_min_snr >= failed_min_snr)");
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("inconsistent settings (") + e.what() + "), " + path);
  }
}
}  // namespace

void applyConfig(const std::string& yaml_path, EstimatorParams& params) {
  ImageFrontendParams unused;  // the visual section's frontend keys are checked, not used
  applyConfig(yaml_path, params, unused);
}

void applyConfig(const std::string& yaml_path, EstimatorParams& params, ImageFrontendParams& frontend) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    throw InputError("cannot read the configuration (" + e.msg + "), " + yaml_path + ":" +
                     std::to_string(e.mark.line + 1));
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) throw InputError("the configuration is not a YAML map, " + yaml_path);
  LidarDepthKeys depth(frontend);
  auto sections = schema(params, frontend, depth);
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
  depth.applyTo(frontend);
  checkConsistent(params, frontend, yaml_path);
}

std::string defaultConfigPath() { return STRATA_VLIO_DEFAULT_CONFIG; }

}  // namespace strata::fusion
