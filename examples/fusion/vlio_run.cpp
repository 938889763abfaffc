// vlio_run DATASET_DIR [--mode lio|vio|fused] [--config FILE.yaml] [--out DIR] [--gate on|off]
//          [--init groundtruth|static] [--duration S] [--json]
// The IMU-centric estimator (frontends/fusion) on a dataset in the EuRoC layout (simulate's output
// or a real EuRoC folder with a lidar0/). Writes DIR/trajectory.tum (T_W_B of every state),
// DIR/gate.csv (the gate's decision per sweep and camera frame), DIR/updates.csv (per sweep:
// decision, times, map size, resident memory) and, with the camera, DIR/visual.csv (per frame); a progress
// line on stderr. With ground truth: ATE after position + yaw alignment, and the drift with the first
// estimated pose put on the first ground-truth pose.
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>

#include <cli.hpp>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>
#include <strata/frontends/fusion/image_feed.hpp>

using namespace strata;
namespace fs = std::filesystem;

namespace {
double residentMb() {
  long pages = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"IMU-centric estimator: LiDAR-, visual- or visual-LiDAR-inertial"};
  std::string root, mode = "lio", lidar_depth, config_path, out_dir = "vlio_out", gate = "on", init;
  double duration_s = 0.0;
  bool json = false;
  app.add_option("DATASET_DIR", root, "dataset folder (holding mav0/, or mav0 itself)")->required();
  app.add_option("--mode", mode, "lio (IMU + LiDAR) | vio (IMU + camera) | fused (IMU + camera + LiDAR)");
  app.add_option("--config", config_path, "YAML configuration (keys: " + fusion::defaultConfigPath() + ")");
  app.add_option("--out", out_dir, "output folder (default vlio_out)");
  app.add_option("--gate", gate, "on | off: off enters every registration with its full information");
  app.add_option("--init", init, "groundtruth | static (default: groundtruth when the dataset has one)");
  app.add_option(
      "--lidar-depth", lidar_depth,
      "on | off: LiDAR depth of the features (fused mode; default: the config's visual.lidar_depth, on)");
  app.add_option("--duration", duration_s, "process only the first S seconds of sweeps (0: all)");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (mode != "lio" && mode != "vio" && mode != "fused")
      throw examples::BadInput("unknown mode '" + mode + "' (lio, vio, fused)", "--mode");
    if (gate != "on" && gate != "off") throw examples::BadInput("must be on or off", "--gate");
    const datasets::EurocDataset data = datasets::loadEuroc(root);
    if (data.imu.empty()) throw examples::BadInput("no IMU samples (imu0/data.csv)", root);
    const bool has_truth = !data.ground_truth.states.empty();
    if (init.empty()) init = has_truth ? "groundtruth" : "static";
    if (init != "groundtruth" && init != "static")
      throw examples::BadInput("must be groundtruth or static", "--init");
    if (init == "groundtruth" && !has_truth)
      throw examples::BadInput("the dataset has no state_groundtruth_estimate0/", "--init groundtruth");
    const bool use_camera = mode != "lio", use_lidar = mode != "vio";
    if (use_camera && data.cam0.empty())
      throw examples::BadInput("--mode " + mode + " needs cam0/ images", root);
    if (use_lidar && data.lidar0.empty())
      std::cerr << "warning: no lidar0/ sweeps: the states run on the " << (use_camera ? "camera and " : "")
                << "IMU alone\n";

    // Precedence: defaults < the dataset's sensor.yaml files < --config < the options below.
    fusion::EstimatorParams params = fusion::datasetParams(data, root);
    if (use_camera) params.visual = fusion::datasetVisualParams(data, root);
    fusion::ImageFrontendParams frontend_params;
    if (!config_path.empty()) fusion::applyConfig(config_path, params, frontend_params);
    if (gate == "off") params.gate_enabled = false;
    if (!use_lidar) {  // no LiDAR in this mode: its silence is expected
      params.on_message = [](const std::string& m) {
        if (m.rfind("lidar:", 0) != 0) std::cerr << m << "\n";
      };
    }
    fs::create_directories(out_dir);
    fusion::Estimator estimator(params);
    std::optional<fusion::ImageFrontend> frontend;
    if (!lidar_depth.empty() && lidar_depth != "on" && lidar_depth != "off")
      throw examples::BadInput("must be on or off", "--lidar-depth");
    if (lidar_depth == "off") frontend_params.max_depth_age_s = -1.0;
    if (lidar_depth == "on" && frontend_params.max_depth_age_s < 0.0)
      frontend_params.max_depth_age_s = fusion::ImageFrontendParams{}.max_depth_age_s;
    if (use_camera) frontend.emplace(*params.visual.camera, params.visual.T_B_C, frontend_params);

    // The initial state: the ground truth at the first sweep's start (or the first IMU sample).
    if (init == "groundtruth") {
      const fusion::EstimatorState start = fusion::groundTruthStart(data);
      estimator.initialize(start);
      std::cout << "init: groundtruth (pose, velocity" << (data.ground_truth.has_bias ? ", biases" : "")
                << " at " << start.t_ns << " ns)\n";
    } else {
      std::cout << "init: static (gravity and gyro bias from the first " << params.static_init.duration_s
                << " s at rest)\n";
    }

    std::ofstream updates(fs::path(out_dir) / "updates.csv");
    updates << std::setprecision(10)
            << "t_s,state,outcome,withheld,correspondences,iterations,registration_ms,update_ms,"
               "map_points,window_factors,rss_mb,note\n";
    const auto wall0 = std::chrono::steady_clock::now();
    std::size_t log_seen = 0;
    fusion::FeedOptions feed;
    if (duration_s > 0.0)
      feed.t_stop_ns =
          (use_lidar && !data.lidar0.empty() ? data.lidar0.front().t_ns : data.imu.front().t_ns) +
          static_cast<std::int64_t>(duration_s * 1e9);
    // The feed counts sweeps and, with a camera, images: the progress line counts both.
    const std::size_t measurements =
        (use_lidar ? data.lidar0.size() : 0) + (use_camera ? data.cam0.size() : 0);
    feed.after_sweep = [&](std::size_t sweeps) {
      for (; log_seen < estimator.lidarLog().size(); ++log_seen) {
        const fusion::LidarRecord& r = estimator.lidarLog()[log_seen];
        updates << std::fixed << std::setprecision(6) << 1e-9 * static_cast<double>(r.t_ns)
                << std::defaultfloat << std::setprecision(10) << ',' << r.state << ','
                << (r.gated ? toString(r.outcome) : "none") << ',' << r.withheld << ',' << r.correspondences
                << ',' << r.iterations << ',' << r.registration_ms << ',' << r.update_ms << ','
                << estimator.map().numPoints() << ',' << estimator.smoother().factors().size() << ','
                << residentMb() << ",\"" << r.note << "\"\n";
      }
      if (sweeps % 50 == 0)
        std::cerr << "sweep " << sweeps << "/" << measurements << ", states " << estimator.numStates() << ", "
                  << std::fixed << std::setprecision(1) << residentMb() << " MB\n"
                  << std::defaultfloat;
    };
    // Everything estimated so far is written out, also when the run stops on an error.
    auto writeEstimate = [&] {
      datasets::writeTum((fs::path(out_dir) / "trajectory.tum").string(), estimator.trajectory());
      estimator.gate().writeCsv((fs::path(out_dir) / "gate.csv").string());
      if (use_camera)
        fusion::writeVisualCsv((fs::path(out_dir) / "visual.csv").string(), estimator.visualLog());
    };
    fusion::ImageFeedOptions image_feed{feed, use_lidar, use_camera};
    fusion::FeedResult fed;
    try {
      fed = use_camera ? fusion::feedDatasetWithImages(data, root, estimator, &*frontend, image_feed)
                       : fusion::feedDataset(data, root, estimator, feed);
    } catch (const std::exception&) {
      writeEstimate();
      std::cerr << "stopped: the " << estimator.trajectory().size() << " states estimated so far are in "
                << out_dir << "/{trajectory.tum,gate.csv}\n";
      throw;
    }
    if (const std::size_t left = estimator.pendingScans() + fed.sweeps_after_imu; left > 0)
      std::cerr << "warning: the IMU ends at " << datasets::formatNsAsSeconds(data.imu.back().t_ns)
                << " s, before " << left << " sweeps end: they are not processed, " << root << "\n";
    const double estimator_s = fed.estimator_s;
    const std::size_t scans_done = fed.sweeps;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (!estimator.initialized())
      throw std::runtime_error("the estimator never initialised (too little IMU)");

    const datasets::Trajectory& traj = estimator.trajectory();
    writeEstimate();
    updates.close();
    if (!updates) throw std::runtime_error("write failed, " + (fs::path(out_dir) / "updates.csv").string());

    int rejected = 0, partial = 0, accepted = 0, degenerate = 0, failed = 0;
    for (const fusion::LidarRecord& r : estimator.lidarLog()) {
      if (!r.gated) continue;
      rejected += r.outcome == GateOutcome::kReject;
      partial += r.outcome == GateOutcome::kPartial;
      accepted += r.outcome == GateOutcome::kAccept;
      failed += !r.registered;
    }
    int visual_rejected = 0;
    for (const GateRecord& g : estimator.gate().log()) {
      degenerate += !g.withheld.empty();
      visual_rejected += g.source == "visual" && g.outcome == GateOutcome::kReject;
    }
    double max_displacement = 0.0;  // from the first pose (a run at rest should stay there)
    for (const datasets::StampedPose& p : traj)
      max_displacement =
          std::max(max_displacement, (p.T_W_B.translation() - traj.front().T_W_B.translation()).norm());
    if (use_camera)
      std::cout << "visual: " << estimator.visualLog().size() << " frames, " << estimator.visualKeyframes()
                << " keyframes, " << visual_rejected << " refused by the gate, declared failed "
                << estimator.visualFailures() << " times; largest distance from the first pose "
                << max_displacement << " m\n";
    const double data_s = 1e-9 * static_cast<double>(traj.back().t_ns - traj.front().t_ns);
    examples::JsonObject o;
    std::cout << "states " << traj.size() << ", sweeps " << scans_done << " (accepted " << accepted
              << ", partial " << partial << ", rejected " << rejected << ", registration failed " << failed
              << "; gate flagged a degenerate direction on " << degenerate << ")\n";
    double ate = std::nan(""), max_err = std::nan("");  // JSON null without ground truth
    datasets::DriftFromStart drift;
    if (has_truth) {
      datasets::EvaluationOptions eo;
      eo.alignment = datasets::Alignment::PosYaw;
      const datasets::Trajectory truth = datasets::toTrajectory(data.ground_truth.states);
      const datasets::EvaluationResult ev = datasets::evaluateTrajectory(truth, traj, eo);
      ate = ev.ate_rmse_m;
      max_err = ev.ate_max_m;
      drift = datasets::driftFromStart(truth, traj);
      std::cout << "ATE (position + yaw) " << ate << " m, max " << max_err
                << " m; from the first pose: final drift " << drift.final_m << " m, max horizontal "
                << drift.max_horizontal_m << " m, max vertical " << drift.max_vertical_m << " m\n";
    }
    std::cout << "time " << estimator_s << " s for " << data_s << " s of data (" << data_s / estimator_s
              << "x real time; " << wall_s << " s with reading)\noutputs: " << out_dir
              << "/{trajectory.tum,gate.csv,updates.csv}\n";
    if (json) {
      o.add("ate_m", ate).add("final_drift_m", drift.final_m).add("max_error_m", max_err);
      o.add("keyframes", estimator.numStates()).add("lidar_rejected", rejected).add("lidar_partial", partial);
      o.add("visual_rejected", visual_rejected)
          .add("time_s", estimator_s)
          .add("realtime_factor", data_s / estimator_s);
      o.add("lidar_accepted", accepted)
          .add("lidar_registration_failed", failed)
          .add("lidar_degenerate", degenerate);
      o.add("max_horizontal_error_m", drift.max_horizontal_m)
          .add("max_vertical_error_m", drift.max_vertical_m);
      o.add("final_horizontal_drift_m", drift.final_horizontal_m).add("wall_time_s", wall_s);
      o.add("rss_mb", residentMb()).add("init", init).add("gate", gate).add("mode", mode);
      o.add("visual_keyframes", estimator.visualKeyframes())
          .add("visual_failures", estimator.visualFailures());
      o.add("max_displacement_m", max_displacement);
      std::cout << o.str() << "\n";
    }
    return 0;
  });
}
