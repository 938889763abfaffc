// Camera models: closed-form projections, project/unproject round trips, analytic Jacobians against
// central differences, and refusal (not garbage) outside the field of view, including fisheye rays
// beyond 90° off axis.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <strata/factors/camera/equidistant_camera.hpp>
#include <strata/factors/camera/pinhole_camera.hpp>
#include <strata/factors/camera/radtan_camera.hpp>
#include <strata/factors/camera/unproject_jacobian.hpp>

using namespace strata;

namespace {

template <class Camera>
Matrix23 numericJacobian(const Camera& cam, const Eigen::Vector3d& p, double h = 1e-6) {
  Matrix23 J;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d a = p, b = p;
    a(i) += h;
    b(i) -= h;
    Vector2 ua, ub;
    REQUIRE(cam.project(a, ua));
    REQUIRE(cam.project(b, ub));
    J.col(i) = (ua - ub) / (2.0 * h);
  }
  return J;
}

template <class Camera>
void checkProjectionJacobian(const Camera& cam, const Eigen::Vector3d& p) {
  Vector2 uv;
  Matrix23 H;
  REQUIRE(cam.project(p, uv, &H));
  const Matrix23 N = numericJacobian(cam, p);
  INFO("point " << p.transpose() << "\nanalytic\n" << H << "\nnumeric\n" << N);
  CHECK((H - N).cwiseAbs().maxCoeff() < 1e-5 * (1.0 + N.cwiseAbs().maxCoeff()));
}

/// Direction at angle theta off the optical axis, azimuth phi.
Eigen::Vector3d ray(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

const PinholeIntrinsics kEurocK{458.654, 457.296, 367.215, 248.375};
const RadTanDistortion kEurocD{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
// A 195° fisheye (Kannala-Brandt fit of the kind Kalibr produces for such lenses).
const PinholeIntrinsics kFisheyeK{285.0, 286.0, 640.0, 512.0};
const EquidistantDistortion kFisheyeD{-0.012, 0.004, -0.0015, 0.0002};
constexpr double kHalfFov = 97.5 * M_PI / 180.0;

}  // namespace

TEST_CASE("Pinhole projection is fx x/z + cx and unprojects to the unit ray", "[camera]") {
  const PinholeCamera cam(kEurocK);
  const Eigen::Vector3d p(0.4, -0.3, 2.0);
  Vector2 uv;
  REQUIRE(cam.project(p, uv));
  CHECK(uv.x() == Approx(458.654 * 0.2 + 367.215));
  CHECK(uv.y() == Approx(457.296 * -0.15 + 248.375));
  const auto b = cam.unproject(uv);
  REQUIRE(b);
  CHECK((*b - p.normalized()).norm() < 1e-12);
  checkProjectionJacobian(cam, p);
  CHECK_FALSE(cam.project(Eigen::Vector3d(0.1, 0.1, -1.0), uv));
  CHECK_FALSE(cam.project(Eigen::Vector3d(0.1, 0.1, 0.0), uv));
  CHECK_THROWS_AS(PinholeCamera(PinholeIntrinsics{0.0, 1.0, 0.0, 0.0}), std::invalid_argument);
}

TEST_CASE("RadTan (EuRoC cam0) round trips over the whole image and has exact Jacobians", "[camera]") {
  const RadTanCamera cam(kEurocK, kEurocD);
  // Distortion with k1 = k2 = p = 0 is the pinhole.
  Vector2 a, b;
  const RadTanCamera plain(kEurocK, RadTanDistortion{});
  REQUIRE(plain.project(Eigen::Vector3d(0.3, 0.2, 1.5), a));
  REQUIRE(PinholeCamera(kEurocK).project(Eigen::Vector3d(0.3, 0.2, 1.5), b));
  CHECK((a - b).norm() < 1e-12);
  double worst = 0.0;
  for (int u = 0; u <= 752; u += 47) {
    for (int v = 0; v <= 480; v += 40) {
      const Vector2 px(u, v);
      const auto ray_c = cam.unproject(px);
      REQUIRE(ray_c);
      CHECK(std::abs(ray_c->norm() - 1.0) < 1e-12);
      Vector2 back;
      REQUIRE(cam.project(*ray_c * 3.0, back));
      worst = std::max(worst, (back - px).norm());
      checkProjectionJacobian(cam, *ray_c * 3.0);
    }
  }
  CHECK(worst < 1e-6);
}

TEST_CASE("RadTan unprojection fails where the distortion folds over", "[camera]") {
  // d(r) = r (1 − 0.5 r²) peaks at r = √(2/3), d = 0.544: no ray maps beyond that radius.
  const RadTanCamera cam(PinholeIntrinsics{400, 400, 0, 0}, RadTanDistortion{-0.5, 0.0, 0.0, 0.0});
  CHECK(cam.unproject(Vector2(400 * 0.50, 0.0)));
  CHECK_FALSE(cam.unproject(Vector2(400 * 0.60, 0.0)));
  CHECK_FALSE(cam.unproject(Vector2(400 * 0.45, 400 * 0.45)));
  CHECK_FALSE(cam.unproject(Vector2(NAN, 0.0)));
}

TEST_CASE("Equidistant fisheye round trips up to 97.5 degrees off axis, beyond the image plane", "[camera]") {
  const EquidistantCamera cam(kFisheyeK, kFisheyeD, kHalfFov);
  double worst_px = 0.0, worst_ray = 0.0;
  for (double deg = 0.0; deg <= 97.0; deg += 3.5) {
    for (double phi = -3.0; phi < 3.2; phi += 0.7) {
      const Eigen::Vector3d d = ray(deg * M_PI / 180.0, phi);
      Vector2 uv;
      REQUIRE(cam.project(2.5 * d, uv));
      const auto back = cam.unproject(uv);
      REQUIRE(back);
      worst_ray = std::max(worst_ray, (*back - d).norm());
      Vector2 uv2;
      REQUIRE(cam.project(*back, uv2));
      worst_px = std::max(worst_px, (uv2 - uv).norm());
      if (deg > 0.0) checkProjectionJacobian(cam, 2.5 * d);
    }
  }
  CHECK(worst_ray < 1e-9);
  CHECK(worst_px < 1e-6);
  // Equidistant without distortion: the image radius is fx·θ, also past 90°.
  const EquidistantCamera ideal(PinholeIntrinsics{300, 300, 0, 0}, EquidistantDistortion{}, kHalfFov);
  Vector2 uv;
  REQUIRE(ideal.project(ray(95.0 * M_PI / 180.0, 0.0), uv));
  CHECK(uv.x() == Approx(300.0 * 95.0 * M_PI / 180.0));
  CHECK(uv.y() == Approx(0.0).margin(1e-9));
  // A point behind the image plane (z < 0) at 95°: valid, with exact Jacobians.
  const Eigen::Vector3d behind = 4.0 * ray(95.0 * M_PI / 180.0, 0.4);
  REQUIRE(behind.z() < 0.0);
  checkProjectionJacobian(cam, behind);
}

TEST_CASE("Equidistant fisheye: on-axis points and limits of the field of view", "[camera]") {
  const EquidistantCamera cam(kFisheyeK, kFisheyeD, kHalfFov);
  Vector2 uv;
  Matrix23 H;
  REQUIRE(cam.project(Eigen::Vector3d(0.0, 0.0, 2.0), uv, &H));
  CHECK((uv - Vector2(640.0, 512.0)).norm() < 1e-12);
  // On the axis the model is a pinhole: ∂u/∂x = fx/z.
  CHECK(H(0, 0) == Approx(285.0 / 2.0));
  CHECK(H.allFinite());
  checkProjectionJacobian(cam, Eigen::Vector3d(1e-7, -2e-7, 2.0));
  // Outside the 195° cone, and straight behind: refused.
  CHECK_FALSE(cam.project(ray(99.0 * M_PI / 180.0, 1.0), uv));
  CHECK_FALSE(cam.project(Eigen::Vector3d(0.0, 0.0, -1.0), uv));
  CHECK_FALSE(cam.project(Eigen::Vector3d::Zero(), uv));
  // Pixels beyond the image circle of 97.5° do not unproject.
  const double td_max = cam.distortTheta(kHalfFov);
  CHECK(cam.unproject(Vector2(640.0 + 285.0 * 0.99 * td_max, 512.0)));
  CHECK_FALSE(cam.unproject(Vector2(640.0 + 285.0 * 1.05 * td_max, 512.0)));
  CHECK_FALSE(cam.unproject(Vector2(640.0, 512.0 + 286.0 * 3.0)));
  CHECK_THROWS_AS(EquidistantCamera(kFisheyeK, kFisheyeD, 3.5), std::invalid_argument);
}

TEST_CASE("Equidistant unprojection fails where theta_d(theta) stops increasing", "[camera]") {
  // θd = θ(1 − 0.3 θ²) peaks at θ = 1.054 rad, θd = 0.702: larger radii have no ray.
  const EquidistantCamera cam(PinholeIntrinsics{300, 300, 0, 0}, EquidistantDistortion{-0.3, 0, 0, 0}, kHalfFov);
  CHECK(cam.unproject(Vector2(300 * 0.6, 0.0)));
  CHECK_FALSE(cam.unproject(Vector2(300 * 0.75, 0.0)));
  Vector2 uv;
  CHECK_FALSE(cam.project(ray(1.2, 0.0), uv));  // past the fold, although inside max_theta
}

TEST_CASE("Unprojection Jacobians match numerical differences for every model, also past 90 degrees", "[camera]") {
  const PinholeCamera pin(kEurocK);
  const RadTanCamera rad(kEurocK, kEurocD);
  const EquidistantCamera fish(kFisheyeK, kFisheyeD, kHalfFov);
  auto check = [](const auto& cam, const Vector2& uv) {
    Eigen::Matrix<double, 3, 2> H;
    const auto b = unprojectWithJacobian(cam, uv, &H);
    REQUIRE(b);
    Eigen::Matrix<double, 3, 2> N;
    const double h = 1e-4;
    for (int i = 0; i < 2; ++i) {
      Vector2 a = uv, c = uv;
      a(i) += h;
      c(i) -= h;
      N.col(i) = (*cam.unproject(a) - *cam.unproject(c)) / (2.0 * h);
    }
    INFO("pixel " << uv.transpose() << "\nanalytic\n" << H << "\nnumeric\n" << N);
    CHECK((H - N).cwiseAbs().maxCoeff() < 1e-7);
    CHECK((b->transpose() * H).norm() < 1e-12);  // stays on the unit sphere
  };
  check(pin, Vector2(100.0, 400.0));
  check(rad, Vector2(30.0, 20.0));
  check(rad, Vector2(400.0, 250.0));
  Vector2 uv;
  REQUIRE(fish.project(ray(95.0 * M_PI / 180.0, 2.0), uv));
  check(fish, uv);
  REQUIRE(fish.project(ray(10.0 * M_PI / 180.0, -1.0), uv));
  check(fish, uv);
}
