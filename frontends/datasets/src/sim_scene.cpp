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
  for (const Box& b : scene.spaces)
    sampleBoxFaces(
        b, spacing, center, radius,
        [&](const Vector3& p, int axis, double side) {
          return freeBeside(p, axis, -side) && !freeBeside(p, axis, side);
        },
        out);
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

RayHit Scene::cast(const Vector3& o, const Vector3& d, double max_range) const {
  RayHit h;
  // Walk the union of spaces: from the current point, jump to the farthest exit among the spaces
  // containing it; when no containing space reaches farther, the ray leaves free space there.
  double t = 0.0;
  int box = -1, axis = -1;
  for (int iter = 0; iter < 32; ++iter) {
    const Vector3 p = o + t * d;
    double best = t + 1e-9;
    int best_box = -1, best_axis = -1;
    for (std::size_t b = 0; b < spaces.size(); ++b) {
      const Box& s = spaces[b];
      if (!s.contains(p)) continue;
      double te = std::numeric_limits<double>::infinity();
      int ax = -1;
      for (int k = 0; k < 3; ++k) {
        if (d(k) == 0.0) continue;
        const double tk = ((d(k) > 0.0 ? s.hi(k) : s.lo(k)) - o(k)) / d(k);
        if (tk < te) {
          te = tk;
          ax = k;
        }
      }
      if (te > best) {
        best = te;
        best_box = static_cast<int>(b);
        best_axis = ax;
      }
    }
    if (best_box < 0) break;
    t = best;
    box = best_box;
    axis = best_axis;
    if (t > max_range) break;
  }
  if (box >= 0) {
    h.hit = true;
    h.range = t;
    h.box = box;
    h.normal = Vector3::Zero();
    h.normal(axis) = d(axis) > 0.0 ? -1.0 : 1.0;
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

// 2 × 3 × 260 m, x ∈ [−100, 160]; the path (x ∈ [1.5, 58.5]) weaves a little so the IMU is excited.
// Both end walls stay ≥ 101.5 m from every point of the path, beyond the LiDAR's 100 m range
// (LidarConfig::max_range_m), so translation along the axis is unobservable over the whole run.
void corridor(Scenario& s, const Material& m) {
  s.scene.spaces.push_back(box("corridor", {-100, -1, 0}, {160, 1, 3}, m));
  for (int i = 0; i <= 10; ++i)
    s.waypoints.emplace_back(1.5 + 5.7 * i, (i % 2 ? 0.35 : -0.35) * (i > 0 && i < 10),
                             1.5 + (i % 3 - 1) * 0.3 * (i > 0 && i < 10));
}

void room(Scenario& s, const Material& m) {
  s.scene.spaces.push_back(box("room", {0, 0, 0}, {10, 8, 4}, m));
  s.scene.obstacles.push_back(box("pillar", {4.5, 3.5, 0}, {5.5, 4.5, 4}, m));
  s.scene.obstacles.push_back(box("crate", {8.6, 6.8, 0}, {9.6, 7.8, 1.2}, m));
  const std::vector<Vector3> loop = {{2, 2, 1.5}, {8, 2, 2.0}, {8, 5.5, 1.2}, {2, 6, 2.2}};
  for (int lap = 0; lap < 2; ++lap)
    for (const auto& p : loop) s.waypoints.push_back(p);
  s.waypoints.emplace_back(2, 2, 1.5);
}
}  // namespace

std::vector<std::string> scenarioNames() {
  return {"corridor", "elevator_shaft", "room", "dark_room", "textureless_corridor", "subt_course"};
}

Scenario makeScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  if (name == "corridor") {
    corridor(s, Material{});
  } else if (name == "textureless_corridor") {
    corridor(s, plain());
  } else if (name == "room") {
    room(s, Material{});
  } else if (name == "dark_room") {
    room(s, dark());
  } else if (name == "elevator_shaft") {
    // ≈ 2.5 × 2.5 × 30 m, climbed vertically: with a horizontal LiDAR, height is unobservable.
    s.scene.spaces.push_back(box("shaft", {-1.25, -1.25, 0}, {1.25, 1.25, 30}));
    s.waypoints = {{0, 0, 1.0}, {0.2, 0.1, 8}, {-0.2, -0.1, 16}, {0.2, 0.1, 23}, {0, 0, 29}};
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
  } else {
    std::string all;
    for (const auto& n : scenarioNames()) all += (all.empty() ? "" : ", ") + n;
    throw InputError("unknown scenario '" + name + "' (" + all + "), --scenario");
  }
  return s;
}

}  // namespace strata::datasets::sim
