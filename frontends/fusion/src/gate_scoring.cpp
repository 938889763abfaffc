#include <cmath>
#include <limits>
#include <stdexcept>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/gate_scoring.hpp>

namespace strata::fusion {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = M_PI / 180.0;
// A stamp farther than this from every ground-truth state is not scored (the simulator writes
// the truth at every IMU sample, 5 ms apart).
constexpr std::int64_t kMaxTruthGapNs = 50'000'000;

std::size_t idx(DirectionClass c) { return static_cast<std::size_t>(c); }

// Angle (rad) between u and the span of `dirs` (π/2 when empty). Directions within 5° of the
// span of those before them add no dimension (the gate's two signals often flag the same one).
double angleToSpan(const Vector6& u, const std::vector<Vector6>& dirs) {
  std::vector<Vector6> basis;
  for (const Vector6& d : dirs) {
    Vector6 r = d.normalized();
    for (const Vector6& b : basis) r -= b.dot(r) * b;
    if (r.norm() > std::sin(5.0 * kDeg)) basis.push_back(r.normalized());
  }
  double c = 0.0;
  for (const Vector6& b : basis) c += std::pow(b.dot(u), 2);
  return std::acos(std::min(1.0, std::sqrt(c) / u.norm()));
}

double angleToAxis(const Vector3& v, const Vector3& axis) {
  return std::acos(std::min(1.0, std::abs(v.normalized().dot(axis.normalized()))));
}
}  // namespace

std::string toString(DirectionClass c) {
  switch (c) {
    case DirectionClass::kVertical:
      return "vertical";
    case DirectionClass::kHorizontal:
      return "horizontal";
    case DirectionClass::kYaw:
      return "yaw";
    case DirectionClass::kTilt:
      return "tilt";
  }
  return "?";
}

double Confusion::recall() const { return positives() ? static_cast<double>(tp) / positives() : kNaN; }
double Confusion::falsePositiveRate() const {
  return negatives() ? static_cast<double>(fp) / negatives() : kNaN;
}

DirectionClass classify(const Vector6& u, const SO3& R_W_B) {
  const bool translation = u.tail<3>().norm() >= u.head<3>().norm();
  const Vector3 w = R_W_B * (translation ? u.tail<3>() : u.head<3>()).normalized();
  const bool vertical = std::abs(w.z()) >= std::cos(45.0 * kDeg);
  if (translation) return vertical ? DirectionClass::kVertical : DirectionClass::kHorizontal;
  return vertical ? DirectionClass::kYaw : DirectionClass::kTilt;
}

std::vector<BodyNullDirection> bodyNullSpace(const datasets::sim::Scenario& scenario, const SE3& T_W_B,
                                             const SE3& T_B_L, const datasets::sim::SensorReach& reach) {
  if (!scenario.unobservable)
    throw std::invalid_argument("scoreGate: scenario '" + scenario.name + "' has no null space");
  const SO3 R_B_W = T_W_B.rotation().inverse();
  std::vector<BodyNullDirection> out;
  for (const datasets::sim::NullDirection& n : scenario.unobservable(T_W_B * T_B_L, reach)) {
    Vector6 u = Vector6::Zero();
    if (n.kind == datasets::sim::NullDirection::Kind::kTranslation) {
      u.tail<3>() = R_B_W * n.direction;
    } else {
      // Rotation about the axis (a, ω): the body origin t moves with (a − t) × ω.
      u.head<3>() = R_B_W * n.direction;
      u.tail<3>() = R_B_W * (n.point - T_W_B.translation()).cross(n.direction);
    }
    u.normalize();
    const DirectionClass c =
        n.kind == datasets::sim::NullDirection::Kind::kRotation
            ? (std::abs(n.direction.z()) >= std::cos(45.0 * kDeg) ? DirectionClass::kYaw
                                                                  : DirectionClass::kTilt)
            : classify(u, T_W_B.rotation());
    out.push_back({u, c});
  }
  return out;
}

GateScore scoreGate(const std::vector<GateRecord>& log, const datasets::GroundTruth& truth, const SE3& T_B_L,
                    const datasets::sim::Scenario& scenario, const datasets::sim::SensorReach& reach,
                    const ScoreParams& params) {
  GateScore score;
  const double tol = params.match_deg * kDeg;
  for (const GateRecord& r : log) {
    if (r.source != params.source) continue;
    const datasets::GroundTruthState* g = nearestTruth(truth, r.stamp_ns);
    // A verdict without information (failed registration) says nothing about directions.
    const bool verdict_only =
        r.health && *r.health != Health::kHealthy && r.withheld.empty() && r.outcome == GateOutcome::kReject;
    if (!g || std::llabs(g->t_ns - r.stamp_ns) > kMaxTruthGapNs || verdict_only) {
      ++score.skipped;
      continue;
    }
    const SE3 T_W_B = g->T_W_B();
    const std::vector<BodyNullDirection> free = bodyNullSpace(scenario, T_W_B, T_B_L, reach);
    std::vector<Vector6> free_dirs;
    for (const auto& f : free) free_dirs.push_back(f.tangent);

    ScoredDecision d;
    d.stamp_ns = r.stamp_ns;
    d.outcome = r.outcome;
    d.vertical_angle_deg = d.lidar_axis_angle_deg = kNaN;
    std::array<bool, kDirectionClasses> false_flag{};
    const Vector3 lidar_z_W = (T_W_B * T_B_L).rotation() * Vector3::UnitZ();
    for (const Vector6& w : r.withheld) {
      const DirectionClass c = classify(w, T_W_B.rotation());
      d.withheld[idx(c)] = true;
      if (angleToSpan(w, free_dirs) > tol) false_flag[idx(c)] = true;
      if (w.tail<3>().norm() >= w.head<3>().norm()) {
        const Vector3 t_W = T_W_B.rotation() * w.tail<3>();
        const double a = angleToAxis(t_W, Vector3::UnitZ()) / kDeg, b = angleToAxis(t_W, lidar_z_W) / kDeg;
        if (std::isnan(d.vertical_angle_deg) || a < d.vertical_angle_deg) {
          d.vertical_angle_deg = a;
          d.lidar_axis_angle_deg = b;
        }
      }
    }
    for (const auto& f : free) d.truth[idx(f.cls)] = true;
    for (int k = 0; k < kDirectionClasses; ++k) {
      Confusion& m = score.per_class[static_cast<std::size_t>(k)];
      const auto c = static_cast<std::size_t>(k);
      if (d.truth[c]) {
        bool found = true;
        for (const auto& f : free)
          if (idx(f.cls) == c && angleToSpan(f.tangent, r.withheld) > tol) found = false;
        found ? ++m.tp : ++m.fn;
        d.correct[c] = found;
      } else {
        false_flag[c] ? ++m.fp : ++m.tn;
        d.correct[c] = !false_flag[c];
      }
    }
    const bool degenerate = !free.empty(), flagged = !r.withheld.empty() || r.outcome == GateOutcome::kReject;
    if (degenerate)
      flagged ? ++score.decisions.tp : ++score.decisions.fn;
    else
      flagged ? ++score.decisions.fp : ++score.decisions.tn;
    if (!score.scored.empty())
      for (std::size_t c = 0; c < kDirectionClasses; ++c)
        score.transitions[c] += score.scored.back().withheld[c] != d.withheld[c];
    score.scored.push_back(d);
  }
  return score;
}

}  // namespace strata::fusion
