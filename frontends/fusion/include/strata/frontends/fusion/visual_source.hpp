// The visual source of the estimator (the depth-enhanced VIO of the seed thesis, ch. 4): feature
// tracks become landmarks in inverse depth anchored at their first keyframe in the window
// (InverseDepthReprojectionFactor, VINS-Mono's parametrisation), with a DepthFactor where the
// frontend measured the feature's LiDAR range.
//
// One input, VisualFrame: the tracked features of one image (track id + pixel, optional LiDAR
// range), with the frontend's health verdict. It is filled either by the image frontend
// (visual::FeatureTracker + assessHealth + LidarDepth) or from a file of tracks (EqVIO).
//
// Per frame (the estimator calls these in time order):
//   1. keyframe? — the first frame, then when the median pixel displacement of the tracks shared
//      with the last keyframe reaches keyframe_parallax_px, less than keyframe_min_shared_ratio of the
//      last keyframe's tracks are still seen, or keyframe_max_interval_s has passed (VINS-Mono's rule, plus a
//      time bound); only keyframes make states;
//   2. prepare() — for a keyframe: observations of live landmarks become reprojection factors
//      (gated against the IMU prediction: the frontend's outliers and track jumps stay out); a
//      track seen in two keyframes of the window becomes a landmark: host = its oldest observation
//      in the window, ρ₀ from the LiDAR range of the host observation, else from the two-ray
//      midpoint triangulation when the rays part by ≥ min_parallax_deg, else 1/default_depth_m;
//      every landmark has a weak prior on ρ (keeps a low-parallax landmark, e.g. at rest, from
//      making the window singular);
//   3. the batch goes through the FactorGate with the frame's verdict; accept() keeps it;
//   4. landmarks are stamped with their host's time, so the smoother marginalises them with it
//      (onMarginalized: their tracks start again at a newer keyframe); the window stays bounded.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <strata/core/factor_gate.hpp>
#include <strata/core/factor_graph.hpp>
#include <strata/core/se3.hpp>
#include <strata/core/values.hpp>
#include <strata/frontends/visual/camera.hpp>

namespace strata::fusion {

struct VisualObservation {
  int track = 0;                 ///< the frontend's track id (stable while tracked)
  Vector2 px = Vector2::Zero();  ///< pixel in the camera model
  double depth_m = 0.0;          ///< LiDAR range along the bearing from the camera; 0: none
  double depth_sigma_m = 0.0;    ///< its standard deviation (> 0 when depth_m is given)
};

struct VisualFrame {
  std::int64_t t_ns = 0;  ///< exposure time (body clock)
  std::vector<VisualObservation> features;
  Health health = Health::kHealthy;  ///< the frontend's verdict (visual::VisualHealth)
  std::string reason;                ///< why, when not healthy
};

struct VisualSourceParams {
  /// The camera model (pixels ↔ bearings); required before frames are added.
  std::optional<visual::Camera> camera;
  SE3 T_B_C;  ///< camera in the body (IMU) frame (cam0/sensor.yaml T_BS)
  /// Pixel noise σ of an observation (Huber at 1.345σ on top: tracks drift and jump).
  double pixel_sigma = 1.0;
  /// Keyframe rule (step 1). Parallax in pixels of the median shared track: more parallax per
  /// keyframe makes depths better conditioned and the window longer in time, but a longer IMU
  /// factor between keyframes.
  double keyframe_parallax_px = 10.0;
  double keyframe_min_shared_ratio = 0.5;
  double keyframe_max_interval_s = 0.5;
  double keyframe_min_interval_s = 0.04;
  /// An observation farther than this from its landmark's reprojection at the IMU-predicted pose
  /// is an outlier and left out (one keyframe of IMU prediction is a few pixels).
  double max_prediction_error_px = 10.0;
  /// Landmark initialisation (step 2).
  double min_parallax_deg = 1.0;
  /// ρ₀ = 1/default_depth_m for a landmark without parallax (0, the default: such tracks wait for
  /// parallax or a LiDAR range). Any fixed depth is wrong somewhere: down a corridor the features
  /// near the direction of flight are tens of metres away, and at 5 m they shortened the estimated
  /// forward motion (subt_course fused ATE 0.47 → 0.40 m without it, fused-report.md).
  double default_depth_m = 0.0;
  double min_depth_m = 0.1, max_depth_m = 200.0;
  /// σ of the prior on ρ (1/m) around ρ₀: weak against a few pixels of parallax.
  double inverse_depth_prior_sigma = 0.5;
  /// Zero-velocity detection (as OpenVINS' zero-velocity update, from the image instead of the
  /// IMU): at least stationary_min_shared tracks shared with the last keyframe whose median moved
  /// less than stationary_parallax_px make a zero-velocity prior of σ stationary_velocity_sigma
  /// (m/s). At rest the landmarks' depths are unobservable and the IMU alone drifts; 0.5 px is
  /// 1 mrad at f = 458 px, so a rotation or a translation of more than a few mm/s at 3 m is never
  /// taken for rest. 0 disables it.
  double stationary_parallax_px = 0.5;
  int stationary_min_shared = 8;
  double stationary_velocity_sigma = 0.01;
  /// Live landmarks at most (new tracks wait when full): bounds the cost of one update.
  int max_landmarks = 120;
  /// Consecutive frames the gate refused after which the visual side is declared failed: its
  /// tracks are dropped and it restarts from the fused state once the frames are accepted again.
  int failed_frames_to_declare = 10;
};

/// What happened to one frame (one row of the visual CSV).
struct VisualRecord {
  std::int64_t t_ns = 0;
  std::int64_t state = -1;  ///< the keyframe's state index; -1 for a non-keyframe
  bool keyframe = false;
  Health health = Health::kHealthy;
  GateOutcome outcome = GateOutcome::kReject;
  bool stationary = false;  ///< a zero-velocity prior entered
  int features = 0, observations = 0, new_landmarks = 0, depth_factors = 0, outliers = 0;
  int landmarks = 0;  ///< live landmarks after the frame
  double parallax_px = 0.0;
  double update_ms = 0.0;
  std::string note;
};

/// Header + one line per frame: t_ns,state,keyframe,stationary,health,decision,features,observations,
/// new_landmarks,depth_factors,outliers,landmarks,parallax_px,update_ms,note (vio-report.md).
/// InputError naming the path when it cannot be written.
void writeVisualCsv(const std::string& path, const std::vector<VisualRecord>& log);

class VisualSource {
 public:
  /// Throws std::invalid_argument on inconsistent parameters.
  explicit VisualSource(VisualSourceParams params);

  /// Step 1; also returns the median parallax against the last keyframe and the tracks shared.
  bool isKeyframe(const VisualFrame& frame, double& parallax_px, int& shared) const;

  struct Batch {
    FactorGraph factors;
    Values values;
    std::map<Key, std::int64_t> stamps;
    int observations = 0, new_landmarks = 0, depth_factors = 0, outliers = 0;
    struct Pending;
    std::shared_ptr<Pending> pending;  ///< the source's state after this batch (accept())
  };
  /// Step 2 for the keyframe `frame` that becomes state X(state) at the predicted body pose;
  /// `window` holds the smoother's current estimate (poses of the older keyframes, landmarks).
  /// Changes nothing until accept().
  /// A keyframe whose shared tracks moved less than stationary_parallax_px adds a zero-velocity
  /// prior on V(state) (`stationary`).
  Batch prepare(const VisualFrame& frame, std::uint64_t state, const SE3& T_W_B_predicted,
                const Values& window, bool stationary = false) const;
  /// The batch entered the estimator: its tracks and landmarks become the source's state.
  void accept(Batch& batch);
  /// Variables the smoother marginalised: landmarks with them leave, observations of keyframes.
  void onMarginalized(const std::vector<Key>& keys);
  /// Forgets every track (the visual side starts again from the fused state with new landmarks).
  void reset();

  int liveLandmarks() const { return static_cast<int>(live_.size()); }
  const VisualSourceParams& params() const { return params_; }

  struct TrackObs {
    std::uint64_t state;
    std::int64_t t_ns;
    Vector2 px;
    Vector3 bearing;
    double depth_m, depth_sigma_m;
  };
  struct Track {
    std::vector<TrackObs> obs;   // keyframe observations in the window, oldest first
    std::int64_t landmark = -1;  // D(landmark) while live
  };

 private:
  std::optional<double> initialInverseDepth(const Track& t, const Values& window, const SE3& T_W_B_k) const;
  double reprojectionError(const TrackObs& host, double rho, const SE3& T_W_Bh, const SE3& T_W_Bt,
                           const Vector2& px) const;

  VisualSourceParams params_;
  std::map<int, Track> tracks_;
  std::set<std::int64_t> live_;                 // live landmark ids
  std::map<std::int64_t, int> landmark_track_;  // landmark → track
  std::int64_t next_landmark_ = 0;
  std::map<int, Vector2> last_keyframe_px_;
  std::int64_t last_keyframe_t_ = -1;
};

}  // namespace strata::fusion
