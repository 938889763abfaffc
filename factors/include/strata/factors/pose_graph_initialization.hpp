// Initial guesses for pose graphs that do not depend on odometry drift.
//
// Chordal initialisation (Martinec & Pajdla, CVPR 2007; Carlone et al., "Initialization Techniques
// for 3D SLAM", ICRA 2015 — GTSAM's InitializePose3):
//   1. rotations: min Σ w_ij ‖R_j − R_i Z_ij‖²_F over unconstrained 3×3 (2×2) matrices, with the
//      anchor's rotation fixed — linear, and separable by rows: rᵢᵀ Z_ij = rⱼᵀ for each row r, so one
//      sparse factorisation serves the three rows; each result is projected onto SO(3) by SVD
//      (on SO(2), the complex number z_j = z_ij z_i, normalised);
//   2. translations with those rotations fixed: min Σ ‖R_iᵀ(t_j − t_i) − t_ij‖²_Ω, linear again.
// The weight w_ij is the mean diagonal of the edge's rotation information. The result is usually
// close enough to the optimum that Gauss-Newton / LM converge in a few iterations, where the
// odometry chain of a large loop-closing graph needs tens to hundreds.
#pragma once

#include <strata/core/linear_system.hpp>
#include <strata/core/values.hpp>
#include <strata/factors/pose_graph_io.hpp>

namespace strata {

/// Chordal initial guess for every pose connected to `anchor`, which keeps `anchor_pose`.
Values chordalInitialization(const PoseGraphFile& file, Key anchor, const Values& anchor_pose,
                             const LinearSolverParams& solver = {});

}  // namespace strata
