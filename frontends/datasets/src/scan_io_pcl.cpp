// The scan readers. The only translation unit that includes PCL (its headers are slow to compile):
// .pcd and .ply into LidarScan with the per-point time conventions of scan_io.hpp, KITTI .bin.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets {

namespace {
// PCD and PLY headers (and PCD ASCII rows) are text: PCL misreads other bytes and crashed on
// them under ASan (fuzz_pcd).
bool hasNonTextBytes(const std::string& line) {
  return std::any_of(line.begin(), line.end(),
                     [](unsigned char c) { return (c < 0x20 && c != '\t') || c > 0x7e; });
}

using Field = pcl::PCLPointField;

const Field* findField(const pcl::PCLPointCloud2& cloud, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (const auto& f : cloud.fields)
      if (f.name == n) return &f;
  return nullptr;
}

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

bool isFloat(std::uint8_t type) { return type == Field::FLOAT32 || type == Field::FLOAT64; }

// A field value of any PCL type as T (double for coordinates and seconds, int64 for ns and rings).
template <typename T>
T loadAs(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case Field::FLOAT32:
      return static_cast<T>(load<float>(p));
    case Field::FLOAT64:
      return static_cast<T>(load<double>(p));
    case Field::INT8:
      return static_cast<T>(load<std::int8_t>(p));
    case Field::UINT8:
      return static_cast<T>(load<std::uint8_t>(p));
    case Field::INT16:
      return static_cast<T>(load<std::int16_t>(p));
    case Field::UINT16:
      return static_cast<T>(load<std::uint16_t>(p));
    case Field::INT32:
      return static_cast<T>(load<std::int32_t>(p));
    case Field::UINT32:
      return static_cast<T>(load<std::uint32_t>(p));
    case Field::INT64:
      return static_cast<T>(load<std::int64_t>(p));
    case Field::UINT64:
      return static_cast<T>(load<std::uint64_t>(p));
    default:
      return std::numeric_limits<T>::has_quiet_NaN ? std::numeric_limits<T>::quiet_NaN() : T(0);
  }
}
double loadDouble(const std::uint8_t* p, std::uint8_t type) { return loadAs<double>(p, type); }
std::int64_t loadInt64(const std::uint8_t* p, std::uint8_t type) { return loadAs<std::int64_t>(p, type); }

// How a time field's values map to absolute ns: t_abs = base + value · scale (in its own type).
struct TimeField {
  const Field* field = nullptr;
  bool absolute = false;  ///< `timestamp`: no scan stamp added
  bool seconds = false;   ///< float values in seconds, else integer ns
};

TimeField timeField(const pcl::PCLPointCloud2& cloud, const std::string& path) {
  TimeField tf;
  if ((tf.field = findField(cloud, {"time", "t"}))) {
    tf.seconds = isFloat(tf.field->datatype);
  } else if ((tf.field = findField(cloud, {"timestamp"}))) {
    tf.absolute = true;
    tf.seconds = isFloat(tf.field->datatype);
    if (tf.field->datatype == Field::FLOAT32)
      throwInput(
          "per-point 'timestamp' is float32: absolute stamps need float64 (float32 resolves 128 s at 1.6e9 "
          "s)",
          path);
    if (!tf.seconds && tf.field->datatype != Field::INT64 && tf.field->datatype != Field::UINT64)
      throwInput("per-point 'timestamp' must be float64 seconds or 64-bit integer ns", path);
  }
  return tf;
}

// Point times into t_ns + t_offset_ns: the earliest point becomes the scan stamp. Seconds are
// differenced in double before rounding to ns, so an absolute stamp loses nothing beyond the
// file's own resolution (238 ns for a double at 1.6e9 s).
void setTimes(LidarScan& scan, const TimeField& tf, const std::vector<double>& sec,
              const std::vector<std::int64_t>& ns, std::int64_t stamp_ns, const std::string& path) {
  const std::size_t n = tf.seconds ? sec.size() : ns.size();
  if (n == 0) return;
  // Spans past a sweep are refused before any ns arithmetic, which could overflow int64 (fuzz_pcd).
  double first_s = 0.0, span_s = 0.0;
  if (tf.seconds) {
    const auto [lo, hi] = std::minmax_element(sec.begin(), sec.end());
    first_s = *lo;
    span_s = *hi - *lo;
  } else {
    const auto [lo, hi] = std::minmax_element(ns.begin(), ns.end());
    first_s = 1e-9 * static_cast<double>(*lo);
    span_s = 1e-9 * (static_cast<double>(*hi) - static_cast<double>(*lo));
  }
  if (!(span_s < 4.3) ||
      !(std::abs(first_s + (tf.absolute ? 0.0 : 1e-9 * static_cast<double>(stamp_ns))) < 9.2e9))
    throwInput("point times span " + std::to_string(span_s) + " s from " + std::to_string(first_s) +
                   " s: more than a sweep (at most 4.29 s) or out of the int64 ns range",
               path);
  std::int64_t base = tf.absolute ? 0 : stamp_ns;
  std::vector<std::int64_t> offsets(n);
  if (tf.seconds) {
    const double t0 = *std::min_element(sec.begin(), sec.end());
    base += std::llround(t0 * 1e9);
    for (std::size_t i = 0; i < n; ++i) offsets[i] = std::llround((sec[i] - t0) * 1e9);
  } else {
    const std::int64_t t0 = *std::min_element(ns.begin(), ns.end());
    base += t0;
    for (std::size_t i = 0; i < n; ++i) offsets[i] = ns[i] - t0;
  }
  const std::int64_t span = *std::max_element(offsets.begin(), offsets.end());
  if (span > std::numeric_limits<std::uint32_t>::max())
    throwInput("point times span " + std::to_string(1e-9 * static_cast<double>(span)) +
                   " s, more than a sweep (at most 4.29 s)",
               path);
  scan.t_ns = base;
  scan.t_offset_ns.assign(offsets.begin(), offsets.end());
}

LidarScan fromCloud2(const pcl::PCLPointCloud2& cloud, std::int64_t stamp_ns, const std::string& path) {
  const Field* fx = findField(cloud, {"x"});
  const Field* fy = findField(cloud, {"y"});
  const Field* fz = findField(cloud, {"z"});
  if (!fx || !fy || !fz) throwInput("scan has no x, y, z fields", path);
  const TimeField tf = timeField(cloud, path);
  const Field* fi = findField(cloud, {"intensity"});
  const Field* fr = findField(cloud, {"ring"});
  if (fr && isFloat(fr->datatype)) throwInput("per-point 'ring' must be an integer field", path);
  // PCL can hand back a cloud whose data is shorter than width × height points, or fields that
  // reach past a point (malformed ASCII rows, fuzz_pcd): every read below stays inside the data.
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (cloud.data.size() < n * cloud.point_step)
    throwInput("the data holds fewer than " + std::to_string(n) + " points", path);
  for (const Field& f : cloud.fields)
    if (f.offset + pcl::getFieldSize(f.datatype) * std::max<std::uint32_t>(f.count, 1) > cloud.point_step)
      throwInput(
          "field '" + f.name + "' reaches past the point's " + std::to_string(cloud.point_step) + " bytes",
          path);
  LidarScan scan;
  scan.t_ns = stamp_ns;
  std::vector<double> sec;
  std::vector<std::int64_t> ns;
  scan.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* base = cloud.data.data() + i * cloud.point_step;
    const Eigen::Vector3d p(loadDouble(base + fx->offset, fx->datatype),
                            loadDouble(base + fy->offset, fy->datatype),
                            loadDouble(base + fz->offset, fz->datatype));
    if (!p.allFinite()) continue;  // organised clouds mark missing returns with NaN
    scan.points.push_back(p);
    if (fi) {
      scan.intensity.push_back(static_cast<float>(loadDouble(base + fi->offset, fi->datatype)));
      if (!std::isfinite(scan.intensity.back()))
        throwInput("point " + std::to_string(i) + " has a non-finite intensity", path);
    }
    if (fr) {
      const std::int64_t ring = loadInt64(base + fr->offset, fr->datatype);
      if (ring < 0 || ring > 65535)
        throwInput("point " + std::to_string(i) + " has ring " + std::to_string(ring), path);
      scan.ring.push_back(static_cast<std::uint16_t>(ring));
    }
    if (!tf.field) continue;
    const std::uint8_t* t = base + tf.field->offset;
    if (tf.seconds) {
      sec.push_back(loadDouble(t, tf.field->datatype));
      if (!std::isfinite(sec.back()))
        throwInput("point " + std::to_string(i) + " has a non-finite '" + tf.field->name + "'", path);
    } else {
      ns.push_back(loadInt64(t, tf.field->datatype));
    }
  }
  setTimes(scan, tf, sec, ns, stamp_ns, path);
  return scan;
}

// PCL 1.13's ASCII reader writes past its buffers on rows with the wrong number of values or
// non-text bytes (fuzz_pcd: heap corruption found by ASan): every row is checked first, one row per
// point, each with one value per FIELDS x COUNT entry, text only.
void checkPcdAsciiBody(const std::string& path, std::streamoff data_start, std::int64_t points,
                       std::int64_t fields_per_point) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(data_start);
  std::string line;
  std::int64_t rows = 0;
  for (std::int64_t line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (hasNonTextBytes(line))
      throwInput("ASCII data row with non-text bytes",
                 path + " (PCD data row " + std::to_string(line_no) + ")");
    const std::vector<std::string> f = splitFields(line, false);
    if (f.empty()) continue;
    if (static_cast<std::int64_t>(f.size()) != fields_per_point)
      throwInput(std::to_string(f.size()) + " values, expected " + std::to_string(fields_per_point),
                 path + " (PCD data row " + std::to_string(line_no) + ")");
    if (++rows > points) break;
  }
  if (rows != points)
    throwInput(std::to_string(rows) + " data rows for " + std::to_string(points) + " points",
               path + " (PCD data)");
}

// PCL 1.13's PCDReader crashes on an empty file and trusts the header's sizes (fuzz_pcd): the
// header is checked here first, its fields against each other and the data against the file size.
void checkPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInput("cannot open scan", path);
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::streamoff data_start = -1;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // The PCD header is ASCII text (PCD v0.7 spec); PCL misread a header line holding other bytes
    // and crashed on it under ASan (fuzz_pcd).
    if (hasNonTextBytes(line)) throwInput("header line with non-text bytes", path + " (PCD header)");
    std::vector<std::string> f = splitFields(line, false);
    if (f.empty() || f[0][0] == '#') continue;
    const std::string key = f[0];
    static const std::set<std::string> known = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                                "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    // A header without VERSION made PCL dereference a null pointer (fuzz_pcd).
    if (!known.count(key))
      throwInput("unknown header line '" + key.substr(0, 40) + "'", path + " (PCD header)");
    f.erase(f.begin());
    header[key] = f;
    if (key == "DATA") {
      data_start = in.tellg();
      break;
    }
  }
  const std::string where = path + " (PCD header)";
  if (data_start < 0) throwInput("no DATA line", where);
  if (!header.count("VERSION")) throwInput("no VERSION line", where);
  auto need = [&](const std::string& key) -> const std::vector<std::string>& {
    const auto it = header.find(key);
    if (it == header.end() || it->second.empty()) throwInput("missing " + key, where);
    return it->second;
  };
  const auto& fields = need("FIELDS");
  const auto& sizes = need("SIZE");
  const auto& types = need("TYPE");
  const std::vector<std::string> counts =
      header.count("COUNT") ? header["COUNT"] : std::vector<std::string>(fields.size(), "1");
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    throwInput("FIELDS, SIZE, TYPE and COUNT differ in length", where);
  std::int64_t point_bytes = 0, fields_per_point = 0;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const std::int64_t size = parseInt64(sizes[k], "SIZE", where),
                       count = parseInt64(counts[k], "COUNT", where);
    if (size != 1 && size != 2 && size != 4 && size != 8) throwInput("SIZE must be 1, 2, 4 or 8", where);
    if (types[k] != "I" && types[k] != "U" && types[k] != "F") throwInput("TYPE must be I, U or F", where);
    if (count < 1 || count > 1024) throwInput("COUNT must be in [1, 1024]", where);
    point_bytes += size * count;
    fields_per_point += count;
  }
  const std::int64_t width = parseInt64(need("WIDTH")[0], "WIDTH", where);
  const std::int64_t height = parseInt64(need("HEIGHT")[0], "HEIGHT", where);
  if (width < 0 || height < 0 || width > (1 << 30) || height > (1 << 30))
    throwInput("WIDTH or HEIGHT out of range", where);
  if (header.count("VIEWPOINT") && header["VIEWPOINT"].size() != 7)
    throwInput("VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)", where);
  const std::int64_t points = width * height;
  if (header.count("POINTS") && parseInt64(need("POINTS")[0], "POINTS", where) != points)
    throwInput("POINTS is not WIDTH x HEIGHT", where);
  const std::string data = need("DATA")[0];
  // PCL went on parsing a binary payload that starts like a header line (COLUMNS…) and crashed
  // (fuzz_pcd), also after empty lines, which it skips: such a payload is refused.
  if (data != "ascii") {
    std::string next;
    while (std::getline(in, next) && next.empty()) {
    }
    const std::vector<std::string> f = splitFields(next.substr(0, 64), false);
    for (const char* key : {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT",
                            "VIEWPOINT", "POINTS", "DATA"})
      if (!f.empty() && f[0].rfind(key, 0) == 0) throwInput("binary data starts with a header line", where);
  }
  in.clear();
  in.seekg(0, std::ios::end);
  const std::int64_t payload = static_cast<std::int64_t>(in.tellg()) - data_start;
  if (data == "binary") {
    if (payload < points * point_bytes)
      throwInput(std::to_string(payload) + " data bytes for " + std::to_string(points) + " points of " +
                     std::to_string(point_bytes) + " bytes",
                 where);
  } else if (data == "binary_compressed") {
    std::uint32_t lzf_sizes[2] = {0, 0};  // compressed, uncompressed
    in.seekg(data_start);
    if (payload < 8 || !in.read(reinterpret_cast<char*>(lzf_sizes), sizeof(lzf_sizes)))
      throwInput("compressed data has no size header", where);
    if (static_cast<std::int64_t>(lzf_sizes[1]) != points * point_bytes || lzf_sizes[0] > payload - 8)
      throwInput("compressed sizes do not match the header", where);
  } else if (data == "ascii") {
    checkPcdAsciiBody(path, data_start, points, fields_per_point);
  } else {
    throwInput("DATA must be ascii, binary or binary_compressed", where);
  }
}

std::string lowerExtension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}
// PCL 1.13's PLY parser asserts (aborts) on a header line that does not begin with its keyword
// (" obj_info …", fuzz_ply) and sizes its buffer from the element counts (a count of -2 asked for
// 90 GB): the header's lines are checked first, text only, each starting with a PLY keyword (PLY
// format, Turk 1994), up to end_header, every element count within [0, file size] (each element
// takes at least one byte in every PLY format).
void checkPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInput("cannot open scan", path);
  static const std::set<std::string> known = {"ply",     "format",   "comment",   "obj_info",
                                              "element", "property", "end_header"};
  const auto file_bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = path + ":" + std::to_string(n) + " (PLY header)";
    if (hasNonTextBytes(line)) throwInput("header line with non-text bytes", where);
    const std::string key = line.substr(0, line.find_first_of(" \t"));
    if (!known.count(key)) throwInput("header line does not start with a PLY keyword", where);
    if (n == 1 && key != "ply") throwInput("the first line must be 'ply'", where);
    if (key == "element") {
      const std::vector<std::string> f = splitFields(line, false);
      if (f.size() != 3) throwInput("an element line is 'element NAME COUNT'", where);
      const std::int64_t count = parseInt64(f[2], "element count", where);
      if (count < 0 || count > file_bytes)
        throwInput("element count " + f[2] + " out of range for the file's size", where);
    }
    if (key == "end_header") return;
  }
  throwInput("no end_header line", path + " (PLY header)");
}
}  // namespace

LidarScan readKittiBin(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throwInput("cannot open scan", path);
  const std::streamsize bytes = in.tellg();
  if (bytes % 16 != 0)
    throwInput("KITTI .bin size " + std::to_string(bytes) + " is not a multiple of 16 bytes", path);
  in.seekg(0);
  std::vector<float> buf(static_cast<std::size_t>(bytes / 4));
  in.read(reinterpret_cast<char*>(buf.data()), bytes);
  LidarScan scan;
  scan.points.reserve(buf.size() / 4);
  scan.intensity.reserve(buf.size() / 4);
  for (std::size_t i = 0; i + 3 < buf.size(); i += 4) {
    const Eigen::Vector3d p(buf[i], buf[i + 1], buf[i + 2]);
    if (!p.allFinite()) continue;
    if (!std::isfinite(buf[i + 3]))
      throwInput("record " + std::to_string(i / 4) + " has a non-finite intensity", path);
    scan.points.push_back(p);
    scan.intensity.push_back(buf[i + 3]);
  }
  return scan;
}

LidarScan readScan(const std::string& path, std::int64_t stamp_ns) {
  if (!std::filesystem::is_regular_file(path)) throwInput("scan file not found", path);
  const std::string ext = lowerExtension(path);
  if (ext == ".bin") {
    LidarScan scan = readKittiBin(path);
    scan.t_ns = stamp_ns;
    return scan;
  }
  pcl::PCLPointCloud2 cloud;
  int rc = -1;
  // PCL's readers also throw standard exceptions on malformed files (std::out_of_range on a header
  // line without its value, fuzz_pcd): those refuse the file, like a negative return.
  try {
    if (ext == ".pcd") {
      checkPcdHeader(path);
      pcl::PCDReader reader;
      // PCL 1.13 dereferences a header without FIELDS (an empty or cut-off file): refuse it first.
      Eigen::Vector4f origin;
      Eigen::Quaternionf orientation;
      int version = 0, data_type = 0;
      unsigned int data_idx = 0;
      if (reader.readHeader(path, cloud, origin, orientation, version, data_type, data_idx) < 0 ||
          cloud.fields.empty())
        throwInput("PCD header incomplete (empty or cut-off file: no FIELDS / DATA)", path);
      rc = reader.read(path, cloud);
    } else if (ext == ".ply") {
      checkPlyHeader(path);
      pcl::PLYReader reader;
      rc = reader.read(path, cloud);
    } else {
      throwInput("unknown scan extension '" + ext + "' (want .pcd, .ply or .bin)", path);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throwInput(std::string("PCL could not parse the scan (") + e.what() + ")", path);
  }
  if (rc < 0) throwInput("PCL could not parse the scan", path);
  return fromCloud2(cloud, stamp_ns, path);
}

std::vector<std::string> listScans(const std::string& folder) {
  if (!std::filesystem::is_directory(folder)) throwInput("scan folder not found", folder);
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = lowerExtension(e.path().string());
    if (ext == ".pcd" || ext == ".ply" || ext == ".bin") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throwInput("no .pcd, .ply or .bin scans in folder", folder);
  return out;
}

}  // namespace strata::datasets
