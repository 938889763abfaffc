// PriorFactor<T>: a Gaussian prior on one variable, r = chart(Z⁻¹·X) for groups, r = x − z for
// vectors and scalars.
#pragma once

#include <type_traits>

#include <strata/core/factor.hpp>
#include <strata/factors/lie_chart.hpp>

namespace strata {

template <class T>
class PriorFactor final : public NoiseModelFactor<Manifold<T>::kDim, T> {
  using Base = NoiseModelFactor<Manifold<T>::kDim, T>;

 public:
  using typename Base::Residual;
  using JacobianT = typename Base::template Jacobian<T>;

  PriorFactor(Key key, const T& prior, const NoiseModel& noise) : Base(noise, {key}), prior_(prior) {}

  Residual evaluate(const T& x, JacobianT* H) const override {
    if constexpr (std::is_floating_point_v<T>) {  // a scalar variable (inverse depth)
      if (H) H->setIdentity();
      return Residual(x - prior_);
    } else if constexpr (detail::IsEigenVector<T>::value) {
      if (H) H->setIdentity();
      return x - prior_;
    } else {
      return LieChart<T>::residual(prior_.inverse() * x, H);
    }
  }

  const T& prior() const { return prior_; }
  std::string name() const override { return "PriorFactor<" + typeName<T>() + ">"; }

 private:
  T prior_;
};

}  // namespace strata
