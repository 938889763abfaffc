// Scoring the gate against a simulated scene's analytic null space (issue 21): for every LiDAR
// decision the directions the gate withheld (GateRecord::withheld, body tangent [ω; ρ]) against
// the directions the scene truly leaves unobservable at the true pose
// (sim::Scenario::unobservable), as a confusion matrix per direction class.
//
// Direction classes, in the world frame at the true attitude: vertical translation, horizontal
// translation (a corridor's axis), yaw (rotation about the vertical: a round shaft's axis) and
// tilt (roll / pitch, which no scene leaves free). A withheld direction belongs to translation
// when ‖ρ‖ ≥ ‖ω‖, and to vertical / yaw when that part is within 45° of the world vertical.
// Per decision and class c:
//   the scene leaves a class-c direction u free:  TP when u lies within match_deg of the span
//       of the withheld directions, FN otherwise;
//   it leaves none:  FP when a withheld class-c direction lies farther than match_deg from the
//       span of the truly free directions, TN otherwise.
// A true rotation about an axis through a ≠ the body origin is the twist [R_W_Bᵀω; R_W_Bᵀ((a − t) × ω)]
// (right perturbation), so the gate's pure-rotation answer counts when the axis is within
// tan(match_deg)·|ω| of the body (0.36 m at 20°).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <strata/core/factor_gate.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>
#include <strata/frontends/datasets/sim_scene.hpp>

namespace strata::fusion {

enum class DirectionClass { kVertical, kHorizontal, kYaw, kTilt };
constexpr int kDirectionClasses = 4;
/// "vertical", "horizontal", "yaw", "tilt".
std::string toString(DirectionClass c);

struct Confusion {
  int tp = 0, fp = 0, fn = 0, tn = 0;
  int positives() const { return tp + fn; }
  int negatives() const { return fp + tn; }
  /// TP / (TP + FN) and FP / (FP + TN); NaN without positives / negatives.
  double recall() const;
  double falsePositiveRate() const;
};

struct ScoreParams {
  /// Angle (deg) within which a true free direction counts as found, and beyond which a withheld
  /// one counts as false: generous against the few degrees by which a scan's noise tilts an
  /// eigen-direction, tight against confusing directions 45°+ apart.
  double match_deg = 20.0;
  /// Only the records of this source are scored.
  std::string source = "lidar";
};

/// One scored decision.
struct ScoredDecision {
  std::int64_t stamp_ns = 0;
  GateOutcome outcome = GateOutcome::kReject;
  std::array<bool, kDirectionClasses> truth{};     ///< the scene leaves a direction of the class free
  std::array<bool, kDirectionClasses> withheld{};  ///< the gate withheld a direction of the class
  std::array<bool, kDirectionClasses> correct{};   ///< this class's cell is TP or TN
  /// Smallest angle (deg) between a withheld translation and the world vertical, and between it
  /// and the LiDAR's z axis; NaN when no translation was withheld.
  double vertical_angle_deg = 0.0, lidar_axis_angle_deg = 0.0;
};

struct GateScore {
  std::array<Confusion, kDirectionClasses> per_class;
  /// Decision level: truly degenerate (any free direction) against flagged (anything withheld).
  Confusion decisions;
  /// Records not scored: a health verdict without information (failed registration), or no
  /// ground truth at the stamp.
  int skipped = 0;
  /// Changes of "a class-c direction withheld" between consecutive scored decisions.
  std::array<int, kDirectionClasses> transitions{};
  std::vector<ScoredDecision> scored;
  const Confusion& of(DirectionClass c) const { return per_class[static_cast<std::size_t>(c)]; }
};

/// Scores the gate's log against the scenario's null space at the ground-truth pose nearest each
/// stamp (the LiDAR at T_W_B·T_B_L). Throws std::invalid_argument when the scenario has no
/// null-space function.
GateScore scoreGate(const std::vector<GateRecord>& log, const datasets::GroundTruth& truth, const SE3& T_B_L,
                    const datasets::sim::Scenario& scenario, const datasets::sim::SensorReach& reach,
                    const ScoreParams& params = {});

/// The free directions of `scenario` at body pose T_W_B as unit body-tangent directions [ω; ρ],
/// with their classes.
struct BodyNullDirection {
  Vector6 tangent;
  DirectionClass cls;
};
std::vector<BodyNullDirection> bodyNullSpace(const datasets::sim::Scenario& scenario, const SE3& T_W_B,
                                             const SE3& T_B_L, const datasets::sim::SensorReach& reach);

/// The class of a unit body-tangent direction at attitude R_W_B (header comment).
DirectionClass classify(const Vector6& u, const SO3& R_W_B);

}  // namespace strata::fusion
