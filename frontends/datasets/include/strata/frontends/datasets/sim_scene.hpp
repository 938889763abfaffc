// Scenes for the SubT-like simulator, built from axis-aligned boxes and vertical cylinders.
// Free space is a union of "spaces" (a room, a corridor, a shaft — overlapping where they connect);
// everything outside the union is rock. Solid "obstacles" (pillars) stand inside the spaces. A ray
// from a point in free space walks through the spaces that contain it until it leaves the union,
// which is where it hits a wall; obstacles are slab-tested. Each space carries the material of its
// walls: procedural block texture (vision works) or none, and an illumination level (dark rooms).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>

namespace strata::datasets::sim {

struct Material {
  bool textured = true;
  double albedo = 0.6;        ///< grey level of untextured walls
  double illumination = 1.0;  ///< scales image brightness (0.02: a dark room)
  double texture_cell_m = 0.4;
};

struct Box {
  Vector3 lo, hi;
  Material material;
  std::string name;
  /// A vertical cylinder instead of the box: the disc inscribed in the box's x–y square (centre
  /// the box's, radius half its x extent; x and y extents must be equal), from lo.z() to hi.z().
  /// Only for spaces (a round shaft), not obstacles.
  bool round = false;
  bool contains(const Vector3& p, double eps = 1e-6) const {
    if (!(p.z() >= lo.z() - eps && p.z() <= hi.z() + eps)) return false;
    if (round) return (p.head<2>() - center().head<2>()).norm() <= radius() + eps;
    return (p.array() >= lo.array() - eps).all() && (p.array() <= hi.array() + eps).all();
  }
  Vector3 center() const { return 0.5 * (lo + hi); }
  double radius() const { return 0.5 * (hi.x() - lo.x()); }
};

struct RayHit {
  bool hit = false;
  double range = 0.0;
  Vector3 point = Vector3::Zero();
  Vector3 normal = Vector3::Zero();  ///< unit, pointing back into free space
  int box = -1;                      ///< index into spaces (wall) or spaces.size() + obstacle index
};

struct Scene {
  std::vector<Box> spaces;
  std::vector<Box> obstacles;

  bool inFreeSpace(const Vector3& p) const;
  /// First surface along origin + t·dir (dir unit), t ≤ max_range.
  RayHit cast(const Vector3& origin, const Vector3& dir, double max_range) const;
  const Material& material(int box) const;
  /// Surface albedo in [0, 1] at a hit: procedural blocks on textured materials.
  double albedo(const RayHit& h) const;
};

/// One free-space box (a room; a corridor or shaft when it reaches far beyond the sensor range).
Scene boxScene(const Vector3& lo, const Vector3& hi, const Material& material = {});

/// Points on the scene's surfaces — the walls of the free space and the obstacles' faces — on a
/// world-aligned grid of `spacing` metres, within `radius` of `center`: a dense, noise-free map.
/// Only the part of each face inside the sphere's bounding box is visited, so spaces may be huge.
std::vector<Vector3> sampleSurfaces(const Scene& scene, double spacing, const Vector3& center, double radius);

/// A direction a LiDAR cannot observe (world frame): a translation along `direction`, or a
/// rotation about the axis through `point` along `direction` (unit).
struct NullDirection {
  enum class Kind { kTranslation, kRotation };
  Kind kind = Kind::kTranslation;
  Vector3 direction = Vector3::UnitZ();
  Vector3 point = Vector3::Zero();
  std::string name;  ///< "vertical", "axis", "yaw"
};

/// What the scene's null space depends on besides the pose: how far up and down (relative to the
/// sensor's own horizontal plane) and how far the LiDAR sees.
struct SensorReach {
  double max_abs_elevation_deg = 15.0;
  double max_range_m = 100.0;
};

/// A scenario: its scene, the polyline the drone follows (smoothed by a B-spline) and its analytic
/// null space: the directions a point-to-plane registration of a sweep taken at T_W_L cannot
/// observe (unobservable(T_W_L, reach), empty where everything is observable).
struct Scenario {
  std::string name;
  Scene scene;
  std::vector<Vector3> waypoints;
  std::string description;  ///< the geometry and which directions are unobservable where
  std::function<std::vector<NullDirection>(const SE3& T_W_L, const SensorReach& reach)> unobservable;
};

/// corridor, elevator_shaft, room, dark_room, textureless_corridor, subt_course, round_shaft,
/// corridor_doors; InputError otherwise. Each scenario's `description` says which directions are
/// unobservable where (frontends/datasets/README.md, "Simulator scenes").
/// corridor / textureless_corridor: 260 m long, both end walls ≥ 101.5 m from the path (beyond the
/// LiDAR's 100 m range), so the axis is unobservable all along. subt_course: the corridor's far end
/// is ≥ 106 m past every corridor point; its near end opens into the room, whose back wall stays in
/// range and in sight through the opening (see frontends/datasets/README.md, "Simulator scenes").
Scenario makeScenario(const std::string& name);
std::vector<std::string> scenarioNames();

}  // namespace strata::datasets::sim
