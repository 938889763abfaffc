// Trajectory evaluation: format detection, time association, alignment (SE3 or Sim3 by Umeyama's
// method, Eigen::umeyama; or position + yaw for visual-inertial runs whose roll / pitch are
// observable), absolute trajectory error and KITTI-style relative pose error.
//
// References: S. Umeyama, "Least-squares estimation of transformation parameters between two point
// patterns", PAMI 1991 (eqs. 40–42); Z. Zhang, D. Scaramuzza, "A tutorial on quantitative trajectory
// evaluation for visual(-inertial) odometry", IROS 2018 (4-DoF alignment, RPE over sub-trajectory
// lengths); A. Geiger et al., KITTI odometry devkit (evaluate_odometry.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <strata/core/sim3.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {

enum class TrajectoryFormat { Auto, Tum, Kitti, Euroc };
enum class Alignment { None, SE3, Sim3, PosYaw };

/// "tum", "kitti", "euroc" (also the OpenVINS csv), "auto"; InputError otherwise.
TrajectoryFormat parseTrajectoryFormat(const std::string& name);
Alignment parseAlignment(const std::string& name);
const char* formatName(TrajectoryFormat f);

/// From the first data line: commas → EuRoC csv; 8 blank-separated numbers → TUM; 12 → KITTI.
TrajectoryFormat detectTrajectoryFormat(const std::string& path);
Trajectory readTrajectory(const std::string& path, TrajectoryFormat format = TrajectoryFormat::Auto);

/// argmin Σ‖dst_i − (s R src_i + t)‖², s = 1 unless `with_scale` (Umeyama 1991, by
/// Eigen::umeyama). Needs ≥ 3 points (std::invalid_argument otherwise).
Similarity3 umeyamaAlignment(const std::vector<Vector3>& src, const std::vector<Vector3>& dst, bool with_scale);
/// The same with R restricted to a rotation about world z (4 DoF): closed form
/// θ = atan2(Σ sx·dy − sy·dx, Σ sx·dx + sy·dy) over centred points, t = μd − R μs.
Similarity3 positionYawAlignment(const std::vector<Vector3>& src, const std::vector<Vector3>& dst);

/// Index pairs (gt, est). By time: each estimate takes the nearest ground-truth stamp within
/// max_dt_ns, each ground-truth pose used once (the closer estimate wins). By index: i ↔ i.
std::vector<std::pair<std::size_t, std::size_t>> associate(const Trajectory& gt, const Trajectory& est,
                                                            std::int64_t max_dt_ns, bool by_index);

struct RelativePoseError {
  double trans_pct = 0.0;        ///< mean ‖t(E)‖ / L · 100
  double rot_deg_per_m = 0.0;    ///< mean angle(E) / L, degrees
  std::size_t segments = 0;
  std::vector<double> lengths_m; ///< the sub-trajectory lengths used
};

/// KITTI devkit RPE on matched pose lists: for every `step`-th first frame i and length L, j is the
/// first frame whose ground-truth path length from i reaches L; E = (Test_i⁻¹ Test_j)⁻¹ (Tgt_i⁻¹ Tgt_j)
/// (the devkit's order); errors are ‖t(E)‖ / ℓ and angle(E) / ℓ with ℓ ≥ L the segment's
/// ground-truth length, averaged. Lengths default to
/// 10 %, 20 %, …, 50 % of the ground-truth path (Zhang & Scaramuzza), since drone runs are far
/// shorter than KITTI's 100–800 m. Values are NaN (JSON null) when no segment fits.
RelativePoseError kittiRelativePoseError(const std::vector<SE3>& gt, const std::vector<SE3>& est,
                                         std::vector<double> lengths_m = {}, std::size_t step = 10);

struct EvaluationOptions {
  Alignment alignment = Alignment::SE3;
  double max_dt_s = 0.01;
  bool associate_by_index = false;  ///< forced for KITTI files (no stamps)
  std::vector<double> rpe_lengths_m;
  std::size_t rpe_step = 10;
};

struct EvaluationResult {
  Similarity3 alignment;  ///< maps the estimate onto the ground truth
  std::size_t matched = 0;
  bool by_index = false;  ///< associated by index (KITTI): t_ns holds pose indices
  double ate_rmse_m = 0.0, ate_mean_m = 0.0, ate_median_m = 0.0, ate_max_m = 0.0;
  double ate_rot_rmse_deg = 0.0;
  RelativePoseError rpe;
  // Per matched pair, in time order: for plots.
  std::vector<std::int64_t> t_ns;
  std::vector<SE3> gt, est_aligned;
  std::vector<double> position_error_m;
};

/// InputError when fewer than 3 pairs match (alignment needs 3).
EvaluationResult evaluateTrajectory(const Trajectory& gt, const Trajectory& est, const EvaluationOptions& options);

/// Drift from the start, without fitting (issue 21's "final drift"): the estimate is moved rigidly
/// so that its first pose lies on the ground-truth pose matched to it, then each estimated position
/// is compared with its match. Pairs as evaluateTrajectory's (associate by time within max_dt_s);
/// the first and last pairs are the start and the end. World z is the vertical.
struct DriftFromStart {
  double final_m = 0.0;                                 ///< position error of the last matched estimate
  double final_horizontal_m = 0.0;                      ///< its x-y part
  double max_horizontal_m = 0.0, max_vertical_m = 0.0;  ///< largest x-y / |z| error over the run
  std::size_t matched = 0;
};
/// InputError when no estimated pose has a ground-truth pose within max_dt_s.
DriftFromStart driftFromStart(const Trajectory& gt, const Trajectory& est, double max_dt_s = 0.01);

}  // namespace strata::datasets
