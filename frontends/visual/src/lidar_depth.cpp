#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <strata/frontends/visual/lidar_depth.hpp>

namespace strata::visual {

const char* depthRefusalName(DepthRefusal r) {
  switch (r) {
    case DepthRefusal::kNone:
      return "ok";
    case DepthRefusal::kTooFewNeighbours:
      return "too few neighbours";
    case DepthRefusal::kNotSurrounded:
      return "not surrounded";
    case DepthRefusal::kDepthEdge:
      return "depth edge";
    case DepthRefusal::kSpread:
      return "depth spread";
    case DepthRefusal::kNotPlanar:
      return "not planar";
    case DepthRefusal::kGrazing:
      return "grazing";
    default:
      return "too near";
  }
}

LidarDepth::LidarDepth(const Camera& camera, const LidarDepthOptions& o) : camera_(camera), options_(o) {
  if (!(o.search_radius_px > 0.0) || o.per_quadrant < 1 || !(o.min_depth_m >= 0.0))
    throw std::invalid_argument(
        "LidarDepth: search_radius_px and per_quadrant must be positive, min_depth_m >= 0");
  cell_px_ = std::max(1, static_cast<int>(std::ceil(o.search_radius_px)));
  cols_ = (camera.width() + cell_px_ - 1) / cell_px_;
  rows_ = (camera.height() + cell_px_ - 1) / cell_px_;
}

void LidarDepth::setCloud(const std::vector<Vector3>& points_L, const SE3& T_C_L) {
  points_C_.clear();
  pixels_.clear();
  grid_.resize(static_cast<std::size_t>(cols_ * rows_));
  for (auto& cell : grid_) cell.clear();  // keeps each cell's capacity from cloud to cloud
  for (const auto& p : points_L) {
    const Vector3 p_C = T_C_L * p;
    Vector2 uv;
    if (!p_C.allFinite() || !camera_.project(p_C, uv) || !camera_.inImage(uv)) continue;
    const int c = static_cast<int>(uv.x()) / cell_px_, r = static_cast<int>(uv.y()) / cell_px_;
    grid_[static_cast<std::size_t>(r * cols_ + c)].push_back(static_cast<int>(points_C_.size()));
    points_C_.push_back(p_C);
    pixels_.push_back(uv);
  }
}

FeatureDepth LidarDepth::depth(const Vector2& px, const Vector3& bearing) const {
  FeatureDepth out;
  const LidarDepthOptions& o = options_;
  // Step 1: the nearest points of each quadrant within the search radius.
  std::array<std::vector<std::pair<double, int>>, 4> quadrant;
  const int c0 = static_cast<int>(std::floor(px.x())) / cell_px_,
            r0 = static_cast<int>(std::floor(px.y())) / cell_px_;
  for (int r = std::max(0, r0 - 1); r <= std::min(rows_ - 1, r0 + 1); ++r)
    for (int c = std::max(0, c0 - 1); c <= std::min(cols_ - 1, c0 + 1); ++c)
      for (int i : grid_[static_cast<std::size_t>(r * cols_ + c)]) {
        const Vector2 d = pixels_[static_cast<std::size_t>(i)] - px;
        const double dist = d.norm();
        if (dist > o.search_radius_px) continue;
        quadrant[static_cast<std::size_t>((d.x() >= 0 ? 1 : 0) + (d.y() >= 0 ? 2 : 0))].emplace_back(dist, i);
      }
  std::vector<int> nb;
  bool surrounded = true;
  for (auto& q : quadrant) {
    surrounded = surrounded && !q.empty();
    std::sort(q.begin(), q.end());
    for (std::size_t k = 0; k < q.size() && static_cast<int>(k) < o.per_quadrant; ++k)
      nb.push_back(q[k].second);
  }
  out.neighbours = static_cast<int>(nb.size());
  if (nb.size() < 3) return out;
  if (!surrounded) {
    out.refusal = DepthRefusal::kNotSurrounded;
    return out;
  }
  // Step 2: depth edge and spread, on the neighbours' ranges.
  std::vector<double> ranges;
  for (int i : nb) ranges.push_back(points_C_[static_cast<std::size_t>(i)].norm());
  std::sort(ranges.begin(), ranges.end());
  const double median = ranges[ranges.size() / 2];
  for (std::size_t k = 1; k < ranges.size(); ++k)
    if (ranges[k] - ranges[k - 1] > o.edge_gap * median) {
      out.refusal = DepthRefusal::kDepthEdge;
      return out;
    }
  if (ranges.back() - ranges.front() > o.max_relative_spread * median) {
    out.refusal = DepthRefusal::kSpread;
    return out;
  }
  // Step 3: the plane through the neighbours (centroid, smallest principal axis).
  Vector3 centroid = Vector3::Zero();
  for (int i : nb) centroid += points_C_[static_cast<std::size_t>(i)];
  centroid /= static_cast<double>(nb.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : nb) {
    const Vector3 d = points_C_[static_cast<std::size_t>(i)] - centroid;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Vector3 n = eig.eigenvectors().col(0);
  const double rms = std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / static_cast<double>(nb.size()));
  if (rms > o.max_plane_rms_m) {
    out.refusal = DepthRefusal::kNotPlanar;
    return out;
  }
  // Step 4: the ray s·b meets the plane nᵀ(x − centroid) = 0 at s = nᵀcentroid / nᵀb.
  const Vector3 b = bearing.normalized();
  const double cos_inc = n.dot(b);
  if (std::abs(cos_inc) < o.min_incidence_cos) {
    out.refusal = DepthRefusal::kGrazing;
    return out;
  }
  out.range_m = n.dot(centroid) / cos_inc;
  if (!(out.range_m >= o.min_depth_m)) {
    out.refusal = DepthRefusal::kTooNear;
    return out;
  }
  out.sigma_m = std::sqrt(rms * rms + o.lidar_sigma_m * o.lidar_sigma_m / static_cast<double>(nb.size())) /
                std::abs(cos_inc);
  out.refusal = DepthRefusal::kNone;
  return out;
}

}  // namespace strata::visual
