// Stamped poses and the plain trajectory file formats: TUM (`t x y z qx qy qz qw`, seconds) and
// KITTI odometry poses (the top 3×4 block of T_W_B, row-major, 12 numbers a line, no stamps).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <strata/core/se3.hpp>
#include <strata/frontends/datasets/sensor_types.hpp>

namespace strata::datasets {

/// A quaternion read from a file: normalised, or InputError when its norm is far from 1 (a file
/// with the components in another order, or a zero quaternion).
Eigen::Quaterniond checkedQuaternion(double w, double x, double y, double z, const std::string& where);

/// Largest |RᵀR − I| (Frobenius) accepted for a rotation read from a file (sensor.yaml T_BS, KITTI
/// poses, simulator configs): files print 4 to 17 digits; a wrong layout or a non-rotation is far off.
inline constexpr double kRotationFileTolerance = 1e-3;
/// A 4×4 transform read from a file as SE3 (re-orthonormalised), or InputError naming `where`
/// (prefixed with `what`) unless its rotation block is a proper rotation within
/// kRotationFileTolerance and its last row is [0 0 0 1].
SE3 checkedRigidTransform(const Eigen::Matrix4d& T, const std::string& what, const std::string& where);

/// TUM: stamps in time order; a repeated stamp keeps the first row (a warning), a stamp going
/// backwards is an InputError naming the line (StampOrder, text_parsing.hpp).
Trajectory readTum(const std::string& path);
void writeTum(const std::string& path, const Trajectory& trajectory);

/// KITTI: poses get t_ns = index (frames are associated by index).
Trajectory readKitti(const std::string& path);
void writeKitti(const std::string& path, const Trajectory& trajectory);

/// Throws InputError unless stamps are strictly increasing; `stream` names the source.
void requireStrictlyIncreasing(const std::vector<std::int64_t>& stamps, const std::string& stream);

}  // namespace strata::datasets
