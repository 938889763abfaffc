// track_features DATASET_DIR [--groundtruth GT.csv] [--lut per-frame|fixed|off] [--overlay DIR] [--json]
// The visual frontend on an EuRoC-layout folder (real EuRoC, or the simulator's output): brightness
// LUT, KLT tracking with RANSAC on bearings, VisualHealth per frame. With --groundtruth, every track
// is triangulated from the ground-truth camera poses (T_W_B · T_B_C) and its reprojection RMS
// measures the tracker alone. --overlay writes one PNG per frame with the tracks drawn.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <time.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cli.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <strata/frontends/camera/eqvio_tracks.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/visual/bearing_ransac.hpp>
#include <strata/frontends/visual/brightness_lut.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>
#include <strata/frontends/visual/track_history.hpp>
#include <strata/frontends/visual/visual_health.hpp>

using namespace strata;
using namespace strata::visual;
namespace fs = std::filesystem;

namespace {
cv::Mat readGrey(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw examples::BadInput("cannot read image", path);
  return img;
}

// Ground-truth camera pose of every frame (none outside the ground truth's span).
std::vector<std::optional<SE3>> cameraPoses(const std::string& gt_path,
                                            const std::vector<datasets::CameraFrame>& frames,
                                            const SE3& T_B_C) {
  const datasets::Trajectory gt = datasets::readTrajectory(gt_path);
  if (gt.size() < 2) throw examples::BadInput("ground truth needs at least 2 poses", gt_path);
  std::vector<std::optional<SE3>> out;
  for (const auto& f : frames) {
    SE3 T_W_B;
    out.push_back(camera::interpolatePose(gt, f.t_ns, T_W_B) ? std::optional<SE3>(T_W_B * T_B_C)
                                                             : std::nullopt);
  }
  return out;
}

// Tracks as trails (last 10 positions), coloured from red (new) to green (≥ 20 frames); RANSAC
// outliers as red crosses; the mask border in blue; the verdict on top.
void drawOverlay(const cv::Mat& grey, const cv::Mat& mask, const FrameTracks& ft, const TrackHistory& hist,
                 const VisualHealth& h, const std::string& path) {
  cv::Mat img;
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(img, contours, -1, cv::Scalar(255, 128, 0), 1);
  auto pt = [](const Vector2& p) {
    return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  };
  for (const auto& f : ft.features) {
    const double a = std::min(1.0, (f.track_length - 1) / 19.0);
    const cv::Scalar colour(0, 255 * a, 255 * (1 - a));
    const auto& obs = hist.tracks().at(f.id);
    for (std::size_t k = obs.size() > 10 ? obs.size() - 10 : 1; k < obs.size(); ++k)
      cv::line(img, pt(obs[k - 1].px), pt(obs[k].px), colour, 1, cv::LINE_AA);
    cv::circle(img, pt(f.px), 2, colour, cv::FILLED, cv::LINE_AA);
  }
  for (const auto& p : ft.ransac_outlier_px)
    cv::drawMarker(img, pt(p), cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 7);
  const cv::Scalar verdict = h.status == HealthStatus::kHealthy    ? cv::Scalar(0, 200, 0)
                             : h.status == HealthStatus::kDegraded ? cv::Scalar(0, 200, 255)
                                                                   : cv::Scalar(0, 0, 255);
  char text[128];
  std::snprintf(text, sizeof text, "%s  tracked %d  new %d", healthName(h.status), ft.tracked, ft.detected);
  cv::putText(img, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, verdict, 1, cv::LINE_AA);
  if (!h.reason.empty())
    cv::putText(img, h.reason, cv::Point(4, 28), cv::FONT_HERSHEY_SIMPLEX, 0.32, verdict, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw examples::BadInput("cannot write overlay", path);
}

// CPU time of this thread, ms: on a shared machine it is what the frontend costs, wall time is
// inflated by the other processes.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct Drift {
  std::vector<double> raw_px, after_rotation_px, after_fit_px;
  double gt_rotation_deg = std::numeric_limits<double>::quiet_NaN(), fit_rotation_deg = 0.0;
};

// Net displacement, first to last frame, of tracks at least 20 frames long; with poses, also what
// is left after the camera's rotation between those frames (ground truth) is taken out, and what
// is left after the one rotation that fits the tracks' first and last bearings best (the tracks'
// disagreement with each other: wander, plus parallax of the translation).
Drift trackDrift(const TrackHistory& history, const std::vector<std::optional<SE3>>& poses,
                 const Camera& camera) {
  Drift d;
  for (const auto& [id, obs] : history.tracks()) {
    if (obs.size() < 20) continue;
    d.raw_px.push_back((obs.back().px - obs.front().px).norm());
    const auto a = static_cast<std::size_t>(obs.front().frame),
               b = static_cast<std::size_t>(obs.back().frame);
    if (b >= poses.size() || !poses[a] || !poses[b]) continue;
    const SO3 R_b_a = poses[b]->rotation().inverse() * poses[a]->rotation();
    Vector2 uv;
    if (camera.project(R_b_a * obs.front().bearing, uv))
      d.after_rotation_px.push_back((obs.back().px - uv).norm());
    d.gt_rotation_deg = R_b_a.log().norm() * 180.0 / M_PI;  // the longest tracks span the whole run
  }
  // Best-fit rotation over the tracks that span the whole run.
  std::vector<Vector3> b0, b1;
  std::vector<Vector2> px1;
  for (const auto& [id, obs] : history.tracks())
    if (obs.size() >= 20)
      b0.push_back(obs.front().bearing), b1.push_back(obs.back().bearing), px1.push_back(obs.back().px);
  if (b0.size() >= 3) {
    std::vector<int> all(b0.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    const Eigen::Matrix3d R = rotationFromBearings(b0, b1, all);
    d.fit_rotation_deg = Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
    for (std::size_t i = 0; i < b0.size(); ++i) {
      Vector2 uv;
      if (camera.project(R * b0[i], uv)) d.after_fit_px.push_back((px1[i] - uv).norm());
    }
  }
  return d;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Track features (KLT + RANSAC on bearings) through an EuRoC-layout folder, with visual health"};
  std::string dataset, gt_path, lut_name = "off", overlay_dir, health_csv, lut_image;
  bool json = false;
  double fov_deg = 0.0;
  int threads = 1;
  TrackerOptions opt;
  HealthThresholds thr;
  app.add_option("DATASET_DIR", dataset, "folder holding mav0/ (or mav0 itself)")->required();
  app.add_option("--groundtruth", gt_path,
                 "ground truth (EuRoC csv, TUM): reprojection RMS of tracks triangulated from it");
  app.add_option("--lut", lut_name,
                 "brightness LUT: off, per-frame, fixed (from the first frame or --lut-image)")
      ->capture_default_str();
  app.add_option("--lut-image", lut_image, "representative image for --lut fixed (default: the first frame)");
  app.add_option("--overlay", overlay_dir, "write PNGs with the tracks drawn into this folder");
  app.add_option("--health-csv", health_csv,
                 "per-frame health: t_s,status,tracked,detected,outlier_share,spread,snr,reason");
  app.add_option("--fov-deg", fov_deg, "field of view of an equidistant lens (default: the model's, 195)");
  app.add_option("--max-features", opt.max_features, "target feature count")->capture_default_str();
  app.add_option("--min-distance", opt.min_distance_px,
                 "minimum feature spacing, px (default: from the image size)");
  app.add_option("--min-corner-snr", opt.min_corner_snr,
                 "corners weaker than this over the noise are refused")
      ->capture_default_str();
  bool frame_to_frame = false;
  app.add_flag("--frame-to-frame", frame_to_frame,
               "frame-to-frame LK only: no fit of each track's first patch into every frame (the default "
               "fit keeps tracks from drifting along the flow)");
  app.add_option("--threads", threads, "OpenCV threads (1: the one-core budget of the drones)")
      ->capture_default_str();
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    const LutMode lut_mode = parseLutMode(lut_name);
    if (threads < 1) throw examples::BadInput("must be >= 1", "--threads");
    cv::setNumThreads(threads == 1 ? 0 : threads);
    if (!fs::is_directory(dataset)) throw examples::BadInput("dataset folder not found", dataset);
    const datasets::EurocDataset data = datasets::loadEuroc(dataset);
    if (data.cam0.empty() || !data.cam0_calibration)
      throw examples::BadInput("no cam0/ with data.csv and sensor.yaml", dataset);
    const Camera camera = cameraFromCalibration(*data.cam0_calibration, CameraOptions{fov_deg});
    std::vector<std::optional<SE3>> poses;
    if (!gt_path.empty()) poses = cameraPoses(gt_path, data.cam0, data.cam0_calibration->T_B_C);
    if (!overlay_dir.empty()) fs::create_directories(overlay_dir);
    std::ofstream hcsv;
    if (!health_csv.empty()) {
      hcsv.open(health_csv);
      if (!hcsv) throw examples::BadInput("cannot write", health_csv);
      hcsv << "t_s,status,tracked,detected,outlier_share,outlier_spread,snr,reason\n";
    }

    opt.refine_against_first = !frame_to_frame;
    FeatureTracker tracker(camera, opt);
    const BrightnessLut fixed_lut =
        lut_mode == LutMode::kFixed
            ? BrightnessLut::fromImage(readGrey(lut_image.empty() ? data.cam0.front().image_path : lut_image))
            : BrightnessLut();
    TrackHistory history;
    std::vector<double> frame_ms, cpu_ms, features;
    double stage[4] = {0, 0, 0, 0};
    long lost[5] = {0, 0, 0, 0, 0};
    int failed = 0, degraded = 0;
    double first_failed_s = std::numeric_limits<double>::quiet_NaN();
    const std::int64_t t0_ns = data.cam0.front().t_ns;
    for (std::size_t k = 0; k < data.cam0.size(); ++k) {
      const cv::Mat raw = readGrey(data.cam0[k].image_path);
      if (raw.cols != camera.width() || raw.rows != camera.height())
        throw examples::BadInput("image size differs from sensor.yaml's resolution", data.cam0[k].image_path);
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = threadCpuMs();
      const cv::Mat img = applyLut(lut_mode, raw, fixed_lut);
      const FrameTracks& ft = tracker.track(img, data.cam0[k].t_ns, raw);
      const ImageQuality quality = measureImageQuality(raw, tracker.validMask());
      const VisualHealth h = assessHealth(ft, camera, &quality, {}, thr);
      frame_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      cpu_ms.push_back(threadCpuMs() - cpu_start);
      stage[0] += ft.timing.pyramid_ms, stage[1] += ft.timing.tracking_ms, stage[2] += ft.timing.ransac_ms;
      stage[3] += ft.timing.detection_ms;
      lost[0] += ft.lost_lk, lost[1] += ft.lost_fb, lost[2] += ft.lost_mask;
      lost[3] += static_cast<long>(ft.ransac_outlier_px.size()), lost[4] += ft.lost_spacing;
      history.add(static_cast<int>(k), ft);
      features.push_back(static_cast<double>(ft.features.size()));
      const double t_s = 1e-9 * static_cast<double>(data.cam0[k].t_ns - t0_ns);
      if (h.status == HealthStatus::kFailed && failed++ == 0) first_failed_s = t_s;
      if (h.status == HealthStatus::kDegraded) ++degraded;
      if (hcsv)
        hcsv << t_s << "," << healthName(h.status) << "," << ft.tracked << "," << ft.detected << ","
             << h.outlier_share << "," << h.outlier_spread << "," << h.snr << ",\"" << h.reason << "\"\n";
      if (!overlay_dir.empty())
        drawOverlay(img, tracker.validMask(), ft, history, h,
                    (fs::path(overlay_dir) / (std::to_string(data.cam0[k].t_ns) + ".png")).string());
      if (k % 100 == 99) std::fprintf(stderr, "\rframe %zu / %zu", k + 1, data.cam0.size());
    }
    if (data.cam0.size() >= 100) std::fprintf(stderr, "\n");

    std::vector<double> lengths;
    for (int l : history.lengths()) lengths.push_back(l);
    const Drift drift = trackDrift(history, poses, camera);
    ReprojectionStats rep;
    rep.rms_px = std::numeric_limits<double>::quiet_NaN();
    if (!poses.empty()) rep = reprojectionFromPoses(history, poses, camera);
    double mean_ms = 0.0, max_ms = 0.0, mean_cpu_ms = 0.0, max_cpu_ms = 0.0, mean_features = 0.0;
    for (double v : frame_ms) mean_ms += v / frame_ms.size(), max_ms = std::max(max_ms, v);
    for (double v : cpu_ms) mean_cpu_ms += v / cpu_ms.size(), max_cpu_ms = std::max(max_cpu_ms, v);
    for (double v : features) mean_features += v / features.size();
    const std::size_t n = data.cam0.size();
    std::printf(
        "%zu frames (%s, %d x %d), LUT %s: %.1f features per frame, median track length %.0f frames per "
        "observation (%.0f over tracks)\n",
        n, camera.name().c_str(), camera.width(), camera.height(), lutModeName(lut_mode), mean_features,
        quantile(history.observationLengths(), 0.5), quantile(lengths, 0.5));
    std::printf("health: %zu healthy, %d degraded, %d failed", n - failed - degraded, degraded, failed);
    if (failed) std::printf(" (first failed at %.2f s)", first_failed_s);
    std::printf("\ntime per frame: mean %.2f ms, max %.2f ms (thread CPU: mean %.2f ms, max %.2f ms)\n",
                mean_ms, max_ms, mean_cpu_ms, max_cpu_ms);
    std::printf("stages, mean ms: pyramid %.2f, tracking %.2f, ransac %.2f, detection %.2f\n", stage[0] / n,
                stage[1] / n, stage[2] / n, stage[3] / n);
    std::printf(
        "tracks lost: %ld by LK, %ld forward-backward, %ld leaving the mask, %ld RANSAC, %ld spacing\n",
        lost[0], lost[1], lost[2], lost[3], lost[4]);
    if (!drift.raw_px.empty())
      std::printf("drift of %zu tracks >= 20 frames: median %.2f px, 95%% %.2f px\n", drift.raw_px.size(),
                  quantile(drift.raw_px, 0.5), quantile(drift.raw_px, 0.95));
    if (!drift.after_rotation_px.empty())
      std::printf("  after the ground-truth rotation (%.3f deg): median %.2f px, 95%% %.2f px\n",
                  drift.gt_rotation_deg, quantile(drift.after_rotation_px, 0.5),
                  quantile(drift.after_rotation_px, 0.95));
    if (!drift.after_fit_px.empty())
      std::printf("  after the best-fit rotation (%.3f deg): median %.2f px, 95%% %.2f px\n",
                  drift.fit_rotation_deg, quantile(drift.after_fit_px, 0.5),
                  quantile(drift.after_fit_px, 0.95));
    if (!poses.empty())
      std::printf("reprojection RMS of %zu tracks triangulated from ground truth: %.3f px (%zu refused)\n",
                  rep.triangulated, rep.rms_px, rep.refused);
    if (json) {
      examples::JsonObject j;
      // median_track_length: per observation (TrackHistory::observationLengths); per track beside it.
      j.add("frames", n).add("mean_features", mean_features);
      j.add("median_track_length", quantile(history.observationLengths(), 0.5));
      j.add("median_track_length_per_track", quantile(lengths, 0.5));
      j.add("reprojection_rms_px", rep.rms_px).add("mean_ms", mean_ms).add("max_ms", max_ms);
      j.add("failed_frames", failed).add("first_failed_s", first_failed_s);
      j.add("degraded_frames", degraded).add("healthy_frames", static_cast<long>(n) - failed - degraded);
      j.add("triangulated_tracks", rep.triangulated).add("refused_tracks", rep.refused);
      j.add("mean_cpu_ms", mean_cpu_ms).add("max_cpu_ms", max_cpu_ms);
      j.add("median_drift_px", quantile(drift.raw_px, 0.5))
          .add("median_drift_after_rotation_px", quantile(drift.after_rotation_px, 0.5))
          .add("lut", lutModeName(lut_mode))
          .add("camera", camera.name());
      std::cout << j.str() << std::endl;
    }
    return 0;
  });
}
