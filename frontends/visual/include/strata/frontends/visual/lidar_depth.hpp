// LiDAR depth for image features (the seed thesis' "depth-enhanced" VIO; DEMO, Zhang et al. ICRA
// 2014; LIMO, Graeter et al. IROS 2018): deskewed LiDAR points are moved into the camera frame
// with the extrinsic and projected; for a feature, the nearest projected points around it (the
// closest few in each image quadrant, so that they surround it and come from more than one scan
// line) are fitted with a plane, and the feature's ray is intersected with it.
// Refusals (DepthRefusal), each a way that LiDAR-feature association goes wrong:
//  - too few neighbours, or not on every side of the feature (the ray would extrapolate);
//  - the neighbours sit on a depth edge: sorted by range, two consecutive ones differ by more than
//    edge_gap × range (foreground and background mixed);
//  - the neighbours' ranges spread too much (max_relative_spread × median): a grazing surface;
//  - the neighbours are not planar (plane RMS beyond max_plane_rms_m), or the ray grazes the plane;
//  - the depth is under min_depth_m.
// The standard deviation combines the plane's RMS and the LiDAR's range noise, scaled by the
// incidence angle: σ = √(rms² + σ_lidar²/k) / |n·b|.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/frontends/visual/camera.hpp>

namespace strata::visual {

struct LidarDepthOptions {
  double search_radius_px = 10.0;    ///< neighbours within this radius of the feature's pixel
  int per_quadrant = 2;              ///< nearest points kept in each image quadrant around the feature
  double edge_gap = 0.1;             ///< relative range gap between sorted neighbours that marks an edge
  double max_relative_spread = 0.2;  ///< (max − min) range / median range of the neighbours
  double max_plane_rms_m = 0.05;     ///< plane fit RMS beyond which the neighbours are not a surface
  double min_incidence_cos = 0.15;   ///< |n·b| below this: the ray grazes the plane
  double min_depth_m = 0.5;          ///< nearer results are refused (LiDAR minimum range, self-hits)
  double lidar_sigma_m = 0.03;       ///< range noise of one LiDAR point
};

enum class DepthRefusal {
  kNone,
  kTooFewNeighbours,
  kNotSurrounded,
  kDepthEdge,
  kSpread,
  kNotPlanar,
  kGrazing,
  kTooNear
};
const char* depthRefusalName(DepthRefusal r);

struct FeatureDepth {
  DepthRefusal refusal = DepthRefusal::kTooFewNeighbours;
  double range_m = 0.0;  ///< along the unit bearing (DepthFactor::range)
  double sigma_m = 0.0;
  int neighbours = 0;
  bool ok() const { return refusal == DepthRefusal::kNone; }
};

class LidarDepth {
 public:
  LidarDepth(const Camera& camera, const LidarDepthOptions& options = {});

  /// Points in the LiDAR frame, deskewed to the image time; T_C_L maps them into the camera.
  void setCloud(const std::vector<Vector3>& points_L, const SE3& T_C_L);
  /// Depth of a feature at pixel `px` with unit bearing `bearing` (camera frame).
  FeatureDepth depth(const Vector2& px, const Vector3& bearing) const;
  std::size_t projectedPoints() const { return points_C_.size(); }

 private:
  Camera camera_;
  LidarDepthOptions options_;
  int cell_px_ = 10, cols_ = 0, rows_ = 0;
  std::vector<Vector3> points_C_;
  std::vector<Vector2> pixels_;
  std::vector<std::vector<int>> grid_;  // point indices per cell of cell_px_ × cell_px_
};

}  // namespace strata::visual
