// Scan-to-map registration: Gauss-Newton on point-to-plane residuals r_i = nᵢᵀ(T pᵢ) + dᵢ with
// IRLS robust weights (Huber by default), correspondences re-found every iteration, and
// degeneracy-aware updates: each step is solved only in the well-constrained subspace of the
// Hessian (Zhang, Kaess & Singh, ICRA 2016, "solution remapping"), so a direction the scene does
// not constrain keeps its initial (predicted) value instead of drifting on noise.
#pragma once

#include <Eigen/Core>
#include <vector>

#include <strata/core/degeneracy.hpp>
#include <strata/core/se3.hpp>
#include <strata/factors/point_to_plane_factor.hpp>
#include <strata/frontends/lidar/voxel_map.hpp>

namespace strata::lidar {

struct RegistrationParams {
  int max_iterations = 30;
  /// Correspondence gate (m): starts at max_correspondence_m and shrinks by `gate_decay` per
  /// iteration down to min_correspondence_m (coarse-to-fine: large basin first, then few outliers).
  double max_correspondence_m = 2.0;
  double min_correspondence_m = 0.5;
  double gate_decay = 0.8;
  /// Point-to-plane standard deviation (m) and robust kernel (in σ units).
  double sigma_m = 0.05;
  RobustKernel kernel = RobustKernel::huber(1.345);
  /// Levenberg damping: (H + λ·diag(H)) δ = −g. 0 = Gauss-Newton.
  double lm_lambda = 0.0;
  /// Converged when a step is below both (rad, m).
  double rotation_tol_rad = 1e-5;
  double translation_tol_m = 1e-5;
  /// Degeneracy analysis of every iteration's Hessian; rotation_scale_m = 0 is the automatic,
  /// information-balanced scale (the residuals' RMS lever arm, core/degeneracy.hpp).
  DegeneracyParams degeneracy{0.0, 1e-6, 1000.0};
  /// Restrict updates to the well-constrained subspace when degenerate.
  bool solution_remapping = true;
  /// Keep the final inlier correspondences (to build raw point-to-plane factors).
  bool keep_correspondences = false;
  int min_correspondences = 20;
  /// One line per iteration on stderr.
  bool verbose = false;
};

struct Correspondence {
  int source_index = -1;  // into the source cloud
  Plane plane;            // map frame
  double weight = 1.0;    // IRLS weight at the solution
};

struct RegistrationResult {
  SE3 T_map_source;
  /// Σ wᵢ JᵢᵀJᵢ / σ² (whitened, [ω; ρ], right perturbation) of the last iteration: the
  /// information the scan carries about the pose.
  Matrix6 hessian = Matrix6::Zero();
  DegeneracyReport degeneracy;
  int correspondences = 0;
  int iterations = 0;
  /// The step fell below rotation_tol_rad / translation_tol_m.
  bool converged = false;
  /// Stopped at the finest gate because the data association cycles: the pose came back to one
  /// reached 1-3 iterations before, so further iterations would only repeat the cycle. Not
  /// `converged`: the returned pose is the cycle's last one, as max_iterations would have
  /// returned, and the cycle's poses can differ by more than the tolerances.
  bool cycled = false;
  /// Some step was restricted to the well-constrained subspace.
  bool remapped = false;
  double rms_residual_m = 0.0;
  double time_s = 0.0;
  std::vector<Correspondence> inliers;  // filled when keep_correspondences
};

/// Registers `source` (sensor-frame points) to `map`, starting from `initial`. Throws
/// std::runtime_error when fewer than min_correspondences are found.
RegistrationResult registerToMap(const PointCloud& source, const VoxelMap& map, const SE3& initial,
                                 const RegistrationParams& params = {});

}  // namespace strata::lidar
