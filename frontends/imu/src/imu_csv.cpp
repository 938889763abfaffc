#include <cmath>
#include <fstream>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/imu/imu_csv.hpp>

namespace strata::frontends {

namespace {
std::string where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

/// Splits on commas and whitespace.
std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',' || c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

double parseDouble(const std::string& s, const std::string& at, const char* what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v))
    throw InputError("invalid " + std::string(what) + " '" + s + "', " + at);
  return v;
}

/// ns integer, or seconds with a decimal point (exactly, without going through double, whose
/// spacing at 1.4e9 s is 238 ns) or an exponent (through double).
std::int64_t parseStamp(const std::string& s, const std::string& at) {
  if (s.find_first_of("eE") != std::string::npos) return std::llround(parseDouble(s, at, "timestamp") * 1e9);
  if (s.find('.') != std::string::npos) return datasets::parseSecondsToNs(s, at);
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size()) throw InputError("invalid timestamp '" + s + "', " + at);
  return v;
}

std::ifstream openOrThrow(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open file, " + path);
  return in;
}
}  // namespace

std::vector<ImuSample> readEurocImuCsv(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  std::vector<ImuSample> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = splitFields(line);
    const std::string at = where(path, n);
    if (f.size() != 7)
      throw InputError("expected 7 columns (t, w, a), got " + std::to_string(f.size()) + ", " + at);
    ImuSample s;
    s.t_ns = parseStamp(f[0], at);
    for (int i = 0; i < 3; ++i) {
      s.gyro(i) = parseDouble(f[1 + i], at, "angular rate");
      s.accel(i) = parseDouble(f[4 + i], at, "acceleration");
    }
    if (!out.empty() && s.t_ns <= out.back().t_ns)
      throw InputError("imu timestamps are not strictly increasing (" + std::to_string(s.t_ns) +
                       " ns after " + std::to_string(out.back().t_ns) + " ns), " + at);
    out.push_back(s);
  }
  if (out.empty()) throw InputError("no imu samples, " + path);
  return out;
}

GroundTruth readGroundTruthCsv(const std::string& path) {
  std::ifstream in = openOrThrow(path);
  GroundTruth gt;
  std::string line;
  int n = 0;
  std::size_t columns = 0;
  gt.layout = "pose-only";
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0]))) {
      if (line.find("p_RS_R_x") != std::string::npos)
        gt.layout = "euroc";
      else if (line.find("px") != std::string::npos)
        gt.layout = "openvins";
      continue;
    }
    const auto f = splitFields(line);
    const std::string at = where(path, n);
    if (columns == 0) {
      columns = f.size();
      if (columns != 8 && columns != 11 && columns != 17)
        throw InputError("expected 8, 11 or 17 columns (t p q [v] [bg ba]), got " + std::to_string(columns) +
                         ", " + at);
    } else if (f.size() != columns) {
      throw InputError("expected " + std::to_string(columns) + " columns like the first row, got " +
                       std::to_string(f.size()) + ", " + at);
    }
    GroundTruthState s;
    s.t_ns = parseStamp(f[0], at);
    Vector3 p;
    for (int i = 0; i < 3; ++i) p(i) = parseDouble(f[1 + i], at, "position");
    const Eigen::Quaterniond q(parseDouble(f[4], at, "quaternion"), parseDouble(f[5], at, "quaternion"),
                               parseDouble(f[6], at, "quaternion"), parseDouble(f[7], at, "quaternion"));
    if (q.norm() < 1e-6) throw InputError("zero quaternion, " + at);
    s.state.pose = SE3(q, p);
    if (columns >= 11)
      for (int i = 0; i < 3; ++i) s.state.velocity(i) = parseDouble(f[8 + i], at, "velocity");
    if (columns == 17)
      for (int i = 0; i < 6; ++i) s.bias(i) = parseDouble(f[11 + i], at, "bias");
    if (!gt.states.empty() && s.t_ns <= gt.states.back().t_ns)
      throw InputError("ground-truth timestamps are not strictly increasing, " + at);
    gt.states.push_back(s);
  }
  if (gt.states.empty()) throw InputError("no ground-truth states, " + path);
  gt.has_velocity = columns >= 11;
  gt.has_bias = columns == 17;
  return gt;
}

}  // namespace strata::frontends
