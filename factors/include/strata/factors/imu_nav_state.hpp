// NavState: pose T_W_B and velocity v_W, predicted from a preintegrated measurement
// (Forster TRO 2017 eq. 33, with first-order Coriolis terms for an Earth rate ω_e in W):
//   R_j = Exp(−ω_e Δt)·R_i·ΔR(b)
//   v_j = v_i + g Δt + R_i Δv(b) − 2 ω_e × v_i Δt
//   p_j = p_i + v_i Δt + ½ g Δt² + R_i Δp(b) − ω_e × v_i Δt²
#pragma once

#include <strata/core/se3.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata {

struct NavState {
  SE3 pose;  ///< T_W_B
  Vector3 velocity = Vector3::Zero();  ///< in W
};

/// The state at j from the state at i, the preintegrated deltas and the bias at i.
NavState predictNavState(const NavState& state_i, const ImuPreintegrator& pim, const ImuBias& bias_i);

}  // namespace strata
