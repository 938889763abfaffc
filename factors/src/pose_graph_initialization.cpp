#include <Eigen/SVD>
#include <strata/core/errors.hpp>
#include <strata/core/factor.hpp>
#include <strata/factors/pose_graph_initialization.hpp>

namespace strata {

namespace {

/// r_j − Mᵀ r_i for rows r of R (as columns): the chordal rotation constraint R_j = R_i M.
template <int N>
class ChordalRowFactor final : public NoiseModelFactor<N, Eigen::Matrix<double, N, 1>, Eigen::Matrix<double, N, 1>> {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Base = NoiseModelFactor<N, Vec, Vec>;

 public:
  ChordalRowFactor(Key i, Key j, const Eigen::Matrix<double, N, N>& M, double weight)
      : Base(NoiseModel::isotropic(N, 1.0 / std::sqrt(weight)), {i, j}), Mt_(M.transpose()) {}
  typename Base::Residual evaluate(const Vec& ri, const Vec& rj, typename Base::template Jacobian<Vec>* Hi,
                                   typename Base::template Jacobian<Vec>* Hj) const override {
    if (Hi) *Hi = -Mt_;
    if (Hj) Hj->setIdentity();
    return rj - Mt_ * ri;
  }

 private:
  Eigen::Matrix<double, N, N> Mt_;
};

/// R_iᵀ(t_j − t_i) − t_ij with R_i known: the relative translation in frame i.
template <int N>
class RelativeTranslationFactor final
    : public NoiseModelFactor<N, Eigen::Matrix<double, N, 1>, Eigen::Matrix<double, N, 1>> {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Base = NoiseModelFactor<N, Vec, Vec>;

 public:
  RelativeTranslationFactor(Key i, Key j, const Eigen::Matrix<double, N, N>& Ri, const Vec& tij,
                            const Eigen::Matrix<double, N, N>& info)
      : Base(NoiseModel::information(info), {i, j}), Rit_(Ri.transpose()), tij_(tij) {}
  typename Base::Residual evaluate(const Vec& ti, const Vec& tj, typename Base::template Jacobian<Vec>* Hi,
                                   typename Base::template Jacobian<Vec>* Hj) const override {
    if (Hi) *Hi = -Rit_;
    if (Hj) *Hj = Rit_;
    return Rit_ * (tj - ti) - tij_;
  }

 private:
  Eigen::Matrix<double, N, N> Rit_;
  Vec tij_;
};

/// Solves the linear least-squares problems of `graph` (constant Jacobians) for several sets of
/// fixed values at once: one factorisation, one solve per set. Unknowns start at zero.
std::vector<Values> solveLinear(const FactorGraph& graph, const std::vector<Values>& sets, Key anchor,
                                const LinearSolverParams& params) {
  BlockLinearSystem sys(graph, sets.front(), {anchor}, params);
  std::vector<Eigen::VectorXd> grads;
  for (const Values& v : sets) {
    sys.linearize(v);
    grads.push_back(sys.gradient());
  }
  if (!sys.factorize()) sys.throwUnderconstrained("chordal initialisation");
  std::vector<Values> out;
  for (std::size_t m = 0; m < sets.size(); ++m) {
    Values v = sets[m];
    sys.retract(v, sys.solve(-grads[m]));
    out.push_back(std::move(v));
  }
  return out;
}

double rotationWeight(const Eigen::MatrixXd& info_rot) { return std::max(info_rot.trace() / info_rot.rows(), 1e-12); }

Values initialize3d(const PoseGraphFile& f, Key anchor, const SE3& anchor_pose, const LinearSolverParams& params) {
  const std::vector<Key> keys = f.poseKeys();
  FactorGraph rot;
  for (const auto& e : f.edges3)
    rot.emplace<ChordalRowFactor<3>>(X(e.from), X(e.to), e.measured.rotation().matrix(),
                                     rotationWeight(e.information.topLeftCorner<3, 3>()));
  const Matrix3 R0 = anchor_pose.rotation().matrix();
  std::vector<Values> rows(3);
  for (int m = 0; m < 3; ++m)
    for (Key k : keys) rows[m].insert(k, k == anchor ? Vector3(R0.row(m).transpose()) : Vector3::Zero());
  rows = solveLinear(rot, rows, anchor, params);
  Values rotations;
  for (Key k : keys) {
    Matrix3 M;
    for (int m = 0; m < 3; ++m) M.row(m) = rows[m].at<Vector3>(k).transpose();
    // Nearest rotation in the Frobenius norm: U diag(1, 1, det(UVᵀ)) Vᵀ.
    Eigen::JacobiSVD<Matrix3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Matrix3 S = Matrix3::Identity();
    S(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    rotations.insert(k, SO3(Matrix3(svd.matrixU() * S * svd.matrixV().transpose())));
  }
  FactorGraph trans;
  for (const auto& e : f.edges3)
    trans.emplace<RelativeTranslationFactor<3>>(X(e.from), X(e.to), rotations.at<SO3>(X(e.from)).matrix(),
                                                e.measured.translation(), e.information.bottomRightCorner<3, 3>());
  Values t0;
  for (Key k : keys) t0.insert(k, k == anchor ? anchor_pose.translation() : Vector3::Zero());
  const Values t = solveLinear(trans, {t0}, anchor, params).front();
  Values out;
  for (Key k : keys) out.insert(k, SE3(rotations.at<SO3>(k), t.at<Vector3>(k)));
  return out;
}

Values initialize2d(const PoseGraphFile& f, Key anchor, const SE2& anchor_pose, const LinearSolverParams& params) {
  using Vec2 = Eigen::Vector2d;
  const std::vector<Key> keys = f.poseKeys();
  FactorGraph rot;
  for (const auto& e : f.edges2) {
    // z = (cos θ, sin θ), the first column of R, obeys z_j = R(θ_ij) z_i: the row factor with
    // Mᵀ = R(θ_ij).
    rot.emplace<ChordalRowFactor<2>>(X(e.from), X(e.to), e.measured.rotation().matrix().transpose(),
                                     std::max(e.information(2, 2), 1e-12));
  }
  Values z0;
  for (Key k : keys) z0.insert(k, k == anchor ? Vec2(anchor_pose.rotation().cos(), anchor_pose.rotation().sin()) : Vec2::Zero());
  const Values z = solveLinear(rot, {z0}, anchor, params).front();
  Values rotations;
  for (Key k : keys) {
    const Vec2 c = z.at<Vec2>(k);
    rotations.insert(k, SE2(0.0, 0.0, std::atan2(c.y(), c.x())));
  }
  FactorGraph trans;
  for (const auto& e : f.edges2)
    trans.emplace<RelativeTranslationFactor<2>>(X(e.from), X(e.to), rotations.at<SE2>(X(e.from)).rotation().matrix(),
                                                e.measured.translation(), e.information.topLeftCorner<2, 2>());
  Values t0;
  for (Key k : keys) t0.insert(k, k == anchor ? anchor_pose.translation() : Vec2::Zero());
  const Values t = solveLinear(trans, {t0}, anchor, params).front();
  Values out;
  for (Key k : keys) out.insert(k, SE2(rotations.at<SE2>(k).rotation(), t.at<Vec2>(k)));
  return out;
}

}  // namespace

Values chordalInitialization(const PoseGraphFile& file, Key anchor, const Values& anchor_pose,
                             const LinearSolverParams& solver) {
  const std::vector<Key> lost = file.unreachableFrom(anchor);
  if (!lost.empty())
    throw UnderconstrainedError("chordal initialisation: pose " + keyName(lost.front()) + " (and " +
                                    std::to_string(lost.size() - 1) + " more) not connected to " + keyName(anchor),
                                lost);
  return file.is3d ? initialize3d(file, anchor, anchor_pose.at<SE3>(anchor), solver)
                   : initialize2d(file, anchor, anchor_pose.at<SE2>(anchor), solver);
}

}  // namespace strata
