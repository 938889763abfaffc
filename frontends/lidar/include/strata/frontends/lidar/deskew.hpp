// Motion compensation of a sweep. With a constant body twist ξ̇ = [ω; v] (per second, in the
// sensor frame, right-perturbation convention) the sensor pose at time τ relative to its pose
// at the scan end t_e is T_e_τ = Exp((τ − t_e)·ξ̇), so a point p_τ measured at τ is, in the end
// frame, p_e = Exp((τ − t_e)·ξ̇)·p_τ.
//
// With a trajectory instead (an IMU propagation of the sensor pose, T_W_L(t) for each point's
// time t), the point is moved through the world: p_e = T_W_L(t_e)⁻¹·T_W_L(τ)·p_τ. This follows
// the motion inside the sweep however it varies, where the constant twist averages it.
#pragma once

#include <cstdint>
#include <functional>

#include <strata/core/se3.hpp>
#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar {

/// The twist that moves T_W_start to T_W_end over `duration_s`: Log(T_W_start⁻¹ T_W_end)/duration.
Vector6 constantVelocityTwist(const SE3& T_W_start, const SE3& T_W_end, double duration_s);

/// All points expressed in the sensor frame at the scan end time (scan.endOffsetNs()). A scan
/// without time offsets is returned unchanged. Throws InputError when the number of offsets does
/// not match the number of points.
PointCloud deskew(const LidarScan& scan, const Vector6& body_twist_per_s);

/// The sensor pose in any fixed frame W at an absolute time (ns).
using PoseAtTime = std::function<SE3(std::int64_t t_ns)>;

/// All points expressed in the sensor frame at the scan end, p_e = T_W_L(t_e)⁻¹·T_W_L(τ)·p_τ with
/// τ = scan.t_ns + offset; `T_W_L_at` is called once per distinct point time (a firing's points
/// share one). Without time offsets the scan is returned unchanged. Throws InputError as above.
PointCloud deskew(const LidarScan& scan, const PoseAtTime& T_W_L_at);

}  // namespace strata::lidar
