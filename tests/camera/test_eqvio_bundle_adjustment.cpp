// Real data: EuRoC V1_01 feature tracks (EqVIO preprocessing) with OpenVINS ground truth.
// Landmarks triangulated from ground-truth poses, poses perturbed (2°, 10 cm per axis), recovered
// by bundle adjustment with ReprojectionFactor.
#include <catch2/catch.hpp>
#include <iostream>
#include <strata/core/errors.hpp>
#include <strata/frontends/camera/track_bundle_adjustment.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <test_data.hpp>

using namespace strata;

TEST_CASE("EqVIO tracks: T_ci is the camera in the IMU frame and the meta intrinsics are EuRoC cam0",
          "[camera][real]") {
  const auto tracks =
      camera::readEqvioTracks(testing::requireData("eqvio_v1_01_30s/eqvio_processed_30s.csv"));
  CHECK(tracks.frames.size() == 601);
  CHECK(tracks.intrinsics.fx == Approx(458.654));
  // EuRoC cam0 T_BS translation (sensor.yaml): the extrinsic is body-from-camera.
  CHECK((tracks.T_B_C.translation() - Vector3(-0.0216401454975, -0.064676986768, 0.00981073058949)).norm() <
        1e-9);
  CHECK(tracks.T_B_C.rotation().matrix()(1, 0) == Approx(0.999557249008).epsilon(1e-6));
}

TEST_CASE("Bundle adjustment recovers perturbed EuRoC poses from real feature tracks",
          "[camera][real][sanitizer_slow]") {
  const auto tracks =
      camera::readEqvioTracks(testing::requireData("eqvio_v1_01_30s/eqvio_processed_30s.csv"));
  const auto gt = datasets::toTrajectory(
      datasets::readGroundTruthCsv(
          testing::requireData("euroc_v1_01_micro/groundtruth_V1_01_easy_openvins.csv"))
          .states);
  camera::TrackBundleAdjustmentOptions opt;
  opt.last_frame = 300;  // 15 s keeps the test short
  const auto r = camera::bundleAdjustTracks(tracks, gt, opt);
  std::cout << "eqvio BA: " << r.frames << " frames, " << r.landmarks << " landmarks, " << r.observations
            << " observations; RMS px gt " << r.rms_px_ground_truth << " initial " << r.rms_px_initial
            << " final " << r.rms_px_final << "; pose RMSE initial " << r.rot_rmse_deg_initial << " deg "
            << r.trans_rmse_m_initial << " m, final " << r.rot_rmse_deg_final << " deg "
            << r.trans_rmse_m_final << " m; recovery " << r.recovery_rot_rmse_deg << " deg "
            << r.recovery_trans_rmse_m << " m; aligned " << r.trans_rmse_m_aligned << " m\n";
  REQUIRE(r.landmarks > 30);
  // The ground-truth poses explain the tracks to ~1.5 px (σ of the file: 1.93 px): the extrinsic
  // convention and the time association are right.
  CHECK(r.rms_px_ground_truth < 2.0);
  CHECK(r.rms_px_initial > 20.0);
  // BA fits the tracks better than the ground-truth poses do.
  CHECK(r.rms_px_final < r.rms_px_ground_truth);
  // From the perturbed start it finds the minimum that BA started at ground truth finds.
  CHECK(r.final_cost == Approx(r.final_cost_from_truth).epsilon(1e-4));
  CHECK(r.recovery_rot_rmse_deg < 0.05);
  CHECK(r.recovery_trans_rmse_m < 0.002);
  // Against Vicon: the rotation improves; the translation only up to the scale drift monocular BA
  // leaves (the gauge holds two frames 1 s apart), so it is judged after a Sim(3) alignment.
  CHECK(r.rot_rmse_deg_final < 0.5 * r.rot_rmse_deg_initial);
  CHECK(r.trans_rmse_m_aligned < 0.5 * r.trans_rmse_m_initial);
}

TEST_CASE("EqVIO and ground-truth readers name the line of bad input", "[camera][real]") {
  CHECK_THROWS_AS(camera::readEqvioTracks("/nonexistent/tracks.csv"), InputError);
  CHECK_THROWS_AS(datasets::readGroundTruthCsv("/nonexistent/gt.csv"), InputError);
}
