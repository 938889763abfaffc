// bench_visual [--euroc DIR] [--repeat N] [--sim-frames N] [--json]
// Per-stage time of the visual frontend, thread CPU time (robust to the load of a shared machine)
// and wall time, per frame:
//  1. real EuRoC V1_01 frames (752 × 480, radial-tangential): LUT (per-frame table + apply),
//     pyramid, tracking (LK forward + backward), RANSAC, detection; side by side with the reference,
//     VINS-Mono's feature_tracker.cpp (Qin et al., T-RO 2018) re-implemented on the same OpenCV
//     calls with its parameters (MAX_CNT 150, MIN_DIST 30, 21 × 21 window, 3 levels, FLOW_BACK,
//     rejectWithF: findFundamentalMat RANSAC at 1 px on a virtual f = 460 camera, detection of
//     MAX_CNT − n every frame), ratio printed;
//  2. the simulator's 190° fisheye (320 × 256), rendered in-process along the room flight, with a
//     16-beam LiDAR sweep per frame for the depth stage (setCloud + one query per feature). The
//     reference needs normalised image coordinates, which rays beyond 90° do not have: not run here.
#include <time.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/tracking.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/visual/brightness_lut.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/lidar_depth.hpp>

using namespace strata;
using namespace strata::visual;

namespace {
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct Stages {
  double lut = 0, pyramid = 0, tracking = 0, ransac = 0, detection = 0, depth = 0, total_cpu = 0,
         total_wall = 0;
  int frames = 0;
  double features = 0;
  void print(const char* name) const {
    const double n = frames;
    std::printf(
        "%-28s per frame (ms): LUT %.2f  pyramid %.2f  tracking %.2f  RANSAC %.2f  detection %.2f  depth %.2f"
        "  | total CPU %.2f  wall %.2f  (%.0f features)\n",
        name, lut / n, pyramid / n, tracking / n, ransac / n, detection / n, depth / n, total_cpu / n,
        total_wall / n, features / n);
  }
};

// Ours: LUT per frame (computed and applied), tracker, and depth when a cloud is given.
Stages runOurs(const std::vector<cv::Mat>& frames, const Camera& camera,
               const std::vector<std::vector<Vector3>>* clouds, const SE3& T_C_L) {
  Stages s;
  FeatureTracker tracker(camera);
  LidarDepth depth(camera);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpuMs();
    const cv::Mat img = applyLut(LutMode::kPerFrame, frames[k], BrightnessLut());
    const double c1 = cpuMs();
    const FrameTracks& ft = tracker.track(img, static_cast<std::int64_t>(k + 1) * 50'000'000, frames[k]);
    const double c2 = cpuMs();
    if (clouds) {
      depth.setCloud((*clouds)[k], T_C_L);
      for (const auto& f : ft.features) (void)depth.depth(f.px, f.bearing);
    }
    const double c3 = cpuMs();
    s.lut += c1 - c0;
    // The tracker's own stage split is wall time; scale it to the CPU time the call took.
    const double scale = ft.timing.total_ms > 0.0 ? (c2 - c1) / ft.timing.total_ms : 1.0;
    s.pyramid += scale * ft.timing.pyramid_ms, s.tracking += scale * ft.timing.tracking_ms;
    s.ransac += scale * ft.timing.ransac_ms, s.detection += scale * ft.timing.detection_ms;
    s.depth += c3 - c2;
    s.total_cpu += c3 - c0;
    s.total_wall += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count();
    s.features += static_cast<double>(ft.features.size());
    ++s.frames;
  }
  return s;
}

// The reference: VINS-Mono feature_tracker.cpp's readImage() on the same frames (no equalisation,
// EQUALIZE = 0 as we run no LUT in it).
Stages runVinsStyle(const std::vector<cv::Mat>& frames, const Camera& camera) {
  Stages s;
  std::vector<cv::Point2f> prev_pts;
  std::vector<int> track_cnt;
  cv::Mat prev;
  for (const auto& img : frames) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpuMs();
    std::vector<cv::Point2f> cur_pts;
    if (!prev_pts.empty()) {
      std::vector<uchar> st, st_back;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(prev, img, prev_pts, cur_pts, st, err, cv::Size(21, 21), 3);
      std::vector<cv::Point2f> back = prev_pts;  // FLOW_BACK
      cv::calcOpticalFlowPyrLK(img, prev, cur_pts, back, st_back, err, cv::Size(21, 21), 1,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      std::size_t j = 0;
      for (std::size_t i = 0; i < cur_pts.size(); ++i) {
        const bool inside = cur_pts[i].x >= 1 && cur_pts[i].y >= 1 && cur_pts[i].x < img.cols - 1 &&
                            cur_pts[i].y < img.rows - 1;
        if (st[i] && st_back[i] && cv::norm(back[i] - prev_pts[i]) <= 0.5 && inside) {
          prev_pts[j] = prev_pts[i], cur_pts[j] = cur_pts[i], track_cnt[j] = track_cnt[i];
          ++j;
        }
      }
      prev_pts.resize(j), cur_pts.resize(j), track_cnt.resize(j);
    }
    const double c1 = cpuMs();
    if (cur_pts.size() >= 8) {  // rejectWithF on a virtual pinhole of f = 460
      std::vector<cv::Point2f> a, b;
      for (std::size_t i = 0; i < cur_pts.size(); ++i) {
        const auto pa = camera.unproject(Vector2(prev_pts[i].x, prev_pts[i].y));
        const auto pb = camera.unproject(Vector2(cur_pts[i].x, cur_pts[i].y));
        a.emplace_back(static_cast<float>(460.0 * pa->x() / pa->z() + 376),
                       static_cast<float>(460.0 * pa->y() / pa->z() + 240));
        b.emplace_back(static_cast<float>(460.0 * pb->x() / pb->z() + 376),
                       static_cast<float>(460.0 * pb->y() / pb->z() + 240));
      }
      std::vector<uchar> st;
      cv::findFundamentalMat(a, b, cv::FM_RANSAC, 1.0, 0.99, st);
      std::size_t j = 0;
      for (std::size_t i = 0; i < cur_pts.size(); ++i)
        if (st[i]) cur_pts[j] = cur_pts[i], track_cnt[j] = track_cnt[i], ++j;
      cur_pts.resize(j), track_cnt.resize(j);
    }
    const double c2 = cpuMs();
    // setMask: longest tracks first, each claims a disc of MIN_DIST; then detect MAX_CNT − n.
    std::vector<std::size_t> order(cur_pts.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t x, std::size_t y) { return track_cnt[x] > track_cnt[y]; });
    cv::Mat mask(img.size(), CV_8U, cv::Scalar(255));
    std::vector<cv::Point2f> kept;
    std::vector<int> kept_cnt;
    for (std::size_t i : order)
      if (mask.at<uchar>(cur_pts[i]) == 255) {
        kept.push_back(cur_pts[i]), kept_cnt.push_back(track_cnt[i] + 1);
        cv::circle(mask, cur_pts[i], 30, 0, -1);
      }
    const int n_max = 150 - static_cast<int>(kept.size());
    if (n_max > 0) {
      std::vector<cv::Point2f> fresh;
      cv::goodFeaturesToTrack(img, fresh, n_max, 0.01, 30, mask);
      for (const auto& p : fresh) kept.push_back(p), kept_cnt.push_back(1);
    }
    const double c3 = cpuMs();
    prev_pts = kept, track_cnt = kept_cnt, prev = img;
    s.tracking += c1 - c0, s.ransac += c2 - c1, s.detection += c3 - c2, s.total_cpu += c3 - c0;
    s.total_wall += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count();
    s.features += static_cast<double>(kept.size());
    ++s.frames;
  }
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Per-stage time of the visual frontend on real EuRoC and simulated fisheye frames"};
  std::string euroc = std::string(STRATA_DATA_DIR) + "/euroc_v1_01_micro";
  int repeat = 3, sim_frames = 60;
  app.add_option("--euroc", euroc, "EuRoC-layout folder with cam0")->capture_default_str();
  app.add_option("--repeat", repeat, "passes over the frames (the fastest pass is reported)")
      ->capture_default_str();
  app.add_option("--sim-frames", sim_frames, "simulated fisheye frames (room flight)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(0);
  try {
    // 1. EuRoC.
    const auto data = datasets::loadEuroc(euroc);
    if (data.cam0.empty() || !data.cam0_calibration) throw std::runtime_error("no cam0 in " + euroc);
    const Camera camera = cameraFromCalibration(*data.cam0_calibration);
    std::vector<cv::Mat> frames;
    for (const auto& f : data.cam0) frames.push_back(cv::imread(f.image_path, cv::IMREAD_GRAYSCALE));
    Stages ours, vins;
    for (int r = 0; r < repeat; ++r) {
      const Stages a = runOurs(frames, camera, nullptr, SE3()), b = runVinsStyle(frames, camera);
      if (r == 0 || a.total_cpu < ours.total_cpu) ours = a;
      if (r == 0 || b.total_cpu < vins.total_cpu) vins = b;
    }
    std::printf("EuRoC V1_01, %zu frames 752 x 480, fastest of %d passes, thread CPU time:\n", frames.size(),
                repeat);
    ours.print("  strata (LUT per frame)");
    vins.print("  VINS-Mono-style reference");
    // Like for like: the reference does no brightness equalisation (VINS-Mono's EQUALIZE 0 here), so
    // the ratio leaves our LUT out; the totals above include it.
    std::printf("  ratio (reference / strata without its LUT, total CPU): %.2f\n",
                vins.total_cpu / (ours.total_cpu - ours.lut));

    // 2. Simulated fisheye + LiDAR.
    namespace sim = datasets::sim;
    const sim::SimConfig cfg;
    const sim::Scenario room = sim::makeScenario("room");
    const sim::SplineTrajectory traj(room.waypoints, 60.0);
    const Camera fisheye =
        cameraFromCalibration(sim::cameraCalibration(cfg.camera), CameraOptions{cfg.camera.fov_deg});
    std::vector<cv::Mat> sim_images;
    std::vector<std::vector<Vector3>> clouds;
    std::mt19937_64 rng(5);
    for (int k = 0; k < sim_frames; ++k) {
      const double t = 5.0 + k / cfg.camera.rate_hz;
      auto px = sim::renderFisheye(room.scene, cfg.camera, traj.pose(t) * cfg.camera.T_B_C, rng);
      sim_images.push_back(cv::Mat(cfg.camera.height, cfg.camera.width, CV_8U, px.data()).clone());
      const SE3 T_L_W = (traj.pose(t) * cfg.lidar.T_B_L).inverse();
      std::vector<Vector3> cloud;
      const datasets::LidarScan scan = sim::simulateLidarScan(room.scene, traj, cfg.lidar, t - 0.05, 0, rng);
      for (std::size_t i = 0; i < scan.points.size(); ++i)
        cloud.push_back(T_L_W * traj.pose(t - 0.05 + 1e-9 * scan.t_offset_ns[i]) * cfg.lidar.T_B_L *
                        scan.points[i]);
      clouds.push_back(std::move(cloud));
    }
    Stages fish;
    for (int r = 0; r < repeat; ++r) {
      const Stages a = runOurs(sim_images, fisheye, &clouds, cfg.camera.T_B_C.inverse() * cfg.lidar.T_B_L);
      if (r == 0 || a.total_cpu < fish.total_cpu) fish = a;
    }
    std::printf("simulated 190 deg fisheye (room), %d frames 320 x 256, %zu LiDAR points per sweep:\n",
                sim_frames, clouds.front().size());
    fish.print("  strata (LUT per frame)");
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
