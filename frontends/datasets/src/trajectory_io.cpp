#include <cmath>
#include <cstdio>
#include <fstream>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {

Eigen::Quaterniond checkedQuaternion(double w, double x, double y, double z, const std::string& where) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (!(std::abs(n - 1.0) < 1e-2))
    throwInput("quaternion norm " + std::to_string(n) + " is not 1 (wrong component order?)", where);
  return q.normalized();
}

SE3 checkedRigidTransform(const Eigen::Matrix4d& T, const std::string& what, const std::string& where) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(orth <= kRotationFileTolerance) || R.determinant() < 0.0 ||
      (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throwInput(what + " is not a rigid transform (rotation block |RᵀR − I| = " + std::to_string(orth) + ")",
               where);
  return SE3(T);
}

void requireStrictlyIncreasing(const std::vector<std::int64_t>& stamps, const std::string& stream) {
  for (std::size_t i = 1; i < stamps.size(); ++i)
    if (stamps[i] <= stamps[i - 1])
      throw InputError(std::string(stamps[i] == stamps[i - 1] ? "duplicate" : "out-of-order") + " stamp " +
                       std::to_string(stamps[i]) + " ns after " + std::to_string(stamps[i - 1]) + " ns, stream '" +
                       stream + "' sample " + std::to_string(i));
}

Trajectory readTum(const std::string& path) {
  LineReader reader(path);
  Trajectory out;
  StampOrder order;
  std::string line;
  while (reader.next(line)) {
    const auto f = splitFields(line, false);
    const std::string where = reader.where();
    if (f.size() != 8) throwInput("TUM line needs 8 fields (t x y z qx qy qz qw), got " + std::to_string(f.size()), where);
    StampedPose p;
    p.t_ns = parseSecondsToNs(f[0], where);
    const Vector3 t(parseDouble(f[1], "x", where), parseDouble(f[2], "y", where), parseDouble(f[3], "z", where));
    const auto q = checkedQuaternion(parseDouble(f[7], "qw", where), parseDouble(f[4], "qx", where),
                                     parseDouble(f[5], "qy", where), parseDouble(f[6], "qz", where), where);
    p.T_W_B = SE3(q, t);
    if (order.keep(p.t_ns, where)) out.push_back(p);
  }
  return out;
}

void writeTum(const std::string& path, const Trajectory& trajectory) {
  std::FILE* f = openForWrite(path);
  std::fprintf(f, "# timestamp tx ty tz qx qy qz qw\n");
  for (const auto& p : trajectory) {
    const auto q = p.T_W_B.quaternion();
    const auto& t = p.T_W_B.translation();
    std::fprintf(f, "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", formatNsAsSeconds(p.t_ns).c_str(), t.x(), t.y(), t.z(),
                 q.x(), q.y(), q.z(), q.w());
  }
  closeWritten(f, path);
}

Trajectory readKitti(const std::string& path) {
  LineReader reader(path);
  Trajectory out;
  std::string line;
  while (reader.next(line)) {
    const auto f = splitFields(line, false);
    const std::string where = reader.where();
    if (f.size() != 12) throwInput("KITTI pose line needs 12 numbers, got " + std::to_string(f.size()), where);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) T(i / 4, i % 4) = parseDouble(f[static_cast<std::size_t>(i)], "T" + std::to_string(i / 4) + std::to_string(i % 4), where);
    out.push_back({static_cast<std::int64_t>(out.size()), checkedRigidTransform(T, "pose", where)});
  }
  return out;
}

void writeKitti(const std::string& path, const Trajectory& trajectory) {
  std::FILE* f = openForWrite(path);
  for (const auto& p : trajectory) {
    const Eigen::Matrix4d T = p.T_W_B.matrix();
    for (int i = 0; i < 12; ++i) std::fprintf(f, "%s%.9e", i ? " " : "", T(i / 4, i % 4));
    std::fprintf(f, "\n");
  }
  closeWritten(f, path);
}

}  // namespace strata::datasets
