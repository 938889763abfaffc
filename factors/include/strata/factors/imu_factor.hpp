// ImuFactor on (T_W_B_i, v_i, T_W_B_j, v_j, b_i): Forster TRO 2017 eq. 45, residual order
// [rotation; position; velocity] (GTSAM's NavState order), whitened with the 9×9 preintegrated
// covariance:
//   r_R = Log(ΔR(b)ᵀ · R_iᵀ · Exp(ω_e Δt) · R_j)
//   r_p = R_iᵀ (p_j − p_i − v_i Δt − ½ g Δt² + ω_e × v_i Δt²) − Δp(b)
//   r_v = R_iᵀ (v_j − v_i − g Δt + 2 ω_e × v_i Δt) − Δv(b)
// Bias i enters through the first-order correction of the deltas.
//
// The bias random walk is a separate BiasRandomWalkFactor (b_i, b_j) rather than a combined 15-dof
// factor: the preintegrated covariance then stays the pure 9×9 measurement noise, independent of
// how often the bias is allowed to change, and a frontend may share one bias variable across
// several IMU factors (GTSAM's ImuFactor + BetweenFactor<imuBias> design). What a combined factor
// would add is the correlation between the bias drift and the deltas inside one interval (GTSAM's
// CombinedImuFactor); over keyframe spacings of a second or less it is second order.
#pragma once

#include <strata/core/factor.hpp>
#include <strata/core/se3.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata {

class ImuFactor final : public NoiseModelFactor<9, SE3, Vector3, SE3, Vector3, ImuBias> {
  using Base = NoiseModelFactor<9, SE3, Vector3, SE3, Vector3, ImuBias>;

 public:
  /// Throws std::invalid_argument when `pim` holds no samples or its covariance is not positive
  /// definite (all noise densities zero).
  ImuFactor(Key pose_i, Key vel_i, Key pose_j, Key vel_j, Key bias_i, const ImuPreintegrator& pim);

  Residual evaluate(const SE3& pose_i, const Vector3& vel_i, const SE3& pose_j, const Vector3& vel_j,
                    const ImuBias& bias_i, Jacobian<SE3>* H_pose_i, Jacobian<Vector3>* H_vel_i,
                    Jacobian<SE3>* H_pose_j, Jacobian<Vector3>* H_vel_j, Jacobian<ImuBias>* H_bias_i) const override;

  const ImuPreintegrator& preintegrated() const { return pim_; }
  std::string name() const override { return "ImuFactor"; }

 private:
  ImuPreintegrator pim_;
  SO3 earth_rotation_;  // Exp(ω_e Δt)
};

/// Bias random walk between consecutive bias variables: r = b_j − b_i with covariance
/// diag(σ_gw² Δt I₃, σ_aw² Δt I₃), the discretised continuous-time random walks of ImuParams.
class BiasRandomWalkFactor final : public NoiseModelFactor<6, ImuBias, ImuBias> {
  using Base = NoiseModelFactor<6, ImuBias, ImuBias>;

 public:
  /// Throws std::invalid_argument when dt_s ≤ 0 or a random walk density is not positive.
  BiasRandomWalkFactor(Key bias_i, Key bias_j, const ImuParams& params, double dt_s);

  Residual evaluate(const ImuBias& bias_i, const ImuBias& bias_j, Jacobian<ImuBias>* H_i,
                    Jacobian<ImuBias>* H_j) const override;
  std::string name() const override { return "BiasRandomWalkFactor"; }
};

}  // namespace strata
