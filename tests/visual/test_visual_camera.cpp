// cameraFromCalibration: the EuRoC radial-tangential camera and the simulator's 190° fisheye come
// out as the matching factors/camera model, with the calibration's numbers; bad models are errors.
#include <catch2/catch.hpp>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/visual/camera.hpp>
#include <test_data.hpp>

using namespace strata;
using namespace strata::visual;

TEST_CASE("The EuRoC cam0 sensor.yaml becomes a radial-tangential pinhole camera", "[visual][camera]") {
  const auto calib =
      datasets::readCameraSensorYaml(testing::requireData("euroc_v1_01_micro/mav0/cam0/sensor.yaml"));
  const Camera cam = cameraFromCalibration(calib);
  REQUIRE(cam.name() == "pinhole-radtan");
  const auto& m = std::get<RadTanCamera>(cam.model());
  CHECK(m.intrinsics().fx == 458.654);
  CHECK(m.intrinsics().cy == 248.375);
  CHECK(m.distortion().k1 == -0.28340811);
  CHECK(m.distortion().p2 == 1.76187114e-05);
  CHECK(cam.width() == 752);
  CHECK(cam.height() == 480);
  // Round trip through the distortion at the image corners, where it is strongest.
  for (const Vector2& uv : {Vector2(5, 5), Vector2(746, 474), Vector2(367, 248), Vector2(700, 30)}) {
    const auto b = cam.unproject(uv);
    REQUIRE(b);
    Vector2 again;
    REQUIRE(cam.project(*b, again));
    CHECK((again - uv).norm() < 1e-6);
  }
}

TEST_CASE("The simulator's calibration becomes an equidistant camera that agrees with its renderer",
          "[visual][camera]") {
  const datasets::sim::CameraConfig cfg;
  const Camera cam = cameraFromCalibration(datasets::sim::cameraCalibration(cfg), CameraOptions{cfg.fov_deg});
  REQUIRE(cam.name() == "pinhole-equidistant");
  CHECK(std::get<EquidistantCamera>(cam.model()).maxTheta() == Approx(0.5 * cfg.fov_deg * M_PI / 180.0));
  // Every pixel's bearing is the ray the simulator rendered it with, and beyond 95° there is none.
  for (int v = 0; v < cfg.height; v += 7)
    for (int u = 0; u < cfg.width; u += 7) {
      Vector3 ray;
      const bool rendered = datasets::sim::fisheyeRay(cfg, u, v, ray);
      const auto b = cam.unproject(Vector2(u, v));
      INFO("pixel " << u << ", " << v);
      REQUIRE(rendered == b.has_value());
      if (rendered) CHECK((*b - ray).norm() < 1e-9);
    }
  // A ray 94° off the axis (behind the image plane) still projects.
  Vector2 uv;
  CHECK(cam.project(Vector3(std::sin(94 * M_PI / 180), 0, std::cos(94 * M_PI / 180)), uv));
}

TEST_CASE("The valid-pixel mask drops the fisheye's black corners and keeps a margin", "[visual][camera]") {
  const datasets::sim::CameraConfig cfg;
  const Camera cam = cameraFromCalibration(datasets::sim::cameraCalibration(cfg), CameraOptions{cfg.fov_deg});
  const cv::Mat mask = validPixelMask(cam, 5);
  CHECK(mask.at<std::uint8_t>(128, 160) == 255);
  CHECK(mask.at<std::uint8_t>(0, 0) == 0);                                // corner: beyond 95°
  CHECK(mask.at<std::uint8_t>(128, 2) == 0);                              // image border margin
  const double r_edge = 0.5 * cfg.fov_deg * M_PI / 180.0 * cfg.focal_px;  // 149 px
  CHECK(mask.at<std::uint8_t>(1, 160) == 0);                              // inside the circle, in the margin
  const int v_in = static_cast<int>(127.5 - (r_edge - 8.0) * std::sin(M_PI / 4)),
            u_in = static_cast<int>(159.5 - (r_edge - 8.0) * std::cos(M_PI / 4));
  const int v_out = static_cast<int>(127.5 - (r_edge - 2.0) * std::sin(M_PI / 4)),
            u_out = static_cast<int>(159.5 - (r_edge - 2.0) * std::cos(M_PI / 4));
  CHECK(mask.at<std::uint8_t>(v_in, u_in) == 255);
  CHECK(mask.at<std::uint8_t>(v_out, u_out) == 0);
}

TEST_CASE("Unsupported calibrations are errors naming the model", "[visual][camera]") {
  datasets::CameraCalibration c;
  c.width = 640;
  c.height = 480;
  c.camera_model = "pinhole";
  c.intrinsics = Eigen::Vector4d(400, 400, 320, 240);
  c.distortion_model = "fov";
  c.distortion = {0.9};
  CHECK_THROWS_WITH(cameraFromCalibration(c), Catch::Contains("distortion_model 'fov'"));
  c.distortion_model = "equidistant";
  CHECK_THROWS_AS(cameraFromCalibration(c), InputError);  // 1 coefficient for 4
  c.camera_model = "omni";
  CHECK_THROWS_WITH(cameraFromCalibration(c), Catch::Contains("camera_model 'omni'"));
  c.camera_model = "pinhole";
  c.distortion_model = "none";
  c.distortion.clear();
  CHECK(cameraFromCalibration(c).name() == "pinhole");
}
