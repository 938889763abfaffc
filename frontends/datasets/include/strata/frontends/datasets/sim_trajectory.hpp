// Smooth drone-like motion for the simulator: a uniform quintic B-spline through control points
// resampled along a waypoint polyline (position and yaw), so position is C⁴ and acceleration, jerk
// and hence attitude and angular rate are continuous. The attitude follows from differential
// flatness (Mellinger & Kumar, ICRA 2011): body z along the thrust a + g·e_z, body x towards the yaw
// heading. The spline starts and ends at rest (first and last control points repeated kDegree + 1
// times, so velocity, acceleration and angular rate are exactly zero at both ends); an optional
// static start of `rest_s` holds that first pose before the flight, so leaving rest is continuous.
#pragma once

#include <vector>

#include <strata/core/se3.hpp>

namespace strata::datasets::sim {

constexpr double kGravity = 9.81;  ///< m/s², world gravity is −kGravity·e_z

struct KinematicState {
  SE3 T_W_B;
  Vector3 v_W = Vector3::Zero();
  Vector3 a_W = Vector3::Zero();
  Vector3 omega_B = Vector3::Zero();           ///< body angular rate (what a gyro reads)
  Vector3 specific_force_B = Vector3::Zero();  ///< R_W_Bᵀ (a_W + g e_z) (what an accelerometer reads)
};

class SplineTrajectory {
 public:
  /// `control_spacing_m` between resampled control points; the flight lasts `duration_s` after
  /// `rest_s` seconds still at the first pose (gravity only on the accelerometer, zero rate).
  SplineTrajectory(const std::vector<Vector3>& waypoints, double duration_s, double control_spacing_m = 2.0,
                   double rest_s = 0.0);

  double duration() const { return rest_ + duration_; }  ///< rest + flight
  double rest() const { return rest_; }
  /// t in seconds from the start (of the rest), clamped to [0, duration()].
  KinematicState state(double t) const;
  SE3 pose(double t) const;
  double maxSpeed() const;

 private:
  static constexpr int kDegree = 5;
  // Value and first `order` derivatives (w.r.t. t) of the spline of `points`.
  template <typename V>
  void evaluate(const std::vector<V>& points, double t, int order, V* out) const;
  SO3 attitude(const Vector3& a, double yaw) const;

  std::vector<Vector3> position_;
  std::vector<double> yaw_;
  double duration_ = 0.0, dt_ = 0.0;  // flight duration, knot spacing
  double rest_ = 0.0;
};

}  // namespace strata::datasets::sim
