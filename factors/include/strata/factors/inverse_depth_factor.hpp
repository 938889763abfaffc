// Landmarks anchored in a host keyframe (VINS-Mono, Qin et al. T-RO 2018): a unit bearing b in the
// host camera, fixed at the first observation, and an inverse depth ρ = D(j), p_Ch = b / ρ.
//
// The projection is scale invariant, so the factor works with the scaled homogeneous point
// ρ·p = (q, ρ) (Civera, Davison & Montiel, T-RO 2008): it stays finite for points at infinity
// (ρ → 0), which is why distant features converge without special cases.
//   q_Bh = R_BC b + ρ t_BC,  q_W = R_WBh q_Bh + ρ t_WBh,  q_Bt = R_WBtᵀ(q_W − ρ t_WBt),
//   q_Ct = R_BCᵀ(q_Bt − ρ t_BC),  r = π(q_Ct) − z_t.
// Jacobians (right perturbations [ω; v]):  ∂q_W/∂δ_h = [−R_WBh [q_Bh]×,  ρ R_WBh],
//   ∂q_Bt/∂δ_t = [[q_Bt]×, −ρ I],  ∂q_Ct/∂ρ follows the chain with ∂q_Bh/∂ρ = t_BC.
// ρ ≤ 0 (a point behind the host camera) and points the target camera cannot see take the
// cheirality penalty of reprojection_factor.hpp.
#pragma once

#include <strata/factors/reprojection_factor.hpp>

namespace strata {

template <class Camera>
class InverseDepthReprojectionFactor final : public NoiseModelFactor<2, SE3, SE3, double> {
 public:
  /// `host_bearing`: the landmark's direction in the host camera (normalised here), e.g. the
  /// camera's unproject() of its host observation; `measured`: its pixel in the target camera.
  InverseDepthReprojectionFactor(Key host_pose, Key target_pose, Key inverse_depth, const Vector3& host_bearing,
                                 const Vector2& measured, const Camera& camera, const SE3& T_B_C,
                                 const NoiseModel& noise = defaultReprojectionNoise())
      : NoiseModelFactor(noise, {host_pose, target_pose, inverse_depth}),
        bearing_(host_bearing.normalized()),
        measured_(measured),
        camera_(camera),
        T_B_C_(T_B_C) {
    if (host_pose == target_pose)
      throw std::invalid_argument("InverseDepthReprojectionFactor: host and target are the same pose " +
                                  keyName(host_pose) + " (an observation in the host frame fixes the bearing, not the depth)");
    if (!host_bearing.allFinite() || !(host_bearing.norm() > 0.0))
      throw std::invalid_argument("InverseDepthReprojectionFactor: host bearing of " + keyName(inverse_depth) + " is zero or not finite");
    if (!measured.allFinite())
      throw std::invalid_argument("InverseDepthReprojectionFactor: measurement of " + keyName(inverse_depth) + " is not finite");
  }

  Residual evaluate(const SE3& T_W_Bh, const SE3& T_W_Bt, const double& rho, Jacobian<SE3>* H_host,
                    Jacobian<SE3>* H_target, Jacobian<double>* H_rho) const override {
    const auto zeroAll = [&] {
      if (H_host) H_host->setZero();
      if (H_target) H_target->setZero();
      if (H_rho) H_rho->setZero();
      return Residual::Constant(2.0 * camera_.focalLength());
    };
    if (!(rho > 0.0) || !std::isfinite(rho)) return zeroAll();
    const Matrix3 R_BC = T_B_C_.rotation().matrix(), R_WBh = T_W_Bh.rotation().matrix();
    const Matrix3 R_WBt_t = T_W_Bt.rotation().matrix().transpose();
    const Vector3& t_BC = T_B_C_.translation();
    const Vector3 q_Bh = R_BC * bearing_ + rho * t_BC;
    const Vector3 q_W = R_WBh * q_Bh + rho * T_W_Bh.translation();
    const Vector3 q_Bt = R_WBt_t * (q_W - rho * T_W_Bt.translation());
    const Vector3 q_Ct = R_BC.transpose() * (q_Bt - rho * t_BC);
    Vector2 uv;
    Matrix23 Hp;
    const bool want = H_host || H_target || H_rho;
    if (!camera_.project(q_Ct, uv, want ? &Hp : nullptr)) return zeroAll();
    if (want) {
      const Matrix23 H_qBt = Hp * R_BC.transpose();
      const Matrix23 H_qW = H_qBt * R_WBt_t;
      if (H_host) {
        H_host->leftCols<3>() = -H_qW * R_WBh * hat3(q_Bh);
        H_host->rightCols<3>() = rho * H_qW * R_WBh;
      }
      if (H_target) {
        H_target->leftCols<3>() = H_qBt * hat3(q_Bt);
        H_target->rightCols<3>() = -rho * H_qBt;
      }
      if (H_rho) {
        const Vector3 dqW = R_WBh * t_BC + T_W_Bh.translation();
        const Vector3 dqBt = R_WBt_t * (dqW - T_W_Bt.translation());
        *H_rho = H_qBt * (dqBt - t_BC);
      }
    }
    return uv - measured_;
  }

  const Vector3& hostBearing() const { return bearing_; }
  std::string name() const override { return "InverseDepthReprojectionFactor"; }

 private:
  Vector3 bearing_;
  Vector2 measured_;
  Camera camera_;
  SE3 T_B_C_;
};

}  // namespace strata
