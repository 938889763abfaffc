#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/camera/eqvio_tracks.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::camera {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double toDouble(const std::string& s, const std::string& what, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError("bad " + what + " '" + s + "', " + where);
  return v;
}

/// A frame index or landmark id: a whole number in [0, INT_MAX] (fuzz_eqvio_tracks: 1e300 was cast).
int toIndex(const std::string& s, const std::string& what, const std::string& where) {
  const double v = toDouble(s, what, where);
  if (!(v >= 0.0 && v <= std::numeric_limits<int>::max() && v == std::floor(v)))
    throw InputError("bad " + what + " '" + s + "' (a whole number >= 0), " + where);
  return static_cast<int>(v);
}

/// Seconds with 17 significant digits → ns, rounded to the microsecond the file resolves; within
/// the int64 ns range (±292 years).
std::int64_t secondsToNs(double t, const std::string& where) {
  if (!(std::abs(t) < 9.2e9)) throw InputError("t_abs " + std::to_string(t) + " s out of range, " + where);
  return static_cast<std::int64_t>(std::llround(t * 1e6)) * 1000;
}

}  // namespace

EqvioTracks readEqvioTracks(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open feature-track file, " + path);
  std::string line;
  int line_no = 0;
  std::map<std::string, double> meta;
  std::map<int, TrackFrame> frames;
  std::vector<ImuSample> imu;
  datasets::StampOrder imu_order;  // repeated IMU stamps: the first row kept, with a warning
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) continue;  // header
    const std::string where = path + ":" + std::to_string(line_no);
    const auto f = splitCsv(line);
    if (f.empty() || f[0].empty()) continue;
    if (f.size() < 22) throw InputError("row has " + std::to_string(f.size()) + " fields, expected 22" + ", " + where);
    if (f[0] == "meta") {
      const std::string& key = f[20];
      if (key.rfind("camera_", 0) == 0 || key.rfind("T_ci_", 0) == 0 || key == "eqf.measurement_noise_variance_px")
        meta[key] = toDouble(f[21], key, where);
    } else if (f[0] == "imu") {
      ImuSample m;
      m.t_ns = secondsToNs(toDouble(f[1], "t_abs", where), where);
      for (int i = 0; i < 3; ++i) {
        m.gyro[i] = toDouble(f[6 + i], "gyro", where);
        m.accel[i] = toDouble(f[9 + i], "accel", where);
      }
      if (imu_order.keep(m.t_ns, where)) imu.push_back(m);
    } else if (f[0] == "vision_feature") {
      const int frame = toIndex(f[4], "frame_idx", where);
      const int id = toIndex(f[5], "landmark_id", where);
      const std::int64_t stamp = secondsToNs(toDouble(f[1], "t_abs", where), where);
      const Eigen::Vector2d m(toDouble(f[18], "u_norm", where), toDouble(f[19], "v_norm", where));
      auto [it, inserted] = frames.try_emplace(frame, TrackFrame{frame, stamp, {}});
      if (!inserted && it->second.t_ns != stamp)
        throw InputError("frame " + std::to_string(frame) + " has two time stamps" + ", " + where);
      it->second.features.push_back({id, m});
    }
  }
  auto need = [&](const char* key) {
    auto it = meta.find(key);
    if (it == meta.end()) throw InputError(std::string("meta key ") + key + " missing" + ", " + path);
    return it->second;
  };
  EqvioTracks t;
  t.intrinsics = {need("camera_fx"), need("camera_fy"), need("camera_cx"), need("camera_cy")};
  if (!(t.intrinsics.fx > 0.0 && t.intrinsics.fy > 0.0))
    throw InputError("meta camera_fx and camera_fy must be > 0, " + path);
  const Eigen::Quaterniond q = datasets::checkedQuaternion(need("T_ci_qw"), need("T_ci_qx"), need("T_ci_qy"),
                                                           need("T_ci_qz"), path + ", meta T_ci_q");
  t.T_B_C = SE3(q, Vector3(need("T_ci_tx"), need("T_ci_ty"), need("T_ci_tz")));
  if (meta.count("eqf.measurement_noise_variance_px")) {
    const double variance = meta["eqf.measurement_noise_variance_px"];
    if (!(variance > 0.0)) throw InputError("meta eqf.measurement_noise_variance_px must be > 0, " + path);
    t.pixel_noise_sigma = std::sqrt(variance);
  }
  for (auto& [i, fr] : frames) {
    if (!t.frames.empty() && fr.t_ns <= t.frames.back().t_ns)
      throw InputError("frame " + std::to_string(i) + " is not later than frame " + std::to_string(t.frames.back().index) + ", " + path);
    t.frames.push_back(std::move(fr));
  }
  if (t.frames.empty()) throw InputError("no vision_feature rows, " + path);
  t.imu = std::move(imu);
  return t;
}

bool interpolatePose(const datasets::Trajectory& traj, std::int64_t t, SE3& out, std::int64_t max_gap_ns) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t,
                             [](const datasets::StampedPose& p, std::int64_t s) { return p.t_ns < s; });
  if (it == traj.end()) return false;
  if (it->t_ns == t) {
    out = it->T_W_B;
    return true;
  }
  if (it == traj.begin()) return false;
  const auto& b = *it;
  const auto& a = *(it - 1);
  if (b.t_ns - a.t_ns > max_gap_ns) return false;
  const double s = double(t - a.t_ns) / double(b.t_ns - a.t_ns);
  out = interpolate(a.T_W_B, b.T_W_B, s);
  return true;
}

}  // namespace strata::camera
