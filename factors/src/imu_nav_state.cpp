#include <strata/factors/imu_nav_state.hpp>

namespace strata {

NavState predictNavState(const NavState& state_i, const ImuPreintegrator& pim, const ImuBias& bias_i) {
  const ImuParams& p = pim.params();
  const double dt = pim.deltaT();
  const ImuDeltas d = pim.correctedDeltas(bias_i);
  const SO3& Ri = state_i.pose.rotation();
  const Vector3& vi = state_i.velocity;
  const Vector3 coriolis = p.earth_rate.cross(vi);  // ω_e × v_i
  NavState out;
  const SO3 Rj = SO3::exp(-p.earth_rate * dt) * Ri * d.R;
  const Vector3 pj = state_i.pose.translation() + vi * dt + 0.5 * dt * dt * p.gravity + Ri * d.p - coriolis * (dt * dt);
  out.pose = SE3(Rj, pj);
  out.velocity = vi + p.gravity * dt + Ri * d.v - 2.0 * dt * coriolis;
  return out;
}

}  // namespace strata
