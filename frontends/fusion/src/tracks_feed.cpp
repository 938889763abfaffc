#include <chrono>

#include <strata/frontends/fusion/tracks_feed.hpp>

namespace strata::fusion {

VisualSourceParams tracksVisualParams(const camera::EqvioTracks& tracks) {
  VisualSourceParams p;
  const PinholeIntrinsics& k = tracks.intrinsics;
  p.camera.emplace(PinholeCamera(k), static_cast<int>(2.0 * k.cx), static_cast<int>(2.0 * k.cy));
  p.T_B_C = tracks.T_B_C;
  p.pixel_sigma = tracks.pixel_noise_sigma;
  return p;
}

std::vector<VisualFrame> framesFromTracks(const camera::EqvioTracks& tracks, int min_features) {
  const PinholeIntrinsics& k = tracks.intrinsics;
  std::vector<VisualFrame> out;
  out.reserve(tracks.frames.size());
  for (const camera::TrackFrame& tf : tracks.frames) {
    VisualFrame f;
    f.t_ns = tf.t_ns;
    for (const camera::FeatureObservation& o : tf.features)
      f.features.push_back(
          {o.landmark, Vector2(k.fx * o.normalized.x() + k.cx, k.fy * o.normalized.y() + k.cy)});
    if (static_cast<int>(f.features.size()) < min_features) {
      f.health = Health::kFailed;
      f.reason = std::to_string(f.features.size()) + " features < " + std::to_string(min_features);
    }
    out.push_back(std::move(f));
  }
  return out;
}

TracksFeedResult feedTracks(const std::vector<VisualFrame>& frames, const std::vector<ImuSample>& imu,
                            Estimator& estimator, std::int64_t t_start_ns) {
  TracksFeedResult r;
  std::size_t i = 0;
  while (i < imu.size() && imu[i].t_ns < t_start_ns) ++i;
  double spent = 0.0;
  const auto timed = [&](auto&& call) {
    const auto t0 = std::chrono::steady_clock::now();
    call();
    spent += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (const VisualFrame& f : frames) {
    if (f.t_ns <= t_start_ns) continue;
    for (; i < imu.size() && imu[i].t_ns <= f.t_ns; ++i, ++r.imu_samples)
      timed([&] { estimator.addImu(imu[i]); });
    timed([&] { estimator.addVisualFrame(f); });
    ++r.frames;
  }
  for (; i < imu.size(); ++i, ++r.imu_samples) timed([&] { estimator.addImu(imu[i]); });
  r.estimator_s = spent;
  return r;
}

}  // namespace strata::fusion
