// ImuFactor and BiasRandomWalkFactor. Jacobians w.r.t. right perturbations T·Exp([δθ; δρ]) (so
// p ← p + R δρ), v ← v + δv, b ← b + δb; with M = R_iᵀ W R_j (W = Exp(ω_e Δt)), E = ΔR(b)ᵀ M:
//   ∂r_R/∂θ_j = Jr⁻¹(r_R),   ∂r_R/∂θ_i = −Jr⁻¹(r_R) Mᵀ,
//   ∂r_R/∂b_g = −Jr⁻¹(r_R) Eᵀ Jr(φ) ∂ΔR/∂b_g with φ = ∂ΔR/∂b_g δb_g  (Forster eq. 44),
//   ∂r_{p,v}/∂θ_i = [R_iᵀ s_{p,v}]× for s the bracketed world-frame terms,
//   ∂r_p/∂ρ_i = −I, ∂r_p/∂ρ_j = R_iᵀR_j, ∂r_v/∂v_j = R_iᵀ, and ∂r_{p,v}/∂b = −∂Δ{p,v}/∂b.
#include <Eigen/Cholesky>
#include <stdexcept>
#include <strata/factors/imu_factor.hpp>

namespace strata {

namespace {
NoiseModel preintegratedNoise(const ImuPreintegrator& pim) {
  if (pim.numSamples() == 0) throw std::invalid_argument("ImuFactor: the preintegrated measurement holds no samples");
  const Eigen::LLT<Matrix9> llt(pim.covariance());
  if (llt.info() != Eigen::Success || !pim.covariance().allFinite())
    throw std::invalid_argument(
        "ImuFactor: preintegrated covariance is not positive definite (are the IMU noise densities zero?)");
  return NoiseModel::covariance(pim.covariance());
}
}  // namespace

ImuFactor::ImuFactor(Key pose_i, Key vel_i, Key pose_j, Key vel_j, Key bias_i, const ImuPreintegrator& pim)
    : Base(preintegratedNoise(pim), {pose_i, vel_i, pose_j, vel_j, bias_i}),
      pim_(pim),
      earth_rotation_(SO3::exp(pim.params().earth_rate * pim.deltaT())) {}

ImuFactor::Residual ImuFactor::evaluate(const SE3& pose_i, const Vector3& vel_i, const SE3& pose_j,
                                        const Vector3& vel_j, const ImuBias& bias_i, Jacobian<SE3>* H_pose_i,
                                        Jacobian<Vector3>* H_vel_i, Jacobian<SE3>* H_pose_j,
                                        Jacobian<Vector3>* H_vel_j, Jacobian<ImuBias>* H_bias_i) const {
  const ImuParams& p = pim_.params();
  const double dt = pim_.deltaT();
  const Vector3 dbg = bias_i.head<3>() - pim_.biasHat().head<3>();
  const Vector3 dba = bias_i.tail<3>() - pim_.biasHat().tail<3>();
  const Vector3 phi = pim_.dR_dbg() * dbg;
  const SO3 dR = pim_.deltaR() * SO3::exp(phi);
  const Vector3 dP = pim_.deltaP() + pim_.dP_dbg() * dbg + pim_.dP_dba() * dba;
  const Vector3 dV = pim_.deltaV() + pim_.dV_dbg() * dbg + pim_.dV_dba() * dba;

  const SO3& Ri = pose_i.rotation();
  const SO3& Rj = pose_j.rotation();
  const Matrix3 RiT = Ri.matrix().transpose();
  const Vector3 coriolis = p.earth_rate.cross(vel_i);
  const Vector3 s_p = pose_j.translation() - pose_i.translation() - vel_i * dt - 0.5 * dt * dt * p.gravity +
                      coriolis * (dt * dt);
  const Vector3 s_v = vel_j - vel_i - p.gravity * dt + 2.0 * dt * coriolis;
  const SO3 M = Ri.inverse() * earth_rotation_ * Rj;
  const SO3 E = dR.inverse() * M;

  Residual r;
  const Vector3 r_R = E.log();
  const Vector3 RiT_sp = RiT * s_p, RiT_sv = RiT * s_v;
  r << r_R, RiT_sp - dP, RiT_sv - dV;

  if (!(H_pose_i || H_vel_i || H_pose_j || H_vel_j || H_bias_i)) return r;
  const Matrix3 JrInv = SO3::rightJacobianInverse(r_R);
  if (H_pose_i) {
    H_pose_i->setZero();
    H_pose_i->block<3, 3>(0, 0) = -JrInv * M.matrix().transpose();
    H_pose_i->block<3, 3>(3, 0) = hat3(RiT_sp);
    H_pose_i->block<3, 3>(3, 3) = -Matrix3::Identity();
    H_pose_i->block<3, 3>(6, 0) = hat3(RiT_sv);
  }
  if (H_vel_i) {
    const Matrix3 We = hat3(p.earth_rate);
    H_vel_i->topRows<3>().setZero();
    H_vel_i->middleRows<3>(3) = RiT * (dt * dt * We - dt * Matrix3::Identity());
    H_vel_i->bottomRows<3>() = RiT * (2.0 * dt * We - Matrix3::Identity());
  }
  if (H_pose_j) {
    H_pose_j->setZero();
    H_pose_j->block<3, 3>(0, 0) = JrInv;
    H_pose_j->block<3, 3>(3, 3) = RiT * Rj.matrix();
  }
  if (H_vel_j) {
    H_vel_j->topRows<3>().setZero();
    H_vel_j->middleRows<3>(3).setZero();
    H_vel_j->bottomRows<3>() = RiT;
  }
  if (H_bias_i) {
    H_bias_i->setZero();
    H_bias_i->block<3, 3>(0, 0) = -JrInv * E.matrix().transpose() * SO3::rightJacobian(phi) * pim_.dR_dbg();
    H_bias_i->block<3, 3>(3, 0) = -pim_.dP_dbg();
    H_bias_i->block<3, 3>(3, 3) = -pim_.dP_dba();
    H_bias_i->block<3, 3>(6, 0) = -pim_.dV_dbg();
    H_bias_i->block<3, 3>(6, 3) = -pim_.dV_dba();
  }
  return r;
}

namespace {
NoiseModel randomWalkNoise(const ImuParams& p, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0))
    throw std::invalid_argument("BiasRandomWalkFactor: dt must be > 0, got " + std::to_string(dt_s));
  if (!(p.gyro_random_walk > 0.0 && p.accel_random_walk > 0.0))
    throw std::invalid_argument("BiasRandomWalkFactor: ImuParams gyro_random_walk and accel_random_walk must be > 0");
  Eigen::Matrix<double, 6, 1> sigmas;
  const double s = std::sqrt(dt_s);
  sigmas << Vector3::Constant(p.gyro_random_walk * s), Vector3::Constant(p.accel_random_walk * s);
  return NoiseModel::diagonal(sigmas);
}
}  // namespace

BiasRandomWalkFactor::BiasRandomWalkFactor(Key bias_i, Key bias_j, const ImuParams& params, double dt_s)
    : Base(randomWalkNoise(params, dt_s), {bias_i, bias_j}) {}

BiasRandomWalkFactor::Residual BiasRandomWalkFactor::evaluate(const ImuBias& bias_i, const ImuBias& bias_j,
                                                              Jacobian<ImuBias>* H_i, Jacobian<ImuBias>* H_j) const {
  if (H_i) *H_i = -Jacobian<ImuBias>::Identity();
  if (H_j) H_j->setIdentity();
  return bias_j - bias_i;
}

}  // namespace strata
