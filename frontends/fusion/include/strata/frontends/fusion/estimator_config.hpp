// The estimator's YAML configuration (config/vlio_default.yaml documents every key and its
// default). Sections imu (Kalibr names), lidar, gate, estimator, init; each key overrides one
// EstimatorParams field, absent keys keep what the params already hold (defaults, or the values
// read from the dataset's sensor.yaml files).
#pragma once

#include <string>

#include <strata/frontends/fusion/estimator.hpp>

namespace strata::fusion {

/// Applies the keys of `yaml_path` to `params`. InputError naming the file, line and key on an
/// unknown section or key, a value of the wrong type or out of range.
void applyConfig(const std::string& yaml_path, EstimatorParams& params);

/// The path of config/vlio_default.yaml in the source tree.
std::string defaultConfigPath();

}  // namespace strata::fusion
