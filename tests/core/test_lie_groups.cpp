// Lie-group identities and Jacobians of SO3, SE3, SE2, checked numerically; SE3 interpolation and
// Similarity3.
#include <catch2/catch.hpp>
#include <random>
#include <strata/core/se2.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/sim3.hpp>

using namespace strata;

namespace {
std::mt19937 rng(42);
Eigen::VectorXd randomVec(int n, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = g(rng);
  return v;
}
// Numerical derivative of f: R^n -> R^m at 0.
template <class F>
Eigen::MatrixXd numericJacobian(F f, int n, double h = 1e-6) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd f0 = f(d);
  Eigen::MatrixXd J(f0.size(), n);
  for (int i = 0; i < n; ++i) {
    d.setZero();
    d(i) = h;
    Eigen::VectorXd fp = f(d);
    d(i) = -h;
    J.col(i) = (fp - f(d)) / (2 * h);
  }
  return J;
}
}  // namespace

TEST_CASE("SO3 exp and log are inverse, also near zero and near pi", "[lie]") {
  for (double scale : {1e-9, 1e-4, 0.5, 2.0}) {
    for (int k = 0; k < 20; ++k) {
      Vector3 w = randomVec(3, scale);
      if (w.norm() > 3.1) w *= 3.1 / w.norm();
      CHECK((SO3::exp(w).log() - w).norm() < 1e-12 + 1e-12 * w.norm());
    }
  }
  // Close to π: the axis and angle survive.
  const Vector3 axis = Vector3(1, 2, 3).normalized();
  for (double theta : {M_PI - 1e-3, M_PI - 1e-7, M_PI}) {
    const Vector3 w = SO3::exp(theta * axis).log();
    CHECK(std::abs(w.norm() - theta) < 1e-9);
    CHECK(std::abs(std::abs(w.normalized().dot(axis)) - 1.0) < 1e-9);
  }
}

TEST_CASE("SO3 matrix exp matches the Rodrigues formula and hat/vee are inverse", "[lie]") {
  const Vector3 w(0.3, -0.2, 0.9);
  const double t = w.norm();
  const Matrix3 W = hat3(w);
  const Matrix3 R = Matrix3::Identity() + std::sin(t) / t * W + (1 - std::cos(t)) / (t * t) * W * W;
  CHECK((SO3::exp(w).matrix() - R).norm() < 1e-12);
  CHECK((vee3(W) - w).norm() < 1e-15);
  CHECK((W * Vector3(1, 2, 3) - w.cross(Vector3(1, 2, 3))).norm() < 1e-15);
}

TEST_CASE("SO3 right Jacobian and its inverse match numerical derivatives", "[lie]") {
  for (double scale : {1e-6, 0.3, 1.5}) {
    const Vector3 w = randomVec(3, scale);
    // Exp(w + δ) = Exp(w)·Exp(Jr δ)  ⇒  Jr = d/dδ Log(Exp(w)⁻¹ Exp(w + δ)).
    const Eigen::MatrixXd Jn = numericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (SO3::exp(w).inverse() * SO3::exp(w + d)).log();
        },
        3);
    CHECK((SO3::rightJacobian(w) - Jn).norm() < 1e-7);
    CHECK((SO3::rightJacobianInverse(w) * SO3::rightJacobian(w) - Matrix3::Identity()).norm() < 1e-10);
    CHECK((SO3::leftJacobian(w) - SO3::exp(w).matrix() * SO3::rightJacobian(w)).norm() < 1e-10);
  }
  // Stays finite at θ = π, where sin θ = 0.
  const Matrix3 Ji = SO3::rightJacobianInverse(Vector3(M_PI, 0, 0));
  CHECK(Ji.allFinite());
}

TEST_CASE("SO3 compose, inverse and act Jacobians", "[lie]") {
  const SO3 A = SO3::exp(Vector3(0.1, 0.5, -0.3)), B = SO3::exp(Vector3(-0.7, 0.2, 0.4));
  const Vector3 p(1, -2, 0.5);
  Matrix3 HA, HB, Hi, HR, Hp;
  const SO3 AB = A.compose(B, &HA, &HB);
  auto local = [&](const SO3& x) -> Eigen::VectorXd { return AB.localCoordinates(x); };
  CHECK((HA - numericJacobian([&](const Eigen::VectorXd& d) { return local(A.retract(d) * B); }, 3)).norm() < 1e-7);
  CHECK((HB - numericJacobian([&](const Eigen::VectorXd& d) { return local(A * B.retract(d)); }, 3)).norm() < 1e-7);
  const SO3 Ai = A.inverse(&Hi);
  CHECK((Hi - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
           return Ai.localCoordinates(A.retract(d).inverse());
         }, 3)).norm() < 1e-7);
  A.act(p, &HR, &Hp);
  CHECK((HR - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return A.retract(d) * p; }, 3)).norm() < 1e-7);
  CHECK((Hp - A.matrix()).norm() < 1e-15);
  CHECK(((A * B).matrix() - A.matrix() * B.matrix()).norm() < 1e-14);
}

TEST_CASE("SE3 exp/log, matrix form, adjoint", "[lie]") {
  for (double scale : {1e-8, 0.2, 1.0}) {
    Vector6 xi = randomVec(6, scale);
    const SE3 T = SE3::exp(xi);
    CHECK((T.log() - xi).norm() < 1e-10);
    // exp of the 4×4 twist matrix by series, as an independent check.
    Eigen::Matrix4d X = SE3::hat(xi), term = Eigen::Matrix4d::Identity(), sum = term;
    for (int k = 1; k < 30; ++k) {
      term = term * X / k;
      sum += term;
    }
    CHECK((T.matrix() - sum).norm() < 1e-10);
    const Vector6 eta = randomVec(6, 0.3);
    CHECK((T * SE3::exp(eta) * T.inverse()).isApprox(SE3::exp(T.Adj() * eta), 1e-10));
  }
  CHECK((SE3::vee(SE3::hat(Vector6(1, 2, 3, 4, 5, 6))) - Vector6(1, 2, 3, 4, 5, 6)).norm() == 0.0);
}

TEST_CASE("SE3 right Jacobian and its inverse match numerical derivatives", "[lie]") {
  for (double scale : {1e-7, 0.3, 1.2}) {
    const Vector6 xi = randomVec(6, scale);
    const Eigen::MatrixXd Jn = numericJacobian(
        [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
          return (SE3::exp(xi).inverse() * SE3::exp(xi + d)).log();
        },
        6);
    CHECK((SE3::rightJacobian(xi) - Jn).norm() < 1e-6);
    CHECK((SE3::rightJacobianInverse(xi) * SE3::rightJacobian(xi) - Matrix6::Identity()).norm() < 1e-9);
    // dLog/dT = Jr⁻¹(Log T).
    const SE3 T = SE3::exp(xi);
    Matrix6 H;
    T.log(&H);
    const Eigen::MatrixXd Hn = numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return T.retract(d).log(); }, 6);
    CHECK((H - Hn).norm() < 1e-6);
  }
}

TEST_CASE("SE3 compose, inverse and act Jacobians", "[lie]") {
  const SE3 A = SE3::exp((Vector6() << 0.1, 0.5, -0.3, 1, 2, 3).finished());
  const SE3 B = SE3::exp((Vector6() << -0.7, 0.2, 0.4, -1, 0.5, 2).finished());
  const Vector3 p(1, -2, 0.5);
  Matrix6 HA, HB, Hi;
  const SE3 AB = A.compose(B, &HA, &HB);
  CHECK((HA - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return AB.localCoordinates(A.retract(d) * B); }, 6)).norm() < 1e-6);
  CHECK((HB - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return AB.localCoordinates(A * B.retract(d)); }, 6)).norm() < 1e-6);
  const SE3 Ai = A.inverse(&Hi);
  CHECK((Hi - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return Ai.localCoordinates(A.retract(d).inverse()); }, 6)).norm() < 1e-6);
  Eigen::Matrix<double, 3, 6> HT;
  Matrix3 Hp;
  A.act(p, &HT, &Hp);
  CHECK((HT - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return A.retract(d) * p; }, 6)).norm() < 1e-6);
  CHECK(((A * B).matrix() - A.matrix() * B.matrix()).norm() < 1e-12);
  CHECK((A * p - (A.matrix() * p.homogeneous()).head<3>()).norm() < 1e-12);
}

TEST_CASE("SE3 interpolation follows the geodesic: ends, constant twist, screw motion", "[lie]") {
  const SE3 a = SE3::exp((Vector6() << 0.1, 0.5, -0.3, 1, 2, 3).finished());
  const SE3 b = SE3::exp((Vector6() << -0.7, 0.2, 0.4, -1, 0.5, 2).finished());
  CHECK(interpolate(a, b, 0.0).isApprox(a, 1e-12));
  CHECK(interpolate(a, b, 1.0).isApprox(b, 1e-12));
  // Equal steps along the geodesic: every step is the same relative motion.
  const SE3 q1 = interpolate(a, b, 0.25), q2 = interpolate(a, b, 0.5), q3 = interpolate(a, b, 0.75);
  CHECK((q1.inverse() * q2).isApprox(a.inverse() * q1, 1e-10));
  CHECK((q2.inverse() * q3).isApprox(a.inverse() * q1, 1e-10));
  CHECK((q3.inverse() * b).isApprox(a.inverse() * q1, 1e-10));
  // The rotation is the slerp of the end rotations.
  CHECK(q1.rotation().isApprox(SO3(a.quaternion().slerp(0.25, b.quaternion())), 1e-10));
  // A half turn about z with a 1 m advance along z is a helix: at s = 0.5 the position is on the
  // circle about the screw axis through (x, y) = (0, 0.5), a quarter turn on, not on the chord.
  const SE3 start(SO3(), Vector3(0, 0, 0));
  const SE3 end(SO3::exp(Vector3(0, 0, M_PI - 1e-9)), Vector3(0, 1, 1));
  const SE3 mid = interpolate(start, end, 0.5);
  CHECK((mid.translation() - Vector3(0.5, 0.5, 0.5)).norm() < 1e-6);
  CHECK(mid.rotation().isApprox(SO3::exp(Vector3(0, 0, 0.5 * (M_PI - 1e-9))), 1e-12));
  // Without rotation it is the straight line.
  const SE3 c(SO3(), Vector3(1, 2, 3)), d(SO3(), Vector3(3, 2, -1));
  CHECK((interpolate(c, d, 0.3).translation() - Vector3(1.6, 2, 1.8)).norm() < 1e-12);
}

TEST_CASE("Similarity3 composes, inverts and acts as x -> s R x + t", "[lie][sim3]") {
  const Similarity3 A(2.5, SO3::exp(Vector3(0.3, -0.2, 0.9)), Vector3(1, -2, 0.5));
  const Similarity3 B(0.4, SO3::exp(Vector3(-1.1, 0.4, 0.2)), Vector3(-3, 0.2, 1));
  const Vector3 p(0.7, -1.3, 2.0);
  CHECK((A * p - (2.5 * (A.rotation() * p) + A.translation())).norm() < 1e-12);
  CHECK(((A * B) * p - A * (B * p)).norm() < 1e-12);
  CHECK(((A * B).matrix() - A.matrix() * B.matrix()).norm() < 1e-12);
  CHECK((A.inverse() * (A * p) - p).norm() < 1e-12);
  CHECK((A * A.inverse()).isApprox(Similarity3::identity(), 1e-12));
  CHECK(Similarity3::fromMatrix(A.matrix()).isApprox(A, 1e-12));
  // A pose carried by S keeps a rigid rotation; its position is S applied to the old position.
  const SE3 T = SE3::exp((Vector6() << 0.1, 0.5, -0.3, 1, 2, 3).finished());
  const SE3 TS = A.transformPose(T);
  CHECK(TS.rotation().isApprox(A.rotation() * T.rotation(), 1e-12));
  CHECK((TS.translation() - A * T.translation()).norm() < 1e-12);
  CHECK_THROWS_AS(Similarity3(0.0, SO3(), Vector3::Zero()), std::invalid_argument);
}

TEST_CASE("SE2 exp/log, adjoint and Jacobians", "[lie]") {
  for (double w : {0.0, 1e-8, 0.4, -2.5, 3.1}) {
    const Eigen::Vector3d xi(0.7, -1.3, w);
    CHECK((SE2::exp(xi).log() - xi).norm() < 1e-10);
    // Against the 3×3 matrix exponential series.
    Eigen::Matrix3d X = Eigen::Matrix3d::Zero();
    X(0, 1) = -w;
    X(1, 0) = w;
    X(0, 2) = xi.x();
    X(1, 2) = xi.y();
    Eigen::Matrix3d term = Eigen::Matrix3d::Identity(), sum = term;
    for (int k = 1; k < 40; ++k) {
      term = term * X / k;
      sum += term;
    }
    CHECK((SE2::exp(xi).matrix() - sum).norm() < 1e-10);
  }
  const SE2 A(1, 2, 0.3), B(-0.5, 0.7, -1.2);
  const Eigen::Vector3d eta(0.1, -0.2, 0.3);
  CHECK((A * SE2::exp(eta) * A.inverse()).isApprox(SE2::exp(A.Adj() * eta), 1e-12));
  Eigen::Matrix3d HA, HB, Hi;
  const SE2 AB = A.compose(B, &HA, &HB);
  CHECK((HA - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return AB.localCoordinates(A.retract(d) * B); }, 3)).norm() < 1e-7);
  const SE2 Ai = A.inverse(&Hi);
  CHECK((Hi - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return Ai.localCoordinates(A.retract(d).inverse()); }, 3)).norm() < 1e-7);
  Eigen::Matrix<double, 2, 3> HT;
  const Eigen::Vector2d p(0.4, -2);
  A.act(p, &HT, nullptr);
  CHECK((HT - numericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return A.retract(d) * p; }, 3)).norm() < 1e-7);
  CHECK(wrapAngle(M_PI) == Approx(M_PI));
  CHECK(wrapAngle(-M_PI) == Approx(M_PI));
  CHECK(wrapAngle(3 * M_PI + 0.1) == Approx(-M_PI + 0.1));
}
