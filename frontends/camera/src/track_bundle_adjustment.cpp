#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>
#include <strata/core/schur_solver.hpp>
#include <strata/core/sim3.hpp>
#include <strata/factors/reprojection_factor.hpp>
#include <strata/factors/triangulation.hpp>
#include <strata/frontends/camera/track_bundle_adjustment.hpp>

namespace strata::camera {

namespace {

struct Obs {
  int slot;  // index into the used frames
  Eigen::Vector2d uv;
  bool inlier = true;
};

struct PoseErrors {
  double rot_rmse_deg = 0, trans_rmse_m = 0, rot_max_deg = 0, trans_max_m = 0;
};

PoseErrors poseErrors(const std::vector<SE3>& truth, const Values& v) {
  PoseErrors e;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const SE3& est = v.at<SE3>(X(i));
    const double r = (truth[i].rotation().inverse() * est.rotation()).log().norm() * 180.0 / M_PI;
    const double t = (est.translation() - truth[i].translation()).norm();
    e.rot_rmse_deg += r * r;
    e.trans_rmse_m += t * t;
    e.rot_max_deg = std::max(e.rot_max_deg, r);
    e.trans_max_m = std::max(e.trans_max_m, t);
  }
  e.rot_rmse_deg = std::sqrt(e.rot_rmse_deg / truth.size());
  e.trans_rmse_m = std::sqrt(e.trans_rmse_m / truth.size());
  return e;
}

/// Errors after the similarity that best aligns the estimated positions to the true ones (Umeyama,
/// PAMI 1991): what is left once the gauge and the scale drift of monocular BA are taken out.
PoseErrors alignedPoseErrors(const std::vector<SE3>& truth, const Values& v) {
  Eigen::Matrix3Xd src(3, truth.size()), dst(3, truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    src.col(i) = v.at<SE3>(X(i)).translation();
    dst.col(i) = truth[i].translation();
  }
  const Similarity3 S = Similarity3::fromMatrix(Eigen::umeyama(src, dst, true));
  Values aligned;
  for (std::size_t i = 0; i < truth.size(); ++i) aligned.insert(X(i), S.transformPose(v.at<SE3>(X(i))));
  return poseErrors(truth, aligned);
}

}  // namespace

TrackBundleAdjustmentReport bundleAdjustTracks(const EqvioTracks& tracks, const datasets::Trajectory& gt,
                                               const TrackBundleAdjustmentOptions& opt) {
  TrackBundleAdjustmentReport rep;
  const PinholeCamera camera(tracks.intrinsics);
  const SE3& T_B_C = tracks.T_B_C;

  // Frames with ground truth, and each landmark's observations in pixels.
  std::vector<SE3> truth;
  std::map<int, std::vector<Obs>> tracks_of;
  for (const auto& fr : tracks.frames) {
    if (fr.index < opt.first_frame || fr.index > opt.last_frame) continue;
    SE3 T;
    if (!interpolatePose(gt, fr.t_ns, T)) continue;
    const int slot = static_cast<int>(truth.size());
    truth.push_back(T);
    for (const auto& f : fr.features) tracks_of[f.landmark].push_back({slot, tracks.intrinsics.denormalize(f.normalized)});
  }
  rep.frames = static_cast<int>(truth.size());
  if (rep.frames < 2 + opt.gauge_frame_offset) throw std::invalid_argument("bundleAdjustTracks: too few frames with ground truth");

  // Triangulate from ground truth: once accepting anything, gate the observations, then again on
  // the inliers with the degeneracy checks.
  auto pixelError = [&](const SE3& T_W_B, const Vector3& p, const Eigen::Vector2d& uv) -> double {
    Vector2 pred;
    if (!camera.project(T_B_C.inverse() * (T_W_B.inverse() * p), pred)) return INFINITY;
    return (pred - uv).norm();
  };
  TriangulationParams loose;
  loose.max_angular_error = M_PI;
  loose.min_parallax = 0.0;
  std::map<int, Vector3> points;
  for (auto& [id, track] : tracks_of) {
    auto& obs = track;  // C++17 lambdas cannot capture a structured binding (clang refuses)
    if (static_cast<int>(obs.size()) < opt.min_track_length) continue;
    auto views = [&](bool inliers_only) {
      std::vector<BearingObservation> v;
      for (const auto& o : obs)
        if (!inliers_only || o.inlier) v.push_back({truth[o.slot] * T_B_C, *camera.unproject(o.uv)});
      return v;
    };
    const auto first = triangulate(views(false), loose);
    int inliers = 0;
    for (auto& o : obs) {
      o.inlier = first.status != TriangulationStatus::kIllConditioned && pixelError(truth[o.slot], first.point_W, o.uv) <= opt.gate_px;
      inliers += o.inlier;
    }
    TriangulationResult r;
    if (inliers >= opt.min_track_length) r = triangulate(views(true));
    if (!r.ok()) {
      ++rep.landmarks_rejected;
      rep.low_parallax += r.status == TriangulationStatus::kLowParallax;
      continue;
    }
    points[id] = r.point_W;
    for (auto& o : obs) {
      // Re-gate against the refined point.
      o.inlier = o.inlier && pixelError(truth[o.slot], r.point_W, o.uv) <= opt.gate_px;
      rep.outlier_observations += !o.inlier;
      rep.observations += o.inlier;
    }
  }
  rep.landmarks = static_cast<int>(points.size());

  FactorGraph graph;
  const NoiseModel noise = defaultReprojectionNoise(tracks.pixel_noise_sigma);
  for (const auto& [id, p] : points)
    for (const auto& o : tracks_of[id])
      if (o.inlier) graph.emplace<ReprojectionFactor<PinholeCamera>>(X(o.slot), L(id), o.uv, camera, T_B_C, noise);

  Values truth_values, initial;
  std::mt19937 rng(opt.seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const int gauge_b = opt.gauge_frame_offset;
  for (int i = 0; i < rep.frames; ++i) {
    truth_values.insert(X(i), truth[i]);
    Vector6 d;
    for (int k = 0; k < 6; ++k) d(k) = n(rng) * (k < 3 ? opt.rotation_perturbation : opt.translation_perturbation);
    initial.insert(X(i), (i == 0 || i == gauge_b) ? truth[i] : truth[i].retract(d));
  }
  for (const auto& [id, p] : points) {
    truth_values.insert(L(id), p);
    initial.insert(L(id), p);
  }

  auto rmsPx = [&](const Values& v) {
    double sum = 0.0;
    for (const auto& [id, p] : points)
      for (const auto& o : tracks_of[id])
        if (o.inlier) {
          const double e = pixelError(v.at<SE3>(X(o.slot)), v.at<Vector3>(L(id)), o.uv);
          sum += std::isfinite(e) ? e * e : 1e6;
        }
    return std::sqrt(sum / std::max(rep.observations, 1));
  };
  rep.rms_px_ground_truth = rmsPx(truth_values);
  rep.rms_px_initial = rmsPx(initial);
  const PoseErrors e0 = poseErrors(truth, initial);
  rep.rot_rmse_deg_initial = e0.rot_rmse_deg;
  rep.trans_rmse_m_initial = e0.trans_rmse_m;

  OptimizerParams params;
  params.max_iterations = opt.max_iterations;
  // Tight: the valley along the weakly observed monocular directions is flat, and the recovery is
  // judged against a second run.
  params.relative_error_tol = 1e-10;
  params.fixed = {X(0), X(gauge_b)};
  params.check_underconstrained = false;
  const OptimizerResult r = optimizeSchur(graph, initial, params);
  rep.initial_cost = r.initial_error;
  rep.final_cost = r.final_error;
  rep.iterations = r.iterations;
  rep.time_s = r.time_s;
  rep.termination = r.termination;
  rep.solver = r.linear_solver;
  rep.rms_px_final = rmsPx(r.values);
  const PoseErrors e1 = poseErrors(truth, r.values);
  rep.rot_rmse_deg_final = e1.rot_rmse_deg;
  rep.trans_rmse_m_final = e1.trans_rmse_m;
  rep.rot_max_deg_final = e1.rot_max_deg;
  rep.trans_max_m_final = e1.trans_max_m;
  // The same BA started at ground truth: its minimum is where the data put the poses, so the
  // distance to it measures how well the perturbed start is recovered, apart from ground-truth error.
  const OptimizerResult from_truth = optimizeSchur(graph, truth_values, params);
  std::vector<SE3> reference;
  for (int i = 0; i < rep.frames; ++i) reference.push_back(from_truth.values.at<SE3>(X(i)));
  const PoseErrors er = poseErrors(reference, r.values);
  rep.recovery_rot_rmse_deg = er.rot_rmse_deg;
  rep.recovery_trans_rmse_m = er.trans_rmse_m;
  rep.final_cost_from_truth = from_truth.final_error;
  const PoseErrors ea = alignedPoseErrors(truth, r.values);
  rep.trans_rmse_m_aligned = ea.trans_rmse_m;
  return rep;
}

}  // namespace strata::camera
