// The tracks a FeatureTracker produced over a sequence, and the measures of the tracker itself
// (not of an estimator): track lengths, drift, and the reprojection error of every track
// triangulated from known (ground-truth) camera poses.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/core/statistics.hpp>
#include <strata/factors/triangulation.hpp>
#include <strata/frontends/visual/camera.hpp>
#include <strata/frontends/visual/feature_tracker.hpp>

namespace strata::visual {

struct TrackObservation {
  int frame = 0;
  Vector2 px;
  Vector3 bearing;
};

class TrackHistory {
 public:
  /// Appends the features of frame number `frame` (0, 1, 2, … in order).
  void add(int frame, const FrameTracks& tracks);
  const std::map<std::uint64_t, std::vector<TrackObservation>>& tracks() const { return tracks_; }
  /// The final length (frames) of every track.
  std::vector<int> lengths() const;
  /// The final length of the track of every observation: a track of 40 frames counts 40 times. Its
  /// median is the span of the typical measurement an estimator gets; the unweighted median of
  /// lengths() is dominated by the many features that die young at the image border.
  std::vector<double> observationLengths() const;

 private:
  std::map<std::uint64_t, std::vector<TrackObservation>> tracks_;
};

struct ReprojectionStats {
  double rms_px = 0.0;           ///< over every observation of the triangulated tracks (NaN: none)
  std::size_t triangulated = 0;  ///< tracks that triangulated
  std::size_t refused = 0;       ///< tracks of ≥ 2 frames that did not (low parallax, …)
  std::size_t observations = 0;
};

/// Triangulates each track of ≥ 2 frames whose frames all have a pose (`T_W_C[frame]`) and returns
/// the RMS pixel error of its observations against the projections of the point.
ReprojectionStats reprojectionFromPoses(const TrackHistory& history,
                                        const std::vector<std::optional<SE3>>& T_W_C, const Camera& camera,
                                        const TriangulationParams& params = {});

}  // namespace strata::visual
