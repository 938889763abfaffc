#include <algorithm>
#include <cmath>
#include <limits>
#include <strata/frontends/visual/track_history.hpp>

namespace strata::visual {

void TrackHistory::add(int frame, const FrameTracks& tracks) {
  for (const auto& f : tracks.features) tracks_[f.id].push_back(TrackObservation{frame, f.px, f.bearing});
}

std::vector<int> TrackHistory::lengths() const {
  std::vector<int> out;
  out.reserve(tracks_.size());
  for (const auto& [id, obs] : tracks_) out.push_back(static_cast<int>(obs.size()));
  return out;
}

std::vector<double> TrackHistory::observationLengths() const {
  std::vector<double> out;
  for (const auto& [id, obs] : tracks_) out.insert(out.end(), obs.size(), static_cast<double>(obs.size()));
  return out;
}

ReprojectionStats reprojectionFromPoses(const TrackHistory& history,
                                        const std::vector<std::optional<SE3>>& T_W_C, const Camera& camera,
                                        const TriangulationParams& params) {
  ReprojectionStats s;
  double sum2 = 0.0;
  for (const auto& [id, obs] : history.tracks()) {
    if (obs.size() < 2) continue;
    std::vector<BearingObservation> views;
    for (const auto& o : obs) {
      const auto f = static_cast<std::size_t>(o.frame);
      if (f >= T_W_C.size() || !T_W_C[f]) break;
      views.push_back(BearingObservation{*T_W_C[f], o.bearing});
    }
    if (views.size() != obs.size()) continue;  // a frame without a pose: not evaluated
    const TriangulationResult r = triangulate(views, params);
    if (!r.ok()) {
      ++s.refused;
      continue;
    }
    double track_sum = 0.0;
    bool projected = true;
    for (std::size_t k = 0; k < obs.size() && projected; ++k) {
      Vector2 uv;
      projected = camera.project(views[k].T_W_C.inverse() * r.point_W, uv);
      track_sum += (uv - obs[k].px).squaredNorm();
    }
    if (!projected) {
      ++s.refused;
      continue;
    }
    ++s.triangulated;
    s.observations += obs.size();
    sum2 += track_sum;
  }
  s.rms_px = s.observations ? std::sqrt(sum2 / static_cast<double>(s.observations))
                            : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace strata::visual
