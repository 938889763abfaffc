#include <algorithm>
#include <chrono>

#include <opencv2/imgcodecs.hpp>

#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/fusion/image_feed.hpp>
#include <strata/frontends/visual/image_quality.hpp>

namespace strata::fusion {

namespace {
Health toHealth(visual::HealthStatus s) {
  switch (s) {
    case visual::HealthStatus::kHealthy:
      return Health::kHealthy;
    case visual::HealthStatus::kDegraded:
      return Health::kDegraded;
    default:
      return Health::kFailed;
  }
}
}  // namespace

ImageFrontend::ImageFrontend(const visual::Camera& camera, const SE3& T_B_C,
                             const ImageFrontendParams& params)
    : camera_(camera),
      T_B_C_(T_B_C),
      params_(params),
      tracker_(camera, params.tracker),
      depth_(camera, params.depth) {}

lidar::PoseAtTime estimatorMotion(const Estimator& estimator) {
  const datasets::Trajectory& past = estimator.trajectory();
  if (past.empty()) return {};
  Vector6 twist = Vector6::Zero();  // per second, body frame (right perturbation)
  if (past.size() >= 2) {
    const datasets::StampedPose& a = past[past.size() - 2];
    const datasets::StampedPose& b = past.back();
    if (b.t_ns > a.t_ns)
      twist = lidar::constantVelocityTwist(a.T_W_B, b.T_W_B, 1e-9 * static_cast<double>(b.t_ns - a.t_ns));
  }
  return [&past, twist](std::int64_t t) {
    if (t >= past.back().t_ns)
      return past.back().T_W_B * SE3::exp(1e-9 * static_cast<double>(t - past.back().t_ns) * twist);
    auto it = std::upper_bound(past.begin(), past.end(), t,
                               [](std::int64_t v, const datasets::StampedPose& s) { return v < s.t_ns; });
    if (it == past.begin()) return past.front().T_W_B;
    const datasets::StampedPose& a = *(it - 1);
    return interpolate(a.T_W_B, it->T_W_B,
                       static_cast<double>(t - a.t_ns) / static_cast<double>(it->t_ns - a.t_ns));
  };
}

datasets::PointCloud sweepAtTime(const datasets::LidarScan& scan, const SE3& T_B_L,
                                 const lidar::PoseAtTime& T_W_B_at, std::int64_t t_ns) {
  datasets::PointCloud p = lidar::deskew(scan, [&](std::int64_t t) { return T_W_B_at(t) * T_B_L; });
  const std::int64_t t_end = scan.t_ns + scan.endOffsetNs();
  const SE3 T_t_end = T_B_L.inverse() * T_W_B_at(t_ns).inverse() * T_W_B_at(t_end) * T_B_L;
  for (Vector3& q : p) q = T_t_end * q;
  return p;
}

void ImageFrontend::setSweep(const datasets::LidarScan& scan, const SE3& T_B_L) {
  sweep_ = scan;
  T_B_L_ = T_B_L;
  depth_.setCloud(sweep_.points, T_B_C_.inverse() * T_B_L);
  sweep_end_ns_ = scan.t_ns + scan.endOffsetNs();
  cloud_ns_ = -1;
}

VisualFrame ImageFrontend::process(const cv::Mat& grey, std::int64_t t_ns,
                                   const lidar::PoseAtTime& T_W_B_at) {
  const auto t0 = std::chrono::steady_clock::now();
  const visual::FrameTracks& tracks = tracker_.track(grey, t_ns, grey);
  const visual::ImageQuality quality = visual::measureImageQuality(grey, tracker_.validMask());
  const visual::VisualHealth h = visual::assessHealth(tracks, camera_, &quality, {}, params_.health);
  const bool depth = sweep_end_ns_ >= 0 && params_.max_depth_age_s >= 0.0 &&
                     std::abs(1e-9 * static_cast<double>(t_ns - sweep_end_ns_)) <= params_.max_depth_age_s;
  if (depth && T_W_B_at && sweep_.hasTimes() && cloud_ns_ != t_ns) {
    depth_.setCloud(sweepAtTime(sweep_, T_B_L_, T_W_B_at, t_ns), T_B_C_.inverse() * T_B_L_);
    cloud_ns_ = t_ns;
  }
  VisualFrame f;
  f.t_ns = t_ns;
  f.health = toHealth(h.status);
  f.reason = h.reason;
  for (const visual::Feature& feat : tracks.features) {
    VisualObservation o{static_cast<int>(feat.id), feat.px};
    if (depth) {
      const visual::FeatureDepth d = depth_.depth(feat.px, feat.bearing);
      if (d.ok()) o.depth_m = d.range_m, o.depth_sigma_m = d.sigma_m;
    }
    f.features.push_back(o);
  }
  last_ms_ = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

FeedResult feedDatasetWithImages(const datasets::EurocDataset& data, const std::string& root,
                                 Estimator& estimator, ImageFrontend* frontend,
                                 const ImageFeedOptions& options) {
  FeedResult r;
  const std::string imu_file = root + "/mav0/imu0/data.csv";
  const auto timed = [&](const auto& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    r.estimator_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const auto withFile = [](const std::string& file, const auto& f) {
    try {
      f();
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + ", " + file);
    }
  };
  const auto pushImuUntil = [&](std::int64_t t) {
    for (; r.imu_samples < data.imu.size() && data.imu[r.imu_samples].t_ns <= t; ++r.imu_samples)
      withFile(imu_file, [&] { timed([&] { estimator.addImu(data.imu[r.imu_samples]); }); });
  };
  const SE3 T_B_L = data.lidar0_calibration ? data.lidar0_calibration->T_B_L : SE3();
  std::size_t si = options.lidar ? 0 : data.lidar0.size();
  std::size_t ci = options.camera && frontend ? 0 : data.cam0.size();
  std::size_t done = 0;
  std::int64_t last_fed = -1;  // the IMU is fed up to the last sweep or image, not beyond
  for (;;) {
    const bool scan_next = si < data.lidar0.size() && data.lidar0[si].t_ns <= options.feed.t_stop_ns;
    const bool image_next = ci < data.cam0.size() && data.cam0[ci].t_ns <= options.feed.t_stop_ns;
    if (!scan_next && !image_next) break;
    if (scan_next && (!image_next || data.lidar0[si].t_ns <= data.cam0[ci].t_ns)) {
      const datasets::LidarScanRef& ref = data.lidar0[si++];
      datasets::LidarScan scan = datasets::readScan(ref);
      const std::int64_t t_end = scan.t_ns + scan.endOffsetNs();
      pushImuUntil(t_end);
      last_fed = std::max(last_fed, t_end);
      if (frontend) timed([&] { frontend->setSweep(scan, T_B_L); });
      withFile(ref.scan_path, [&] { timed([&] { estimator.addLidarScan(std::move(scan)); }); });
      ++r.sweeps;
    } else {
      const datasets::CameraFrame& cf = data.cam0[ci++];
      const cv::Mat grey = cv::imread(cf.image_path, cv::IMREAD_GRAYSCALE);
      if (grey.empty()) throw InputError("cannot read the image, " + cf.image_path);
      pushImuUntil(cf.t_ns);
      last_fed = std::max(last_fed, cf.t_ns);
      withFile(cf.image_path, [&] {
        timed(
            [&] { estimator.addVisualFrame(frontend->process(grey, cf.t_ns, estimatorMotion(estimator))); });
      });
    }
    if (options.feed.after_sweep) options.feed.after_sweep(++done);
  }
  pushImuUntil(std::min(last_fed, options.feed.t_stop_ns));
  return r;
}

VisualSourceParams datasetVisualParams(const datasets::EurocDataset& data, const std::string& root) {
  if (!data.cam0_calibration) throw InputError("no cam0/sensor.yaml (camera model), " + root);
  VisualSourceParams p;
  p.camera = visual::cameraFromCalibration(*data.cam0_calibration);
  p.T_B_C = data.cam0_calibration->T_B_C;
  return p;
}

}  // namespace strata::fusion
