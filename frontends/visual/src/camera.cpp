#include <cmath>
#include <opencv2/imgproc.hpp>
#include <strata/core/errors.hpp>
#include <strata/frontends/visual/camera.hpp>

namespace strata::visual {

Camera::Camera(CameraModel model, int width, int height)
    : model_(std::move(model)), width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("Camera: image size must be positive, got " + std::to_string(width) + " x " +
                                std::to_string(height));
}

bool Camera::project(const Eigen::Vector3d& p_C, Vector2& uv, Matrix23* H) const {
  return std::visit([&](const auto& m) { return m.project(p_C, uv, H); }, model_);
}

std::optional<Eigen::Vector3d> Camera::unproject(const Vector2& uv) const {
  return std::visit([&](const auto& m) { return m.unproject(uv); }, model_);
}

double Camera::focalLength() const {
  return std::visit([](const auto& m) { return m.focalLength(); }, model_);
}

std::string Camera::name() const {
  switch (model_.index()) {
    case 0:
      return "pinhole";
    case 1:
      return "pinhole-radtan";
    default:
      return "pinhole-equidistant";
  }
}

Camera cameraFromCalibration(const datasets::CameraCalibration& c, const CameraOptions& options) {
  const std::string where = "camera calibration (" + c.camera_model + ", " + c.distortion_model + ")";
  if (c.camera_model != "pinhole")
    throw InputError("camera_model '" + c.camera_model + "' is not supported, " + where);
  const PinholeIntrinsics k{c.intrinsics(0), c.intrinsics(1), c.intrinsics(2), c.intrinsics(3)};
  const auto& d = c.distortion;
  auto need = [&](std::size_t n) {
    if (d.size() != n)
      throw InputError(c.distortion_model + " needs " + std::to_string(n) + " distortion coefficients, got " +
                       std::to_string(d.size()) + ", " + where);
  };
  if (c.distortion_model == "radial-tangential" || c.distortion_model == "radtan") {
    need(4);
    return Camera(RadTanCamera(k, RadTanDistortion{d[0], d[1], d[2], d[3]}), c.width, c.height);
  }
  if (c.distortion_model == "equidistant") {
    need(4);
    const EquidistantDistortion e{d[0], d[1], d[2], d[3]};
    if (options.fisheye_fov_deg > 0.0)
      return Camera(EquidistantCamera(k, e, 0.5 * options.fisheye_fov_deg * M_PI / 180.0), c.width, c.height);
    return Camera(EquidistantCamera(k, e), c.width, c.height);
  }
  if (c.distortion_model == "none" || c.distortion_model.empty())
    return Camera(PinholeCamera(k), c.width, c.height);
  throw InputError("distortion_model '" + c.distortion_model +
                   "' is not supported (radial-tangential, equidistant, none), " + where);
}

cv::Mat validPixelMask(const Camera& camera, int margin_px) {
  cv::Mat mask(camera.height(), camera.width(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < camera.height(); ++v)
    for (int u = 0; u < camera.width(); ++u) {
      const Vector2 uv(u, v);
      const auto b = camera.unproject(uv);
      Vector2 again;
      if (b && camera.project(*b, again) && (again - uv).norm() < 0.1) mask.at<std::uint8_t>(v, u) = 255;
    }
  if (margin_px > 0) {
    // Pixels outside the image count as invalid (constant border 0), so the erosion keeps the
    // mask `margin_px` off the image border as well as off the invalid region.
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin_px + 1, 2 * margin_px + 1));
    cv::erode(mask, mask, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return mask;
}

}  // namespace strata::visual
