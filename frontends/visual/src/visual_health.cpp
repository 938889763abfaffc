#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <strata/frontends/visual/visual_health.hpp>
#include <vector>

namespace strata::visual {

const char* healthName(HealthStatus s) {
  switch (s) {
    case HealthStatus::kHealthy:
      return "healthy";
    case HealthStatus::kDegraded:
      return "degraded";
    default:
      return "failed";
  }
}

namespace {
struct Verdict {
  VisualHealth& h;
  void add(HealthStatus s, const std::string& why) {
    if (s > h.status) h.status = s;
    h.reason += (h.reason.empty() ? "" : "; ") + why;
  }
};

std::string fmt(const char* f, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// The outlier signal: 3D-2D reprojection when the estimator gives a pose and landmarks, else the
// tracker's epipolar RANSAC. Fills the pixels of tested features and of outliers.
void collectOutliers(const FrameTracks& frame, const Camera& camera, const EstimatorState& est,
                     double threshold_px, VisualHealth& h, std::vector<Vector2>& tested,
                     std::vector<Vector2>& outliers) {
  if (est.T_W_C && est.landmarks_W) {
    h.reprojection_based = true;
    const SE3 T_C_W = est.T_W_C->inverse();
    for (const auto& f : frame.features) {
      if (f.track_length < 2) continue;
      const auto it = est.landmarks_W->find(f.id);
      if (it == est.landmarks_W->end()) continue;
      Vector2 uv;
      tested.push_back(f.px);
      if (!camera.project(T_C_W * it->second, uv) || (uv - f.px).norm() > threshold_px)
        outliers.push_back(f.px);
    }
    return;
  }
  tested = frame.ransac_inlier_px;
  tested.insert(tested.end(), frame.ransac_outlier_px.begin(), frame.ransac_outlier_px.end());
  outliers = frame.ransac_outlier_px;
}

// Share of grid cells holding tested features whose outlier share exceeds cell_outlier_share.
void outlierSpread(const std::vector<Vector2>& tested, const std::vector<Vector2>& outliers,
                   const Camera& camera, const HealthThresholds& t, VisualHealth& h) {
  const int cells = t.grid_cols * t.grid_rows;
  std::vector<int> n(static_cast<std::size_t>(cells), 0), bad(static_cast<std::size_t>(cells), 0);
  auto cell = [&](const Vector2& px) {
    const int c = std::clamp(static_cast<int>(px.x() * t.grid_cols / camera.width()), 0, t.grid_cols - 1);
    const int r = std::clamp(static_cast<int>(px.y() * t.grid_rows / camera.height()), 0, t.grid_rows - 1);
    return static_cast<std::size_t>(r * t.grid_cols + c);
  };
  for (const auto& p : tested) ++n[cell(p)];
  for (const auto& p : outliers) ++bad[cell(p)];
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (n[i] == 0) continue;
    ++h.occupied_cells;
    if (bad[i] > t.cell_outlier_share * n[i]) ++h.outlier_cells;
  }
  h.outlier_spread = h.occupied_cells ? static_cast<double>(h.outlier_cells) / h.occupied_cells : 0.0;
}
}  // namespace

VisualHealth assessHealth(const FrameTracks& frame, const Camera& camera, const ImageQuality* image,
                          const EstimatorState& est, const HealthThresholds& t) {
  VisualHealth h;
  Verdict v{h};
  h.tracked_features = frame.first ? static_cast<int>(frame.features.size()) : frame.tracked;
  // Signal 1: tracked features.
  if (h.tracked_features < t.failed_min_tracked)
    v.add(HealthStatus::kFailed,
          fmt("%.0f tracked features < %.0f", h.tracked_features, t.failed_min_tracked));
  else if (h.tracked_features < t.degraded_min_tracked)
    v.add(HealthStatus::kDegraded,
          fmt("%.0f tracked features < %.0f", h.tracked_features, t.degraded_min_tracked));
  // Signal 2: outliers, their share and spread.
  std::vector<Vector2> tested, outliers;
  collectOutliers(frame, camera, est, t.reprojection_threshold_px, h, tested, outliers);
  h.tested = static_cast<int>(tested.size());
  h.outliers = static_cast<int>(outliers.size());
  h.outlier_share = h.tested ? static_cast<double>(h.outliers) / h.tested : 0.0;
  outlierSpread(tested, outliers, camera, t, h);
  const char* kind = h.reprojection_based ? "reprojection" : "epipolar";
  if (h.outlier_share > t.failed_outlier_share && h.outlier_spread > t.failed_outlier_spread)
    v.add(HealthStatus::kFailed,
          fmt(("%.2f " + std::string(kind) + " outliers spread over %.2f of the cells").c_str(),
              h.outlier_share, h.outlier_spread));
  else if (h.outlier_share > t.degraded_outlier_share)
    v.add(HealthStatus::kDegraded, fmt(("%.2f " + std::string(kind) + " outliers > %.2f").c_str(),
                                       h.outlier_share, t.degraded_outlier_share));
  // Signal 3: the raw image's signal-to-noise ratio.
  if (image) {
    h.snr = image->snr;
    if (h.snr < t.failed_min_snr)
      v.add(HealthStatus::kFailed, fmt("image SNR %.1f < %.1f", h.snr, t.failed_min_snr));
    else if (h.snr < t.degraded_min_snr)
      v.add(HealthStatus::kDegraded, fmt("image SNR %.1f < %.1f", h.snr, t.degraded_min_snr));
  }
  // Signal 4: the estimator's biases and pose jump.
  if (est.gyro_bias) {
    h.gyro_bias_norm = est.gyro_bias->norm();
    if (h.gyro_bias_norm > t.failed_gyro_bias)
      v.add(HealthStatus::kFailed, fmt("gyro bias %.3f rad/s > %.3f", h.gyro_bias_norm, t.failed_gyro_bias));
  }
  if (est.accel_bias) {
    h.accel_bias_norm = est.accel_bias->norm();
    if (h.accel_bias_norm > t.failed_accel_bias)
      v.add(HealthStatus::kFailed,
            fmt("accel bias %.3f m/s^2 > %.3f", h.accel_bias_norm, t.failed_accel_bias));
  }
  if (est.T_W_B && est.T_W_B_previous) {
    const SE3 d = est.T_W_B_previous->inverse() * *est.T_W_B;
    h.jump_m = d.translation().norm();
    h.jump_deg = d.rotation().log().norm() * 180.0 / M_PI;
    if (h.jump_m > t.failed_jump_m)
      v.add(HealthStatus::kFailed, fmt("pose jump %.2f m > %.2f", h.jump_m, t.failed_jump_m));
    if (h.jump_deg > t.failed_jump_deg)
      v.add(HealthStatus::kFailed, fmt("pose jump %.1f deg > %.1f", h.jump_deg, t.failed_jump_deg));
  }
  return h;
}

}  // namespace strata::visual
