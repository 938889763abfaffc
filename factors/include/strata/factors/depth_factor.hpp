// DepthFactor: a LiDAR depth measurement of an inverse-depth landmark D(j) in its host camera
// (what makes the visual-inertial pipeline "depth-enhanced", as in LIMO / DEMO).
//
// The LiDAR's noise is Gaussian in depth, not in inverse depth, so the residual is written in the
// measurement space:  r = s/ρ − d,  ∂r/∂ρ = −s/ρ²,  with s = 1 for a range along the unit bearing
// (p = b/ρ, ‖p‖ = 1/ρ) and s = b_z for the z-depth of a depth image. Linearising σ into inverse
// depth (σ_ρ = σ/d²) instead is wrong where it matters most, close to the sensor's minimum range,
// where σ is a large fraction of d: fusing 0.20 m and 0.25 m there gives the harmonic rather than
// the arithmetic mean.
// Near ρ → 0 (far points) s/ρ explodes; below ρ_floor = s/(1000 d) the residual continues along its
// tangent, so it is finite, continuous and still pushes ρ back towards s/d.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include <strata/core/factor.hpp>

namespace strata {

class DepthFactor final : public NoiseModelFactor<1, double> {
 public:
  /// Range `measured` (m) of the landmark from the host camera centre, σ = `sigma` (m); the
  /// sensor reports nothing below `min_range`, so a smaller measurement is bad input.
  /// Like every camera factor it is robust by default (Huber at 1.345σ): LiDAR-to-feature
  /// association picks the background at depth edges.
  static DepthFactor range(Key inverse_depth, double measured, double sigma, double min_range = 0.0,
                           const RobustKernel& kernel = RobustKernel::huber()) {
    return DepthFactor(inverse_depth, measured, sigma, min_range, 1.0, kernel);
  }
  /// z-depth (along the camera's optical axis) of a landmark with unit host bearing `bearing_z`
  /// (its z component; must be > 0: a z-depth exists only in front of the camera).
  static DepthFactor zDepth(Key inverse_depth, double measured, double sigma, double bearing_z, double min_range = 0.0,
                            const RobustKernel& kernel = RobustKernel::huber()) {
    if (!(bearing_z > 0.0 && bearing_z <= 1.0 + 1e-12))
      throw std::invalid_argument("DepthFactor: z-depth needs a bearing in front of the camera, " + keyName(inverse_depth) +
                                  " has bearing z " + std::to_string(bearing_z));
    return DepthFactor(inverse_depth, measured, sigma, min_range, bearing_z, kernel);
  }

  Residual evaluate(const double& rho, Jacobian<double>* H) const override {
    const double rho_eval = std::isfinite(rho) ? std::max(rho, rho_floor_) : rho_floor_;
    const double depth = scale_ / rho_eval;
    const double slope = -depth / rho_eval;
    if (H) (*H)(0) = slope;
    // Tangent continuation below the floor (and for a non-finite ρ, a finite residual).
    const double extra = std::isfinite(rho) && rho < rho_floor_ ? slope * (rho - rho_floor_) : 0.0;
    return Residual(depth - measured_ + extra);
  }

  double measured() const { return measured_; }
  double sigma() const { return sigma_; }
  std::string name() const override { return "DepthFactor"; }

 private:
  DepthFactor(Key key, double measured, double sigma, double min_range, double scale, const RobustKernel& kernel)
      : NoiseModelFactor(checkedNoise(key, sigma).robust(kernel), {key}), measured_(measured), sigma_(sigma), scale_(scale) {
    if (!std::isfinite(measured) || !(measured > 0.0))
      throw std::invalid_argument("DepthFactor: depth of " + keyName(key) + " must be positive and finite, got " +
                                  std::to_string(measured));
    if (!(min_range >= 0.0) || measured < min_range)
      throw std::invalid_argument("DepthFactor: depth " + std::to_string(measured) + " m of " + keyName(key) +
                                  " is below the sensor's minimum range " + std::to_string(min_range) + " m");
    rho_floor_ = scale_ / (1000.0 * measured);
  }
  static NoiseModel checkedNoise(Key key, double sigma) {
    if (!(sigma > 0.0) || !std::isfinite(sigma))
      throw std::invalid_argument("DepthFactor: sigma of " + keyName(key) + " must be positive, got " + std::to_string(sigma));
    return NoiseModel::isotropic(1, sigma);
  }

  double measured_, sigma_, scale_, rho_floor_ = 0.0;
};

}  // namespace strata
