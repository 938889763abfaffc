// gate_confusion DATASET_DIR [--scenario NAME] [--config FILE.yaml] [--duration S] [--out DIR]
//                [--match-deg D] [--min-eigenvalue T ...] [--json]
// Runs the estimator (defaults + the dataset's sensor.yaml, ground-truth start, the map it builds
// itself) on a simulated dataset and scores every LiDAR gate decision against the scene's
// analytic null space (gate_scoring.hpp): a confusion matrix per direction class, the transitions
// of each class's flag, the angle of a withheld translation to the world vertical, and the
// per-decision eigen statistics (condition number, smallest eigenvalue) against fixed thresholds.
#include <cli.hpp>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <strata/core/statistics.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/fusion/dataset_feed.hpp>
#include <strata/frontends/fusion/estimator_config.hpp>
#include <strata/frontends/fusion/gate_scoring.hpp>

using namespace strata;
namespace fs = std::filesystem;

namespace {

// Quantiles of the finite values (NaN when none).
std::vector<double> quantiles(const std::vector<double>& v, const std::vector<double>& qs) {
  std::vector<double> finite, out;
  for (double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  for (double q : qs) out.push_back(finite.empty() ? std::nan("") : quantile(finite, q));
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Score the estimator's LiDAR gate against a simulated scene's analytic null space"};
  std::string root, scenario_name, config_path, out_dir;
  double duration_s = 0.0;
  bool json = false;
  fusion::ScoreParams score_params;
  std::vector<double> min_eig_thresholds;
  app.add_option("DATASET_DIR", root, "a dataset written by simulate (reads sim_scenario.yaml)")->required();
  app.add_option("--scenario", scenario_name,
                 "scenario whose null space is the truth (default: the dataset's)");
  app.add_option("--config", config_path, "estimator YAML configuration (default: the built-in defaults)");
  app.add_option("--duration", duration_s, "process only the first S seconds of sweeps (0: all)");
  app.add_option("--out", out_dir, "write the gate's decisions to DIR/gate.csv");
  app.add_option("--match-deg", score_params.match_deg, "angle within which a free direction counts as found")
      ->capture_default_str();
  app.add_option(
      "--min-eigenvalue", min_eig_thresholds,
      "fixed minimum-eigenvalue thresholds to count per decision beside the gate's own (repeatable)");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(duration_s >= 0.0)) throw examples::BadInput("must be >= 0", "--duration");
    if (!(score_params.match_deg > 0.0 && score_params.match_deg < 90.0))
      throw examples::BadInput("must be in (0, 90) deg", "--match-deg");
    if (scenario_name.empty()) scenario_name = datasets::sim::readScenarioName(root);
    const datasets::sim::Scenario scenario = datasets::sim::makeScenario(scenario_name);
    const datasets::EurocDataset data = datasets::loadEuroc(root);
    if (data.ground_truth.states.empty())
      throw examples::BadInput("no state_groundtruth_estimate0/ (the score needs the true poses)", root);
    if (data.lidar0.empty() || !data.lidar0_calibration) throw examples::BadInput("no lidar0/ sweeps", root);

    fusion::EstimatorParams params = fusion::datasetParams(data, root);
    if (!config_path.empty()) fusion::applyConfig(config_path, params);
    params.on_message = [](const std::string& m) { std::cerr << m << "\n"; };
    fusion::Estimator estimator(params);
    estimator.initialize(fusion::groundTruthStart(data));
    fusion::FeedOptions feed;
    if (duration_s > 0.0)
      feed.t_stop_ns = data.lidar0.front().t_ns + static_cast<std::int64_t>(duration_s * 1e9);
    feed.after_sweep = [&](std::size_t n) {
      if (n % 100 == 0) std::cerr << "sweep " << n << "/" << data.lidar0.size() << "\n";
    };
    fusion::feedDataset(data, root, estimator, feed);
    if (!out_dir.empty()) {
      fs::create_directories(out_dir);
      estimator.gate().writeCsv((fs::path(out_dir) / "gate.csv").string());
    }

    // The LiDAR's reach from its calibration (beam elevations, range).
    datasets::sim::SensorReach reach;
    const datasets::LidarCalibration& lc = *data.lidar0_calibration;
    reach.max_range_m = lc.max_range_m;
    reach.max_abs_elevation_deg = 0.0;
    for (double e : lc.beam_elevations_deg)
      reach.max_abs_elevation_deg = std::max(reach.max_abs_elevation_deg, std::abs(e));
    const fusion::GateScore s =
        fusion::scoreGate(estimator.gate().log(), data.ground_truth, lc.T_B_L, scenario, reach, score_params);

    // Per-decision eigen statistics of the same registrations (no hysteresis).
    const GatePolicy& gp = params.gate;
    std::vector<double> kappa, lmin;
    for (const GateRecord& r : estimator.gate().log())
      if (r.source == score_params.source && std::isfinite(r.min_eigenvalue)) {
        kappa.push_back(r.condition_number);
        lmin.push_back(r.min_eigenvalue);
      }
    const int n_eig = static_cast<int>(kappa.size());
    int over_kappa = 0;
    for (double k : kappa) over_kappa += !(k <= gp.condition_enter);
    std::vector<double> thresholds = {gp.min_eigenvalue_enter};
    thresholds.insert(thresholds.end(), min_eig_thresholds.begin(), min_eig_thresholds.end());
    std::vector<int> under(thresholds.size(), 0);
    for (std::size_t i = 0; i < thresholds.size(); ++i)
      for (double l : lmin) under[i] += l < thresholds[i];

    const int scored = static_cast<int>(s.scored.size());
    std::cout << "scenario " << scenario.name << ": " << scenario.description << "\n"
              << scored << " decisions scored, " << s.skipped << " skipped (failed registration / no truth)\n"
              << std::fixed << std::setprecision(1);
    std::cout << "class        truly-free   TP   FN   FP   TN  recall%  false%  transitions\n";
    for (int k = 0; k < fusion::kDirectionClasses; ++k) {
      const auto c = static_cast<fusion::DirectionClass>(k);
      const fusion::Confusion& m = s.of(c);
      std::cout << std::left << std::setw(12) << toString(c) << std::right << std::setw(11) << m.positives()
                << std::setw(5) << m.tp << std::setw(5) << m.fn << std::setw(5) << m.fp << std::setw(5)
                << m.tn << std::setw(9) << 100.0 * m.recall() << std::setw(8) << 100.0 * m.falsePositiveRate()
                << std::setw(13) << s.transitions[static_cast<std::size_t>(k)] << "\n";
    }
    const fusion::Confusion& d = s.decisions;
    std::cout << "decisions (any free direction vs anything withheld): TP " << d.tp << ", FN " << d.fn
              << ", FP " << d.fp << ", TN " << d.tn << "\n";
    std::vector<double> vert, lidar_axis;
    for (const auto& x : s.scored)
      if (std::isfinite(x.vertical_angle_deg)) {
        vert.push_back(x.vertical_angle_deg);
        lidar_axis.push_back(x.lidar_axis_angle_deg);
      }
    const auto qv = quantiles(vert, {0.5, 0.9}), ql = quantiles(lidar_axis, {0.5, 0.9});
    std::cout << "withheld translation: " << vert.size() << " decisions; angle to the world vertical median "
              << qv[0] << " deg, p90 " << qv[1] << " deg; to the LiDAR's z axis median " << ql[0] << " deg\n";
    const auto qk = quantiles(kappa, {0.1, 0.5, 0.9}), ql2 = quantiles(lmin, {0.1, 0.5, 0.9});
    std::cout << std::setprecision(3) << "condition number p10/p50/p90 " << qk[0] << " / " << qk[1] << " / "
              << qk[2] << ", > " << gp.condition_enter << " in " << over_kappa << " of " << n_eig << "\n"
              << "smallest eigenvalue p10/p50/p90 " << ql2[0] << " / " << ql2[1] << " / " << ql2[2];
    for (std::size_t i = 0; i < thresholds.size(); ++i)
      std::cout << ", < " << thresholds[i] << " in " << under[i];
    std::cout << " of " << n_eig << "\n" << std::defaultfloat;

    if (json) {
      nlohmann::ordered_json classes = nlohmann::ordered_json::object();
      for (int k = 0; k < fusion::kDirectionClasses; ++k) {
        const auto c = static_cast<fusion::DirectionClass>(k);
        const fusion::Confusion& m = s.of(c);
        classes[toString(c)] = {{"tp", m.tp},
                                {"fn", m.fn},
                                {"fp", m.fp},
                                {"tn", m.tn},
                                {"transitions", s.transitions[static_cast<std::size_t>(k)]}};
      }
      nlohmann::ordered_json lmin_flags = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < thresholds.size(); ++i)
        lmin_flags.push_back({{"threshold", thresholds[i]}, {"decisions", under[i]}});
      examples::JsonObject j;
      j.add("scenario", scenario.name).add("decisions", scored).add("skipped", s.skipped);
      j.add("classes", classes);
      j.add("decisions_tp", d.tp)
          .add("decisions_fn", d.fn)
          .add("decisions_fp", d.fp)
          .add("decisions_tn", d.tn);
      j.add("vertical_angle_median_deg", qv[0]).add("vertical_angle_p90_deg", qv[1]);
      j.add("lidar_axis_angle_median_deg", ql[0]);
      j.add("condition_p10", qk[0]).add("condition_p50", qk[1]).add("condition_p90", qk[2]);
      j.add("eigen_decisions", n_eig).add("condition_flagged", over_kappa);
      j.add("min_eigenvalue_p10", ql2[0]).add("min_eigenvalue_p50", ql2[1]).add("min_eigenvalue_p90", ql2[2]);
      j.add("min_eigenvalue_flagged", lmin_flags);
      std::cout << j.str() << std::endl;
    }
    return 0;
  });
}
