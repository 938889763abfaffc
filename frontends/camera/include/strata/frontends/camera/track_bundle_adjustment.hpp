// Bundle adjustment over real feature tracks with ground truth: landmarks are triangulated from the
// ground-truth camera poses, the poses are perturbed, and LM with ReprojectionFactor (Huber, the
// dataset's pixel σ; landmarks eliminated by the Schur complement) recovers them.
#pragma once

#include <string>

#include <strata/frontends/camera/eqvio_tracks.hpp>

namespace strata::camera {

struct TrackBundleAdjustmentOptions {
  int first_frame = 0;
  int last_frame = 1 << 30;  ///< inclusive
  double rotation_perturbation = 2.0 * M_PI / 180.0;  ///< σ per axis, rad
  double translation_perturbation = 0.10;             ///< σ per axis, m
  unsigned seed = 1;
  /// Observations farther than this from the reprojection of the ground-truth triangulation are
  /// front-end outliers (the file has track jumps) and left out.
  double gate_px = 5.0;
  int min_track_length = 3;
  /// Gauge: the first used frame and the one this many frames later are held at ground truth
  /// (monocular BA leaves rotation, translation and scale free).
  int gauge_frame_offset = 20;
  int max_iterations = 100;
};

struct TrackBundleAdjustmentReport {
  int frames = 0, landmarks = 0, observations = 0, outlier_observations = 0;
  int landmarks_rejected = 0;  ///< degenerate triangulation or too few inlier views
  int low_parallax = 0;
  double rms_px_ground_truth = 0.0;  ///< ground-truth poses, triangulated landmarks
  double rms_px_initial = 0.0, rms_px_final = 0.0;
  double rot_rmse_deg_initial = 0.0, trans_rmse_m_initial = 0.0;
  double rot_rmse_deg_final = 0.0, trans_rmse_m_final = 0.0;
  double rot_max_deg_final = 0.0, trans_max_m_final = 0.0;
  /// Position RMSE after the Sim(3) alignment of the optimised positions to ground truth.
  double trans_rmse_m_aligned = 0.0;
  /// Against the minimum of the same BA started at ground truth (final cost final_cost_from_truth).
  double recovery_rot_rmse_deg = 0.0, recovery_trans_rmse_m = 0.0, final_cost_from_truth = 0.0;
  double initial_cost = 0.0, final_cost = 0.0, time_s = 0.0;
  int iterations = 0;
  std::string termination, solver;
};

TrackBundleAdjustmentReport bundleAdjustTracks(const EqvioTracks& tracks,
                                               const datasets::Trajectory& ground_truth,
                                               const TrackBundleAdjustmentOptions& options = {});

}  // namespace strata::camera
