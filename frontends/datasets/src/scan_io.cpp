// PCD writing and scan-folder stamps (the readers are in scan_io_pcl.cpp, the PCL unit).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {
namespace fs = std::filesystem;

void writePcd(const std::string& path, const LidarScan& scan) {
  const std::size_t n = scan.points.size();
  if ((scan.hasTimes() && scan.t_offset_ns.size() != n) ||
      (!scan.intensity.empty() && scan.intensity.size() != n) ||
      (!scan.ring.empty() && scan.ring.size() != n))
    throw std::invalid_argument("writePcd: per-point fields do not match the " + std::to_string(n) +
                                " points, " + path);
  std::string text =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring t\n"
      "SIZE 4 4 4 4 2 4\nTYPE F F F F U U\nCOUNT 1 1 1 1 1 1\nWIDTH " +
      std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
      "\nDATA binary\n";
  const std::size_t header = text.size();
  text.resize(header + n * 22);
  char* b = text.data() + header;
  for (std::size_t i = 0; i < n; ++i, b += 22) {
    const Eigen::Vector3f p = scan.points[i].cast<float>();
    const float intensity = scan.intensity.empty() ? 0.0f : scan.intensity[i];
    const std::uint16_t ring = scan.ring.empty() ? 0 : scan.ring[i];
    const std::uint32_t t = scan.hasTimes() ? scan.t_offset_ns[i] : 0;
    std::memcpy(b, p.data(), 12);
    std::memcpy(b + 12, &intensity, 4);
    std::memcpy(b + 16, &ring, 2);
    std::memcpy(b + 18, &t, 4);
  }
  writeTextFile(path, text);
}

bool isStampName(const std::string& stem) {
  const auto dot = stem.find('.');
  const std::string whole = stem.substr(0, dot);
  const bool digits = !whole.empty() && whole.find_first_not_of("0123456789") == std::string::npos;
  if (dot == std::string::npos) return digits && whole.size() >= 16 && whole.size() <= 19;
  const std::string frac = stem.substr(dot + 1);
  return digits && whole.size() >= 9 && whole.size() <= 10 && !frac.empty() &&
         frac.find_first_not_of("0123456789") == std::string::npos;
}

namespace {
// One stamp per scan file and where it came from (the file name, or times.txt's line).
struct FolderStamp {
  std::int64_t t_ns;
  std::string where;
};

// KITTI odometry keeps times.txt next to velodyne/ (sequences/00/times.txt), raw exports in the
// scan folder itself.
std::vector<FolderStamp> readTimesTxt(const fs::path& file, const std::vector<std::string>& scans) {
  LineReader reader(file.string());
  std::vector<FolderStamp> out;
  std::string line;
  while (reader.next(line)) {
    const auto f = splitFields(line, false);
    if (f.size() != 1)
      throwInput("times.txt line needs 1 field (seconds), got " + std::to_string(f.size()), reader.where());
    const std::string scan =
        out.size() < scans.size() ? " (scan " + fs::path(scans[out.size()]).filename().string() + ")" : "";
    out.push_back({parseSecondsToNs(f[0], reader.where()), reader.where() + scan});
  }
  if (out.size() != scans.size())
    throwInput(std::to_string(out.size()) + " stamps for " + std::to_string(scans.size()) + " scans",
               file.string());
  return out;
}

std::vector<FolderStamp> folderStamps(const std::string& folder, const std::vector<std::string>& files,
                                      std::optional<double> period_s) {
  fs::path dir(folder);
  if (dir.filename().empty()) dir = dir.parent_path();  // "velodyne/"
  bool named = true;
  for (const auto& f : files) named = named && isStampName(fs::path(f).stem().string());
  std::vector<FolderStamp> stamps;
  if (named) {
    for (const auto& f : files) stamps.push_back({parseStampNs(fs::path(f).stem().string(), f), f});
  } else if (const fs::path t = dir / "times.txt"; fs::is_regular_file(t)) {
    stamps = readTimesTxt(t, files);
  } else if (const fs::path p = dir.parent_path() / "times.txt"; fs::is_regular_file(p)) {
    stamps = readTimesTxt(p, files);
  } else if (period_s) {
    if (!(*period_s > 0.0)) throwInput("scan period must be > 0, got " + std::to_string(*period_s), folder);
    for (std::size_t k = 0; k < files.size(); ++k)
      stamps.push_back(
          {static_cast<std::int64_t>(std::llround(static_cast<double>(k) * *period_s * 1e9)), files[k]});
  } else {
    throwInput("scan names are frame indices, not stamps, and there is no times.txt: give the scan period",
               folder);
  }
  return stamps;
}
}  // namespace

std::vector<LidarScanRef> scanFolder(const std::string& folder, std::optional<double> period_s) {
  const std::vector<std::string> files = listScans(folder);
  const std::vector<FolderStamp> stamps = folderStamps(folder, files, period_s);
  // The readers' one stamp rule: a repeated stamp keeps the first scan (by name), with a warning
  // naming the one dropped; a stamp going backwards is an error.
  StampOrder order;
  std::vector<LidarScanRef> out;
  for (std::size_t k = 0; k < files.size(); ++k)
    if (order.keep(stamps[k].t_ns, stamps[k].where)) out.push_back({stamps[k].t_ns, files[k]});
  return out;
}

}  // namespace strata::datasets
