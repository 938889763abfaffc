#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <strata/frontends/visual/affine_patch.hpp>

namespace strata::visual::detail {

namespace {
using Vector7 = Eigen::Matrix<double, 7, 1>;
using Matrix7 = Eigen::Matrix<double, 7, 7>;

// Bilinear value of a CV_8UC1 image at (u, v); the caller keeps (u, v) one pixel inside.
double bilinear(const cv::Mat& m, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const double a = u - u0, b = v - v0;
  const std::uint8_t* r0 = m.ptr<std::uint8_t>(v0);
  const std::uint8_t* r1 = m.ptr<std::uint8_t>(v0 + 1);
  return (1 - b) * ((1 - a) * r0[u0] + a * r0[u0 + 1]) + b * ((1 - a) * r1[u0] + a * r1[u0 + 1]);
}
bool inside(const cv::Mat& m, double u, double v) {
  return u >= 0.0 && v >= 0.0 && u < m.cols - 1.0 && v < m.rows - 1.0;
}
}  // namespace

Patch samplePatch(const cv::Mat& image, const Eigen::Vector2d& px, int half) {
  Patch p;
  p.half = half;
  // One more row and column on each side, for the central differences.
  const int n = 2 * half + 3;
  std::vector<double> s(static_cast<std::size_t>(n * n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = px.x() + (j - half - 1), v = px.y() + (i - half - 1);
      if (!inside(image, u, v)) return p;
      s[static_cast<std::size_t>(i * n + j)] = bilinear(image, u, v);
    }
  auto at = [&](int i, int j) { return s[static_cast<std::size_t>(i * n + j)]; };
  Matrix7 H = Matrix7::Zero();
  for (int dv = -half; dv <= half; ++dv)
    for (int du = -half; du <= half; ++du) {
      const int i = dv + half + 1, j = du + half + 1;
      const double tu = 0.5 * (at(i, j + 1) - at(i, j - 1)), tv = 0.5 * (at(i + 1, j) - at(i - 1, j));
      Vector7 J;
      J << tu * du, tu * dv, tv * du, tv * dv, tu, tv, 1.0;
      p.values.push_back(static_cast<float>(at(i, j)));
      p.jacobian.push_back(J);
      H += J * J.transpose();
    }
  const Eigen::LDLT<Matrix7> ldlt(H);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-9 * H.trace())) {
    p.jacobian.clear();
    return p;
  }
  p.hessian_inverse = ldlt.solve(Matrix7::Identity());
  return p;
}

AffineFit alignAffine(const Patch& T, const cv::Mat& image, const Eigen::Vector2d& c0,
                      const Eigen::Matrix2d& A0, int iterations, double epsilon_px) {
  AffineFit fit;
  fit.px = c0;
  fit.A = A0;
  if (!T.usable()) return fit;
  double beta = 0.0;
  for (int it = 0; it < iterations; ++it) {
    // Step 1: the image at the current warp, against the template with the current offset.
    Vector7 b = Vector7::Zero();
    double sse = 0.0;
    std::size_t k = 0;
    for (int dv = -T.half; dv <= T.half; ++dv)
      for (int du = -T.half; du <= T.half; ++du, ++k) {
        const Eigen::Vector2d p = fit.px + fit.A * Eigen::Vector2d(du, dv);
        if (!inside(image, p.x(), p.y())) return fit;
        const double e = bilinear(image, p.x(), p.y()) - T.values[k] - beta;
        b += T.jacobian[k] * e;
        sse += e * e;
      }
    fit.rms = std::sqrt(sse / static_cast<double>(T.values.size()));
    // Step 2: the template-side step, and the warp composed with its inverse.
    const Vector7 step = T.hessian_inverse * b;
    Eigen::Matrix2d dA;
    dA << 1.0 + step(0), step(1), step(2), 1.0 + step(3);
    if (!(std::abs(dA.determinant()) > 1e-6)) return fit;
    const Eigen::Matrix2d A = fit.A * dA.inverse();
    const Eigen::Vector2d move = -A * step.segment<2>(4);
    fit.A = A;
    fit.px += move;
    beta += step(6);
    if (!fit.px.allFinite()) return fit;
    if (move.norm() < epsilon_px) {
      fit.converged = true;
      return fit;
    }
  }
  return fit;
}

}  // namespace strata::visual::detail
