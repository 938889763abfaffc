#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <strata/factors/triangulation.hpp>

namespace strata {

std::string toString(TriangulationStatus s) {
  switch (s) {
    case TriangulationStatus::kOk: return "ok";
    case TriangulationStatus::kTooFewViews: return "too few views";
    case TriangulationStatus::kLowParallax: return "low parallax";
    case TriangulationStatus::kIllConditioned: return "ill-conditioned";
    case TriangulationStatus::kBehindCamera: return "behind camera";
    case TriangulationStatus::kNotConverged: return "not converged";
    case TriangulationStatus::kInconsistent: return "inconsistent bearings";
  }
  return "?";
}

namespace {

/// Two unit vectors orthogonal to unit b (rows of the 2 × 3 result).
Eigen::Matrix<double, 2, 3> tangentBasis(const Vector3& b) {
  const Vector3 a = std::abs(b.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY();
  const Vector3 e1 = b.cross(a).normalized();
  const Vector3 e2 = b.cross(e1);
  Eigen::Matrix<double, 2, 3> B;
  B.row(0) = e1.transpose();
  B.row(1) = e2.transpose();
  return B;
}

double maxParallax(const std::vector<BearingObservation>& views, const Vector3& p) {
  double best = 0.0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Vector3 ri = (p - views[i].T_W_C.translation()).normalized();
    for (std::size_t j = i + 1; j < views.size(); ++j) {
      const Vector3 rj = (p - views[j].T_W_C.translation()).normalized();
      best = std::max(best, std::atan2(ri.cross(rj).norm(), ri.dot(rj)));
    }
  }
  return best;
}

}  // namespace

TriangulationResult triangulate(const std::vector<BearingObservation>& views, const TriangulationParams& params) {
  TriangulationResult res;
  if (views.size() < 2) return res;

  // DLT normal equations: Σ Mᵢᵀ Mᵢ p = Σ Mᵢᵀ Mᵢ tᵢ with Mᵢ = [bᵢ]× R_WCᵢᵀ (rank 2 per view).
  Matrix3 N = Matrix3::Zero();
  Vector3 y = Vector3::Zero();
  std::vector<Vector3> bearings;
  bearings.reserve(views.size());
  for (const auto& v : views) {
    const Vector3 b = v.bearing_C.normalized();
    bearings.push_back(b);
    const Matrix3 M = hat3(b) * v.T_W_C.rotation().matrix().transpose();
    const Matrix3 MtM = M.transpose() * M;
    N += MtM;
    y += MtM * v.T_W_C.translation();
  }
  Eigen::SelfAdjointEigenSolver<Matrix3> eig(N);
  const double lmin = eig.eigenvalues()(0), lmax = eig.eigenvalues()(2);
  res.condition = lmin > 0.0 ? lmax / lmin : INFINITY;
  if (!(lmin > 0.0) || res.condition > params.max_condition) {
    res.status = TriangulationStatus::kIllConditioned;
    return res;
  }
  Vector3 p = N.ldlt().solve(y);

  // Gauss-Newton on r_i = B_i · u(R_iᵀ(p − t_i)), u(q) = q/‖q‖, ∂u/∂q = (I − u uᵀ)/‖q‖.
  bool converged = false;
  for (int it = 0; it < params.max_iterations; ++it) {
    Matrix3 H = Matrix3::Zero();
    Vector3 g = Vector3::Zero();
    for (std::size_t i = 0; i < views.size(); ++i) {
      const Matrix3 Rt = views[i].T_W_C.rotation().matrix().transpose();
      const Vector3 q = Rt * (p - views[i].T_W_C.translation());
      const double n = q.norm();
      if (!(n > 0.0)) break;
      const Vector3 u = q / n;
      const auto B = tangentBasis(bearings[i]);
      const Eigen::Vector2d r = B * u;
      const Eigen::Matrix<double, 2, 3> J = B * ((Matrix3::Identity() - u * u.transpose()) / n) * Rt;
      H += J.transpose() * J;
      g += J.transpose() * r;
    }
    const Vector3 dp = -H.ldlt().solve(g);
    if (!dp.allFinite()) break;
    p += dp;
    res.iterations = it + 1;
    if (dp.norm() <= 1e-9 * (1.0 + p.norm())) {
      converged = true;
      break;
    }
  }
  res.point_W = p;
  if (!converged || !p.allFinite()) {
    res.status = TriangulationStatus::kNotConverged;
    return res;
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Vector3 q = views[i].T_W_C.rotation().inverse() * (p - views[i].T_W_C.translation());
    const double c = q.normalized().dot(bearings[i]);
    const double angle = std::atan2(q.normalized().cross(bearings[i]).norm(), c);
    res.max_angular_error = std::max(res.max_angular_error, angle);
    // A point on the ray behind the camera fits the DLT equally well: the sign is the test.
    if (c <= 0.0) {
      res.status = TriangulationStatus::kBehindCamera;
      return res;
    }
  }
  res.parallax = maxParallax(views, p);
  if (res.parallax < params.min_parallax) {
    res.status = TriangulationStatus::kLowParallax;
    return res;
  }
  if (res.max_angular_error > params.max_angular_error) {
    res.status = TriangulationStatus::kInconsistent;
    return res;
  }
  res.status = TriangulationStatus::kOk;
  return res;
}

}  // namespace strata
