// Manifold traits: how the solver moves a variable type along its tangent space.
// A type is usable as a variable when Manifold<T> gives kDim, retract and local; group types
// (SO3, SE3, SE2, user types with the same members) get it for free, vectors and scalars below.
#pragma once

#include <Eigen/Core>
#include <string>
#include <type_traits>
#include <typeinfo>

namespace strata {

/// Default: T has kDim, retract(Tangent) and localCoordinates(T).
template <class T>
struct Manifold {
  static constexpr int kDim = T::kDim;
  using Tangent = Eigen::Matrix<double, kDim, 1>;
  static T retract(const T& x, const Tangent& d) { return x.retract(d); }
  static Tangent local(const T& x, const T& y) { return x.localCoordinates(y); }
};

/// Vector spaces (points, velocities, biases): x ⊕ d = x + d.
template <int N>
struct Manifold<Eigen::Matrix<double, N, 1>> {
  static_assert(N > 0, "variables need a fixed dimension");
  static constexpr int kDim = N;
  using T = Eigen::Matrix<double, N, 1>;
  using Tangent = T;
  static T retract(const T& x, const Tangent& d) { return x + d; }
  static Tangent local(const T& x, const T& y) { return y - x; }
};

/// Scalars (inverse depths): x ⊕ d = x + d.
template <>
struct Manifold<double> {
  static constexpr int kDim = 1;
  using Tangent = Eigen::Matrix<double, 1, 1>;
  static double retract(double x, const Tangent& d) { return x + d(0); }
  static Tangent local(double x, double y) { return Tangent(y - x); }
};

namespace detail {
std::string demangle(const char* mangled);
template <class T>
struct IsEigenVector : std::false_type {};
template <int N>
struct IsEigenVector<Eigen::Matrix<double, N, 1>> : std::true_type {};
}  // namespace detail

/// A readable name for error messages ("strata::SE3", "Vector3", "double").
template <class T>
std::string typeName() {
  if constexpr (detail::IsEigenVector<T>::value) {
    return "Vector" + std::to_string(T::RowsAtCompileTime);
  } else {
    return detail::demangle(typeid(T).name());
  }
}

}  // namespace strata
