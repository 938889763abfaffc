// LiDAR scan files, read into the one LidarScan (sensor_types.hpp) the LiDAR frontend consumes:
// .pcd and .ply through PCL, KITTI .bin (float32 x, y, z, intensity records; no per-point times).
// PCL stays inside the implementation (src/scan_io_pcl.cpp).
//
// Per-point time fields, as the common drivers write them:
//   `time`      float32/64 seconds relative to the scan stamp (Velodyne, velodyne_pointcloud)
//   `t`         uint32 ns relative to the scan stamp (Ouster); float fields as seconds
//   `timestamp` float64 absolute seconds (Livox, Hesai); uint64/int64 absolute ns
// The scan's t_ns becomes the earliest point time and t_offset_ns the ns after it, computed from
// the field's own type (absolute stamps are differenced in double before anything is narrowed).
// A float32 `timestamp` (1.6e9 s resolved to 128 s) is an InputError.
//
// Writing: PCD v0.7 binary with fields x y z intensity (F4), ring (U2), t (U4, ns after the scan
// stamp, Ouster's convention) — what the simulator produces and readScan reads back.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <strata/frontends/datasets/sensor_types.hpp>

namespace strata::datasets {

/// By extension (.pcd, .ply, .bin; case-insensitive). `stamp_ns` is the scan stamp relative point
/// times refer to (0 when unknown); absolute point stamps override it. InputError naming the file.
LidarScan readScan(const std::string& path, std::int64_t stamp_ns = 0);
/// The sweep a dataset lists (EurocDataset::lidar0, scanFolder).
inline LidarScan readScan(const LidarScanRef& ref) { return readScan(ref.scan_path, ref.t_ns); }
LidarScan readKittiBin(const std::string& path);

void writePcd(const std::string& path, const LidarScan& scan);

/// The scan files (.pcd, .ply, .bin) in a folder, sorted by name. Throws InputError when the
/// folder is missing or holds none.
std::vector<std::string> listScans(const std::string& folder);

/// True when a file stem is a time stamp rather than a frame index: ns since the epoch (16 to 19
/// digits, EuRoC / rosbag exports) or decimal seconds with at least 9 integer digits. KITTI's
/// `000000` … are frame indices.
bool isStampName(const std::string& stem);

/// The scans of a folder with their stamps: the file names when every one is stamp-like; else
/// KITTI's times.txt (seconds, one line per scan, in the folder or its parent); else
/// index · period_s when a period is given. InputError naming the folder or file otherwise, or when
/// times.txt has another number of lines. Stamps follow the readers' one rule (StampOrder,
/// text_parsing.hpp): a scan repeating the previous scan's stamp is dropped with a warning naming
/// its file (or times.txt's line), the first one by name kept; a stamp going backwards is an
/// InputError naming the file or line.
std::vector<LidarScanRef> scanFolder(const std::string& folder,
                                     std::optional<double> period_s = std::nullopt);

}  // namespace strata::datasets
