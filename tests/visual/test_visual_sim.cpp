// The visual frontend on the simulator's 190° fisheye, rendered in-process (a few seconds of flight
// each, for CI): tracks triangulated from the ground-truth poses reproject to under a pixel in the
// room and the corridor; on a course lit → dark → lit → texture-less → lit, VisualHealth fails
// within 1 s of entering the dark and the texture-less stretches, with the reason, and is healthy
// again within 1 s of leaving them, with or without the brightness LUT.
#include <catch2/catch.hpp>
#include <iostream>
#include <map>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/visual/brightness_lut.hpp>
#include <strata/frontends/visual/track_history.hpp>
#include <strata/frontends/visual/visual_health.hpp>

using namespace strata;
using namespace strata::visual;
using namespace strata::datasets::sim;

namespace {
struct Frame {
  double t;
  SE3 T_W_C;
  FrameTracks tracks;
  VisualHealth health;
};

// Renders the flight at the camera rate and runs LUT, tracker and health on every frame.
std::vector<Frame> fly(const Scenario& s, double duration_s, double stop_s, LutMode lut,
                       TrackHistory* history = nullptr) {
  const CameraConfig cfg;
  const SplineTrajectory traj(s.waypoints, duration_s);
  const Camera camera = cameraFromCalibration(cameraCalibration(cfg), CameraOptions{cfg.fov_deg});
  FeatureTracker tracker(camera);
  std::mt19937_64 rng(7);
  std::vector<Frame> out;
  for (int k = 0; k / cfg.rate_hz <= stop_s; ++k) {
    Frame f;
    f.t = k / cfg.rate_hz;
    f.T_W_C = traj.pose(f.t) * cfg.T_B_C;
    auto pixels = renderFisheye(s.scene, cfg, f.T_W_C, rng);
    const cv::Mat raw(cfg.height, cfg.width, CV_8U, pixels.data());
    const cv::Mat img = applyLut(lut, raw, BrightnessLut());
    f.tracks = tracker.track(img, static_cast<std::int64_t>(k) * 66'666'667, raw);
    const ImageQuality q = measureImageQuality(raw, tracker.validMask());
    f.health = assessHealth(f.tracks, camera, &q);
    if (history) history->add(k, f.tracks);
    out.push_back(std::move(f));
  }
  return out;
}

double reprojectionRms(const std::string& scenario, double duration_s, double stop_s) {
  TrackHistory history;
  const auto frames = fly(makeScenario(scenario), duration_s, stop_s, LutMode::kOff, &history);
  std::vector<std::optional<SE3>> poses;
  for (const auto& f : frames) poses.emplace_back(f.T_W_C);
  const CameraConfig cfg;
  const auto stats = reprojectionFromPoses(
      history, poses, cameraFromCalibration(cameraCalibration(cfg), CameraOptions{cfg.fov_deg}));
  INFO(scenario << ": " << stats.triangulated << " tracks, " << stats.observations << " observations, "
                << stats.refused << " refused");
  CHECK(stats.triangulated > 100);
  return stats.rms_px;
}

Material dark() {
  Material m;
  m.illumination = 0.02;  // the simulator's dark room
  return m;
}
Material blank() {
  Material m;
  m.textured = false;  // the simulator's texture-less corridor
  m.albedo = 0.55;
  return m;
}

// Five 6 m stretches joined at right angles, so that no stretch sees far into the next one.
Scenario course() {
  Scenario s;
  s.name = "lit-dark-lit-blank-lit";
  s.scene.spaces = {Box{{0, -1.5, 0}, {8.5, 1.5, 3}, Material{}, "lit A"},
                    Box{{5.5, -1.5, 0}, {8.5, 9, 3}, dark(), "dark"},
                    Box{{-1.5, 6, 0}, {8.5, 9, 3}, Material{}, "lit B"},
                    Box{{-1.5, 6, 0}, {1.5, 16.5, 3}, blank(), "blank"},
                    Box{{-1.5, 13.5, 0}, {8.5, 16.5, 3}, Material{}, "lit C"}};
  s.waypoints = {{1, 0, 1.5}, {7, 0, 1.5}, {7, 7.5, 1.5}, {0, 7.5, 1.5}, {0, 15, 1.5}, {7, 15, 1.5}};
  return s;
}

// The stretch the camera is in: the last space (in path order) that contains it.
int stretch(const Scenario& s, const Vector3& p) {
  int in = -1;
  for (std::size_t i = 0; i < s.scene.spaces.size(); ++i)
    if (s.scene.spaces[i].contains(p)) in = static_cast<int>(i);
  return in;
}
}  // namespace

TEST_CASE("Tracks triangulated from ground-truth poses reproject to under a pixel in room and corridor",
          "[visual][sim][sanitizer_slow]") {
  const double room = reprojectionRms("room", 30.0, 5.0);
  const double corridor = reprojectionRms("corridor", 30.0, 5.0);
  std::cout << "reprojection RMS from ground-truth poses: room " << room << " px, corridor " << corridor
            << " px\n";
  CHECK(room < 1.0);
  CHECK(corridor < 1.0);
}

TEST_CASE("VisualHealth fails within 1 s of entering dark or texture-less stretches and recovers within 1 s",
          "[visual][sim][health][sanitizer_slow]") {
  const Scenario s = course();
  const double duration = 14.0;
  for (LutMode lut : {LutMode::kOff, LutMode::kPerFrame}) {
    const auto frames = fly(s, duration, duration, lut);
    // Entry times of each stretch, and the verdicts inside.
    std::vector<double> entry(s.scene.spaces.size(), -1.0);
    const SplineTrajectory traj(s.waypoints, duration);
    std::vector<int> where;
    for (const auto& f : frames) {
      const int w = stretch(s, f.T_W_C.translation());
      where.push_back(w);
      if (w >= 0 && entry[static_cast<std::size_t>(w)] < 0.0) entry[static_cast<std::size_t>(w)] = f.t;
    }
    for (double e : entry) REQUIRE(e >= 0.0);
    auto firstAfter = [&](double t0, HealthStatus status) {
      for (const auto& f : frames)
        if (f.t >= t0 && f.health.status == status) return f.t - t0;
      return 1e9;
    };
    INFO("LUT " << lutModeName(lut) << ", entries (s): dark " << entry[1] << ", lit " << entry[2]
                << ", blank " << entry[3] << ", lit " << entry[4]);
    const double dark_fail = firstAfter(entry[1], HealthStatus::kFailed);
    const double dark_recover = firstAfter(entry[2], HealthStatus::kHealthy);
    const double blank_fail = firstAfter(entry[3], HealthStatus::kFailed);
    const double blank_recover = firstAfter(entry[4], HealthStatus::kHealthy);
    std::cout << "LUT " << lutModeName(lut) << ": failed " << dark_fail
              << " s after entering the dark, healthy " << dark_recover << " s after leaving; failed "
              << blank_fail << " s after entering the texture-less stretch, healthy " << blank_recover
              << " s after leaving\n";
    CHECK(dark_fail <= 1.0);
    CHECK(dark_recover <= 1.0);
    CHECK(blank_fail <= 1.0);
    CHECK(blank_recover <= 1.0);
    // Healthy all through the first lit stretch; and once failed in the dark, never healthy there,
    // whatever the LUT makes of the noise.
    int healthy_in_dark = 0, lit_a = 0, lit_a_healthy = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      if (where[k] == 1 && frames[k].t >= entry[1] + dark_fail)
        healthy_in_dark += frames[k].health.status == HealthStatus::kHealthy;
      if (where[k] == 0) ++lit_a, lit_a_healthy += frames[k].health.status == HealthStatus::kHealthy;
      if (where[k] == 1 && frames[k].t >= entry[1] + dark_fail &&
          frames[k].health.status == HealthStatus::kFailed)
        CHECK(!frames[k].health.reason.empty());
    }
    CHECK(healthy_in_dark == 0);
    CHECK(lit_a_healthy >= 0.95 * lit_a);
  }
}

// Forward flight down a textured corridor at subt_course's speed (1.8 m/s): every feature moves
// outwards from the direction of flight and its patch grows, which the translational LK model
// follows only approximately. The error that matters to the estimator is the one that builds up
// along a track (the landmark's bearing is fixed at its first keyframe): here the pixel of each
// track against the true projection of the surface point its first pixel sees, minus that
// difference at the track's first frame. Measured median after 8–15 frames: 0.34 px when each
// track's first patch is fitted into every frame (affine, refine_against_first), 1.31 px frame to
// frame alone with the automatic window (11 px on this 320 × 256 image), 1.74 px with the 21 px that
// fits a 752 × 480 camera (subt_course's corridor: 2.0 against 3.4 px frame to frame; there this
// drift, 1–2 % of the flow short along it, shortened the fused estimate of the corridor,
// fused-report.md).
TEST_CASE("Down a textured corridor the tracks stay on their surface points",
          "[visual][sim][sanitizer_slow]") {
  const auto run = [](int window_px, bool refine) {
    Scenario s;
    s.name = "corridor 3 m";
    s.scene.spaces = {Box{{-2, -1.5, 0}, {60, 1.5, 3}, Material{}, "corridor"}};
    s.waypoints = {{0, 0, 1.5}, {40, 0, 1.5}};
    const CameraConfig cfg;
    const SplineTrajectory traj(s.waypoints, 40.0 / 1.8);
    const Camera camera = cameraFromCalibration(cameraCalibration(cfg), CameraOptions{cfg.fov_deg});
    TrackerOptions opt;
    opt.window_px = window_px;
    opt.refine_against_first = refine;
    FeatureTracker tracker(camera, opt);
    std::mt19937_64 rng(11);
    struct Start {
      Vector3 p_W;
      Vector2 offset;
      int frame;
    };
    std::map<std::uint64_t, Start> start;
    std::vector<double> err;
    for (int k = 0; k < 60; ++k) {
      const SE3 T_W_C = traj.pose(2.0 + k / cfg.rate_hz) * cfg.T_B_C;
      auto pixels = renderFisheye(s.scene, cfg, T_W_C, rng);
      const FrameTracks& ft =
          tracker.track(cv::Mat(cfg.height, cfg.width, CV_8U, pixels.data()), std::int64_t(k) * 66'666'667);
      for (const Feature& f : ft.features) {
        auto it = start.find(f.id);
        if (it == start.end()) {
          const RayHit h = s.scene.cast(T_W_C.translation(), T_W_C.rotation() * f.bearing, 100.0);
          Vector2 uv;
          if (h.hit && camera.project(T_W_C.inverse() * h.point, uv)) start[f.id] = {h.point, f.px - uv, k};
          continue;
        }
        Vector2 uv;
        const int age = k - it->second.frame;
        if (age >= 8 && age < 16 && camera.project(T_W_C.inverse() * it->second.p_W, uv))
          err.push_back((f.px - uv - it->second.offset).norm());
      }
    }
    REQUIRE(err.size() > 200);
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    return err[err.size() / 2];
  };
  const double automatic = run(0, true), frame_to_frame = run(0, false), wide = run(21, false);
  std::cout << "corridor track drift after 8-15 frames (median): automatic window, first patch fitted "
            << automatic << " px; frame to frame only " << frame_to_frame
            << " px; 21 px window, frame to frame " << wide << " px\n";
  CHECK(automatic < 0.6);
  CHECK(automatic < 0.5 * frame_to_frame);
  CHECK(frame_to_frame < wide);
}
