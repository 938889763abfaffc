// Reprojection of a world point L(j) into a camera on body pose X(i) = T_W_B, with body-from-camera
// extrinsic T_B_C either fixed (ReprojectionFactor) or a variable E(k) (ReprojectionExtrinsicFactor).
//   p_B = T_W_B⁻¹ p_W,   p_C = T_B_C⁻¹ p_B,   r = π(p_C) − z   (pixels; π is the camera model).
// Right perturbations T ⊕ δ = T·Exp([ω; v]) give T⁻¹p ↦ Exp(−δ)·T⁻¹p, so
//   ∂(T⁻¹p)/∂ω = [T⁻¹p]×,  ∂(T⁻¹p)/∂v = −I,  ∂(T⁻¹p)/∂p = Rᵀ.
// A point the camera cannot see (behind it, outside the fisheye FOV) gives GTSAM's cheirality
// penalty: the constant residual 2·f per axis with zero Jacobians, so that a step that moves a point
// out of view raises the cost and LM rejects it, and nothing becomes NaN.
#pragma once

#include <strata/core/factor.hpp>
#include <strata/core/se3.hpp>
#include <strata/factors/camera/pinhole_camera.hpp>

namespace strata {

/// Pixel noise σ with a Huber kernel at 1.345σ: the default of every reprojection factor, since
/// feature tracks always hold some wrong associations.
inline NoiseModel defaultReprojectionNoise(double sigma_px = 1.0) {
  return NoiseModel::isotropic(2, sigma_px).robust(RobustKernel::huber(1.345));
}

namespace detail {

using Matrix26 = Eigen::Matrix<double, 2, 6>;

/// d(T⁻¹p)/dδ_T for right perturbations of T, given q = T⁻¹p.
inline Eigen::Matrix<double, 3, 6> inverseActJacobian(const Vector3& q) {
  Eigen::Matrix<double, 3, 6> H;
  H << hat3(q), -Matrix3::Identity();
  return H;
}

template <class Camera>
Vector2 reproject(const Camera& cam, const SE3& T_W_B, const Vector3& p_W, const SE3& T_B_C, const Vector2& z,
                  Matrix26* H_pose, Eigen::Matrix<double, 2, 3>* H_point, Matrix26* H_ext) {
  const Matrix3 R_WB_t = T_W_B.rotation().matrix().transpose();
  const Matrix3 R_BC_t = T_B_C.rotation().matrix().transpose();
  const Vector3 p_B = R_WB_t * (p_W - T_W_B.translation());
  const Vector3 p_C = R_BC_t * (p_B - T_B_C.translation());
  Vector2 uv;
  Matrix23 Hp;
  const bool want = H_pose || H_point || H_ext;
  if (!cam.project(p_C, uv, want ? &Hp : nullptr)) {
    if (H_pose) H_pose->setZero();
    if (H_point) H_point->setZero();
    if (H_ext) H_ext->setZero();
    return Vector2::Constant(2.0 * cam.focalLength());
  }
  if (want) {
    const Matrix23 Hb = Hp * R_BC_t;  // ∂π/∂p_B
    if (H_pose) *H_pose = Hb * inverseActJacobian(p_B);
    if (H_point) *H_point = Hb * R_WB_t;
    if (H_ext) *H_ext = Hp * inverseActJacobian(p_C);
  }
  return uv - z;
}

}  // namespace detail

/// Pixel observation z of landmark L(j) from the camera on pose X(i); T_B_C fixed.
template <class Camera>
class ReprojectionFactor final : public NoiseModelFactor<2, SE3, Vector3> {
 public:
  ReprojectionFactor(Key pose, Key point, const Vector2& measured, const Camera& camera, const SE3& T_B_C,
                     const NoiseModel& noise = defaultReprojectionNoise())
      : NoiseModelFactor(noise, {pose, point}), measured_(measured), camera_(camera), T_B_C_(T_B_C) {
    if (!measured.allFinite()) throw std::invalid_argument("ReprojectionFactor: measurement is not finite");
  }

  Residual evaluate(const SE3& T_W_B, const Vector3& p_W, Jacobian<SE3>* H_pose,
                    Jacobian<Vector3>* H_point) const override {
    return detail::reproject(camera_, T_W_B, p_W, T_B_C_, measured_, H_pose, H_point, nullptr);
  }

  const Vector2& measured() const { return measured_; }
  const Camera& camera() const { return camera_; }
  std::string name() const override { return "ReprojectionFactor"; }

 private:
  Vector2 measured_;
  Camera camera_;
  SE3 T_B_C_;
};

/// The same with the extrinsic T_B_C as variable E(k) (calibration); hold it in
/// OptimizerParams::fixed to use a known one.
template <class Camera>
class ReprojectionExtrinsicFactor final : public NoiseModelFactor<2, SE3, Vector3, SE3> {
 public:
  ReprojectionExtrinsicFactor(Key pose, Key point, Key extrinsic, const Vector2& measured, const Camera& camera,
                              const NoiseModel& noise = defaultReprojectionNoise())
      : NoiseModelFactor(noise, {pose, point, extrinsic}), measured_(measured), camera_(camera) {
    if (!measured.allFinite()) throw std::invalid_argument("ReprojectionExtrinsicFactor: measurement is not finite");
  }

  Residual evaluate(const SE3& T_W_B, const Vector3& p_W, const SE3& T_B_C, Jacobian<SE3>* H_pose,
                    Jacobian<Vector3>* H_point, Jacobian<SE3>* H_ext) const override {
    return detail::reproject(camera_, T_W_B, p_W, T_B_C, measured_, H_pose, H_point, H_ext);
  }

  const Vector2& measured() const { return measured_; }
  std::string name() const override { return "ReprojectionExtrinsicFactor"; }

 private:
  Vector2 measured_;
  Camera camera_;
};

}  // namespace strata
