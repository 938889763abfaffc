// evaluate_trajectory GT EST --align se3|sim3|posyaw|none: ATE and KITTI-style RPE of an estimate
// against ground truth (TUM, KITTI or EuRoC / OpenVINS csv, detected from content), optional SVG plot.
#include <cli.hpp>
#include <cstdio>
#include <iostream>
#include <strata/frontends/datasets/svg_plot.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>

using namespace strata;
using namespace strata::datasets;

int main(int argc, char** argv) {
  CLI::App app{"Absolute and relative trajectory error of an estimate against ground truth"};
  std::string gt_path, est_path, align = "se3", format = "auto", gt_format = "auto", plot;
  double max_dt = 0.01;
  std::vector<double> lengths;
  bool json = false;
  app.add_option("GT", gt_path, "ground-truth trajectory (TUM, KITTI, EuRoC / OpenVINS csv)")->required();
  app.add_option("EST", est_path, "estimated trajectory")->required();
  app.add_option("--align", align, "alignment: se3, sim3, posyaw (4-DoF, for VIO), none")->capture_default_str();
  app.add_option("--format", format, "format of EST (and of GT unless --gt-format): auto, tum, kitti, euroc")->capture_default_str();
  app.add_option("--gt-format", gt_format, "format of GT: auto, tum, kitti, euroc")->capture_default_str();
  app.add_option("--max-dt", max_dt, "largest stamp difference of a matched pair [s]")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--rpe-lengths", lengths, "RPE sub-trajectory lengths [m] (default 10..50 % of the path)");
  app.add_option("--plot", plot, "write an SVG with top / side views and the error over time");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&] {
    const TrajectoryFormat ef = parseTrajectoryFormat(format);
    const TrajectoryFormat gf = gt_format != "auto" ? parseTrajectoryFormat(gt_format) : ef;
    const Alignment alignment = parseAlignment(align);
    const TrajectoryFormat gf_used = gf == TrajectoryFormat::Auto ? detectTrajectoryFormat(gt_path) : gf;
    const TrajectoryFormat ef_used = ef == TrajectoryFormat::Auto ? detectTrajectoryFormat(est_path) : ef;
    const Trajectory gt = readTrajectory(gt_path, gf_used), est = readTrajectory(est_path, ef_used);
    EvaluationOptions opt;
    opt.alignment = alignment;
    opt.max_dt_s = max_dt;
    opt.rpe_lengths_m = lengths;
    const bool kitti_gt = gf_used == TrajectoryFormat::Kitti, kitti_est = ef_used == TrajectoryFormat::Kitti;
    if (kitti_gt != kitti_est)
      throw examples::BadInput("KITTI files have no stamps; both trajectories must be KITTI to associate by index", est_path);
    opt.associate_by_index = kitti_gt;
    const EvaluationResult r = evaluateTrajectory(gt, est, opt);
    std::printf("ground truth: %s (%s, %zu poses)\nestimate:     %s (%s, %zu poses)\n", gt_path.c_str(), formatName(gf_used),
                gt.size(), est_path.c_str(), formatName(ef_used), est.size());
    std::printf("matched %zu pairs, alignment %s (scale %.6f)\n", r.matched, align.c_str(),
                r.alignment.scale());
    std::printf("ATE  rmse %.6f m  mean %.6f m  median %.6f m  max %.6f m  (rotation rmse %.4f deg)\n", r.ate_rmse_m,
                r.ate_mean_m, r.ate_median_m, r.ate_max_m, r.ate_rot_rmse_deg);
    std::printf("RPE  %.4f %%  %.6f deg/m  over %zu segments (lengths", r.rpe.trans_pct, r.rpe.rot_deg_per_m, r.rpe.segments);
    for (double L : r.rpe.lengths_m) std::printf(" %.2f", L);
    std::printf(" m)\n");
    if (!plot.empty()) {
      writeTrajectoryPlot(plot, r, est_path + " vs " + gt_path + " (" + align + ")");
      std::printf("plot written to %s\n", plot.c_str());
    }
    if (json) {
      examples::JsonObject j;
      j.add("ate_rmse_m", r.ate_rmse_m).add("ate_max_m", r.ate_max_m).add("rpe_trans_pct", r.rpe.trans_pct);
      j.add("rpe_rot_deg_per_m", r.rpe.rot_deg_per_m).add("matched", r.matched);
      std::cout << j.str() << std::endl;
    }
    return 0;
  });
}
