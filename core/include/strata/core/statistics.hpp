// Order statistics of error samples, shared by the evaluators (IMU prediction, feature tracks,
// LiDAR depth).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace strata {

/// q-quantile (q clamped to [0, 1]) by linear interpolation between order statistics (type 7 of
/// Hyndman & Fan 1996, numpy's default); NaN for no values.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace strata
