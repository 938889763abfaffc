// nees_eval DATASET_DIR [--config FILE.yaml] [--map-truth] [--duration S] [--skip S] [--every N]
//           [--out FILE.csv] [--json]
// The estimator's consistency on a dataset with ground truth (issue 21): every N-th sweep after a
// warm-up, the NEES of the newest pose in the subspace the LiDAR gate accepted for it
// (fusion/consistency.hpp), and their mean per degree of freedom (1 for a consistent estimator).
// --map-truth builds the LiDAR map from the true poses (evaluation only): it separates the
// registration's own consistency from the map's drift.
#include <cli.hpp>
#include <fstream>
#include <iostream>
#include <strata/core/statistics.hpp>
#include <strata/frontends/fusion/consistency.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>

using namespace strata;

int main(int argc, char** argv) {
  CLI::App app{"NEES of the estimator's pose in the subspace its LiDAR gate accepted"};
  std::string root, config_path, out_csv;
  double duration_s = 0.0, skip_s = 2.0;
  int every = 10;
  bool map_truth = false, json = false;
  app.add_option("DATASET_DIR", root, "dataset folder with state_groundtruth_estimate0/")->required();
  app.add_option("--config", config_path, "estimator YAML configuration (default: the built-in defaults)");
  app.add_flag("--map-truth", map_truth,
               "evaluation only: sweeps enter the map at the true pose instead of the estimate");
  app.add_option("--duration", duration_s, "process only the first S seconds of sweeps (0: all)");
  app.add_option("--skip", skip_s, "no sample in the first S seconds (the start's prior dominates)")
      ->capture_default_str();
  app.add_option("--every", every, "a sample every N sweeps")->capture_default_str();
  app.add_option("--out", out_csv, "one line per sample: t_ns, nees, dof, rotation and translation parts");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(duration_s >= 0.0)) throw examples::BadInput("must be >= 0", "--duration");
    if (!(skip_s >= 0.0)) throw examples::BadInput("must be >= 0", "--skip");
    if (every < 1) throw examples::BadInput("must be >= 1", "--every");
    const datasets::EurocDataset data = datasets::loadEuroc(root);
    if (data.ground_truth.states.empty())
      throw examples::BadInput("no state_groundtruth_estimate0/ (the NEES needs the true poses)", root);
    if (data.lidar0.empty() || !data.lidar0_calibration) throw examples::BadInput("no lidar0/ sweeps", root);

    fusion::EstimatorParams params = fusion::datasetParams(data, root);
    if (!config_path.empty()) fusion::applyConfig(config_path, params);
    params.on_message = [](const std::string& m) { std::cerr << m << "\n"; };
    if (map_truth)
      params.evaluation_map_pose = [&](std::int64_t t) {
        const std::optional<SE3> T = fusion::truthPoseAt(data.ground_truth, t);
        if (!T) throw InputError("no ground truth at the sweep end " + std::to_string(t) + " ns, " + root);
        return *T;
      };
    fusion::Estimator estimator(params);
    estimator.initialize(fusion::groundTruthStart(data));
    const std::int64_t t0 = data.lidar0.front().t_ns;
    std::vector<fusion::PoseNees> samples;
    fusion::FeedOptions feed;
    if (duration_s > 0.0) feed.t_stop_ns = t0 + static_cast<std::int64_t>(duration_s * 1e9);
    feed.after_sweep = [&](std::size_t n) {
      if (n % every != 0 || estimator.estimate().t_ns - t0 < static_cast<std::int64_t>(skip_s * 1e9)) return;
      const std::optional<SE3> T = fusion::truthPoseAt(data.ground_truth, estimator.estimate().t_ns);
      if (!T) return;
      if (const auto s = fusion::newestPoseNees(estimator, *T)) samples.push_back(*s);
    };
    fusion::feedDataset(data, root, estimator, feed);
    if (samples.empty()) throw std::runtime_error("no sample: no sweep entered after the warm-up");

    double sum = 0.0, sum_r = 0.0, sum_t = 0.0, dof = 0.0, dof_r = 0.0, dof_t = 0.0;
    std::vector<double> per_dof;
    for (const fusion::PoseNees& s : samples) {
      sum += s.nees, sum_r += s.nees_rotation, sum_t += s.nees_translation;
      dof += s.dof, dof_r += s.dof_rotation, dof_t += s.dof_translation;
      per_dof.push_back(s.nees / s.dof);
    }
    if (!out_csv.empty()) {
      std::ofstream f(out_csv);
      if (!f) throw examples::BadInput("cannot write", out_csv);
      f << "t_ns,nees,dof,nees_rotation,dof_rotation,nees_translation,dof_translation,"
           "e_wx,e_wy,e_wz,e_x,e_y,e_z,s_wx,s_wy,s_wz,s_x,s_y,s_z\n";
      for (const fusion::PoseNees& s : samples) {
        f << s.t_ns << "," << s.nees << "," << s.dof << "," << s.nees_rotation << "," << s.dof_rotation << ","
          << s.nees_translation << "," << s.dof_translation;
        for (int i = 0; i < 6; ++i) f << "," << s.error(i);
        for (int i = 0; i < 6; ++i) f << "," << s.sigma(i);
        f << "\n";
      }
    }
    const double anees = sum / dof;
    std::cout << samples.size() << " samples, map from " << (map_truth ? "the true poses" : "the estimates")
              << ": NEES per dof " << anees << " (median " << quantile(per_dof, 0.5) << "), rotation "
              << sum_r / dof_r << ", translation " << sum_t / dof_t << "; a consistent estimator gives 1\n";
    if (json) {
      examples::JsonObject j;
      j.add("samples", samples.size()).add("map", map_truth ? "truth" : "estimate");
      j.add("nees_per_dof", anees).add("nees_per_dof_median", quantile(per_dof, 0.5));
      j.add("nees_rotation_per_dof", sum_r / dof_r).add("nees_translation_per_dof", sum_t / dof_t);
      j.add("dof", dof).add("dof_rotation", dof_r).add("dof_translation", dof_t);
      std::cout << j.str() << std::endl;
    }
    return 0;
  });
}
