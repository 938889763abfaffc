#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <strata/frontends/datasets/sim_trajectory.hpp>

namespace strata::datasets::sim {
namespace {

// m-th derivative of the cardinal B-spline of degree p (support [0, p+1]):
// N⁽ᵐ⁾(x) = 1/(p−m)! Σₖ (−1)ᵏ C(p+1, k) (x − k)₊^(p−m)   (de Boor, "A Practical Guide to Splines").
double cardinal(double x, int p, int m) {
  if (x <= 0.0 || x >= p + 1) return 0.0;
  double sum = 0.0, binom = 1.0;
  for (int k = 0; k <= p + 1; ++k) {
    if (k > 0) binom = binom * (p + 2 - k) / k;
    const double y = x - k;
    if (y <= 0.0) break;
    sum += (k % 2 ? -1.0 : 1.0) * binom * std::pow(y, p - m);
  }
  double fact = 1.0;
  for (int i = 2; i <= p - m; ++i) fact *= i;
  return sum / fact;
}

}  // namespace

SplineTrajectory::SplineTrajectory(const std::vector<Vector3>& wp, double duration_s, double spacing,
                                   double rest_s)
    : duration_(duration_s), rest_(rest_s) {
  if (wp.size() < 2) throw std::invalid_argument("a trajectory needs at least 2 waypoints");
  if (!(duration_s > 0.0) || !(spacing > 0.0))
    throw std::invalid_argument("duration and control spacing must be > 0");
  if (!(rest_s >= 0.0)) throw std::invalid_argument("rest must be >= 0");
  // Resample the polyline at equal arc length; the heading of each sample is its segment's
  // horizontal direction (held through vertical segments), unwrapped.
  std::vector<Vector3> pts;
  std::vector<double> yaw;
  double heading = 0.0;
  bool have_heading = false;
  for (std::size_t i = 0; i + 1 < wp.size(); ++i) {
    const Vector3 d = wp[i + 1] - wp[i];
    const double len = d.norm();
    if (len <= 0.0) continue;
    if (d.head<2>().norm() > 0.3 * len) {
      double h = std::atan2(d.y(), d.x());
      if (have_heading) h = heading + std::remainder(h - heading, 2.0 * M_PI);
      heading = h;
      if (!have_heading)
        for (auto& y : yaw) y = heading;
      have_heading = true;
    }
    const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int k = 0; k < n; ++k) {
      pts.push_back(wp[i] + d * (static_cast<double>(k) / n));
      yaw.push_back(heading);
    }
  }
  pts.push_back(wp.back());
  yaw.push_back(heading);
  // At rest at both ends: kDegree extra copies of the first and last control points.
  for (int k = 0; k < kDegree; ++k) {
    position_.push_back(pts.front());
    yaw_.push_back(yaw.front());
  }
  position_.insert(position_.end(), pts.begin(), pts.end());
  yaw_.insert(yaw_.end(), yaw.begin(), yaw.end());
  for (int k = 0; k < kDegree; ++k) {
    position_.push_back(pts.back());
    yaw_.push_back(yaw.back());
  }
  // Valid parameter range u ∈ [p, m]: m − p segments of dt each.
  dt_ = duration_ / static_cast<double>(position_.size() - kDegree);
}

template <typename V>
void SplineTrajectory::evaluate(const std::vector<V>& c, double t, int order, V* out) const {
  t = std::clamp(t - rest_, 0.0, duration_);  // flight time: the pose of t = 0 during the rest
  const double u = kDegree + t / dt_;
  const int last = std::min(static_cast<int>(c.size()) - 1, static_cast<int>(std::floor(u)));
  for (int m = 0; m <= order; ++m) out[m] = c[0] * 0.0;
  for (int i = std::max(0, last - kDegree); i <= last; ++i) {
    for (int m = 0; m <= order; ++m)
      out[m] += c[static_cast<std::size_t>(i)] * (cardinal(u - i, kDegree, m) / std::pow(dt_, m));
  }
}

SO3 SplineTrajectory::attitude(const Vector3& a, double yaw) const {
  const Vector3 zb = (a + Vector3(0, 0, kGravity)).normalized();
  const Vector3 xc(std::cos(yaw), std::sin(yaw), 0.0);
  const Vector3 yb = zb.cross(xc).normalized();
  Matrix3 R;
  R.col(0) = yb.cross(zb);
  R.col(1) = yb;
  R.col(2) = zb;
  return SO3(R);
}

SE3 SplineTrajectory::pose(double t) const {
  Vector3 p[3];
  double y[1];
  evaluate(position_, t, 2, p);
  evaluate(yaw_, t, 0, y);
  return SE3(attitude(p[2], y[0]), p[0]);
}

KinematicState SplineTrajectory::state(double t) const {
  Vector3 p[3];
  double y[1];
  evaluate(position_, t, 2, p);
  evaluate(yaw_, t, 0, y);
  KinematicState s;
  const SO3 R = attitude(p[2], y[0]);
  s.T_W_B = SE3(R, p[0]);
  s.v_W = p[1];
  s.a_W = p[2];
  s.specific_force_B = R.inverse() * (p[2] + Vector3(0, 0, kGravity));
  // ω_B = Log(R(t−h)ᵀ R(t+h)) / 2h: the attitude map is smooth, central differences are accurate to
  // O(h²) ≈ 1e-10 rad/s here. Near the ends, one-sided inside the valid range.
  const double h = 1e-5;
  const double t0 = std::clamp(t - h, 0.0, duration()), t1 = std::clamp(t + h, 0.0, duration());
  auto R_at = [&](double tt) {
    Vector3 q[3];
    double yy[1];
    evaluate(position_, tt, 2, q);
    evaluate(yaw_, tt, 0, yy);
    return attitude(q[2], yy[0]);
  };
  if (t1 > t0) s.omega_B = (R_at(t0).inverse() * R_at(t1)).log() / (t1 - t0);
  return s;
}

double SplineTrajectory::maxSpeed() const {
  double v = 0.0;
  for (double t = rest_; t <= duration(); t += 0.05) {
    Vector3 p[2];
    evaluate(position_, t, 1, p);
    v = std::max(v, p[1].norm());
  }
  return v;
}

}  // namespace strata::datasets::sim
