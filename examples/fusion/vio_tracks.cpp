// vio_tracks TRACKS.csv --imu-config imu0/sensor.yaml [--imu imu0/data.csv] --groundtruth GT.csv
//            [--out DIR] [--json]
// The estimator's visual source (frontends/fusion) on a file of real feature tracks (the EqVIO
// preprocessed EuRoC file) and its IMU rows (or --imu): the same back end as vlio_run --mode vio,
// without the image frontend. Starts from the ground truth at the first frame (pose, velocity,
// biases); ATE after position + yaw alignment. --out writes trajectory.tum, gate.csv, visual.csv.
#include <filesystem>
#include <iostream>

#include <cli.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/trajectory.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/tracks_feed.hpp>

using namespace strata;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"Visual-inertial estimator on a file of feature tracks (EqVIO format) + IMU"};
  std::string tracks_path, imu_config, imu_path, gt_path, out_dir;
  bool json = false;
  fusion::EstimatorParams params;
  double parallax_px = fusion::VisualSourceParams().keyframe_parallax_px;
  app.add_option("TRACKS", tracks_path, "feature-track file (EqVIO preprocessed csv)")->required();
  app.add_option("--imu-config", imu_config, "imu0/sensor.yaml (noise densities, T_BS)")->required();
  app.add_option("--imu", imu_path, "imu0/data.csv instead of the track file's imu rows");
  app.add_option("--groundtruth", gt_path, "ground truth csv (EuRoC / OpenVINS): start and ATE")->required();
  app.add_option("--out", out_dir, "write trajectory.tum, gate.csv and visual.csv here");
  app.add_option("--window", params.window_states, "keyframes (states) in the fixed-lag window")
      ->capture_default_str();
  app.add_option("--keyframe-parallax", parallax_px, "median track parallax (px) that makes a keyframe")
      ->capture_default_str();
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    const camera::EqvioTracks tracks = camera::readEqvioTracks(tracks_path);
    const std::vector<ImuSample> imu = imu_path.empty() ? tracks.imu : datasets::readEurocImu(imu_path);
    if (imu.empty()) throw examples::BadInput("no IMU samples (no imu rows; give --imu)", tracks_path);
    const datasets::GroundTruth gt = datasets::readGroundTruthCsv(gt_path);
    if (gt.states.empty()) throw examples::BadInput("no ground-truth states", gt_path);

    const datasets::ImuCalibration cal = datasets::readImuSensorYaml(imu_config);
    params.imu.gyro_noise_density = cal.params.gyro_noise_density;
    params.imu.accel_noise_density = cal.params.accel_noise_density;
    params.imu.gyro_random_walk = cal.params.gyro_random_walk;
    params.imu.accel_random_walk = cal.params.accel_random_walk;
    params.imu.T_B_S = cal.params.T_B_S;
    params.visual = fusion::tracksVisualParams(tracks);
    params.visual.keyframe_parallax_px = parallax_px;
    params.on_message = [](const std::string& m) {
      if (m.rfind("lidar:", 0) != 0) std::cerr << m << "\n";  // no LiDAR here: its silence is expected
    };
    fusion::Estimator estimator(params);

    // The start: the ground truth at the first frame the IMU and the ground truth both cover.
    const std::int64_t t_first =
        std::max({tracks.frames.front().t_ns, imu.front().t_ns, gt.states.front().t_ns});
    const datasets::GroundTruthState* g = fusion::nearestTruth(gt, t_first);
    estimator.initialize({g->t_ns, g->state, g->bias});
    std::cout << "init: groundtruth (pose, velocity" << (gt.has_bias ? ", biases" : "") << " at " << g->t_ns
              << " ns)\n";
    const std::vector<fusion::VisualFrame> frames = fusion::framesFromTracks(tracks);
    const fusion::TracksFeedResult fed = fusion::feedTracks(frames, imu, estimator, g->t_ns);

    const datasets::Trajectory& traj = estimator.trajectory();
    datasets::EvaluationOptions eo;
    eo.alignment = datasets::Alignment::PosYaw;
    const datasets::EvaluationResult ev =
        datasets::evaluateTrajectory(datasets::toTrajectory(gt.states), traj, eo);
    if (!out_dir.empty()) {
      fs::create_directories(out_dir);
      datasets::writeTum((fs::path(out_dir) / "trajectory.tum").string(), traj);
      estimator.gate().writeCsv((fs::path(out_dir) / "gate.csv").string());
      fusion::writeVisualCsv((fs::path(out_dir) / "visual.csv").string(), estimator.visualLog());
    }
    int rejected = 0;
    for (const fusion::VisualRecord& r : estimator.visualLog()) rejected += r.outcome == GateOutcome::kReject;
    const double data_s = 1e-9 * static_cast<double>(traj.back().t_ns - traj.front().t_ns);
    std::cout << "frames " << fed.frames << ", keyframes " << estimator.visualKeyframes() << ", states "
              << traj.size() << ", frames refused " << rejected << ", declared failed "
              << estimator.visualFailures() << "\nATE (position + yaw) " << ev.ate_rmse_m << " m, max "
              << ev.ate_max_m << " m over " << ev.matched << " states\ntime " << fed.estimator_s << " s for "
              << data_s << " s of data (" << data_s / fed.estimator_s << "x real time)\n";
    if (json) {
      examples::JsonObject o;
      o.add("ate_m", ev.ate_rmse_m).add("frames", static_cast<int>(fed.frames));
      o.add("keyframes", estimator.visualKeyframes()).add("failures", estimator.visualFailures());
      o.add("time_s", fed.estimator_s).add("realtime_factor", data_s / fed.estimator_s);
      o.add("max_error_m", ev.ate_max_m).add("visual_rejected", rejected);
      std::cout << o.str() << "\n";
    }
    return 0;
  });
}
