// Robust kernels ρ(s) of the squared whitened residual norm s = ‖r‖² (Ceres' convention), applied by
// iteratively reweighted least squares: a factor's cost is ½ρ(s), and its linearisation is scaled by
// √ρ'(s) (GTSAM's reweighting scheme).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace strata {

class RobustKernel {
 public:
  enum class Type { kNone, kHuber, kCauchy, kTukey, kGemanMcClure };

  RobustKernel() = default;
  /// `k` is the kernel's scale in whitened units (sigmas): where it departs from least squares.
  RobustKernel(Type type, double k) : type_(type), k_(k), k2_(k * k) {
    if (type != Type::kNone && !(k > 0.0 && std::isfinite(k)))
      throw std::invalid_argument("RobustKernel: scale must be positive and finite, got " + std::to_string(k));
  }
  static RobustKernel none() { return {}; }
  /// ρ(s) = s for s ≤ k², 2k√s − k² beyond: quadratic core, linear tails.
  static RobustKernel huber(double k = 1.345) { return {Type::kHuber, k}; }
  /// ρ(s) = k² log(1 + s/k²).
  static RobustKernel cauchy(double k = 1.0) { return {Type::kCauchy, k}; }
  /// ρ(s) = k²/3 (1 − (1 − s/k²)³) for s ≤ k², k²/3 beyond: outliers get zero weight.
  static RobustKernel tukey(double k = 4.6851) { return {Type::kTukey, k}; }
  /// ρ(s) = s k² / (k² + s).
  static RobustKernel gemanMcClure(double k = 1.0) { return {Type::kGemanMcClure, k}; }

  Type type() const { return type_; }
  double scale() const { return k_; }
  bool active() const { return type_ != Type::kNone; }

  double rho(double s) const {
    switch (type_) {
      case Type::kNone: return s;
      case Type::kHuber: return s <= k2_ ? s : 2.0 * k_ * std::sqrt(s) - k2_;
      case Type::kCauchy: return k2_ * std::log1p(s / k2_);
      case Type::kTukey: {
        if (s > k2_) return k2_ / 3.0;
        const double a = 1.0 - s / k2_;
        return k2_ / 3.0 * (1.0 - a * a * a);
      }
      case Type::kGemanMcClure: return s * k2_ / (k2_ + s);
    }
    return s;
  }
  /// ρ'(s): the IRLS weight.
  double weight(double s) const {
    switch (type_) {
      case Type::kNone: return 1.0;
      case Type::kHuber: return s <= k2_ ? 1.0 : k_ / std::sqrt(s);
      case Type::kCauchy: return 1.0 / (1.0 + s / k2_);
      case Type::kTukey: {
        if (s > k2_) return 0.0;
        const double a = 1.0 - s / k2_;
        return a * a;
      }
      case Type::kGemanMcClure: {
        const double d = k2_ + s;
        return k2_ * k2_ / (d * d);
      }
    }
    return 1.0;
  }
  std::string name() const {
    switch (type_) {
      case Type::kNone: return "none";
      case Type::kHuber: return "huber";
      case Type::kCauchy: return "cauchy";
      case Type::kTukey: return "tukey";
      case Type::kGemanMcClure: return "geman_mcclure";
    }
    return "?";
  }

 private:
  Type type_ = Type::kNone;
  double k_ = 0.0, k2_ = 0.0;
};

}  // namespace strata
