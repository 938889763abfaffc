// Checks analytic factor Jacobians against central numerical differences on the manifold:
//   ∂r/∂δ_k ≈ (r(x ⊕_k h·e_i) − r(x ⊕_k −h·e_i)) / 2h   for every key k and tangent direction i.
// Every factor test in the project uses it.
#pragma once

#include <Eigen/Core>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <strata/core/factor.hpp>

namespace strata::testing {

struct JacobianCheck {
  bool ok = true;
  double max_abs_error = 0.0;
  std::string report;  // which key / entry failed
};

namespace detail {
inline void compareBlock(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric, Key key,
                         double tol, JacobianCheck& out) {
  const Eigen::MatrixXd diff = analytic - numeric;
  const double err = diff.cwiseAbs().maxCoeff();
  out.max_abs_error = std::max(out.max_abs_error, err);
  // Relative to the entry size, so that large Jacobians (pixels) and small ones compare alike.
  const double scale = 1.0 + numeric.cwiseAbs().maxCoeff();
  if (!(err <= tol * scale)) {
    out.ok = false;
    std::ostringstream s;
    s << "Jacobian w.r.t. " << keyName(key) << " differs by " << err << "\nanalytic:\n"
      << analytic << "\nnumeric:\n" << numeric << "\n";
    out.report += s.str();
  }
}
}  // namespace detail

/// Any Factor: compares the A of linearize() with numerical derivatives of its b. Valid where the
/// robust kernel (if any) is in its quadratic region, since IRLS ignores the weight's derivative.
inline JacobianCheck checkFactorJacobians(const Factor& factor, const Values& values, double h = 1e-6,
                                          double tol = 1e-5) {
  JacobianCheck out;
  LinearizedFactor lin;
  factor.linearize(values, lin);
  int col = 0;
  for (Key k : factor.keys()) {
    const int d = values.dim(k);
    Eigen::MatrixXd numeric(lin.b.size(), d);
    for (int i = 0; i < d; ++i) {
      Eigen::VectorXd step = Eigen::VectorXd::Zero(d);
      LinearizedFactor plus, minus;
      Values vp = values, vm = values;
      step(i) = h;
      vp.retractInPlace(k, step.data());
      step(i) = -h;
      vm.retractInPlace(k, step.data());
      factor.linearize(vp, plus);
      factor.linearize(vm, minus);
      numeric.col(i) = (plus.b - minus.b) / (2.0 * h);
    }
    detail::compareBlock(lin.A.middleCols(col, d), numeric, k, tol, out);
    col += d;
  }
  return out;
}

namespace detail {
template <int R, class... Vars, std::size_t... I>
JacobianCheck checkTyped(const NoiseModelFactor<R, Vars...>& f, const Values& values, double h, double tol,
                         std::index_sequence<I...>) {
  using F = NoiseModelFactor<R, Vars...>;
  using Tuple = std::tuple<Vars...>;
  const Tuple x{values.at<Vars>(f.keys()[I])...};
  std::tuple<typename F::template Jacobian<Vars>...> H;
  f.evaluate(std::get<I>(x)..., &std::get<I>(H)...);
  auto eval = [&](const Tuple& xs) {
    return f.evaluate(std::get<I>(xs)..., static_cast<typename F::template Jacobian<Vars>*>(nullptr)...);
  };
  JacobianCheck out;
  auto checkOne = [&](auto J) {
    constexpr std::size_t j = decltype(J)::value;
    using T = std::tuple_element_t<j, Tuple>;
    constexpr int d = Manifold<T>::kDim;
    Eigen::MatrixXd numeric(R, d);
    for (int i = 0; i < d; ++i) {
      typename Manifold<T>::Tangent step = Manifold<T>::Tangent::Zero();
      Tuple xp = x, xm = x;
      step(i) = h;
      std::get<j>(xp) = Manifold<T>::retract(std::get<j>(x), step);
      step(i) = -h;
      std::get<j>(xm) = Manifold<T>::retract(std::get<j>(x), step);
      numeric.col(i) = (eval(xp) - eval(xm)) / (2.0 * h);
    }
    compareBlock(std::get<j>(H), numeric, f.keys()[j], tol, out);
  };
  (checkOne(std::integral_constant<std::size_t, I>{}), ...);
  return out;
}
}  // namespace detail

/// A NoiseModelFactor: compares the Jacobians of `evaluate` (before whitening and any robust
/// kernel) with numerical derivatives of its residual, on typed variables.
template <int R, class... Vars>
JacobianCheck checkJacobians(const NoiseModelFactor<R, Vars...>& factor, const Values& values,
                             double h = 1e-6, double tol = 1e-5) {
  return detail::checkTyped(factor, values, h, tol, std::index_sequence_for<Vars...>{});
}

}  // namespace strata::testing
