#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <strata/core/errors.hpp>
#include <strata/core/factor_gate.hpp>

namespace strata {

std::string toString(Health h) {
  switch (h) {
    case Health::kHealthy:
      return "healthy";
    case Health::kDegraded:
      return "degraded";
    case Health::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string toString(GateOutcome o) {
  switch (o) {
    case GateOutcome::kAccept:
      return "accept";
    case GateOutcome::kPartial:
      return "partial";
    case GateOutcome::kReject:
      return "reject";
  }
  return "unknown";
}

FactorGate::FactorGate(GatePolicy policy) : policy_(std::move(policy)) {
  const GatePolicy& p = policy_;
  if (p.condition_enter > 0.0 && !(p.condition_leave > 0.0 && p.condition_leave <= p.condition_enter))
    throw std::invalid_argument("FactorGate: need 0 < condition_leave <= condition_enter");
  if (p.min_eigenvalue_enter > 0.0 && !(p.min_eigenvalue_leave >= p.min_eigenvalue_enter))
    throw std::invalid_argument("FactorGate: need min_eigenvalue_leave >= min_eigenvalue_enter");
  if (!(p.localizability_leave_ratio >= 1.0))
    throw std::invalid_argument("FactorGate: localizability_leave_ratio must be >= 1");
  if (p.min_dwell < 1) throw std::invalid_argument("FactorGate: min_dwell must be >= 1");
  if (p.min_kept_directions < 1 || p.min_kept_directions > 6)
    throw std::invalid_argument("FactorGate: min_kept_directions must be in [1, 6]");
}

bool FactorGate::updateSlot(Slot& s, bool enter, bool clear) const {
  if (enter) {
    s.flagged = true;
    s.clear_streak = 0;
  } else if (s.flagged) {
    s.clear_streak = clear ? s.clear_streak + 1 : 0;
    if (s.clear_streak >= policy_.min_dwell) s = Slot{};
  }
  return s.flagged;
}

namespace {
std::string where(const GateInput& in) {
  return "source '" + in.source + "' at stamp " + std::to_string(in.stamp_ns) + " ns";
}
bool usesEigenvalues(GatePolicy::Signal s) { return s != GatePolicy::Signal::kLocalizability; }
bool usesLocalizability(GatePolicy::Signal s) { return s != GatePolicy::Signal::kEigenvalues; }
}  // namespace

std::vector<Vector6> FactorGate::flaggedDirections(const GateInput& in, const DegeneracyReport& rep,
                                                   SourceState& st) const {
  const GatePolicy& p = policy_;
  std::vector<Vector6> out;
  // Eigenvalue ranks: the condition test (Hinduja) and the minimum-eigenvalue test (Zhang).
  const bool cond = p.condition_enter > 0.0, mineig = p.min_eigenvalue_enter > 0.0;
  for (int i = 0; i < 6; ++i) {
    const double l = rep.eigenvalues(i), kappa = conditionNumber(l, rep.eigenvalues(5));
    const bool enter = (cond && kappa > p.condition_enter) || (mineig && !(l >= p.min_eigenvalue_enter));
    const bool clear = (!cond || kappa < p.condition_leave) && (!mineig || l > p.min_eigenvalue_leave);
    if (updateSlot(st.slots[i], enter, clear) && usesEigenvalues(p.signal)) out.push_back(rep.direction(i));
  }
  // X-ICP directions, rotation then translation.
  if (usesLocalizability(p.signal)) {
    if (!rep.localizability)
      throw InputError("FactorGate: the policy needs localizability but the report of " + where(in) +
                       " has none (addLocalizability)");
    const Localizability& loc = *rep.localizability;
    const double r = p.localizability_leave_ratio;
    for (int b = 0; b < 2; ++b)
      for (int j = 0; j < 3; ++j) {
        const bool rot = b == 0;
        const bool localizable = rot ? loc.rotation_localizable[j] : loc.translation_localizable[j];
        const double comb = rot ? loc.rotation_combined(j) : loc.translation_combined(j);
        const double high = rot ? loc.rotation_high(j) : loc.translation_high(j);
        const bool clear = comb >= r * loc.params.min_combined || high >= r * loc.params.min_high;
        if (updateSlot(st.slots[6 + 3 * b + j], !localizable, clear)) {
          Vector6 v = Vector6::Zero();
          v.segment<3>(3 * b) = rot ? rep.eigenvectors_rotation.col(j) : rep.eigenvectors_translation.col(j);
          out.push_back(v);
        }
      }
  }
  return out;
}

bool FactorGate::snapToReference(const GateInput& in, std::vector<Vector6>& withheld) const {
  const GatePolicy& p = policy_;
  if (!p.reference_translation || !(p.reference_snap_deg > 0.0) || !in.pose) return false;
  const double n = p.reference_translation->norm();
  if (!(n > 0.0) || !std::isfinite(n)) return false;
  // Right perturbation X·Exp(δ): a tangent translation ρ moves the pose by R·ρ, so the reference
  // r is the tangent translation Rᵀr.
  const Vector3 ref = in.pose->rotation().inverse() * (*p.reference_translation / n);
  const double cos_max = std::cos(p.reference_snap_deg * 3.14159265358979323846 / 180.0);
  bool snapped = false;
  for (Vector6& u : withheld) {
    const double t = u.tail<3>().norm();
    if (u.head<3>().norm() > 1e-6 * std::max(1.0, t) || !(t > 0.0)) continue;
    if (std::abs(ref.dot(u.tail<3>()) / t) < cos_max) continue;
    u << Vector3::Zero(), ref;
    snapped = true;
  }
  return snapped;
}

GateDecision FactorGate::decideOnInformation(const GateInput& in, SourceState& st, GateDecision d) const {
  GateRecord& rec = d.record;
  DegeneracyReport rep;
  // The batch's Gauss-Newton model at the pose, computed once: the analysis (without a report)
  // and the restriction (partial) both use it.
  Matrix6 H_factors = Matrix6::Zero();
  Vector6 g_factors = Vector6::Zero();
  const bool linearized = !in.factors.empty() && in.pose;
  if (linearized) linearizeOnPose(in.factors, in.key, *in.pose, H_factors, g_factors);
  if (in.degeneracy) {
    rep = *in.degeneracy;
  } else {
    rep = analyzeDegeneracy(H_factors, policy_.degeneracy);
  }
  rec.condition_number = rep.condition_number;
  rec.condition_number_rotation = rep.condition_number_rotation;
  rec.condition_number_translation = rep.condition_number_translation;
  rec.min_eigenvalue = rep.eigenvalues(0);

  rec.withheld = flaggedDirections(in, rep, st);
  const bool snapped = snapToReference(in, rec.withheld);
  const SubspaceInformation sub =
      withholdDirections(rep.information, Vector6::Zero(), rec.withheld, rep.params.rotation_scale_m);
  const int kept = sub.kept();
  auto reject = [&](const std::string& why) {
    d.outcome = GateOutcome::kReject;
    rec.reason = why;
    return d;
  };
  if (kept == 0) return reject("all directions degenerate");
  if (!(rep.eigenvalues(5) > 0.0)) return reject("no information");
  if (kept < policy_.min_kept_directions)
    return reject("only " + std::to_string(kept) + " directions kept (min " +
                  std::to_string(policy_.min_kept_directions) + ")");
  if (sub.withheld > 0 && !policy_.partial) return reject("degenerate and partial acceptance off");

  if (sub.withheld == 0) {
    d.outcome = GateOutcome::kAccept;
    rec.reason = "well constrained";
    if (!in.factors.empty())
      d.factors = in.factors;
    else if (in.pose)
      d.factors.push_back(std::make_shared<PartialPoseFactor>(in.key, *in.pose, rep.information));
  } else {
    d.outcome = GateOutcome::kPartial;
    rec.reason = "partial: " + std::to_string(kept) + " of 6 kept" + (snapped ? " (reference snapped)" : "");
    d.projector = sub.projector;
    if (!in.factors.empty()) {
      if (!in.pose)
        throw InputError("FactorGate: restricting the factors of " + where(in) + " needs its pose");
      auto f = restrictLinearization(in.key, *in.pose, H_factors, g_factors, rec.withheld);
      if (!f) return reject("the factors carry no information outside the withheld directions");
      d.factors.push_back(f);
    } else if (in.pose) {
      const Matrix6 Hw = 0.5 * (sub.information + sub.information.transpose());
      d.factors.push_back(std::make_shared<PartialPoseFactor>(in.key, *in.pose, Hw));
    }
  }
  rec.directions_kept = kept;
  return d;
}

GateDecision FactorGate::submit(const GateInput& in) {
  const bool has_information = in.degeneracy || (!in.factors.empty() && in.pose);
  if (!in.health && !has_information)
    throw InputError("FactorGate: the batch of " + where(in) +
                     " has neither a health verdict nor information (a report, or factors and a pose)");
  if (in.source.empty() || in.source.find_first_of(",\n\r") != std::string::npos)
    throw InputError("FactorGate: source name '" + in.source + "' at stamp " + std::to_string(in.stamp_ns) +
                     " ns must be non-empty and free of commas and line breaks (it is a CSV field)");
  SourceState& st = state_[in.source];
  if (st.seen && in.stamp_ns < st.last_stamp_ns)
    throw InputError("FactorGate: stamp goes backwards for " + where(in) + " (previous " +
                     std::to_string(st.last_stamp_ns) + " ns)");
  st.seen = true;
  st.last_stamp_ns = in.stamp_ns;

  GateDecision d;
  GateRecord& rec = d.record;
  rec.stamp_ns = in.stamp_ns;
  rec.source = in.source;
  rec.health = in.health;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rec.condition_number = rec.condition_number_rotation = rec.condition_number_translation =
      rec.min_eigenvalue = nan;

  // Step 1: the verdict, with its own hysteresis (min_dwell healthy verdicts to recover).
  bool trusted = true;
  if (in.health) {
    const bool ok =
        *in.health == Health::kHealthy || (*in.health == Health::kDegraded && policy_.accept_degraded);
    if (!ok) {
      st.distrusted = true;
      st.healthy_streak = 0;
      rec.reason = "health: " + toString(*in.health);
      trusted = false;
    } else if (st.distrusted) {
      if (++st.healthy_streak >= policy_.min_dwell) {
        st.distrusted = false;
        st.healthy_streak = 0;
      } else {
        rec.reason = "recovering: " + std::to_string(st.healthy_streak) + " of " +
                     std::to_string(policy_.min_dwell) + " healthy verdicts";
        trusted = false;
      }
    }
  }
  // Step 2: the information, if any (its hysteresis state advances even for a distrusted batch,
  // so that a source recovering from a failure does not start from stale flags).
  if (has_information) {
    GateDecision info = decideOnInformation(in, st, d);
    if (trusted) {
      d = std::move(info);
    } else {
      d.record.condition_number = info.record.condition_number;
      d.record.condition_number_rotation = info.record.condition_number_rotation;
      d.record.condition_number_translation = info.record.condition_number_translation;
      d.record.min_eigenvalue = info.record.min_eigenvalue;
    }
  } else if (trusted) {
    d.outcome = GateOutcome::kAccept;
    d.factors = in.factors;
    d.record.directions_kept = 6;
    d.record.reason = "healthy";
  }
  if (!trusted) {
    d.outcome = GateOutcome::kReject;
    d.factors.clear();
    d.record.directions_kept = 0;
  }
  d.record.outcome = d.outcome;
  log_.push_back(d.record);
  return d;
}

void FactorGate::refuseLast(const std::string& source, const std::string& reason) {
  auto it = std::find_if(log_.rbegin(), log_.rend(), [&](const GateRecord& r) { return r.source == source; });
  if (it == log_.rend())
    throw std::logic_error("FactorGate::refuseLast: no decision on '" + source + "' yet");
  SourceState& st = state_[source];
  st.distrusted = true;
  st.healthy_streak = 0;
  it->outcome = GateOutcome::kReject;
  it->health = Health::kFailed;
  it->directions_kept = 0;
  it->withheld.clear();
  it->reason = "health: " + toString(Health::kFailed) + " (" + reason + ")";
}

namespace {
void writeNumber(std::ostream& os, double v) {
  if (std::isnan(v)) return;
  if (std::isinf(v)) {
    os << (v > 0 ? "inf" : "-inf");
    return;
  }
  os << v;
}
}  // namespace

void FactorGate::writeCsv(std::ostream& os) const {
  os << "stamp_ns,source,decision,health,condition_number,condition_number_rotation,condition_number_"
        "translation,"
        "min_eigenvalue,directions_kept,withheld,reason\n";
  std::ostringstream line;
  line << std::setprecision(10);
  for (const GateRecord& r : log_) {
    line.str("");
    line << r.stamp_ns << ',' << r.source << ',' << toString(r.outcome) << ','
         << (r.health ? toString(*r.health) : "") << ',';
    writeNumber(line, r.condition_number);
    line << ',';
    writeNumber(line, r.condition_number_rotation);
    line << ',';
    writeNumber(line, r.condition_number_translation);
    line << ',';
    writeNumber(line, r.min_eigenvalue);
    line << ',' << r.directions_kept << ',';
    for (std::size_t j = 0; j < r.withheld.size(); ++j) {
      if (j) line << ';';
      for (int k = 0; k < 6; ++k) line << (k ? " " : "") << r.withheld[j](k);
    }
    line << ',' << r.reason << '\n';
    os << line.str();
  }
}

void FactorGate::writeCsv(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw InputError("FactorGate::writeCsv: cannot open " + path + " for writing");
  writeCsv(f);
  if (!f) throw InputError("FactorGate::writeCsv: writing " + path + " failed");
}

}  // namespace strata
