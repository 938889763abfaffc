#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/sim_scene.hpp>

namespace strata::datasets::sim {

bool Scene::inFreeSpace(const Vector3& p) const {
  for (const auto& o : obstacles)
    if (o.contains(p, 0.0)) return false;
  for (const auto& s : spaces)
    if (s.contains(p, 0.0)) return true;
  return false;
}

Scene boxScene(const Vector3& lo, const Vector3& hi, const Material& material) {
  Scene s;
  s.spaces.push_back(Box{lo, hi, material, "box"});
  return s;
}

namespace {
// Grid points of the faces of box b within the sphere (center, radius), kept when `keep` says
// they lie on a real surface.
template <typename Keep>
void sampleBoxFaces(const Box& b, double spacing, const Vector3& center, double radius, const Keep& keep,
                    std::vector<Vector3>& out) {
  const Vector3 lo = b.lo.cwiseMax((center.array() - radius).matrix());
  const Vector3 hi = b.hi.cwiseMin((center.array() + radius).matrix());
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (const double at : {b.lo(axis), b.hi(axis)}) {
      if (std::abs(at - center(axis)) > radius) continue;
      for (double a = std::ceil(lo(u) / spacing) * spacing; a <= hi(u); a += spacing)
        for (double c = std::ceil(lo(v) / spacing) * spacing; c <= hi(v); c += spacing) {
          Vector3 p;
          p(axis) = at;
          p(u) = a;
          p(v) = c;
          if ((p - center).norm() <= radius && keep(p, axis, at == b.lo(axis) ? -1.0 : 1.0)) out.push_back(p);
        }
    }
  }
}

// Points of a round space's wall (spacing along its circumference and height) and of its caps
// (a grid clipped to the disc), within the sphere, kept when `keep(p, inward normal)` says so.
template <typename Keep>
void sampleCylinder(const Box& b, double spacing, const Vector3& center, double radius, const Keep& keep,
                    std::vector<Vector3>& out) {
  const Vector3 c = b.center();
  const double R = b.radius();
  const int n = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * R / spacing)));
  const double zlo = std::max(b.lo.z(), center.z() - radius), zhi = std::min(b.hi.z(), center.z() + radius);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    const Vector3 radial(std::cos(a), std::sin(a), 0.0);
    for (double z = std::ceil(zlo / spacing) * spacing; z <= zhi; z += spacing) {
      const Vector3 p(c.x() + R * radial.x(), c.y() + R * radial.y(), z);
      if ((p - center).norm() <= radius && keep(p, Vector3(-radial))) out.push_back(p);
    }
  }
  for (const double z : {b.lo.z(), b.hi.z()}) {
    if (std::abs(z - center.z()) > radius) continue;
    const Vector3 inward(0, 0, z == b.lo.z() ? 1.0 : -1.0);
    for (double x = std::ceil(b.lo.x() / spacing) * spacing; x <= b.hi.x(); x += spacing)
      for (double y = std::ceil(b.lo.y() / spacing) * spacing; y <= b.hi.y(); y += spacing) {
        const Vector3 p(x, y, z);
        if ((p - c).head<2>().norm() <= R && (p - center).norm() <= radius && keep(p, inward))
          out.push_back(p);
      }
  }
}
}  // namespace

std::vector<Vector3> sampleSurfaces(const Scene& scene, double spacing, const Vector3& center,
                                    double radius) {
  if (!(spacing > 0.0) || !(radius > 0.0))
    throw std::invalid_argument("sampleSurfaces: spacing and radius must be > 0");
  std::vector<Vector3> out;
  // A wall point is real when free space lies on one side of it only (not an opening into a
  // neighbouring space) and no obstacle covers it; an obstacle face point when it faces free space.
  auto freeBeside = [&](const Vector3& p, int axis, double side) {
    Vector3 q = p;
    q(axis) += side * 1e-6;
    return scene.inFreeSpace(q);
  };
  for (const Box& b : scene.spaces) {
    if (b.round) {
      sampleCylinder(
          b, spacing, center, radius,
          [&](const Vector3& p, const Vector3& inward) {
            return scene.inFreeSpace(p + 1e-6 * inward) && !scene.inFreeSpace(p - 1e-6 * inward);
          },
          out);
      continue;
    }
    sampleBoxFaces(
        b, spacing, center, radius,
        [&](const Vector3& p, int axis, double side) {
          return freeBeside(p, axis, -side) && !freeBeside(p, axis, side);
        },
        out);
  }
  for (const Box& b : scene.obstacles)
    sampleBoxFaces(
        b, spacing, center, radius,
        [&](const Vector3& p, int axis, double side) { return freeBeside(p, axis, side); }, out);
  return out;
}

const Material& Scene::material(int box) const {
  const auto b = static_cast<std::size_t>(box);
  return b < spaces.size() ? spaces[b].material : obstacles[b - spaces.size()].material;
}

namespace {
// Distance from o (inside `s`) along the unit d to where the ray leaves s, and the wall normal
// there (pointing back into s).
double exitDistance(const Box& s, const Vector3& o, const Vector3& d, Vector3& normal) {
  double te = std::numeric_limits<double>::infinity();
  const int axes = s.round ? 1 : 3;  // a cylinder: its caps (z) here, its wall below
  for (int j = 0; j < axes; ++j) {
    const int k = s.round ? 2 : j;
    if (d(k) == 0.0) continue;
    const double tk = ((d(k) > 0.0 ? s.hi(k) : s.lo(k)) - o(k)) / d(k);
    if (tk < te) {
      te = tk;
      normal = Vector3::Zero();
      normal(k) = d(k) > 0.0 ? -1.0 : 1.0;
    }
  }
  if (s.round) {
    // |(o − c)_xy + t·d_xy|² = R²: the larger root (o is inside).
    const Eigen::Vector2d q = (o - s.center()).head<2>(), v = d.head<2>();
    const double a = v.squaredNorm(), b = q.dot(v), c = q.squaredNorm() - s.radius() * s.radius();
    if (a > 0.0) {
      const double t = (-b + std::sqrt(std::max(0.0, b * b - a * c))) / a;
      if (t < te) {
        te = t;
        const Eigen::Vector2d w = q + t * v;
        normal = Vector3(-w.x(), -w.y(), 0.0) / w.norm();
      }
    }
  }
  return te;
}
}  // namespace

RayHit Scene::cast(const Vector3& o, const Vector3& d, double max_range) const {
  RayHit h;
  // Walk the union of spaces: from the current point, jump to the farthest exit among the spaces
  // containing it; when no containing space reaches farther, the ray leaves free space there.
  double t = 0.0;
  int box = -1;
  Vector3 normal = Vector3::Zero();
  for (int iter = 0; iter < 32; ++iter) {
    const Vector3 p = o + t * d;
    double best = t + 1e-9;
    int best_box = -1;
    Vector3 best_normal = Vector3::Zero();
    for (std::size_t b = 0; b < spaces.size(); ++b) {
      if (!spaces[b].contains(p)) continue;
      Vector3 n;
      const double te = exitDistance(spaces[b], o, d, n);
      if (te > best) {
        best = te;
        best_box = static_cast<int>(b);
        best_normal = n;
      }
    }
    if (best_box < 0) break;
    t = best;
    box = best_box;
    normal = best_normal;
    if (t > max_range) break;
  }
  if (box >= 0) {
    h.hit = true;
    h.range = t;
    h.box = box;
    h.normal = normal;
  }
  // Obstacles: slab test, nearest entry in front of the origin.
  for (std::size_t b = 0; b < obstacles.size(); ++b) {
    const Box& s = obstacles[b];
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    int ax = -1;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (d(k) == 0.0) {
        miss = o(k) < s.lo(k) || o(k) > s.hi(k);
        continue;
      }
      double a = (s.lo(k) - o(k)) / d(k), c = (s.hi(k) - o(k)) / d(k);
      if (a > c) std::swap(a, c);
      if (a > t0) {
        t0 = a;
        ax = k;
      }
      t1 = std::min(t1, c);
      miss = t0 > t1;
    }
    if (miss || ax < 0 || (h.hit && t0 >= h.range)) continue;
    h.hit = true;
    h.range = t0;
    h.box = static_cast<int>(spaces.size() + b);
    h.normal = Vector3::Zero();
    h.normal(ax) = d(ax) > 0.0 ? -1.0 : 1.0;
  }
  if (h.hit && h.range > max_range) h.hit = false;
  if (h.hit) h.point = o + h.range * d;
  return h;
}

namespace {
// Integer hash (Wang / Jenkins mix) to a uniform [0, 1).
double hash01(std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t x = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL ^
                    static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ULL;
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return static_cast<double>(x >> 11) * (1.0 / 9007199254740992.0);
}
}  // namespace

double Scene::albedo(const RayHit& h) const {
  const Material& m = material(h.box);
  if (!m.textured) return m.albedo;
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(h.normal(k)) > std::abs(h.normal(axis))) axis = k;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const std::int64_t face = h.box * 6 + axis * 2 + (h.normal(axis) > 0 ? 1 : 0);
  // Two octaves of random grey blocks: large ones carry the corners, small ones add detail.
  const double c = m.texture_cell_m;
  const auto iu = static_cast<std::int64_t>(std::floor(h.point(u) / c)),
             iv = static_cast<std::int64_t>(std::floor(h.point(v) / c));
  const auto ju = static_cast<std::int64_t>(std::floor(h.point(u) * 4.0 / c)),
             jv = static_cast<std::int64_t>(std::floor(h.point(v) * 4.0 / c));
  return 0.12 + 0.7 * hash01(face, iu, iv) + 0.12 * hash01(face + 1000003, ju, jv);
}

namespace {
Box box(const std::string& name, Vector3 lo, Vector3 hi, Material m = {}) { return Box{lo, hi, m, name}; }

Material dark() {
  Material m;
  m.illumination = 0.02;
  return m;
}
Material plain() {
  Material m;
  m.textured = false;
  m.albedo = 0.55;
  return m;
}

// --- Analytic null spaces -------------------------------------------------------------------
// A point-to-plane registration cannot observe a direction when no return's normal n has a
// component along it (translation), or no return's p × n (rotation): the information
// Σ [p×n; n][p×n; n]ᵀ is exactly singular there. Below, the conditions under which a scene's
// walls leave such a direction, from the sensor pose and its reach.

// The steepest world elevation (rad) any beam reaches: the beams' own plus the tilt of the
// sensor's z axis from the world vertical.
double steepestBeam(const SE3& T_W_L, const SensorReach& r) {
  const double tilt = std::acos(std::clamp((T_W_L.rotation() * Vector3::UnitZ()).z(), -1.0, 1.0));
  return std::min(r.max_abs_elevation_deg * M_PI / 180.0 + tilt, 0.5 * M_PI);
}

// Farthest horizontal distance from p to a shaft's wall (every beam meets the wall within it).
double farthestWall(const Box& shaft, const Vector3& p) {
  if (shaft.round) return shaft.radius() + (p - shaft.center()).head<2>().norm();
  return std::hypot(std::max(p.x() - shaft.lo.x(), shaft.hi.x() - p.x()),
                    std::max(p.y() - shaft.lo.y(), shaft.hi.y() - p.y()));
}

// Inside a vertical shaft whose walls are unbroken over (floor_z, ceiling_z), every beam meets a
// wall within ±farthestWall·tan(steepest beam) of the sensor's height: while that band stays
// inside (floor_z, ceiling_z) every normal is horizontal, and the vertical is free.
bool shaftHidesFloorAndCeiling(const Box& shaft, double floor_z, double ceiling_z, const SE3& T_W_L,
                               const SensorReach& r) {
  const Vector3 p = T_W_L.translation();
  const double steepest = steepestBeam(T_W_L, r);
  if (!shaft.contains(p, 0.0) || steepest >= 0.5 * M_PI - 1e-9) return false;
  const double band = farthestWall(shaft, p) * std::tan(steepest);
  return p.z() - band > floor_z && p.z() + band < ceiling_z;
}

NullDirection vertical() {
  return {NullDirection::Kind::kTranslation, Vector3::UnitZ(), Vector3::Zero(), "vertical"};
}

using NullFn = std::function<std::vector<NullDirection>(const SE3&, const SensorReach&)>;
NullFn nothing() {
  return [](const SE3&, const SensorReach&) { return std::vector<NullDirection>{}; };
}

// A straight corridor along x whose end walls are at x_lo and x_hi and whose walls carry surfaces
// facing the axis at `faces_x` (door frames): the axis is free while none of them is within range
// (a surface farther than max_range along x is farther than max_range along any ray).
NullFn corridorAxis(double x_lo, double x_hi, std::vector<double> faces_x = {}) {
  faces_x.push_back(x_lo);
  faces_x.push_back(x_hi);
  return [faces_x](const SE3& T_W_L, const SensorReach& r) {
    const double x = T_W_L.translation().x();
    for (const double f : faces_x)
      if (std::abs(f - x) <= r.max_range_m) return std::vector<NullDirection>{};
    return std::vector<NullDirection>{
        {NullDirection::Kind::kTranslation, Vector3::UnitX(), Vector3::Zero(), "axis"}};
  };
}

// 2 × 3 × 260 m, x ∈ [−100, 160]; the path (x ∈ [1.5, 58.5]) weaves a little so the IMU is excited.
// Both end walls stay ≥ 101.5 m from every point of the path, beyond the LiDAR's 100 m range
// (LidarConfig::max_range_m), so translation along the axis is unobservable over the whole run.
void corridor(Scenario& s, const Material& m) {
  s.scene.spaces.push_back(box("corridor", {-100, -1, 0}, {160, 1, 3}, m));
  for (int i = 0; i <= 10; ++i)
    s.waypoints.emplace_back(1.5 + 5.7 * i, (i % 2 ? 0.35 : -0.35) * (i > 0 && i < 10),
                             1.5 + (i % 3 - 1) * 0.3 * (i > 0 && i < 10));
  s.description =
      "corridor 2 x 3 x 260 m, x in [-100, 160], path x in [1.5, 58.5]: both end walls >= 101.5 m from "
      "every path point, beyond the 100 m range; unobservable: translation along the axis (x), all along";
  s.unobservable = corridorAxis(-100, 160);
}

// The corridor with a door frame every 10 m at x = 0, 10, …, 60: jambs 0.15 m into the corridor
// and a lintel 0.3 m below the ceiling, 0.1 m deep. Their faces look along the axis, so from
// every point of the path several frames are in range (the nearest ≤ 5 m away): nothing is
// unobservable, but the axis is held only by them (a transition test for the gate).
constexpr double kJamb = 0.3, kLintel = 0.5, kDoorDepth = 0.3;  // m
void corridorDoors(Scenario& s) {
  corridor(s, Material{});
  std::vector<double> frames;
  for (int i = 0; i <= 6; ++i) {
    const double x = 10.0 * i;
    frames.push_back(x);
    const std::string n = "door " + std::to_string(i);
    const double h = 0.5 * kDoorDepth;
    s.scene.obstacles.push_back(box(n + " left jamb", {x - h, 1 - kJamb, 0}, {x + h, 1, 3}));
    s.scene.obstacles.push_back(box(n + " right jamb", {x - h, -1, 0}, {x + h, -1 + kJamb, 3}));
    s.scene.obstacles.push_back(box(n + " lintel", {x - h, -1 + kJamb, 3 - kLintel}, {x + h, 1 - kJamb, 3}));
  }
  s.description =
      "corridor 2 x 3 x 260 m (as 'corridor') with door frames every 10 m at x = 0, 10, ..., 60 (jambs "
      "0.15 m into the corridor, lintel 0.3 m, 0.1 m deep); path x in [1.5, 58.5] passes 5 frames "
      "(x = 10 ... 50); frames are in range from every path point: nothing is unobservable, the axis "
      "is held by the frames alone";
  s.unobservable = corridorAxis(-100, 160, frames);
}

void room(Scenario& s, const Material& m) {
  s.scene.spaces.push_back(box("room", {0, 0, 0}, {10, 8, 4}, m));
  s.scene.obstacles.push_back(box("pillar", {4.5, 3.5, 0}, {5.5, 4.5, 4}, m));
  s.scene.obstacles.push_back(box("crate", {8.6, 6.8, 0}, {9.6, 7.8, 1.2}, m));
  const std::vector<Vector3> loop = {{2, 2, 1.5}, {8, 2, 2.0}, {8, 5.5, 1.2}, {2, 6, 2.2}};
  for (int lap = 0; lap < 2; ++lap)
    for (const auto& p : loop) s.waypoints.push_back(p);
  s.waypoints.emplace_back(2, 2, 1.5);
  s.description = "room 10 x 8 x 4 m with a pillar and a crate, everything in range: nothing is unobservable";
  s.unobservable = nothing();
}

// A shaft climbed from near its floor to near its top; the vertical is free while the beams
// cannot reach floor or ceiling; a round shaft also leaves the rotation about its axis.
NullFn shaftNullSpace(const Box& shaft, double floor_z, double ceiling_z) {
  return [shaft, floor_z, ceiling_z](const SE3& T_W_L, const SensorReach& r) {
    std::vector<NullDirection> u;
    if (!shaftHidesFloorAndCeiling(shaft, floor_z, ceiling_z, T_W_L, r)) return u;
    u.push_back(vertical());
    if (shaft.round) u.push_back({NullDirection::Kind::kRotation, Vector3::UnitZ(), shaft.center(), "yaw"});
    return u;
  };
}

// A shaft climbed from z_start to z_end near its axis, weaving ±0.2 m so the IMU is excited.
void shaft(Scenario& s, const Box& b, double z_start, double z_end) {
  s.scene.spaces.push_back(b);
  s.waypoints = {{0, 0, z_start}, {0.2, 0.1, 8}, {-0.2, -0.1, 16}, {0.2, 0.1, 23}, {0, 0, z_end}};
  s.unobservable = shaftNullSpace(b, b.lo.z(), b.hi.z());
}

// subt_course: the shaft between the corridor (z < 3) and the dark room (z > 27), and the dark
// room itself, 4 m high: its ±15° beams meet the walls (≤ 5.7 m away, the shaft's top included)
// before floor or ceiling in its middle. `reach_box` bounds the horizontal extent seen from there.
NullFn subtNullSpace(const Box& shaft, const Box& dark_room) {
  Box reach_box = dark_room;
  reach_box.lo.x() = shaft.lo.x();
  return [shaft, dark_room, reach_box](const SE3& T_W_L, const SensorReach& r) {
    const Vector3 p = T_W_L.translation();
    const bool free = shaftHidesFloorAndCeiling(shaft, 3.0, dark_room.lo.z(), T_W_L, r) ||
                      (dark_room.contains(p, 0.0) &&
                       shaftHidesFloorAndCeiling(reach_box, dark_room.lo.z(), dark_room.hi.z(), T_W_L, r));
    return free ? std::vector<NullDirection>{vertical()} : std::vector<NullDirection>{};
  };
}
}  // namespace

std::vector<std::string> scenarioNames() {
  return {"corridor",    "elevator_shaft", "room",          "dark_room", "textureless_corridor",
          "subt_course", "round_shaft",    "corridor_doors"};
}

Scenario makeScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  if (name == "corridor") {
    corridor(s, Material{});
  } else if (name == "textureless_corridor") {
    corridor(s, plain());
    s.description += " (untextured walls)";
  } else if (name == "corridor_doors") {
    corridorDoors(s);
  } else if (name == "room") {
    room(s, Material{});
  } else if (name == "dark_room") {
    room(s, dark());
    s.description = "dark room (as 'room', illumination 0.02): nothing is unobservable";
  } else if (name == "elevator_shaft") {
    // ≈ 2.5 × 2.5 × 30 m, climbed vertically: with a horizontal LiDAR, height is unobservable.
    shaft(s, box("shaft", {-1.25, -1.25, 0}, {1.25, 1.25, 30}), 1.0, 29.0);
    s.description =
        "square shaft 2.5 x 2.5 x 30 m climbed from z = 1 to 29: unobservable: vertical translation while "
        "no beam reaches floor or ceiling (on the path every beam meets a wall within 2 m horizontally, "
        "within +-0.53 m of the sensor's height with +-15 deg beams, +-0.92 m with the LiDAR tilted 10 deg)";
  } else if (name == "round_shaft") {
    // A cylinder, diameter 2.5 m, 32 m high: its walls' normals all point at the axis, so
    // neither the height nor the rotation about the axis changes what the LiDAR sees.
    Box b = box("round shaft", {-1.25, -1.25, 0}, {1.25, 1.25, 32});
    b.round = true;
    shaft(s, b, 1.5, 30.0);
    s.description =
        "round shaft, diameter 2.5 m, 32 m high, axis x = y = 0, climbed from z = 1.5 to 30: unobservable: "
        "vertical translation and the rotation about the shaft's axis (yaw), while no beam reaches floor "
        "or ceiling";
  } else if (name == "subt_course") {
    // room → corridor → elevator shaft (climbed) → dark room at the top. The corridor runs on past
    // the shaft's foot to x = 175, ≥ 106 m from every point of the flown corridor (x ≤ 69), beyond
    // the LiDAR's 100 m range; its near end opens into the room, whose back wall x = 0 (9.5–69 m
    // away) stays in line of sight through the 2 × 3 m opening, so the axis keeps that one constraint.
    s.scene.spaces.push_back(box("room", {0, -4, 0}, {10, 4, 4}));
    s.scene.spaces.push_back(box("corridor", {9, -1, 0}, {175, 1, 3}));
    s.scene.spaces.push_back(box("shaft", {70, -1.25, 0}, {72.5, 1.25, 31}));
    s.scene.spaces.push_back(box("dark_room", {71, -3, 27}, {79, 3, 31}, dark()));
    s.scene.obstacles.push_back(box("pillar", {5, -1.6, 0}, {6, -0.9, 4}));
    s.waypoints = {{2, 0, 1.5},       {2, -2.5, 1.5},    {8, -2.5, 2.0},   {8, 2.5, 1.5}, {2, 2.5, 2.0},
                   {2, 0, 1.5},       {3, 0, 1.5},       {9.5, 0, 1.5},    {40, 0, 1.5},  {69, 0, 1.5},
                   {71.25, 0, 1.8},   {71.25, 0, 15},    {71.25, 0, 28.5}, {74, 0, 29},   {77, -1.8, 29},
                   {77.5, 1.8, 29.5}, {74.5, 1.5, 28.8}, {74.5, -0.5, 29}};
    s.description =
        "room -> corridor (x in [9, 175]) -> shaft (x in [70, 72.5], 31 m) -> dark room on top; the "
        "corridor's "
        "far end is >= 106 m away but the room's back wall stays in sight: the corridor axis is (weakly) "
        "observable; unobservable: vertical translation in the shaft while no beam reaches the corridor "
        "below (z < 3) or the dark room above (z > 27), and in the 4 m high dark room while no beam "
        "reaches its floor or ceiling (its middle)";
    s.unobservable = subtNullSpace(s.scene.spaces[2], s.scene.spaces[3]);
  } else {
    std::string all;
    for (const auto& n : scenarioNames()) all += (all.empty() ? "" : ", ") + n;
    throw InputError("unknown scenario '" + name + "' (" + all + "), --scenario");
  }
  return s;
}

}  // namespace strata::datasets::sim
