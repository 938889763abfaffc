// PositionPriorFactor: an absolute position measurement z of a pose's translation (a GPS or motion-
// capture fix of the body origin), r = t − z. Unlike PriorFactor<SE3> with a loose rotation sigma,
// it leaves the rotation untouched: with T·Exp([δθ; δρ]), t ← t + R δρ, so ∂r/∂δ = [0, R].
#pragma once

#include <strata/core/factor.hpp>
#include <strata/core/se3.hpp>

namespace strata {

class PositionPriorFactor final : public NoiseModelFactor<3, SE3> {
 public:
  PositionPriorFactor(Key pose, const Vector3& position, const NoiseModel& noise)
      : NoiseModelFactor<3, SE3>(noise, {pose}), position_(position) {}

  Residual evaluate(const SE3& pose, Jacobian<SE3>* H) const override {
    if (H) {
      H->leftCols<3>().setZero();
      H->rightCols<3>() = pose.rotation().matrix();
    }
    return pose.translation() - position_;
  }

  const Vector3& position() const { return position_; }
  std::string name() const override { return "PositionPriorFactor"; }

 private:
  Vector3 position_;
};

}  // namespace strata
