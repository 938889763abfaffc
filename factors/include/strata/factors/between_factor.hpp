// BetweenFactor<T>: a relative measurement Z of T_i⁻¹·T_j, residual r = chart(Z⁻¹·T_i⁻¹·T_j)
// (r = (x_j − x_i) − z for vectors).
//
// Jacobians with H = T_i⁻¹T_j, E = Z⁻¹H and C = d chart / dE (LieChart):
//   T_j ⊕ δ  ⇒  E·Exp(δ)                       ⇒  ∂r/∂δ_j = C
//   T_i ⊕ δ  ⇒  E·H⁻¹·Exp(−δ)·H = E·Exp(−Adj(H⁻¹)δ)  ⇒  ∂r/∂δ_i = −C·Adj(H⁻¹)
#pragma once

#include <strata/core/factor.hpp>
#include <strata/factors/lie_chart.hpp>

namespace strata {

template <class T>
class BetweenFactor final : public NoiseModelFactor<Manifold<T>::kDim, T, T> {
  using Base = NoiseModelFactor<Manifold<T>::kDim, T, T>;

 public:
  using typename Base::Residual;
  using JacobianT = typename Base::template Jacobian<T>;

  BetweenFactor(Key key_i, Key key_j, const T& measured, const NoiseModel& noise)
      : Base(noise, {key_i, key_j}), measured_(measured) {}

  Residual evaluate(const T& xi, const T& xj, JacobianT* Hi, JacobianT* Hj) const override {
    if constexpr (detail::IsEigenVector<T>::value) {
      if (Hi) *Hi = -JacobianT::Identity();
      if (Hj) Hj->setIdentity();
      return (xj - xi) - measured_;
    } else {
      const T H = xi.inverse() * xj;
      JacobianT C;
      const Residual r = LieChart<T>::residual(measured_.inverse() * H, (Hi || Hj) ? &C : nullptr);
      if (Hi) *Hi = -C * H.inverse().Adj();
      if (Hj) *Hj = C;
      return r;
    }
  }

  const T& measured() const { return measured_; }
  std::string name() const override { return "BetweenFactor<" + typeName<T>() + ">"; }

 private:
  T measured_;
};

}  // namespace strata
