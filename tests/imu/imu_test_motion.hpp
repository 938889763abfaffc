// Analytic test motions with closed-form body rates and specific forces.
//
// Coning: R(t) = R0·Rz(Ωt)·Rx(β)·Rz(−Ωt), so RᵀṘ = [Ω Rz(Ωt)(Rx(−β)e_z − e_z)]× and the body rate is
//   ω_B(t) = Ω Rz(Ωt) (0, sin β, cos β − 1)
// (the body z axis sweeps a cone of half-angle β). Position: a circle of radius r at rate Ωp in x–y
// plus a constant vertical acceleration c, p(t) = p0 + (r cos Ωp t, r sin Ωp t, ½ c t²).
// Specific force f_B = R(t)ᵀ (p̈(t) − g).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <strata/factors/imu_nav_state.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata::testing {

struct ConingMotion {
  double cone_rate = 1.5;   // Ω, rad/s
  double cone_angle = 0.3;  // β, rad
  double radius = 0.5;      // r, m
  double circle_rate = 0.8; // Ωp, rad/s
  double climb = 0.2;       // c, m/s²
  SO3 R0 = SO3::exp(Vector3(0.1, -0.2, 0.3));
  Vector3 p0 = Vector3(1.0, 2.0, 3.0);
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);

  static Matrix3 rotZ(double a) { return SO3::exp(Vector3(0, 0, a)).matrix(); }
  SO3 rotation(double t) const {
    return R0 * SO3(Matrix3(rotZ(cone_rate * t) * SO3::exp(Vector3(cone_angle, 0, 0)).matrix() * rotZ(-cone_rate * t)));
  }
  Vector3 position(double t) const {
    return p0 + Vector3(radius * std::cos(circle_rate * t), radius * std::sin(circle_rate * t), 0.5 * climb * t * t);
  }
  Vector3 velocity(double t) const {
    const double w = circle_rate;
    return {-radius * w * std::sin(w * t), radius * w * std::cos(w * t), climb * t};
  }
  Vector3 acceleration(double t) const {
    const double w = circle_rate;
    return {-radius * w * w * std::cos(w * t), -radius * w * w * std::sin(w * t), climb};
  }
  Vector3 gyro(double t) const {
    return cone_rate * (rotZ(cone_rate * t) * Vector3(0.0, std::sin(cone_angle), std::cos(cone_angle) - 1.0));
  }
  Vector3 specificForce(double t) const { return rotation(t).inverse() * (acceleration(t) - gravity); }
  NavState state(double t) const { return {SE3(rotation(t), position(t)), velocity(t)}; }

  /// Noise-free samples every `dt_ns` from 0 to `end_ns` inclusive.
  std::vector<ImuSample> samples(std::int64_t dt_ns, std::int64_t end_ns) const {
    std::vector<ImuSample> out;
    for (std::int64_t t = 0; t <= end_ns; t += dt_ns) {
      const double ts = static_cast<double>(t) * 1e-9;
      out.push_back({t, gyro(ts), specificForce(ts)});
    }
    return out;
  }
};

/// Errors of a prediction against a reference state: rotation angle (rad), position and velocity norms.
struct StateError {
  double rot, pos, vel;
};
inline StateError stateError(const NavState& a, const NavState& b) {
  return {a.pose.rotation().localCoordinates(b.pose.rotation()).norm(),
          (a.pose.translation() - b.pose.translation()).norm(), (a.velocity - b.velocity).norm()};
}

}  // namespace strata::testing
