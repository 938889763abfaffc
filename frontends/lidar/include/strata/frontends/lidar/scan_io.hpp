// Scan readers: .pcd and .ply through PCL (fields x, y, z, and a per-point time field when present:
// "time", "t" or "timestamp", in seconds relative to the first point), KITTI .bin (float32
// x, y, z, intensity records; no times). PCL stays inside the implementation.
#pragma once

#include <string>
#include <vector>

#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar {

/// By extension (.pcd, .ply, .bin; case-insensitive). Throws InputError naming the file.
LidarScan readScan(const std::string& path);
LidarScan readKittiBin(const std::string& path);

/// The scan files (.pcd, .ply, .bin) in a folder, sorted by name. Throws InputError when the
/// folder is missing or holds none.
std::vector<std::string> listScans(const std::string& folder);

}  // namespace strata::lidar
