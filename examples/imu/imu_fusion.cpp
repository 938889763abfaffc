// imu_fusion: IMU preintegration factors between keyframes, fused with a sparse absolute position
// source — ground-truth positions subsampled to 1 Hz with 0.1 m Gaussian noise, a GPS stand-in — in
// a batch Levenberg–Marquardt smoother (strata::optimize). Reports the keyframe ATE and the 1 s
// IMU-only prediction errors of issue 4.
//
//   imu_fusion --imu mav0/imu0/data.csv --imu-config mav0/imu0/sensor.yaml
//              --groundtruth groundtruth_V1_01_easy_openvins.csv [--json]
//
// Graph: X(k) = T_W_B, V(k), B(k) per keyframe; ImuFactor(k−1, k) + BiasRandomWalkFactor; a
// PositionPriorFactor at every fix. The first keyframe gets its attitude from the ground truth
// (σ 0.05 rad, a stand-in for a static alignment), a zero-velocity prior (σ 0.1 m/s, the sequence
// starts at rest) and a zero-bias prior (σ 0.05 rad/s, 0.2 m/s²). The graph grows keyframe by
// keyframe; new states are predicted from the last estimate (NavState), and at every fix the whole
// graph is re-optimised. After each optimisation, IMU factors whose bias estimate left the
// first-order region (ImuParams thresholds) are re-integrated at the new bias.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <random>

#include <cli.hpp>
#include <strata/core/factor_graph.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/imu_factor.hpp>
#include <strata/factors/position_prior_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/imu/imu_prediction_eval.hpp>

using namespace strata;
using namespace strata::datasets;
using namespace strata::imu;
using strata::examples::BadInput;

namespace {

struct Options {
  std::string imu, imu_config, groundtruth, output;
  double keyframe_interval_s = 0.5;
  double fix_rate_hz = 1.0;
  double fix_sigma_m = 0.1;
  double duration_s = 0.0;
  unsigned seed = 1;
  bool json = false;
};

struct Keyframe {
  std::int64_t t_ns;
  std::size_t gt_index;
  bool has_fix = false;
  Vector3 fix = Vector3::Zero();
};

/// The smoother's factors, kept apart so that re-integrated IMU factors can replace the old ones.
struct Problem {
  ImuParams params;
  std::vector<Keyframe> keyframes;
  std::vector<ImuPreintegrator> pims;  // pims[k − 1] between keyframes k − 1 and k
  FactorGraph priors;                  // first-state priors
  double fix_sigma = 0.1;

  FactorGraph graph(std::size_t n) const {
    FactorGraph g;
    g.add(priors);
    for (std::size_t k = 0; k < n; ++k) {
      if (keyframes[k].has_fix)
        g.emplace<PositionPriorFactor>(X(k), keyframes[k].fix, NoiseModel::isotropic(3, fix_sigma));
      if (k == 0) continue;
      g.emplace<ImuFactor>(X(k - 1), V(k - 1), X(k), V(k), B(k - 1), pims[k - 1]);
      const double dt = static_cast<double>(keyframes[k].t_ns - keyframes[k - 1].t_ns) * 1e-9;
      g.emplace<BiasRandomWalkFactor>(B(k - 1), B(k), params, dt);
    }
    return g;
  }
};

/// Re-integrates every IMU factor whose current bias estimate is outside its first-order region.
int reintegrate(Problem& p, const Values& values, std::size_t n) {
  int count = 0;
  for (std::size_t k = 1; k < n; ++k) {
    const ImuBias b = values.at<ImuBias>(B(k - 1));
    if (p.pims[k - 1].needsReintegration(b)) {
      p.pims[k - 1].reintegrate(b);
      ++count;
    }
  }
  return count;
}

int run(const Options& o) {
  const auto start = std::chrono::steady_clock::now();
  if (!(o.keyframe_interval_s > 0.0)) throw BadInput("--keyframe-interval must be > 0", "command line");
  if (!(o.fix_rate_hz > 0.0)) throw BadInput("--fix-rate must be > 0", "command line");
  if (!(o.fix_sigma_m > 0.0)) throw BadInput("--fix-sigma must be > 0", "command line");
  const auto imu = readEurocImu(o.imu);
  const ImuCalibration cfg = readImuSensorYaml(o.imu_config);
  const GroundTruth gt = readGroundTruthCsv(o.groundtruth);
  validateImuStream(imu, cfg.params, o.imu);
  if (!gt.has_velocity || !gt.has_bias)
    throw BadInput("ground truth needs velocity and bias columns (17) for the prediction figures", o.groundtruth);

  // Keyframes on ground-truth stamps inside the IMU span, about keyframe_interval apart; a fix on
  // the first keyframe of every 1/fix_rate period.
  Problem p;
  p.params = cfg.params;
  p.fix_sigma = o.fix_sigma_m;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.fix_sigma_m);
  const auto interval_ns = static_cast<std::int64_t>(std::llround(o.keyframe_interval_s * 1e9));
  const auto fix_period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.fix_rate_hz));
  std::int64_t next_fix = std::numeric_limits<std::int64_t>::min();
  for (std::size_t i = 0; i < gt.states.size(); ++i) {
    const std::int64_t t = gt.states[i].t_ns;
    if (t < imu.front().t_ns || t > imu.back().t_ns) continue;
    if (!p.keyframes.empty() && t - p.keyframes.back().t_ns < interval_ns - interval_ns / 10) continue;
    if (o.duration_s > 0.0 && !p.keyframes.empty() && (t - p.keyframes.front().t_ns) * 1e-9 > o.duration_s) break;
    Keyframe kf{t, i};
    if (t >= next_fix) {
      kf.has_fix = true;
      Vector3 e;  // one draw per statement: argument order is unspecified
      for (int k = 0; k < 3; ++k) e(k) = noise(rng);
      kf.fix = gt.states[i].state.pose.translation() + e;
      next_fix = (next_fix == std::numeric_limits<std::int64_t>::min() ? t : next_fix) + fix_period_ns;
      while (next_fix <= t) next_fix += fix_period_ns;
    }
    p.keyframes.push_back(kf);
  }
  if (p.keyframes.size() < 2) throw BadInput("fewer than two keyframes inside the IMU span", o.groundtruth);

  const NavState& gt0 = gt.states[p.keyframes[0].gt_index].state;
  Eigen::Matrix<double, 6, 1> pose_sigmas;
  pose_sigmas << Vector3::Constant(0.05), Vector3::Constant(o.fix_sigma_m);
  p.priors.emplace<PriorFactor<SE3>>(X(0), gt0.pose, NoiseModel::diagonal(pose_sigmas));
  p.priors.emplace<PriorFactor<Vector3>>(V(0), Vector3::Zero(), NoiseModel::isotropic(3, 0.1));
  Eigen::Matrix<double, 6, 1> bias_sigmas;
  bias_sigmas << Vector3::Constant(0.05), Vector3::Constant(0.2);
  p.priors.emplace<PriorFactor<ImuBias>>(B(0), ImuBias::Zero(), NoiseModel::diagonal(bias_sigmas));

  Values values;
  values.insert(X(0), gt0.pose);
  values.insert(V(0), Vector3(Vector3::Zero()));
  values.insert(B(0), ImuBias(ImuBias::Zero()));
  OptimizerParams lm;
  lm.max_iterations = 50;
  int reintegrations = 0, optimizations = 0, fixes = p.keyframes[0].has_fix ? 1 : 0;
  double final_error = 0.0;
  const std::size_t n = p.keyframes.size();
  auto optimizeUpTo = [&](std::size_t count) {
    // LM, then re-integrate the factors whose bias moved too far and polish (at most 3 rounds).
    for (int round = 0; round < 3; ++round) {
      const OptimizerResult r = optimize(p.graph(count), values, lm);
      values = r.values;
      final_error = r.final_error;
      ++optimizations;
      const int redone = reintegrate(p, values, count);
      reintegrations += redone;
      if (redone == 0) break;
    }
  };
  for (std::size_t k = 1; k < n; ++k) {
    const ImuBias b = values.at<ImuBias>(B(k - 1));
    ImuPreintegrator pim(p.params, b);
    integrateImuInterval(imu, p.keyframes[k - 1].t_ns, p.keyframes[k].t_ns, pim);
    const NavState predicted =
        predictNavState({values.at<SE3>(X(k - 1)), values.at<Vector3>(V(k - 1))}, pim, b);
    p.pims.push_back(std::move(pim));
    values.insert(X(k), predicted.pose);
    values.insert(V(k), predicted.velocity);
    values.insert(B(k), b);
    if (p.keyframes[k].has_fix) {
      ++fixes;
      optimizeUpTo(k + 1);
    }
    if (k % 40 == 0)
      std::cerr << "imu_fusion: keyframe " << k << "/" << n << ", t = " << std::fixed << std::setprecision(1)
                << (p.keyframes[k].t_ns - p.keyframes[0].t_ns) * 1e-9 << " s\n";
  }
  optimizeUpTo(n);

  double se = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vector3 e = values.at<SE3>(X(k)).translation() - gt.states[p.keyframes[k].gt_index].state.pose.translation();
    se += e.squaredNorm();
  }
  const double ate = std::sqrt(se / static_cast<double>(n));
  const PredictionErrorStats pred = evaluateImuPrediction(imu, gt, cfg.params);
  const ImuBias b_end = values.at<ImuBias>(B(n - 1));
  const double time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!o.output.empty()) {
    Trajectory estimate;
    for (std::size_t k = 0; k < n; ++k) estimate.push_back({p.keyframes[k].t_ns, values.at<SE3>(X(k))});
    writeTum(o.output, estimate);  // stamps as exact decimal seconds
  }

  std::cout << "keyframes: " << n << ", position fixes: " << fixes << " (sigma " << o.fix_sigma_m << " m)\n"
            << "ATE (keyframe positions, RMS): " << ate << " m\n"
            << "1 s IMU-only prediction over " << pred.count << " starts: rotation median " << pred.rot_median_deg
            << " deg (p95 " << pred.rot_p95_deg << "), position median " << pred.pos_median_m << " m (p95 "
            << pred.pos_p95_m << ")\n"
            << "optimizations: " << optimizations << ", IMU factors re-integrated: " << reintegrations
            << ", final error: " << final_error << "\n"
            << "final bias: gyro " << b_end.head<3>().transpose() << ", accel " << b_end.tail<3>().transpose() << "\n"
            << "time: " << time_s << " s\n";
  if (o.json) {
    strata::examples::JsonObject j;
    j.add("ate_m", ate)
        .add("preint_rot_err_deg_median", pred.rot_median_deg)
        .add("preint_pos_err_m_median", pred.pos_median_m)
        .add("preint_rot_err_deg_p95", pred.rot_p95_deg)
        .add("preint_pos_err_m_p95", pred.pos_p95_m)
        .add("keyframes", n)
        .add("position_fixes", static_cast<long>(fixes))
        .add("reintegrations", static_cast<long>(reintegrations))
        .add("final_error", final_error)
        .add("time_s", time_s);
    std::cout << j.str() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"IMU preintegration factors + sparse absolute positions (1 Hz GPS stand-in) in a batch smoother"};
  app.add_option("--imu", o.imu, "EuRoC imu0/data.csv")->required();
  app.add_option("--imu-config", o.imu_config, "Kalibr/EuRoC imu0/sensor.yaml")->required();
  app.add_option("--groundtruth", o.groundtruth, "ground truth csv, EuRoC or OpenVINS layout (t p q v bg ba)")
      ->required();
  app.add_option("--keyframe-interval", o.keyframe_interval_s, "seconds between keyframes (default 0.5)");
  app.add_option("--fix-rate", o.fix_rate_hz, "absolute position fixes per second (default 1)");
  app.add_option("--fix-sigma", o.fix_sigma_m, "position fix noise, m (default 0.1)");
  app.add_option("--duration", o.duration_s, "use only the first seconds of the sequence (0: all)");
  app.add_option("--seed", o.seed, "seed of the fix noise");
  app.add_option("--output", o.output, "write the keyframe trajectory (TUM format)");
  app.add_flag("--json", o.json, "print one JSON object as the last line");
  return strata::examples::runProgram(app, argc, argv, [&] { return run(o); });
}
