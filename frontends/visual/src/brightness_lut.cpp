#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <strata/frontends/visual/brightness_lut.hpp>

namespace strata::visual {

LutMode parseLutMode(const std::string& name) {
  if (name == "off") return LutMode::kOff;
  if (name == "per-frame") return LutMode::kPerFrame;
  if (name == "fixed") return LutMode::kFixed;
  throw std::invalid_argument("unknown LUT mode '" + name + "' (off, per-frame, fixed)");
}

const char* lutModeName(LutMode mode) {
  switch (mode) {
    case LutMode::kOff:
      return "off";
    case LutMode::kPerFrame:
      return "per-frame";
    default:
      return "fixed";
  }
}

BrightnessLut::BrightnessLut() : lut_(1, 256, CV_8U) {
  for (int v = 0; v < 256; ++v) table_[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(v);
  knots_ = {0.0, 1.0};
  std::copy(table_.begin(), table_.end(), lut_.ptr<std::uint8_t>());
}

namespace {
// Step 1: the 256-bin histogram of the centred ROI.
std::array<double, 256> roiHistogram(const cv::Mat& image, double roi_fraction) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const int w = std::max(1, static_cast<int>(std::lround(roi_fraction * grey.cols)));
  const int h = std::max(1, static_cast<int>(std::lround(roi_fraction * grey.rows)));
  const cv::Mat roi = grey(cv::Rect((grey.cols - w) / 2, (grey.rows - h) / 2, w, h));
  std::array<double, 256> hist{};
  for (int r = 0; r < roi.rows; ++r) {
    const std::uint8_t* p = roi.ptr<std::uint8_t>(r);
    for (int c = 0; c < roi.cols; ++c) hist[p[c]] += 1.0;
  }
  return hist;
}
}  // namespace

BrightnessLut BrightnessLut::fromImage(const cv::Mat& image, const LutOptions& o) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw std::invalid_argument("BrightnessLut: needs an 8-bit grey or 3-channel image");
  if (o.sections < 1 || o.sections > 255)
    throw std::invalid_argument("BrightnessLut: sections must be in [1, 255]");
  if (!(o.roi_fraction > 0.0 && o.roi_fraction <= 1.0))
    throw std::invalid_argument("BrightnessLut: roi_fraction must be in (0, 1]");
  const auto hist = roiHistogram(image, o.roi_fraction);
  // Step 2: normalised cumulative sum, the darkest grey present at 0.
  std::array<double, 256> cdf{};
  double sum = 0.0;
  for (int v = 0; v < 256; ++v) cdf[static_cast<std::size_t>(v)] = sum += hist[static_cast<std::size_t>(v)];
  const double c0 = *std::find_if(cdf.begin(), cdf.end(), [](double c) { return c > 0.0; });
  BrightnessLut lut;
  if (!(sum > c0)) return lut;  // a single grey level: nothing to stretch, keep the identity
  auto c = [&](double v) {
    // c(v) between integer greys by linear interpolation (the knots 255·k/32 are not integers).
    const int lo = std::min(254, static_cast<int>(std::floor(v)));
    const double f = v - lo;
    const double a = cdf[static_cast<std::size_t>(lo)], b = cdf[static_cast<std::size_t>(lo + 1)];
    return std::max(0.0, ((1.0 - f) * a + f * b - c0) / (sum - c0));
  };
  // Step 3: the curve at the knots, linear in between.
  lut.knots_.resize(static_cast<std::size_t>(o.sections) + 1);
  const double step = 255.0 / o.sections;
  for (int k = 0; k <= o.sections; ++k) lut.knots_[static_cast<std::size_t>(k)] = c(k * step);
  for (int v = 0; v < 256; ++v) {
    const int k = std::min(o.sections - 1, static_cast<int>(v / step));
    const double f = (v - k * step) / step;
    const double y =
        (1.0 - f) * lut.knots_[static_cast<std::size_t>(k)] + f * lut.knots_[static_cast<std::size_t>(k) + 1];
    lut.table_[static_cast<std::size_t>(v)] =
        static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * y), 0L, 255L));
  }
  std::copy(lut.table_.begin(), lut.table_.end(), lut.lut_.ptr<std::uint8_t>());
  return lut;
}

void BrightnessLut::apply(const cv::Mat& in, cv::Mat& out) const {
  if (in.empty() || in.depth() != CV_8U)
    throw std::invalid_argument("BrightnessLut::apply: needs an 8-bit image");
  // Step 4: one table for every channel (cv::LUT applies a single-channel table to each).
  cv::LUT(in, lut_, out);
}

cv::Mat applyLut(LutMode mode, const cv::Mat& image, const BrightnessLut& fixed, const LutOptions& options) {
  if (mode == LutMode::kOff) return image;
  cv::Mat out;
  if (mode == LutMode::kPerFrame)
    BrightnessLut::fromImage(image, options).apply(image, out);
  else
    fixed.apply(image, out);
  return out;
}

}  // namespace strata::visual
