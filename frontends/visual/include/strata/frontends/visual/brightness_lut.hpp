// Brightness look-up table (the seed thesis, §3.3 "Image Brightness Look-up-table"): a grey-level
// remapping that stretches the histogram of a centred region of interest over the whole 8-bit
// range, so that dark or bright clusters regain contrast for the feature detector.
//   1. histogram h(v), v = 0..255, of the grey image inside a centred ROI (a fisheye's black
//      border is left out: it would claim the bottom of the curve);
//   2. cumulative sum C(v) = Σ_{w ≤ v} h(w), normalised to c(v) = (C(v) − C(v₀)) / (N − C(v₀)) with
//      v₀ the darkest grey present (OpenCV equalizeHist's normalisation: the darkest grey maps to 0);
//   3. the curve is kept at 33 knots v_k = 255·k/32 (32 sections) and interpolated linearly
//      between them: a smooth curve that a camera can hold in its hardware LUT;
//   4. table(v) = round(255 · curve(v)), applied to every channel.
// Computed on every frame ("per-frame") or once on a representative image and then fixed
// ("fixed"), which the thesis found nearly as good at no per-frame cost. The LUT amplifies noise as
// much as signal: in the dark it turns sensor noise into texture (VisualHealth must not trust it).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace strata::visual {

enum class LutMode { kOff, kPerFrame, kFixed };
/// "off", "per-frame", "fixed"; std::invalid_argument otherwise.
LutMode parseLutMode(const std::string& name);
const char* lutModeName(LutMode mode);

struct LutOptions {
  int sections = 32;          ///< linear pieces of the curve (the thesis: 32)
  double roi_fraction = 0.6;  ///< the centred ROI spans this fraction of width and height
};

class BrightnessLut {
 public:
  /// The identity table.
  BrightnessLut();
  /// The table of a grey (CV_8UC1) or colour (CV_8UC3, histogram of its grey conversion) image.
  static BrightnessLut fromImage(const cv::Mat& image, const LutOptions& options = {});

  /// Applies the table to every channel of an 8-bit image (out may alias in).
  void apply(const cv::Mat& in, cv::Mat& out) const;
  const std::array<std::uint8_t, 256>& table() const { return table_; }
  /// The normalised curve at the knots v_k = 255·k/sections, k = 0..sections.
  const std::vector<double>& knots() const { return knots_; }

 private:
  std::array<std::uint8_t, 256> table_{};
  std::vector<double> knots_;
  cv::Mat lut_;  // table_ as a 1 × 256 CV_8U matrix for cv::LUT
};

/// Applies a LUT the way `mode` says: off → the image; per-frame → a table of this image; fixed →
/// `fixed` (computed by the caller once). Returns the image to process.
cv::Mat applyLut(LutMode mode, const cv::Mat& image, const BrightnessLut& fixed,
                 const LutOptions& options = {});

}  // namespace strata::visual
