#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <strata/core/key.hpp>
#include <strata/factors/depth_factor.hpp>
#include <strata/factors/inverse_depth_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/frontends/fusion/visual_source.hpp>

namespace strata::fusion {

struct VisualSource::Batch::Pending {
  std::map<int, Track> tracks;
  std::set<std::int64_t> live;
  std::map<std::int64_t, int> landmark_track;
  std::int64_t next_landmark = 0;
  std::map<int, Vector2> keyframe_px;
  std::int64_t keyframe_t = -1;
};

VisualSource::VisualSource(VisualSourceParams params) : params_(std::move(params)) {
  const VisualSourceParams& p = params_;
  if (!(p.pixel_sigma > 0.0) || !(p.keyframe_max_interval_s > 0.0) || !(p.default_depth_m >= 0.0) ||
      !(p.inverse_depth_prior_sigma > 0.0) || p.max_landmarks < 1 || p.failed_frames_to_declare < 1 ||
      !(p.min_depth_m > 0.0) || !(p.max_depth_m > p.min_depth_m))
    throw std::invalid_argument(
        "VisualSourceParams: pixel_sigma, keyframe_max_interval_s, default_depth_m, "
        "inverse_depth_prior_sigma, "
        "max_landmarks and failed_frames_to_declare must be positive, 0 < min_depth_m < max_depth_m");
}

bool VisualSource::isKeyframe(const VisualFrame& frame, double& parallax_px, int& shared_tracks) const {
  parallax_px = 0.0;
  shared_tracks = 0;
  if (last_keyframe_t_ < 0) return true;
  const double dt = 1e-9 * static_cast<double>(frame.t_ns - last_keyframe_t_);
  if (dt < params_.keyframe_min_interval_s) return false;
  std::vector<double> d;
  for (const VisualObservation& o : frame.features) {
    auto it = last_keyframe_px_.find(o.track);
    if (it != last_keyframe_px_.end()) d.push_back((o.px - it->second).norm());
  }
  shared_tracks = static_cast<int>(d.size());
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    parallax_px = d[d.size() / 2];
  }
  const double shared =
      static_cast<double>(d.size()) / static_cast<double>(std::max<std::size_t>(1, last_keyframe_px_.size()));
  return dt >= params_.keyframe_max_interval_s || shared < params_.keyframe_min_shared_ratio ||
         parallax_px >= params_.keyframe_parallax_px;
}

// The pixel error of the landmark (host bearing b, inverse depth ρ) seen from T_W_Bt, the model of
// InverseDepthReprojectionFactor evaluated directly (p_W = T_W_Bh·T_B_C·(b/ρ)).
double VisualSource::reprojectionError(const TrackObs& host, double rho, const SE3& T_W_Bh, const SE3& T_W_Bt,
                                       const Vector2& px) const {
  const Vector3 p_W = T_W_Bh * (params_.T_B_C * Vector3(host.bearing / rho));
  const Vector3 p_C = params_.T_B_C.inverse() * (T_W_Bt.inverse() * p_W);
  Vector2 uv;
  if (!params_.camera->project(p_C, uv)) return std::numeric_limits<double>::infinity();
  return (uv - px).norm();
}

// ρ₀ of a new landmark: the host's LiDAR range, else the midpoint of the host ray and the newest
// ray when they part by enough (rays c + s·d: minimise ‖c_h + s_h d_h − c_k − s_k d_k‖), else the
// default depth. None when the triangulation puts the point behind a camera or out of range.
std::optional<double> VisualSource::initialInverseDepth(const Track& t, const Values& window,
                                                        const SE3& T_W_B_k) const {
  const TrackObs& h = t.obs.front();
  const TrackObs& k = t.obs.back();
  if (h.depth_m > 0.0) return 1.0 / h.depth_m;
  const SE3 T_W_Ch = window.at<SE3>(X(h.state)) * params_.T_B_C;
  const SE3 T_W_Ck = T_W_B_k * params_.T_B_C;
  const Vector3 dh = T_W_Ch.rotation() * h.bearing, dk = T_W_Ck.rotation() * k.bearing;
  const double cos_par = std::clamp(dh.dot(dk), -1.0, 1.0);
  if (std::acos(cos_par) < params_.min_parallax_deg * M_PI / 180.0)
    return params_.default_depth_m > 0.0 ? std::optional<double>(1.0 / params_.default_depth_m)
                                         : std::nullopt;
  const Vector3 c = T_W_Ck.translation() - T_W_Ch.translation();
  // [dh·dh  −dh·dk; dh·dk  −dk·dk] [s_h; s_k] = [dh·c; dk·c]
  const double a = 1.0, b = -cos_par, e = cos_par, f = -1.0;
  const double det = a * f - b * e;
  const double sh = (dh.dot(c) * f - b * dk.dot(c)) / det;
  const double sk = (a * dk.dot(c) - e * dh.dot(c)) / det;
  if (!(sh > params_.min_depth_m && sh < params_.max_depth_m && sk > 0.0)) return std::nullopt;
  return 1.0 / sh;
}

VisualSource::Batch VisualSource::prepare(const VisualFrame& frame, std::uint64_t state,
                                          const SE3& T_W_B_pred, const Values& window,
                                          bool stationary) const {
  if (!params_.camera) throw std::logic_error("VisualSource: no camera model in VisualSourceParams");
  const visual::Camera& cam = *params_.camera;
  const NoiseModel noise = defaultReprojectionNoise(params_.pixel_sigma);
  const NoiseModel rho_prior = NoiseModel::isotropic(1, params_.inverse_depth_prior_sigma);
  Batch b;
  b.pending = std::make_shared<Batch::Pending>(
      Batch::Pending{tracks_, live_, landmark_track_, next_landmark_, {}, frame.t_ns});
  Batch::Pending& s = *b.pending;
  if (stationary)
    b.factors.emplace<PriorFactor<Vector3>>(V(state), Vector3::Zero(),
                                            NoiseModel::isotropic(3, params_.stationary_velocity_sigma));
  for (const VisualObservation& o : frame.features) {
    s.keyframe_px[o.track] = o.px;
    const std::optional<Vector3> bearing = cam.unproject(o.px);
    if (!bearing || !o.px.allFinite()) continue;
    Track& t = s.tracks[o.track];
    const TrackObs obs{state, frame.t_ns, o.px, *bearing, o.depth_m, o.depth_sigma_m};
    if (t.landmark >= 0) {
      // A live landmark: one reprojection factor, gated against the prediction.
      const TrackObs& h = t.obs.front();
      const double rho = window.at<double>(D(t.landmark));
      if (reprojectionError(h, rho, window.at<SE3>(X(h.state)), T_W_B_pred, o.px) >
          params_.max_prediction_error_px) {
        ++b.outliers;
        continue;
      }
      b.factors.emplace<InverseDepthReprojectionFactor<visual::Camera>>(
          X(h.state), X(state), D(t.landmark), h.bearing, o.px, cam, params_.T_B_C, noise);
      t.obs.push_back(obs);
      ++b.observations;
      continue;
    }
    t.obs.push_back(obs);
    if (t.obs.size() < 2 || static_cast<int>(s.live.size()) >= params_.max_landmarks) continue;
    // A new landmark, hosted by the oldest observation in the window.
    const std::optional<double> rho0 = initialInverseDepth(t, window, T_W_B_pred);
    if (!rho0) continue;
    const TrackObs& h = t.obs.front();
    const SE3 T_W_Bh = window.at<SE3>(X(h.state));
    bool consistent = true;
    for (std::size_t i = 1; i < t.obs.size() && consistent; ++i) {
      const SE3 T_W_Bt = t.obs[i].state == state ? T_W_B_pred : window.at<SE3>(X(t.obs[i].state));
      consistent =
          reprojectionError(h, *rho0, T_W_Bh, T_W_Bt, t.obs[i].px) <= params_.max_prediction_error_px;
    }
    if (!consistent) {
      // The track disagrees with itself under the estimated motion: start it again here.
      ++b.outliers;
      t.obs.erase(t.obs.begin(), t.obs.end() - 1);
      continue;
    }
    const std::int64_t j = s.next_landmark++;
    b.values.insert(D(j), *rho0);
    b.stamps[D(j)] = h.t_ns;
    b.factors.emplace<PriorFactor<double>>(D(j), *rho0, rho_prior);
    if (h.depth_m > 0.0) {
      b.factors.add(std::make_shared<DepthFactor>(DepthFactor::range(D(j), h.depth_m, h.depth_sigma_m)));
      ++b.depth_factors;
    }
    for (std::size_t i = 1; i < t.obs.size(); ++i) {
      b.factors.emplace<InverseDepthReprojectionFactor<visual::Camera>>(
          X(h.state), X(t.obs[i].state), D(j), h.bearing, t.obs[i].px, cam, params_.T_B_C, noise);
      ++b.observations;
    }
    t.landmark = j;
    s.live.insert(j);
    s.landmark_track[j] = o.track;
    ++b.new_landmarks;
  }
  // Tracks the frame no longer sees end; their landmarks stay in the window until marginalised.
  for (auto it = s.tracks.begin(); it != s.tracks.end();) {
    const bool seen = s.keyframe_px.count(it->first) > 0;
    if (!seen && it->second.landmark < 0)
      it = s.tracks.erase(it);
    else
      ++it;
  }
  return b;
}

void VisualSource::accept(Batch& batch) {
  if (!batch.pending) return;
  Batch::Pending& s = *batch.pending;
  tracks_ = std::move(s.tracks);
  live_ = std::move(s.live);
  landmark_track_ = std::move(s.landmark_track);
  next_landmark_ = s.next_landmark;
  last_keyframe_px_ = std::move(s.keyframe_px);
  last_keyframe_t_ = s.keyframe_t;
  batch.pending.reset();
}

void VisualSource::onMarginalized(const std::vector<Key>& keys) {
  std::set<std::uint64_t> states;
  for (Key k : keys) {
    if (keySymbol(k) == 'x') states.insert(keyIndex(k));
    if (keySymbol(k) != 'd') continue;
    const std::int64_t j = static_cast<std::int64_t>(keyIndex(k));
    live_.erase(j);
    auto lt = landmark_track_.find(j);
    if (lt == landmark_track_.end()) continue;
    auto t = tracks_.find(lt->second);
    // The marginal prior holds what its observations said: the track starts again afresh.
    if (t != tracks_.end() && t->second.landmark == j) tracks_.erase(t);
    landmark_track_.erase(lt);
  }
  if (states.empty()) return;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    auto& obs = it->second.obs;
    if (it->second.landmark < 0)
      obs.erase(std::remove_if(obs.begin(), obs.end(),
                               [&](const TrackObs& o) { return states.count(o.state) > 0; }),
                obs.end());
    if (obs.empty() && it->second.landmark < 0)
      it = tracks_.erase(it);
    else
      ++it;
  }
}

void VisualSource::reset() {
  // Live landmarks keep their factors in the smoother; they receive no more observations.
  tracks_.clear();
  landmark_track_.clear();
  live_.clear();
  last_keyframe_px_.clear();
  last_keyframe_t_ = -1;
}

}  // namespace strata::fusion
