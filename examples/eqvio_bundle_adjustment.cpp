// eqvio_bundle_adjustment: bundle adjustment on the real EuRoC V1_01 feature tracks of EqVIO
// (landmarks triangulated from ground truth, poses perturbed and recovered); prints the RMS
// reprojection error in pixels and the pose errors before and after.
#include <cli.hpp>
#include <cstdio>
#include <iostream>
#include <strata/frontends/camera/track_bundle_adjustment.hpp>
#include <strata/frontends/datasets/euroc.hpp>

using namespace strata;

int main(int argc, char** argv) {
  CLI::App app{"Bundle adjustment on EqVIO EuRoC V1_01 feature tracks with ground-truth-triangulated landmarks"};
  std::string tracks_file = examples::sharedDataDir() + "/eqvio_v1_01_30s/eqvio_processed_30s.csv";
  std::string gt_file = examples::sharedDataDir() + "/euroc_v1_01_micro/groundtruth_V1_01_easy_openvins.csv";
  camera::TrackBundleAdjustmentOptions o;
  double rot_deg = 2.0;
  bool json = false;
  app.add_option("--tracks", tracks_file, "eqvio_processed_30s.csv");
  app.add_option("--ground-truth", gt_file, "OpenVINS ground-truth csv");
  app.add_option("--first-frame", o.first_frame, "first frame index used");
  app.add_option("--last-frame", o.last_frame, "last frame index used");
  app.add_option("--rotation-perturbation-deg", rot_deg, "initial pose rotation error sigma per axis, deg")->check(CLI::NonNegativeNumber);
  app.add_option("--translation-perturbation", o.translation_perturbation, "initial pose translation error sigma per axis, m")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--gate-px", o.gate_px, "outlier gate on ground-truth reprojection, px")->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "perturbation seed");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&] {
    o.rotation_perturbation = rot_deg * M_PI / 180.0;
    const auto tracks = camera::readEqvioTracks(tracks_file);
    const auto gt = datasets::toTrajectory(datasets::readGroundTruthCsv(gt_file).states);
    const auto r = camera::bundleAdjustTracks(tracks, gt, o);
    std::printf("%d frames, %d landmarks (%d rejected, %d low parallax), %d observations (%d outliers gated)\n", r.frames,
                r.landmarks, r.landmarks_rejected, r.low_parallax, r.observations, r.outlier_observations);
    std::printf("RMS reprojection: ground truth %.3f px, perturbed %.3f px, optimised %.3f px\n", r.rms_px_ground_truth,
                r.rms_px_initial, r.rms_px_final);
    std::printf("pose RMSE: initial %.3f deg / %.4f m, optimised %.4f deg / %.5f m (max %.4f deg / %.5f m)\n",
                r.rot_rmse_deg_initial, r.trans_rmse_m_initial, r.rot_rmse_deg_final, r.trans_rmse_m_final, r.rot_max_deg_final,
                r.trans_max_m_final);
    std::printf("position RMSE after Sim(3) alignment (scale drift removed): %.5f m\n", r.trans_rmse_m_aligned);
    std::printf("against BA started at ground truth (cost %.6g): %.2e deg / %.2e m\n", r.final_cost_from_truth,
                r.recovery_rot_rmse_deg, r.recovery_trans_rmse_m);
    std::printf("cost %.6g -> %.6g in %d iterations, %.3f s; %s; %s\n", r.initial_cost, r.final_cost, r.iterations, r.time_s,
                r.solver.c_str(), r.termination.c_str());
    if (json) {
      examples::JsonObject j;
      j.add("frames", r.frames).add("landmarks", r.landmarks).add("observations", r.observations)
          .add("outlier_observations", r.outlier_observations).add("landmarks_rejected", r.landmarks_rejected)
          .add("rms_px_ground_truth", r.rms_px_ground_truth).add("rms_px_initial", r.rms_px_initial)
          .add("rms_px_final", r.rms_px_final).add("rot_rmse_deg_initial", r.rot_rmse_deg_initial)
          .add("trans_rmse_m_initial", r.trans_rmse_m_initial).add("rot_rmse_deg_final", r.rot_rmse_deg_final)
          .add("trans_rmse_m_final", r.trans_rmse_m_final).add("rot_max_deg_final", r.rot_max_deg_final)
          .add("trans_max_m_final", r.trans_max_m_final)
          .add("recovery_rot_rmse_deg", r.recovery_rot_rmse_deg).add("recovery_trans_rmse_m", r.recovery_trans_rmse_m)
.add("trans_rmse_m_aligned", r.trans_rmse_m_aligned).add("iterations", r.iterations).add("time_s", r.time_s);
      std::cout << j.str() << std::endl;
    }
    return 0;
  });
}
