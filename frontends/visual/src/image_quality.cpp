#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <strata/frontends/visual/image_quality.hpp>
#include <vector>

namespace strata::visual {

ImageQuality measureImageQuality(const cv::Mat& grey, const cv::Mat& mask, int stride) {
  if (grey.type() != CV_8UC1 || (!mask.empty() && (mask.size() != grey.size() || mask.type() != CV_8UC1)))
    throw std::invalid_argument(
        "measureImageQuality: needs a CV_8UC1 image and an empty or same-size CV_8UC1 mask");
  std::vector<double> lap;
  double sum = 0.0, sum2 = 0.0;
  for (int r = 1; r + 1 < grey.rows; r += stride) {
    const std::uint8_t *a = grey.ptr<std::uint8_t>(r - 1), *b = grey.ptr<std::uint8_t>(r),
                       *c = grey.ptr<std::uint8_t>(r + 1);
    for (int x = 1; x + 1 < grey.cols; x += stride) {
      if (!mask.empty() && !mask.at<std::uint8_t>(r, x)) continue;
      const int n = a[x - 1] - 2 * a[x] + a[x + 1] - 2 * (b[x - 1] - 2 * b[x] + b[x + 1]) + c[x - 1] -
                    2 * c[x] + c[x + 1];
      lap.push_back(std::abs(n));
      sum += b[x];
      sum2 += static_cast<double>(b[x]) * b[x];
    }
  }
  ImageQuality q;
  if (lap.empty()) return q;
  const auto mid = lap.begin() + static_cast<std::ptrdiff_t>(lap.size() / 2);
  std::nth_element(lap.begin(), mid, lap.end());
  const double count = static_cast<double>(lap.size());
  q.mean_dn = sum / count;
  const double var = std::max(0.0, sum2 / count - q.mean_dn * q.mean_dn);
  q.noise_dn = *mid / (0.6745 * 6.0);
  q.signal_dn = std::sqrt(std::max(0.0, var - q.noise_dn * q.noise_dn));
  q.snr = q.noise_dn > 0.0 ? q.signal_dn / q.noise_dn : std::numeric_limits<double>::infinity();
  return q;
}

double cornerSnr(const cv::Mat& grey, int u, int v, int side, double noise_dn) {
  const int h = side / 2;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  int n = 0;
  for (int y = std::max(1, v - h); y <= std::min(grey.rows - 2, v + h); ++y)
    for (int x = std::max(1, u - h); x <= std::min(grey.cols - 2, u + h); ++x) {
      const double gx = 0.5 * (grey.at<std::uint8_t>(y, x + 1) - grey.at<std::uint8_t>(y, x - 1));
      const double gy = 0.5 * (grey.at<std::uint8_t>(y + 1, x) - grey.at<std::uint8_t>(y - 1, x));
      sxx += gx * gx, sxy += gx * gy, syy += gy * gy;
      ++n;
    }
  if (n == 0) return 0.0;
  if (!(noise_dn > 0.0)) return std::numeric_limits<double>::infinity();
  const double lambda_min = 0.5 * (sxx + syy) - std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  return std::sqrt(std::max(0.0, lambda_min) / (0.5 * n * noise_dn * noise_dn));
}

}  // namespace strata::visual
