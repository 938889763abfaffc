// FactorGate: decides, batch by batch, what a frontend's factors may tell the estimator.
//
// A batch is the factors one source (a LiDAR scan, a camera frame) produced for one pose, with
// either a health verdict or the 6×6 information it carries about that pose (its
// DegeneracyReport). The gate answers
//   accept   the batch enters as it is;
//   partial  the batch enters with its information restricted to the well-constrained subspace:
//            a corridor scan still fixes lateral and vertical position and all rotation, a shaft
//            scan everything but height; along the withheld directions it adds no information at
//            all (partial_pose_factor.hpp), so there the estimate is what the other sensors give;
//   reject   nothing enters.
//
// Which directions are degenerate (per eigenvector i of the scaled Hessian, core/degeneracy.hpp):
//   condition number  λmax/λᵢ > condition_enter     (Hinduja, Ho & Kaess, IROS 2019)
//   minimum eigenvalue λᵢ < min_eigenvalue_enter    (Zhang, Kaess & Singh, ICRA 2016)
// and, with Signal::kLocalizability / kEither, X-ICP's non-localizable rotation and translation
// directions (Tuna et al., T-RO 2023; DegeneracyReport::localizability). With partial acceptance
// (Hinduja's partially constrained factor) only the degenerate directions are withheld;
// without it (Zhang's test used as a switch, LOAM / LIO-SAM style) any degenerate direction
// rejects the batch.
//
// Hysteresis (per source, per direction slot): a direction is flagged as soon as its metric
// crosses the enter threshold and released only after it has been past the leave threshold for
// min_dwell consecutive batches, so a metric oscillating around one threshold does not make the
// decisions flap. A source whose verdict was degraded or failed is accepted again only after
// min_dwell consecutive healthy verdicts. Direction slots are the eigenvalue ranks (0 = weakest),
// so "the weakest direction" keeps its state while the body turns.
//
// Every decision is recorded (stamp, source, condition numbers, smallest eigenvalue, directions
// kept, decision) and the log can be written as CSV.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <strata/core/degeneracy.hpp>
#include <strata/core/factor.hpp>
#include <strata/core/partial_pose_factor.hpp>
#include <strata/core/se3.hpp>

namespace strata {

enum class Health { kHealthy, kDegraded, kFailed };
enum class GateOutcome { kAccept, kPartial, kReject };
std::string toString(Health h);
std::string toString(GateOutcome o);

struct GatePolicy {
  enum class Signal {
    kEigenvalues,     ///< eigenvalue tests on the scaled Hessian (default)
    kLocalizability,  ///< X-ICP localizability (the report must carry it)
    kEither,          ///< withhold what either signal flags
  };
  Signal signal = Signal::kEigenvalues;

  /// Condition-number test (Hinduja et al. 2019: per direction λmax/λᵢ). Enter at 1000, the
  /// default of DegeneracyParams::max_condition (why not lower: a narrow corridor's roll is
  /// legitimately ~200× weaker than pitch and yaw); leave below 300, a band of ~1.8× in standard
  /// deviation so a direction hovering near 1000 stays flagged. Hinduja's public
  /// re-implementation uses 10 on an unscaled 6×6 Hessian, which mixes rad and m; here
  /// eigenvalues are of the scaled Hessian, so the figure is not comparable. ≤ 0 disables it.
  double condition_enter = 1000.0;
  double condition_leave = 300.0;
  /// Minimum-eigenvalue test (Zhang et al. 2016: λᵢ below a threshold). LOAM / LeGO-LOAM use 10
  /// and LOAM scan-to-map / LIO-SAM / LVI-SAM 100 on an unwhitened Hessian (≈ count of aligned
  /// points). Here H is an information (whitened), so λ = 1/σ² of the direction (σ in m; for
  /// rotation, m of displacement at the report's lever arm L): enter at 100 ⇔ σ > 0.1 m, LIO-SAM's
  /// own LiDAR prior σ; leave above 300 ⇔ σ < 5.8 cm. Scale-dependent by nature (a fixed λ flips
  /// with point count and weights; notes in degeneracy-notes.md), hence the condition test beside it.
  /// ≤ 0 disables it.
  double min_eigenvalue_enter = 100.0;
  double min_eigenvalue_leave = 300.0;
  /// X-ICP directions leave when combined ≥ ratio·min_combined or high ≥ ratio·min_high (ours).
  double localizability_leave_ratio = 1.5;
  /// Consecutive batches past the leave threshold before a direction is released, and healthy
  /// verdicts before a degraded or failed source is accepted again. 5 = 0.5 s of a 10 Hz LiDAR,
  /// longer than the frame-to-frame noise of the metrics and short against a corridor (ours).
  int min_dwell = 5;

  /// Partial acceptance (Hinduja et al. 2019). false: any degenerate direction rejects the batch.
  bool partial = true;
  /// A partial batch needs at least this many kept directions, else it is rejected.
  int min_kept_directions = 1;
  /// A degraded verdict is accepted (true) or rejected (false, the default: a frontend that
  /// reports itself degraded is not trusted until healthy again).
  bool accept_degraded = false;
  /// Reference direction hint (optional, generic): a translation direction, in the frame the
  /// batches' poses map into (e.g. world), that the estimator observes well by other means (for an
  /// IMU-centric estimator, gravity's axis). A withheld pure translation within
  /// reference_snap_deg of it — compared in the batch's tangent, R_poseᵀ·reference — is withheld
  /// exactly along it instead. Why: a direction the scene leaves free is tilted off it by the
  /// batch's own spurious information (a shaft's vertical by beam rings locking to the map's), and
  /// what the tilt keeps leaks into the kept directions. Needs GateInput::pose; the log records the
  /// direction actually withheld. Unset or reference_snap_deg ≤ 0: no snapping.
  std::optional<Vector3> reference_translation;
  double reference_snap_deg = 15.0;
  /// Used when a batch has factors and a pose but no report: the gate analyses the factors' own
  /// Hessian at the pose with these parameters (automatic lever arm).
  DegeneracyParams degeneracy{0.0, 1e-6, 1000.0};
};

/// One batch from a frontend. Either `health` is set (a verdict, e.g. a visual frontend's
/// tracking state), or the batch carries information about `key`: a `degeneracy` report (of the
/// 6×6 information it carries about the pose), or factors on `key` alone and the `pose` at which
/// the gate may analyse them. Both may be set: the verdict is applied first.
struct GateInput {
  std::string source;  ///< "lidar", "cam0": hysteresis state is kept per source
  std::int64_t stamp_ns = 0;
  Key key = 0;  ///< the pose X(k) the batch is about
  /// The batch, entered as is when accepted. Restricting it (partial) needs every factor to be on
  /// `key` alone; otherwise provide `pose` and `degeneracy` without factors.
  std::vector<FactorPtr> factors;
  std::optional<Health> health;
  std::optional<DegeneracyReport> degeneracy;
  /// The pose the batch measured (registration result): the measurement of the PartialPoseFactor
  /// made when there are no factors, and the linearisation point of restricted factors.
  std::optional<SE3> pose;
};

/// What was decided, as logged.
struct GateRecord {
  std::int64_t stamp_ns = 0;
  std::string source;
  GateOutcome outcome = GateOutcome::kReject;
  std::optional<Health> health;
  /// From the report (NaN without one). min_eigenvalue is the smallest scaled eigenvalue.
  double condition_number = 0.0, condition_number_rotation = 0.0, condition_number_translation = 0.0;
  double min_eigenvalue = 0.0;
  int directions_kept = 0;        ///< 6 − dim span(withheld); 0 for a rejected batch
  std::vector<Vector6> withheld;  ///< unit tangent directions [ω; ρ]
  std::string reason;             ///< one phrase, no commas
};

struct GateDecision {
  GateOutcome outcome = GateOutcome::kReject;
  /// To insert into the estimator: the batch (accept; with no factors, a PartialPoseFactor with
  /// the full information), the restricted factor (partial), nothing (reject).
  std::vector<FactorPtr> factors;
  /// Maps a tangent update of `key` onto the kept directions (identity unless partial).
  Matrix6 projector = Matrix6::Identity();
  GateRecord record;
};

class FactorGate {
 public:
  explicit FactorGate(GatePolicy policy = {});

  /// Decides on one batch and records it. Throws InputError (naming source and stamp) when the
  /// batch has neither a verdict nor information, when its stamp goes backwards for its source,
  /// when a partial restriction needs a pose that is missing or the report lacks the
  /// localizability the signal needs; std::invalid_argument from the restriction when a factor
  /// touches another variable than `key`.
  GateDecision submit(const GateInput& input);

  /// Turns the last decision on `source` into a failed verdict, as if the batch had carried one:
  /// for a frontend that can judge a batch only after the gate chose its kept directions (the
  /// estimator refuses a registration whose kept directions moved implausibly far from the
  /// prediction). The record becomes a rejection (health failed, nothing withheld or kept, `reason`
  /// appended); the hysteresis the batch's information advanced stays. Its factors are the
  /// caller's to drop. Throws std::logic_error when the source has no decision.
  void refuseLast(const std::string& source, const std::string& reason);

  const std::vector<GateRecord>& log() const { return log_; }
  const GatePolicy& policy() const { return policy_; }
  /// Forgets the hysteresis state of one source (e.g. after the estimator reset it).
  void resetSource(const std::string& source) { state_.erase(source); }

  /// Header + one line per decision: stamp_ns,source,decision,health,condition_number,
  /// condition_number_rotation,condition_number_translation,min_eigenvalue,directions_kept,
  /// withheld,reason. withheld: directions separated by ';', components by spaces; empty fields
  /// for values a batch did not have.
  void writeCsv(std::ostream& os) const;
  /// Writes the CSV to a file; throws InputError naming the path when it cannot be written.
  void writeCsv(const std::string& path) const;

 private:
  static constexpr int kSlots = 12;  // 6 eigenvalue ranks, 3 rotation + 3 translation X-ICP directions
  struct Slot {
    bool flagged = false;
    int clear_streak = 0;
  };
  struct SourceState {
    std::array<Slot, kSlots> slots{};
    bool distrusted = false;  // after a degraded / failed verdict
    int healthy_streak = 0;
    std::int64_t last_stamp_ns = 0;
    bool seen = false;
  };

  /// Updates a slot from this batch's enter / clear tests; returns whether it is flagged.
  bool updateSlot(Slot& s, bool enter, bool clear) const;
  /// The directions to withhold (tangent, unit), after hysteresis.
  std::vector<Vector6> flaggedDirections(const GateInput& in, const DegeneracyReport& rep,
                                         SourceState& st) const;
  /// Snaps withheld translations onto the reference (GatePolicy::reference_translation).
  bool snapToReference(const GateInput& in, std::vector<Vector6>& withheld) const;
  GateDecision decideOnInformation(const GateInput& in, SourceState& st, GateDecision d) const;

  GatePolicy policy_;
  std::map<std::string, SourceState> state_;
  std::vector<GateRecord> log_;
};

}  // namespace strata
