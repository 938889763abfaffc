// The only translation unit that includes PCL.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <strata/core/errors.hpp>
#include <strata/frontends/lidar/scan_io.hpp>

namespace strata::lidar {

namespace {
std::string lowerExtension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& cloud, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (const auto& f : cloud.fields)
      if (f.name == n) return &f;
  return nullptr;
}

double readAsDouble(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    default: return std::nan("");
  }
}

LidarScan fromCloud2(const pcl::PCLPointCloud2& cloud, const std::string& path) {
  const auto* fx = findField(cloud, {"x"});
  const auto* fy = findField(cloud, {"y"});
  const auto* fz = findField(cloud, {"z"});
  if (!fx || !fy || !fz) throw InputError("scan has no x, y, z fields, " + path);
  const auto* ft = findField(cloud, {"time", "t", "timestamp"});
  LidarScan scan;
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  scan.points.reserve(n);
  if (ft) scan.time_offsets_s.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* base = cloud.data.data() + i * cloud.point_step;
    const Eigen::Vector3d p(readAsDouble(base + fx->offset, fx->datatype), readAsDouble(base + fy->offset, fy->datatype),
                            readAsDouble(base + fz->offset, fz->datatype));
    if (!p.allFinite()) continue;  // organised clouds mark missing returns with NaN
    scan.points.push_back(p);
    if (ft) scan.time_offsets_s.push_back(static_cast<float>(readAsDouble(base + ft->offset, ft->datatype)));
  }
  if (ft && !scan.time_offsets_s.empty()) {
    // Ouster stores ns (uint32), Velodyne drivers seconds; make them seconds from the first point.
    const float t0 = *std::min_element(scan.time_offsets_s.begin(), scan.time_offsets_s.end());
    const float scale = ft->datatype == pcl::PCLPointField::UINT32 ? 1e-9f : 1.0f;
    for (float& t : scan.time_offsets_s) t = (t - t0) * scale;
  }
  return scan;
}
}  // namespace

LidarScan readKittiBin(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError("cannot open scan, " + path);
  const std::streamsize bytes = in.tellg();
  if (bytes % 16 != 0)
    throw InputError("KITTI .bin size " + std::to_string(bytes) + " is not a multiple of 16 bytes, " + path);
  in.seekg(0);
  std::vector<float> buf(static_cast<std::size_t>(bytes / 4));
  in.read(reinterpret_cast<char*>(buf.data()), bytes);
  LidarScan scan;
  scan.points.reserve(buf.size() / 4);
  for (std::size_t i = 0; i + 3 < buf.size(); i += 4) {
    const Eigen::Vector3d p(buf[i], buf[i + 1], buf[i + 2]);
    if (p.allFinite()) scan.points.push_back(p);
  }
  return scan;
}

LidarScan readScan(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("scan file not found, " + path);
  const std::string ext = lowerExtension(path);
  if (ext == ".bin") return readKittiBin(path);
  pcl::PCLPointCloud2 cloud;
  int rc;
  if (ext == ".pcd") {
    pcl::PCDReader reader;
    rc = reader.read(path, cloud);
  } else if (ext == ".ply") {
    pcl::PLYReader reader;
    rc = reader.read(path, cloud);
  } else {
    throw InputError("unknown scan extension '" + ext + "' (want .pcd, .ply or .bin), " + path);
  }
  if (rc < 0) throw InputError("PCL could not parse the scan, " + path);
  return fromCloud2(cloud, path);
}

std::vector<std::string> listScans(const std::string& folder) {
  if (!std::filesystem::is_directory(folder)) throw InputError("scan folder not found, " + folder);
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = lowerExtension(e.path().string());
    if (ext == ".pcd" || ext == ".ply" || ext == ".bin") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError("no .pcd, .ply or .bin scans in folder, " + folder);
  return out;
}

}  // namespace strata::lidar
