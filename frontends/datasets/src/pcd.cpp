#include <cstring>
#include <fstream>
#include <sstream>
#include <strata/frontends/datasets/pcd.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets {

void writePcd(const std::string& path, const std::vector<LidarPoint>& points) {
  std::ofstream o(path, std::ios::binary);
  if (!o) throw std::runtime_error("cannot write file " + path);
  o << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring t\n"
    << "SIZE 4 4 4 4 2 4\nTYPE F F F F U U\nCOUNT 1 1 1 1 1 1\nWIDTH " << points.size() << "\nHEIGHT 1\n"
    << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size() << "\nDATA binary\n";
  std::vector<char> buf(points.size() * 22);
  char* b = buf.data();
  for (const auto& p : points) {
    std::memcpy(b, p.p.data(), 12);
    std::memcpy(b + 12, &p.intensity, 4);
    std::memcpy(b + 16, &p.ring, 2);
    std::memcpy(b + 18, &p.t_offset_ns, 4);
    b += 22;
  }
  o.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

namespace {
struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  int offset = 0;
};

double readValue(const char* b, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, b, 4); return v; }
      if (f.size == 8) { double v; std::memcpy(&v, b, 8); return v; }
      break;
    case 'U':
      if (f.size == 1) { std::uint8_t v; std::memcpy(&v, b, 1); return v; }
      if (f.size == 2) { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      if (f.size == 4) { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      if (f.size == 8) { std::uint64_t v; std::memcpy(&v, b, 8); return static_cast<double>(v); }
      break;
    case 'I':
      if (f.size == 1) { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      if (f.size == 2) { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      if (f.size == 4) { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      if (f.size == 8) { std::int64_t v; std::memcpy(&v, b, 8); return static_cast<double>(v); }
      break;
  }
  return 0.0;
}
}  // namespace

LidarScan readPcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInput("cannot open file", path);
  std::vector<Field> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  long points = -1, width = -1, height = 1;
  std::string data, line;
  int line_no = 0;
  while (data.empty() && std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto f = splitFields(line, false);
    if (f.empty()) continue;
    const std::string& key = f[0];
    if (f.size() < 2) throwInput("PCD header entry '" + key + "' has no value", where);
    auto ints = [&](std::vector<int>& out) {
      for (std::size_t i = 1; i < f.size(); ++i) out.push_back(static_cast<int>(parseInt64(f[i], key, where)));
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      for (std::size_t i = 1; i < f.size(); ++i) fields.push_back({f[i]});
    } else if (key == "SIZE") {
      ints(sizes);
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i < f.size(); ++i) {
        if (f[i].size() != 1 || std::string("FUI").find(f[i][0]) == std::string::npos) throwInput("unknown TYPE '" + f[i] + "'", where);
        types.push_back(f[i][0]);
      }
    } else if (key == "COUNT") {
      ints(counts);
    } else if (key == "WIDTH") {
      width = parseInt64(f[1], key, where);
    } else if (key == "HEIGHT") {
      height = parseInt64(f[1], key, where);
    } else if (key == "POINTS") {
      points = parseInt64(f[1], key, where);
    } else if (key == "DATA") {
      if (f.size() != 2 || (f[1] != "ascii" && f[1] != "binary"))
        throwInput("DATA must be ascii or binary (binary_compressed is not supported)", where);
      data = f[1];
    } else {
      throwInput("unknown PCD header entry '" + key + "'", where);
    }
  }
  if (data.empty()) throwInput("no DATA line in the PCD header", path);
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    throwInput("FIELDS, SIZE, TYPE and COUNT have different lengths", path);
  if (points < 0) points = width * height;
  if (points < 0 || points != width * height) throwInput("POINTS does not equal WIDTH × HEIGHT", path);
  int stride = 0;
  int ix = -1, iy = -1, iz = -1, ii = -1, ir = -1, it = -1;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    Field& fd = fields[k];
    fd.size = sizes[k];
    fd.type = types[k];
    fd.count = counts[k];
    fd.offset = stride;
    if (fd.type == 'F' ? (fd.size != 4 && fd.size != 8) : (fd.size != 1 && fd.size != 2 && fd.size != 4 && fd.size != 8))
      throwInput("field '" + fd.name + "' has an unsupported SIZE " + std::to_string(fd.size), path);
    stride += fd.size * fd.count;
    const int idx = static_cast<int>(k);
    if (fd.name == "x") ix = idx;
    if (fd.name == "y") iy = idx;
    if (fd.name == "z") iz = idx;
    if (fd.name == "intensity") ii = idx;
    if (fd.name == "ring") ir = idx;
    if (fd.name == "t" || fd.name == "time") it = idx;
  }
  if (ix < 0 || iy < 0 || iz < 0) throwInput("PCD needs fields x, y, z", path);
  LidarScan scan;
  scan.has_time = it >= 0;
  scan.has_ring = ir >= 0;
  scan.points.resize(static_cast<std::size_t>(points));
  // "time" (Velodyne) is float seconds, "t" (Ouster) integer ns.
  const double time_scale = it >= 0 && fields[static_cast<std::size_t>(it)].name == "time" ? 1e9 : 1.0;
  std::vector<double> v(fields.size());
  std::vector<char> row(static_cast<std::size_t>(stride));
  for (long n = 0; n < points; ++n) {
    if (data == "binary") {
      if (!in.read(row.data(), stride)) throwInput("binary data truncated at point " + std::to_string(n) + " of " + std::to_string(points), path);
      for (std::size_t k = 0; k < fields.size(); ++k) v[k] = readValue(row.data() + fields[k].offset, fields[k]);
    } else {
      if (!std::getline(in, line)) throwInput("ascii data truncated at point " + std::to_string(n), path);
      ++line_no;
      const std::string where = path + ":" + std::to_string(line_no);
      const auto f = splitFields(line, false);
      std::size_t col = 0;
      for (std::size_t k = 0; k < fields.size(); ++k) {
        if (col + static_cast<std::size_t>(fields[k].count) > f.size()) throwInput("too few values on the line", where);
        v[k] = parseDouble(f[col], fields[k].name, where);
        col += static_cast<std::size_t>(fields[k].count);
      }
    }
    LidarPoint& p = scan.points[static_cast<std::size_t>(n)];
    p.p = Eigen::Vector3f(static_cast<float>(v[static_cast<std::size_t>(ix)]), static_cast<float>(v[static_cast<std::size_t>(iy)]),
                          static_cast<float>(v[static_cast<std::size_t>(iz)]));
    if (ii >= 0) p.intensity = static_cast<float>(v[static_cast<std::size_t>(ii)]);
    if (ir >= 0) p.ring = static_cast<std::uint16_t>(v[static_cast<std::size_t>(ir)]);
    if (it >= 0) {
      const double t = v[static_cast<std::size_t>(it)] * time_scale;
      if (!(t >= 0.0 && t < 4.2e9)) throwInput("point " + std::to_string(n) + " has a time offset outside [0, 4.2 s]", path);
      p.t_offset_ns = static_cast<std::uint32_t>(t + 0.5);
    }
  }
  return scan;
}

}  // namespace strata::datasets
