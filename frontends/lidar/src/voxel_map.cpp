#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <strata/frontends/lidar/voxel_map.hpp>

namespace strata::lidar {

namespace {
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

// 21 bits per axis (±1M voxels), offset to be non-negative.
std::uint64_t packKey(const Eigen::Vector3i& c) {
  constexpr std::int64_t kOffset = 1 << 20;
  const auto u = [](int v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + kOffset) & 0x1FFFFF;
  };
  return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
}
std::size_t hashKey(std::uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  return static_cast<std::size_t>(k);
}
}  // namespace

VoxelMap::VoxelMap(const VoxelMapParams& params) : params_(params) {
  if (!(params.voxel_m > 0.0)) throw std::invalid_argument("VoxelMap: voxel_m must be positive");
  if (params.max_points_per_voxel < 1)
    throw std::invalid_argument("VoxelMap: max_points_per_voxel must be ≥ 1");
  if (params.plane_neighbors < 3 || params.min_plane_points < 3 ||
      params.min_plane_points > params.plane_neighbors)
    throw std::invalid_argument("VoxelMap: need 3 ≤ min_plane_points ≤ plane_neighbors");
  inv_voxel_ = 1.0 / params.voxel_m;
  table_.assign(64, Entry{kEmpty, -1});
}

Eigen::Vector3i VoxelMap::coordOf(const Eigen::Vector3d& p) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv_voxel_)),
                         static_cast<int>(std::floor(p.y() * inv_voxel_)),
                         static_cast<int>(std::floor(p.z() * inv_voxel_)));
}

int VoxelMap::find(const Eigen::Vector3i& c) const {
  const std::uint64_t key = packKey(c);
  const std::size_t mask = table_.size() - 1;
  for (std::size_t i = hashKey(key) & mask;; i = (i + 1) & mask) {
    const Entry& e = table_[i];
    if (e.key == key) return e.slot;
    if (e.key == kEmpty) return -1;
  }
}

int VoxelMap::findOrCreate(const Eigen::Vector3i& c) {
  const int existing = find(c);
  if (existing >= 0) return existing;
  if (2 * (voxels_.size() + 1) > table_.size()) {
    table_.assign(table_.size() * 2, Entry{kEmpty, -1});
    rebuildIndex();
  }
  Voxel v;
  v.coord = c;
  voxels_.push_back(std::move(v));
  const int slot = static_cast<int>(voxels_.size()) - 1;
  const std::uint64_t key = packKey(c);
  const std::size_t mask = table_.size() - 1;
  std::size_t i = hashKey(key) & mask;
  while (table_[i].key != kEmpty) i = (i + 1) & mask;
  table_[i] = Entry{key, slot};
  return slot;
}

void VoxelMap::rebuildIndex() {
  std::fill(table_.begin(), table_.end(), Entry{kEmpty, -1});
  const std::size_t mask = table_.size() - 1;
  for (std::size_t s = 0; s < voxels_.size(); ++s) {
    const std::uint64_t key = packKey(voxels_[s].coord);
    std::size_t i = hashKey(key) & mask;
    while (table_[i].key != kEmpty) i = (i + 1) & mask;
    table_[i] = Entry{key, static_cast<int>(s)};
  }
}

void VoxelMap::invalidatePlanesAround(const Eigen::Vector3i& c) {
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const int s = find(c + Eigen::Vector3i(dx, dy, dz));
        if (s >= 0) std::fill(voxels_[s].plane_state.begin(), voxels_[s].plane_state.end(), 0);
      }
}

// A cached fit changes only when a new point joins its neighbours: for a fine fit, a point
// within its k-th neighbour's distance (within voxel_m while it has fewer than k); refit_r2 is
// infinite for a grown fit, so any arrival in the 27 voxels refits it. Exact for fine fits, and
// most arrivals in a revisited place (beyond the k-th neighbour of the points already there)
// now refit nothing. Trade: one distance test per cached plane in the 27 voxels per new point.
void VoxelMap::invalidatePlanesReaching(const Eigen::Vector3d& p) {
  const Eigen::Vector3i c = coordOf(p);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const int s = find(c + Eigen::Vector3i(dx, dy, dz));
        if (s < 0) continue;
        Voxel& v = voxels_[s];
        for (std::size_t i = 0; i < v.points.size(); ++i)
          if (v.plane_state[i] && (v.points[i] - p).squaredNorm() <= v.refit_r2[i]) v.plane_state[i] = 0;
      }
}

void VoxelMap::insert(const PointCloud& points_map) {
  const double min_d2 = params_.min_point_distance_m * params_.min_point_distance_m;
  std::vector<Eigen::Vector3d> added;
  for (const Eigen::Vector3d& p : points_map) {
    if (!p.allFinite()) continue;
    const int s = findOrCreate(coordOf(p));
    Voxel& v = voxels_[s];
    if (static_cast<int>(v.points.size()) >= params_.max_points_per_voxel) continue;
    bool too_close = false;
    for (const Eigen::Vector3d& q : v.points)
      if ((q - p).squaredNorm() < min_d2) {
        too_close = true;
        break;
      }
    if (too_close) continue;
    if (any_plane_) added.push_back(p);
    v.points.push_back(p);
    v.planes.emplace_back();
    v.plane_state.push_back(0);
    v.refit_r2.push_back(0.0);
  }
  for (const Eigen::Vector3d& p : added) invalidatePlanesReaching(p);
}

void VoxelMap::removeFar(const Eigen::Vector3d& center) {
  const double r2 = params_.max_distance_m * params_.max_distance_m;
  const auto far = [&](const Voxel& v) {
    const Eigen::Vector3d c = (v.coord.cast<double>() + Eigen::Vector3d::Constant(0.5)) * params_.voxel_m;
    return (c - center).squaredNorm() > r2;
  };
  std::vector<Eigen::Vector3i> removed;
  for (const Voxel& v : voxels_)
    if (far(v)) removed.push_back(v.coord);
  if (removed.empty()) return;
  voxels_.erase(std::remove_if(voxels_.begin(), voxels_.end(), far), voxels_.end());
  std::size_t cap = 64;
  while (cap < 2 * voxels_.size()) cap *= 2;
  table_.assign(cap, Entry{kEmpty, -1});
  rebuildIndex();
  // Voxels at the new border lost neighbours: their planes were fitted with them.
  for (const Eigen::Vector3i& c : removed) invalidatePlanesAround(c);
}

void VoxelMap::clear() {
  voxels_.clear();
  table_.assign(64, Entry{kEmpty, -1});
  any_plane_ = false;
}

std::size_t VoxelMap::numPoints() const {
  std::size_t n = 0;
  for (const Voxel& v : voxels_) n += v.points.size();
  return n;
}

VoxelMap::PointRef VoxelMap::nearest(const Eigen::Vector3d& query, double max_distance) const {
  PointRef best;
  double best_d2 = max_distance * max_distance;
  const Eigen::Vector3i c = coordOf(query);
  // Squared gaps from the query to the lower / upper face of its voxel, per axis (m²).
  const Eigen::Vector3d local = (query * inv_voxel_ - c.cast<double>()) * params_.voxel_m;
  const Eigen::Vector3d gap_lo = local.cwiseAbs2(),
                        gap_hi = (Eigen::Vector3d::Constant(params_.voxel_m) - local).cwiseAbs2();
  const auto scan = [&](int s) {
    const auto& pts = voxels_[s].points;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d2 = (pts[i] - query).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best.voxel = s;
        best.index = static_cast<int>(i);
      }
    }
  };
  // Own voxel first: its best point usually prunes most neighbours by the distance from the
  // query to their box, before any hash lookup.
  if (const int s = find(c); s >= 0) scan(s);
  for (int dx = -1; dx <= 1; ++dx) {
    const double bx = dx < 0 ? gap_lo.x() : (dx > 0 ? gap_hi.x() : 0.0);
    if (bx >= best_d2) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      const double by = bx + (dy < 0 ? gap_lo.y() : (dy > 0 ? gap_hi.y() : 0.0));
      if (by >= best_d2) continue;
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const double bz = by + (dz < 0 ? gap_lo.z() : (dz > 0 ? gap_hi.z() : 0.0));
        if (bz >= best_d2) continue;
        if (const int s = find(c + Eigen::Vector3i(dx, dy, dz)); s >= 0) scan(s);
      }
    }
  }
  best.squared_distance = best_d2;
  return best;
}

const MapPlane& VoxelMap::plane(const PointRef& ref) const {
  const Voxel& v = voxels_[ref.voxel];
  if (!v.plane_state[ref.index]) {
    v.planes[ref.index] = fitPlane(v.points[ref.index], v.refit_r2[ref.index]);
    v.plane_state[ref.index] = 1;
    any_plane_ = true;
  }
  return v.planes[ref.index];
}

namespace {
using Neighbours = std::vector<const Eigen::Vector3d*>;

// kPlane: passes. kSparse: too few points or a line; kNarrow: thin (every point within
// plane_max_distance_m) but too narrow for its normal to be sure (λ₀ > max_flatness·λ₁); more
// points around may make either a plane. kThick: a point off the plane (edge, corner, clutter).
enum class Fit { kPlane, kSparse, kNarrow, kThick };

struct Principal {
  Eigen::Vector3d mean, lambda;  // scatter eigenvalues, ascending
  Eigen::Matrix3d axes;          // their eigenvectors, as columns
};
Principal principal(const Neighbours& nn) {
  Principal pc;
  pc.mean.setZero();
  for (const Eigen::Vector3d* q : nn) pc.mean += *q;
  pc.mean /= static_cast<double>(nn.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d* q : nn) {
    const Eigen::Vector3d d = *q - pc.mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.compute(cov);  // iterative: the closed form loses ~1e-3 in the normal when λ₁ ≈ λ₂
  pc.lambda = es.eigenvalues();
  pc.axes = es.eigenvectors();
  return pc;
}

// The plane through the points' principal components (set whenever there are 3 points). A plane
// is thin across (λ₀ ≤ max_flatness·λ₁, every point within plane_max_distance_m) and wide in
// both in-plane directions (λ₁ ≥ min_spread·λ₂).
Fit fitNeighbours(const Neighbours& nn, const VoxelMapParams& p, Plane& plane) {
  if (nn.size() < 3) return Fit::kSparse;
  const Principal pc = principal(nn);
  plane.normal = pc.axes.col(0).normalized();
  plane.offset = -plane.normal.dot(pc.mean);
  if (static_cast<int>(nn.size()) < p.min_plane_points || !(pc.lambda(1) >= p.min_spread * pc.lambda(2)))
    return Fit::kSparse;
  for (const Eigen::Vector3d* q : nn)
    if (!(std::abs(plane.signedDistance(*q)) <= p.plane_max_distance_m)) return Fit::kThick;
  return pc.lambda(0) <= p.max_flatness * pc.lambda(1) ? Fit::kPlane : Fit::kNarrow;
}

int support(const Plane& plane, const Neighbours& around, double tol) {
  int n = 0;
  for (const Eigen::Vector3d* q : around) n += std::abs(plane.signedDistance(*q)) <= tol;
  return n;
}

// Of the planes that contain the line through `line` (≥ 2 points), the one holding most of
// `around` within tol: the plane through the line and one of (at most 64 of) the points off it.
bool planeThroughLine(const Neighbours& line, const Neighbours& around, double tol, Plane& best) {
  if (line.size() < 2) return false;
  const Principal pc = principal(line);
  const Eigen::Vector3d d = pc.axes.col(2);
  const std::size_t stride = std::max<std::size_t>(1, around.size() / 64);
  int best_support = -1;
  for (std::size_t i = 0; i < around.size(); i += stride) {
    const Eigen::Vector3d n = d.cross(*around[i] - pc.mean);
    if (n.norm() < 2.0 * tol) continue;  // on the line: no plane
    Plane h;
    h.normal = n.normalized();
    h.offset = -h.normal.dot(pc.mean);
    const int s = support(h, around, tol);
    if (s > best_support) {
      best_support = s;
      best = h;
    }
  }
  return best_support >= 0;
}
}  // namespace

void VoxelMap::gatherWithin(const Eigen::Vector3d& center, double radius,
                            std::vector<const Eigen::Vector3d*>& out) const {
  const double r2 = radius * radius;
  const int reach = static_cast<int>(std::ceil(radius * inv_voxel_));
  const Eigen::Vector3i c = coordOf(center);
  for (int dx = -reach; dx <= reach; ++dx)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dz = -reach; dz <= reach; ++dz) {
        // A voxel |d| away (per axis) is at least |d| − 1 voxel sides from any point of ours.
        const Eigen::Vector3d gap =
            (Eigen::Vector3d(std::abs(dx), std::abs(dy), std::abs(dz)).array() - 1.0).max(0.0).matrix() *
            params_.voxel_m;
        if (gap.squaredNorm() > r2) continue;
        const int s = find(c + Eigen::Vector3i(dx, dy, dz));
        if (s < 0) continue;
        for (const Eigen::Vector3d& p : voxels_[s].points)
          if ((p - center).squaredNorm() <= r2) out.push_back(&p);
      }
}

MapPlane VoxelMap::fitPlane(const Eigen::Vector3d& center, double& refit_r2) const {
  MapPlane out;
  // 1. The k nearest within voxel_m (the 27 voxels around), kept sorted in a small buffer.
  const int k = params_.plane_neighbors;
  const double r2 = params_.voxel_m * params_.voxel_m;
  std::vector<std::pair<double, const Eigen::Vector3d*>> nearest;
  nearest.reserve(static_cast<std::size_t>(k) + 1);
  const Eigen::Vector3i c = coordOf(center);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const int s = find(c + Eigen::Vector3i(dx, dy, dz));
        if (s < 0) continue;
        for (const Eigen::Vector3d& p : voxels_[s].points) {
          const double d2 = (p - center).squaredNorm();
          if (d2 > r2) continue;
          if (static_cast<int>(nearest.size()) == k && d2 >= nearest.back().first) continue;
          auto pos = std::upper_bound(
              nearest.begin(), nearest.end(), d2,
              [](double a, const std::pair<double, const Eigen::Vector3d*>& b) { return a < b.first; });
          nearest.insert(pos, {d2, &p});
          if (static_cast<int>(nearest.size()) > k) nearest.pop_back();
        }
      }
  Neighbours nn;
  nn.reserve(nearest.size());
  for (const auto& e : nearest) nn.push_back(e.second);
  refit_r2 = static_cast<int>(nearest.size()) == k ? nearest.back().first : r2;
  const Fit fine = fitNeighbours(nn, params_, out.plane);
  if (fine == Fit::kPlane || fine == Fit::kThick || !(params_.sparse_plane_radius_m > params_.voxel_m)) {
    out.valid = fine == Fit::kPlane;
    return out;
  }
  refit_r2 = std::numeric_limits<double>::infinity();
  // 2. Sparse or narrow: grow the patch over sparse_plane_radius_m. Start from the narrow fit's
  // plane, or for a line (a ring arc, whose normal is arbitrary about it) from the plane through
  // it that holds most points around; keep the points within plane_max_distance_m of the current
  // plane and refit, a few rounds. A strip or an arc so extends over the neighbouring arcs of the
  // same surface and leaves another surface (a wall at a floor's edge) out. The result passes the
  // same tests and must still hold the fine neighbours and the map point itself.
  const double tol = params_.plane_max_distance_m;
  Neighbours around;
  gatherWithin(center, params_.sparse_plane_radius_m, around);
  if (fine == Fit::kSparse && !planeThroughLine(nn, around, tol, out.plane)) return out;
  const Neighbours seed = nn;
  Fit grown = Fit::kSparse;
  for (int round = 0; round < 3; ++round) {
    nn.clear();
    for (const Eigen::Vector3d* q : around)
      if (std::abs(out.plane.signedDistance(*q)) <= tol) nn.push_back(q);
    grown = fitNeighbours(nn, params_, out.plane);
  }
  if (support(out.plane, seed, tol) != static_cast<int>(seed.size())) return out;
  // A surface is seen from its free side: the points around that are off the patch lie on one
  // side of it (a wall standing on the floor: above), up to 5 % (noise, clutter). A plane through
  // a corner's cross-section (ring arcs of a wall and of the ceiling at the same distance down a
  // corridor) cuts through the points on both sides.
  int above = 0, below = 0;
  for (const Eigen::Vector3d* q : around) {
    const double d = out.plane.signedDistance(*q);
    above += d > tol;
    below += d < -tol;
  }
  if (std::min(above, below) > 0.05 * (above + below)) return out;
  out.valid = grown == Fit::kPlane && std::abs(out.plane.signedDistance(center)) <= tol;
  return out;
}

}  // namespace strata::lidar
