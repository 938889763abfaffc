#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/camera/eqvio_tracks.hpp>

namespace strata::frontends {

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

/// Seconds with 17 significant digits → ns, rounded to the microsecond the file resolves.
std::int64_t secondsToNs(double t) { return static_cast<std::int64_t>(std::llround(t * 1e6)) * 1000; }

}  // namespace

EqvioTracks readEqvioTracks(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open feature-track file, " + path);
  std::string line;
  int line_no = 0;
  std::map<std::string, double> meta;
  std::map<int, TrackFrame> frames;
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
    } else if (f[0] == "vision_feature") {
      const int frame = static_cast<int>(toDouble(f[4], "frame_idx", where));
      const int id = static_cast<int>(toDouble(f[5], "landmark_id", where));
      const std::int64_t stamp = secondsToNs(toDouble(f[1], "t_abs", where));
      const Eigen::Vector2d m(toDouble(f[18], "u_norm", where), toDouble(f[19], "v_norm", where));
      auto [it, inserted] = frames.try_emplace(frame, TrackFrame{frame, stamp, {}});
      if (!inserted && it->second.stamp_ns != stamp)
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
  t.intrinsics.validate("readEqvioTracks");
  const Eigen::Quaterniond q(need("T_ci_qw"), need("T_ci_qx"), need("T_ci_qy"), need("T_ci_qz"));
  t.T_B_C = SE3(q, Vector3(need("T_ci_tx"), need("T_ci_ty"), need("T_ci_tz")));
  if (meta.count("eqf.measurement_noise_variance_px")) t.pixel_noise_sigma = std::sqrt(meta["eqf.measurement_noise_variance_px"]);
  for (auto& [i, fr] : frames) {
    if (!t.frames.empty() && fr.stamp_ns <= t.frames.back().stamp_ns)
      throw InputError("frame " + std::to_string(i) + " is not later than frame " + std::to_string(t.frames.back().index) + ", " + path);
    t.frames.push_back(std::move(fr));
  }
  if (t.frames.empty()) throw InputError("no vision_feature rows, " + path);
  return t;
}

std::vector<StampedPose> readOpenVinsGroundTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open ground-truth file, " + path);
  std::string line;
  int line_no = 0;
  std::vector<StampedPose> out;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    const auto f = splitCsv(line);
    if (f.size() < 8) throw InputError("row has " + std::to_string(f.size()) + " fields, expected at least 8" + ", " + where);
    char* end = nullptr;
    const long long ns = std::strtoll(f[0].c_str(), &end, 10);
    if (end == f[0].c_str()) throw InputError("bad time stamp '" + f[0] + "'" + ", " + where);
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = toDouble(f[i + 1], "pose field", where);
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-2) throw InputError("quaternion norm " + std::to_string(q.norm()) + " is not 1" + ", " + where);
    if (!out.empty() && ns <= out.back().stamp_ns)
      throw InputError("time stamp " + std::to_string(ns) + " ns is not after " + std::to_string(out.back().stamp_ns) + " ns" + ", " + where);
    out.push_back({ns, SE3(q, Vector3(v[0], v[1], v[2]))});
  }
  if (out.empty()) throw InputError("no poses, " + path);
  return out;
}

bool interpolatePose(const std::vector<StampedPose>& traj, std::int64_t t, SE3& out, std::int64_t max_gap_ns) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t, [](const StampedPose& p, std::int64_t s) { return p.stamp_ns < s; });
  if (it == traj.end()) return false;
  if (it->stamp_ns == t) {
    out = it->T_W_B;
    return true;
  }
  if (it == traj.begin()) return false;
  const auto& b = *it;
  const auto& a = *(it - 1);
  if (b.stamp_ns - a.stamp_ns > max_gap_ns) return false;
  const double s = double(t - a.stamp_ns) / double(b.stamp_ns - a.stamp_ns);
  out = interpolate(a.T_W_B, b.T_W_B, s);
  return true;
}

}  // namespace strata::frontends
