// The brightness LUT on images with a known histogram: the curve at its 33 knots is the
// normalised cumulative histogram, the result fills the 8-bit range evenly, the ROI keeps a black
// border out, colour channels share the table.
#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>
#include <strata/frontends/visual/brightness_lut.hpp>

using namespace strata::visual;

namespace {
// 256 × 252 image in which each grey of [64, 127] covers exactly 1/64 of the pixels.
cv::Mat uniformBand() {
  cv::Mat img(252, 256, CV_8U);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c)
      img.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(64 + (c + 7 * r) % 64);
  return img;
}
}  // namespace

TEST_CASE("The LUT curve is the normalised cumulative histogram at 32 sections", "[visual][lut]") {
  const BrightnessLut lut = BrightnessLut::fromImage(uniformBand(), LutOptions{32, 1.0});
  REQUIRE(lut.knots().size() == 33);
  // C(v) = (v − 63)/64 · N on [64, 127]; normalised with C(64) = N/64: c(x) = (x − 64)/63, clamped.
  for (int k = 0; k <= 32; ++k) {
    const double x = 255.0 * k / 32.0;
    const double expected = std::clamp((x - 64.0) / 63.0, 0.0, 1.0);
    INFO("knot " << k << " at grey " << x);
    CHECK(lut.knots()[static_cast<std::size_t>(k)] == Approx(expected).margin(1e-12));
  }
  // Monotone, full range.
  for (int v = 1; v < 256; ++v)
    CHECK(lut.table()[static_cast<std::size_t>(v)] >= lut.table()[static_cast<std::size_t>(v - 1)]);
  CHECK(lut.table()[64] <= 1);  // 64 sits just above the knot 63.75, where the curve is 0
  CHECK(lut.table()[255] == 255);
}

TEST_CASE("The LUT spreads a narrow histogram evenly over the whole range", "[visual][lut]") {
  const cv::Mat img = uniformBand();
  cv::Mat out;
  BrightnessLut::fromImage(img).apply(img, out);
  double lo, hi;
  cv::minMaxLoc(out, &lo, &hi);
  CHECK(lo <= 1);
  CHECK(hi >= 250);
  // Four bins of 64 greys each hold a quarter of the pixels (the input: all in one bin).
  int bins[4] = {0, 0, 0, 0};
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) ++bins[out.at<std::uint8_t>(r, c) / 64];
  for (int b : bins) CHECK(b / static_cast<double>(out.total()) == Approx(0.25).margin(0.03));
}

TEST_CASE("The ROI keeps a dark fisheye rim out of the histogram", "[visual][lut]") {
  const cv::Mat content = uniformBand();
  // A vignetted, noisy rim of greys 0..30 around the content (three quarters of the pixels).
  cv::Mat framed(content.rows * 2, content.cols * 2, CV_8U);
  cv::RNG(5).fill(framed, cv::RNG::UNIFORM, 0, 31);
  content.copyTo(framed(cv::Rect(content.cols / 2, content.rows / 2, content.cols, content.rows)));
  const BrightnessLut with_border = BrightnessLut::fromImage(framed, LutOptions{32, 0.5});
  const BrightnessLut alone = BrightnessLut::fromImage(content, LutOptions{32, 1.0});
  CHECK(with_border.table() == alone.table());
  // The whole image, rim included: the rim takes the bottom three quarters of the curve.
  const BrightnessLut whole = BrightnessLut::fromImage(framed, LutOptions{32, 1.0});
  CHECK(whole.table()[64] > 150);
}

TEST_CASE("The LUT applies the grey table to every colour channel", "[visual][lut]") {
  const cv::Mat grey = uniformBand();
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{grey, grey, grey}, colour);
  const BrightnessLut lut = BrightnessLut::fromImage(colour);
  CHECK(lut.table() == BrightnessLut::fromImage(grey).table());
  cv::Mat out, out_grey;
  lut.apply(colour, out);
  lut.apply(grey, out_grey);
  std::vector<cv::Mat> ch;
  cv::split(out, ch);
  for (const auto& c : ch) CHECK(cv::norm(c, out_grey, cv::NORM_INF) == 0);
}

TEST_CASE("LUT modes: off passes through, fixed reuses its table, per-frame recomputes", "[visual][lut]") {
  const cv::Mat img = uniformBand();
  const cv::Mat dark = img / 4;  // greys 16..31
  const BrightnessLut fixed = BrightnessLut::fromImage(img);
  CHECK(cv::norm(applyLut(LutMode::kOff, dark, fixed), dark, cv::NORM_INF) == 0);
  cv::Mat expect;
  fixed.apply(dark, expect);
  CHECK(cv::norm(applyLut(LutMode::kFixed, dark, fixed), expect, cv::NORM_INF) == 0);
  double lo, hi;
  cv::minMaxLoc(applyLut(LutMode::kPerFrame, dark, fixed), &lo, &hi);
  CHECK(hi >= 250);  // stretched from its own histogram
  CHECK(parseLutMode("per-frame") == LutMode::kPerFrame);
  CHECK_THROWS_AS(parseLutMode("auto"), std::invalid_argument);
  // A flat image has nothing to stretch: identity.
  CHECK(BrightnessLut::fromImage(cv::Mat(10, 10, CV_8U, cv::Scalar(90))).table()[90] == 90);
}
