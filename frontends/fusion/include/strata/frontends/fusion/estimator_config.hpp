// The estimator's YAML configuration (config/vlio_default.yaml documents every key and its
// default). Sections imu (Kalibr names), lidar, gate, visual, estimator, init; each key overrides
// one EstimatorParams field (the visual section's frontend keys one ImageFrontendParams field),
// absent keys keep what the params already hold (defaults, or the values read from the dataset's
// sensor.yaml files).
#pragma once

#include <string>

#include <strata/frontends/fusion/estimator.hpp>
#include <strata/frontends/fusion/image_feed.hpp>

namespace strata::fusion {

/// Applies the keys of `yaml_path` to `params`. InputError naming the file, line and key on an
/// unknown section or key, a value of the wrong type or out of range; naming the file when the
/// values are inconsistent together (the gate's enter/leave order, min_depth_m < max_depth_m, ...).
/// The visual section's image-frontend keys (max_features, lidar_depth*, health_*) are checked
/// but take effect only through the overload below.
void applyConfig(const std::string& yaml_path, EstimatorParams& params);
/// The same, the image frontend's keys applied to `frontend`.
void applyConfig(const std::string& yaml_path, EstimatorParams& params, ImageFrontendParams& frontend);

/// The path of config/vlio_default.yaml in the source tree.
std::string defaultConfigPath();

}  // namespace strata::fusion
