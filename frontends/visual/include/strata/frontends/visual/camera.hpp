// The camera a dataset describes, as one value: the matching model of strata/factors/camera/
// (pinhole, pinhole + radial-tangential, pinhole + equidistant fisheye) with the image size, built
// from a Kalibr / EuRoC `cam0/sensor.yaml` so that no caller writes the switch over models.
// `Camera` has the models' value-type interface (project / unproject / focalLength), so it can be
// the template parameter of the reprojection factors too.
#pragma once

#include <optional>
#include <string>
#include <variant>

#include <opencv2/core.hpp>

#include <strata/factors/camera/equidistant_camera.hpp>
#include <strata/factors/camera/pinhole_camera.hpp>
#include <strata/factors/camera/radtan_camera.hpp>
#include <strata/frontends/datasets/euroc.hpp>

namespace strata::visual {

using CameraModel = std::variant<PinholeCamera, RadTanCamera, EquidistantCamera>;

class Camera {
 public:
  Camera(CameraModel model, int width, int height);

  /// Projection of a point in the camera frame; false outside the model's field of view (the
  /// pixel may still fall outside the image: see inImage()).
  bool project(const Eigen::Vector3d& p_C, Vector2& uv, Matrix23* H = nullptr) const;
  /// Unit bearing of a pixel, or none where the model does not invert.
  std::optional<Eigen::Vector3d> unproject(const Vector2& uv) const;
  double focalLength() const;

  int width() const { return width_; }
  int height() const { return height_; }
  bool inImage(const Vector2& uv, double border_px = 0.0) const {
    return uv.x() >= border_px && uv.y() >= border_px && uv.x() <= width_ - 1 - border_px &&
           uv.y() <= height_ - 1 - border_px;
  }
  const CameraModel& model() const { return model_; }
  /// "pinhole", "pinhole-radtan" or "pinhole-equidistant".
  std::string name() const;

 private:
  CameraModel model_;
  int width_ = 0, height_ = 0;
};

struct CameraOptions {
  /// Field of view of an equidistant (fisheye) lens, degrees; beyond half of it from the axis the
  /// model refuses rays (the image is black there). 0: the model's default, 195°.
  double fisheye_fov_deg = 0.0;
};

/// camera_model "pinhole" with distortion_model "radial-tangential" (k1 k2 p1 p2), "equidistant"
/// (k1..k4) or "none"; InputError naming the model otherwise.
Camera cameraFromCalibration(const datasets::CameraCalibration& calibration,
                             const CameraOptions& options = {});

/// CV_8U mask (255 = usable) of the pixels whose ray the model inverts and re-projects to within
/// 0.1 px, eroded by `margin_px` and kept `margin_px` away from the image border: the detector and
/// the tracker ignore the rest (a fisheye's black corners, where a radial-tangential model folds).
cv::Mat validPixelMask(const Camera& camera, int margin_px);

}  // namespace strata::visual
