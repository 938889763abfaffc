// The camera of "Bundle Adjustment in the Large" (Agarwal et al., ECCV 2010; the BAL / Bundler
// format): world-to-camera pose, focal length f and radial distortion k1, k2. With P = R X + t,
//   p = −(P_x, P_y)/P_z,  r(p) = 1 + k1 |p|² + k2 |p|⁴,  uv = f · r(p) · p
// (the camera looks down −z, hence the sign). A 9-dof variable: pose T_C_W ⊕ [ω; v] = T·Exp, and
// f, k1, k2 additively.
#pragma once

#include <strata/core/factor.hpp>
#include <strata/core/se3.hpp>

namespace strata {

using Vector9 = Eigen::Matrix<double, 9, 1>;

struct BalCamera {
  static constexpr int kDim = 9;
  SE3 T_C_W;
  double f = 1.0, k1 = 0.0, k2 = 0.0;

  BalCamera retract(const Vector9& d) const {
    return {T_C_W.retract(d.head<6>()), f + d(6), k1 + d(7), k2 + d(8)};
  }
  Vector9 localCoordinates(const BalCamera& o) const {
    Vector9 d;
    d << T_C_W.localCoordinates(o.T_C_W), o.f - f, o.k1 - k1, o.k2 - k2;
    return d;
  }
};

/// Residual uv(camera, X) − z in pixels; unit noise by default, so the cost is ½ Σ squared pixel
/// errors, BAL's (and Ceres' bundle_adjuster's) objective.
class BalReprojectionFactor final : public NoiseModelFactor<2, BalCamera, Vector3> {
 public:
  BalReprojectionFactor(Key camera, Key point, const Eigen::Vector2d& measured,
                        const NoiseModel& noise = NoiseModel::unit(2))
      : NoiseModelFactor(noise, {camera, point}), measured_(measured) {}

  Residual evaluate(const BalCamera& c, const Vector3& X, Jacobian<BalCamera>* Hc, Jacobian<Vector3>* Hx) const override {
    const Matrix3 R = c.T_C_W.rotation().matrix();
    const Vector3 P = R * X + c.T_C_W.translation();
    if (!(std::abs(P.z()) > 1e-12)) {
      // On the camera plane the projection is undefined: a constant penalty, zero Jacobians.
      if (Hc) Hc->setZero();
      if (Hx) Hx->setZero();
      return Residual::Constant(2.0 * std::max(c.f, 1.0));
    }
    const double iz = 1.0 / P.z();
    const Eigen::Vector2d p(-P.x() * iz, -P.y() * iz);
    const double r2 = p.squaredNorm();
    const double dist = 1.0 + r2 * (c.k1 + c.k2 * r2);
    const Residual r = c.f * dist * p - measured_;
    if (Hc || Hx) {
      // ∂uv/∂p = f (dist·I + p (∂dist/∂p)ᵀ), ∂dist/∂p = 2 (k1 + 2 k2 r²) p; ∂p/∂P = [−1/z 0 x/z²; 0 −1/z y/z²].
      const Eigen::Matrix2d Jp = c.f * (dist * Eigen::Matrix2d::Identity() + 2.0 * (c.k1 + 2.0 * c.k2 * r2) * p * p.transpose());
      Eigen::Matrix<double, 2, 3> JP;
      JP << -iz, 0.0, P.x() * iz * iz, 0.0, -iz, P.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> J = Jp * JP;  // ∂uv/∂P
      if (Hx) *Hx = J * R;
      if (Hc) {
        // P = T·Exp(δ)·X: ∂P/∂ω = −R [X]×, ∂P/∂v = R.
        const Eigen::Matrix<double, 2, 3> JR = J * R;
        Hc->leftCols<3>() = -JR * hat3(X);
        Hc->middleCols<3>(3) = JR;
        Hc->col(6) = dist * p;
        Hc->col(7) = c.f * r2 * p;
        Hc->col(8) = c.f * r2 * r2 * p;
      }
    }
    return r;
  }

  const Eigen::Vector2d& measured() const { return measured_; }
  std::string name() const override { return "BalReprojectionFactor"; }

 private:
  Eigen::Vector2d measured_;
};

}  // namespace strata
