#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <Eigen/Geometry>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>

namespace strata::datasets {

TrajectoryFormat parseTrajectoryFormat(const std::string& name) {
  if (name == "auto") return TrajectoryFormat::Auto;
  if (name == "tum") return TrajectoryFormat::Tum;
  if (name == "kitti") return TrajectoryFormat::Kitti;
  if (name == "euroc" || name == "openvins") return TrajectoryFormat::Euroc;
  throw InputError("unknown trajectory format '" + name + "' (auto, tum, kitti, euroc), --format");
}

Alignment parseAlignment(const std::string& name) {
  if (name == "none") return Alignment::None;
  if (name == "se3") return Alignment::SE3;
  if (name == "sim3") return Alignment::Sim3;
  if (name == "posyaw") return Alignment::PosYaw;
  throw InputError("unknown alignment '" + name + "' (se3, sim3, posyaw, none), --align");
}

const char* formatName(TrajectoryFormat f) {
  switch (f) {
    case TrajectoryFormat::Auto: return "auto";
    case TrajectoryFormat::Tum: return "tum";
    case TrajectoryFormat::Kitti: return "kitti";
    case TrajectoryFormat::Euroc: return "euroc";
  }
  return "?";
}

TrajectoryFormat detectTrajectoryFormat(const std::string& path) {
  LineReader reader(path);
  std::string line;
  if (!reader.next(line)) throwInput("file has no data lines", path);
  if (line.find(',') != std::string::npos) {
    const auto n = splitFields(line, true).size();
    if (n == 17 || n == 8) return TrajectoryFormat::Euroc;
    throwInput("comma-separated line with " + std::to_string(n) + " fields is no known trajectory format (EuRoC: 8 or 17)", reader.where());
  }
  const auto n = splitFields(line, false).size();
  if (n == 8) return TrajectoryFormat::Tum;
  if (n == 12) return TrajectoryFormat::Kitti;
  throwInput("line with " + std::to_string(n) + " fields is no known trajectory format (TUM: 8, KITTI: 12)", reader.where());
}

Trajectory readTrajectory(const std::string& path, TrajectoryFormat format) {
  if (format == TrajectoryFormat::Auto) format = detectTrajectoryFormat(path);
  switch (format) {
    case TrajectoryFormat::Tum: return readTum(path);
    case TrajectoryFormat::Kitti: return readKitti(path);
    case TrajectoryFormat::Euroc: return toTrajectory(readGroundTruthCsv(path).states);
    case TrajectoryFormat::Auto: break;
  }
  throw std::logic_error("unreachable");
}

namespace {
void checkSizes(const std::vector<Vector3>& a, const std::vector<Vector3>& b) {
  if (a.size() != b.size() || a.size() < 3)
    throw std::invalid_argument("alignment needs two equally long point lists of at least 3 points");
}
Eigen::Matrix3Xd columns(const std::vector<Vector3>& v) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}
}  // namespace

Similarity3 umeyamaAlignment(const std::vector<Vector3>& src, const std::vector<Vector3>& dst, bool with_scale) {
  checkSizes(src, dst);
  // Eigen::umeyama returns [[s·R, t], [0, 1]] (eqs. 40–42, with the reflection guard of eq. 39).
  const Eigen::Matrix4d M = Eigen::umeyama(columns(src), columns(dst), with_scale);
  if (!with_scale) return Similarity3(1.0, SO3(Matrix3(M.topLeftCorner<3, 3>())), M.topRightCorner<3, 1>());
  return Similarity3::fromMatrix(M);
}

// Rotation about z only: with centred points s_i, d_i, minimising Σ‖d_i − R_z(θ) s_i‖² maximises
// Σ d_i·R_z(θ) s_i = cos θ·Σ(sx dx + sy dy) + sin θ·Σ(sx dy − sy dx), so θ = atan2 of the two sums.
// (Not an Umeyama problem: the rotation is constrained to one axis.)
Similarity3 positionYawAlignment(const std::vector<Vector3>& src, const std::vector<Vector3>& dst) {
  checkSizes(src, dst);
  const Vector3 ms = columns(src).rowwise().mean(), md = columns(dst).rowwise().mean();
  double sin_sum = 0.0, cos_sum = 0.0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Vector3 s = src[i] - ms, d = dst[i] - md;
    sin_sum += s.x() * d.y() - s.y() * d.x();
    cos_sum += s.x() * d.x() + s.y() * d.y();
  }
  const SO3 R = SO3::exp(Vector3(0, 0, std::atan2(sin_sum, cos_sum)));
  return Similarity3(1.0, R, md - R * ms);
}

std::vector<std::pair<std::size_t, std::size_t>> associate(const Trajectory& gt, const Trajectory& est,
                                                            std::int64_t max_dt_ns, bool by_index) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  if (by_index) {
    for (std::size_t i = 0; i < std::min(gt.size(), est.size()); ++i) pairs.emplace_back(i, i);
    return pairs;
  }
  std::vector<std::int64_t> best_dt;
  for (std::size_t j = 0; j < est.size(); ++j) {
    const std::int64_t t = est[j].t_ns;
    auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const StampedPose& p, std::int64_t s) { return p.t_ns < s; });
    std::size_t best = gt.size();
    std::int64_t dt = max_dt_ns + 1;
    if (it != gt.end()) { best = static_cast<std::size_t>(it - gt.begin()); dt = it->t_ns - t; }
    if (it != gt.begin() && t - std::prev(it)->t_ns < dt) { best = static_cast<std::size_t>(std::prev(it) - gt.begin()); dt = t - std::prev(it)->t_ns; }
    if (best == gt.size() || dt > max_dt_ns) continue;
    // Both lists are time-ordered, so a reused ground-truth pose can only be the last one taken.
    if (!pairs.empty() && pairs.back().first == best) {
      if (dt < best_dt.back()) { pairs.back().second = j; best_dt.back() = dt; }
      continue;
    }
    pairs.emplace_back(best, j);
    best_dt.push_back(dt);
  }
  return pairs;
}

RelativePoseError kittiRelativePoseError(const std::vector<SE3>& gt, const std::vector<SE3>& est,
                                         std::vector<double> lengths_m, std::size_t step) {
  if (gt.size() != est.size()) throw std::invalid_argument("RPE needs matched pose lists of equal length");
  if (step == 0) step = 1;
  RelativePoseError out;
  std::vector<double> dist(gt.size(), 0.0);
  for (std::size_t i = 1; i < gt.size(); ++i) dist[i] = dist[i - 1] + (gt[i].translation() - gt[i - 1].translation()).norm();
  const double total = gt.empty() ? 0.0 : dist.back();
  if (lengths_m.empty() && total > 0.0)
    for (int k = 1; k <= 5; ++k) lengths_m.push_back(0.1 * k * total);
  out.lengths_m = lengths_m;
  double t_sum = 0.0, r_sum = 0.0;
  for (std::size_t i = 0; i < gt.size(); i += step) {
    for (const double L : lengths_m) {
      if (!(L > 0.0)) continue;
      const auto it = std::lower_bound(dist.begin() + static_cast<long>(i), dist.end(), dist[i] + L);
      if (it == dist.end()) continue;
      const std::size_t j = static_cast<std::size_t>(it - dist.begin());
      const SE3 E = (est[i].inverse() * est[j]).inverse() * (gt[i].inverse() * gt[j]);
      // Normalised by the segment's own ground-truth length (≥ L), not the nominal L as in the
      // devkit, which over-states errors when poses are sparse.
      const double length = dist[j] - dist[i];
      t_sum += E.translation().norm() / length;
      r_sum += E.rotation().log().norm() / length;
      ++out.segments;
    }
  }
  if (out.segments == 0) {
    out.trans_pct = out.rot_deg_per_m = std::nan("");
  } else {
    out.trans_pct = 100.0 * t_sum / static_cast<double>(out.segments);
    out.rot_deg_per_m = r_sum / static_cast<double>(out.segments) * 180.0 / M_PI;
  }
  return out;
}

EvaluationResult evaluateTrajectory(const Trajectory& gt, const Trajectory& est, const EvaluationOptions& o) {
  if (!(o.max_dt_s >= 0.0)) throw InputError("max-dt must be >= 0, --max-dt");
  const auto pairs = associate(gt, est, static_cast<std::int64_t>(std::llround(o.max_dt_s * 1e9)), o.associate_by_index);
  if (pairs.size() < 3)
    throw InputError("only " + std::to_string(pairs.size()) + " poses matched (need 3; stamps within " +
                     std::to_string(o.max_dt_s) + " s), ground truth vs estimate");
  EvaluationResult r;
  r.matched = pairs.size();
  r.by_index = o.associate_by_index;
  std::vector<Vector3> src, dst;
  for (const auto& [g, e] : pairs) {
    dst.push_back(gt[g].T_W_B.translation());
    src.push_back(est[e].T_W_B.translation());
  }
  switch (o.alignment) {
    case Alignment::None: break;
    case Alignment::SE3: r.alignment = umeyamaAlignment(src, dst, false); break;
    case Alignment::Sim3: r.alignment = umeyamaAlignment(src, dst, true); break;
    case Alignment::PosYaw: r.alignment = positionYawAlignment(src, dst); break;
  }
  double sq = 0.0, rot_sq = 0.0;
  for (const auto& [g, e] : pairs) {
    r.t_ns.push_back(gt[g].t_ns);
    r.gt.push_back(gt[g].T_W_B);
    r.est_aligned.push_back(r.alignment.transformPose(est[e].T_W_B));
    const double err = (r.est_aligned.back().translation() - r.gt.back().translation()).norm();
    r.position_error_m.push_back(err);
    sq += err * err;
    r.ate_mean_m += err;
    r.ate_max_m = std::max(r.ate_max_m, err);
    rot_sq += std::pow((r.gt.back().rotation().inverse() * r.est_aligned.back().rotation()).log().norm(), 2);
  }
  const double n = static_cast<double>(r.matched);
  r.ate_rmse_m = std::sqrt(sq / n);
  r.ate_mean_m /= n;
  r.ate_rot_rmse_deg = std::sqrt(rot_sq / n) * 180.0 / M_PI;
  std::vector<double> sorted = r.position_error_m;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  r.ate_median_m = sorted[sorted.size() / 2];
  r.rpe = kittiRelativePoseError(r.gt, r.est_aligned, o.rpe_lengths_m, o.rpe_step);
  return r;
}

DriftFromStart driftFromStart(const Trajectory& gt, const Trajectory& est, double max_dt_s) {
  if (!(max_dt_s >= 0.0)) throw InputError("max-dt must be >= 0, driftFromStart");
  const auto pairs = associate(gt, est, static_cast<std::int64_t>(std::llround(max_dt_s * 1e9)), false);
  if (pairs.empty())
    throw InputError("no estimated pose has a ground-truth pose within " + std::to_string(max_dt_s) +
                     " s, ground truth vs estimate");
  // T_W_B(gt, start) = A · T_W_B(est, start): the whole estimate moved by A.
  const SE3 A = gt[pairs.front().first].T_W_B * est[pairs.front().second].T_W_B.inverse();
  DriftFromStart d;
  d.matched = pairs.size();
  for (const auto& [g, e] : pairs) {
    const Vector3 err = A * est[e].T_W_B.translation() - gt[g].T_W_B.translation();
    d.max_horizontal_m = std::max(d.max_horizontal_m, err.head<2>().norm());
    d.max_vertical_m = std::max(d.max_vertical_m, std::abs(err.z()));
    d.final_m = err.norm();
    d.final_horizontal_m = err.head<2>().norm();
  }
  return d;
}

}  // namespace strata::datasets
