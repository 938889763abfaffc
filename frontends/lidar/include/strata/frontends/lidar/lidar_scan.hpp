// The LiDAR frontend consumes the one sweep type the readers return (datasets/sensor_types.hpp):
// points in the sensor frame L with int64 ns stamp and per-point ns offsets.
#pragma once

#include <strata/frontends/datasets/sensor_types.hpp>

namespace strata::lidar {

using datasets::LidarScan;
using datasets::PointCloud;

}  // namespace strata::lidar
