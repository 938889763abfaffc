// Scenes for the SubT-like simulator, built from axis-aligned boxes.
// Free space is a union of "spaces" (a room, a corridor, a shaft — overlapping where they connect);
// everything outside the union is rock. Solid "obstacles" (pillars) stand inside the spaces. A ray
// from a point in free space walks through the spaces that contain it until it leaves the union,
// which is where it hits a wall; obstacles are slab-tested. Each space carries the material of its
// walls: procedural block texture (vision works) or none, and an illumination level (dark rooms).
#pragma once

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
  bool contains(const Vector3& p, double eps = 1e-6) const {
    return (p.array() >= lo.array() - eps).all() && (p.array() <= hi.array() + eps).all();
  }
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

/// A scenario: its scene and the polyline the drone follows (smoothed by a B-spline).
struct Scenario {
  std::string name;
  Scene scene;
  std::vector<Vector3> waypoints;
};

/// corridor, elevator_shaft, room, dark_room, textureless_corridor, subt_course; InputError otherwise.
/// corridor / textureless_corridor: 260 m long, both end walls ≥ 101.5 m from the path (beyond the
/// LiDAR's 100 m range), so the axis is unobservable all along. subt_course: the corridor's far end
/// is ≥ 106 m past every corridor point; its near end opens into the room, whose back wall stays in
/// range and in sight through the opening (see frontends/datasets/README.md, "Simulator scenes").
Scenario makeScenario(const std::string& name);
std::vector<std::string> scenarioNames();

}  // namespace strata::datasets::sim
