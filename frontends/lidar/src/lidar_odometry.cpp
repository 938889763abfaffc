#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include <strata/core/errors.hpp>
#include <strata/frontends/lidar/deskew.hpp>
#include <strata/frontends/lidar/lidar_odometry.hpp>
#include <strata/frontends/lidar/scan_to_map.hpp>

namespace strata::lidar {

std::vector<Vector6> degenerateDirections(const LidarOdometryResult& result) {
  const DegeneracyReport& d = result.registration.degeneracy;
  std::vector<Vector6> out = d.degenerate_directions;
  if (d.localizability)
    out.insert(out.end(), d.localizability->non_localizable_directions.begin(),
               d.localizability->non_localizable_directions.end());
  return out;
}

bool translationDegenerateAlong(const LidarOdometryResult& result, const Vector3& axis_map,
                                double max_angle_deg) {
  const Vector3 axis_sensor = result.T_map_sensor.rotation().inverse() * axis_map.normalized();
  const double min_cos = std::cos(max_angle_deg * M_PI / 180.0);
  for (const Vector6& v : degenerateDirections(result)) {
    if (v.tail<3>().norm() < 0.9) continue;  // mostly rotation
    if (std::abs(axis_sensor.dot(v.tail<3>().normalized())) >= min_cos) return true;
  }
  return false;
}

LidarOdometry::LidarOdometry(const LidarOdometryParams& params) : params_(params), map_(params.map) {}

LidarOdometryResult LidarOdometry::process(const LidarScan& scan,
                                           const std::optional<Vector6>& body_twist_per_s) {
  const auto t0 = std::chrono::steady_clock::now();
  LidarOdometryResult out;
  out.index = static_cast<int>(poses_.size());
  out.t_ns = scan.t_ns + scan.endOffsetNs();
  if (!stamps_.empty() && out.t_ns <= stamps_.back())
    throw InputError("LidarOdometry: scan end time " + std::to_string(out.t_ns) +
                     " ns is not after the previous " + std::to_string(stamps_.back()) + " ns");
  out.raw_points = static_cast<int>(scan.points.size());

  // Constant velocity from the last two poses predicts both the sweep's motion and the pose.
  Vector6 twist = Vector6::Zero();
  SE3 predicted;
  if (body_twist_per_s) {
    if (!body_twist_per_s->allFinite())
      throw InputError("LidarOdometry: non-finite predicted twist, scan at " + std::to_string(scan.t_ns) +
                       " ns");
    twist = *body_twist_per_s;
  } else if (poses_.size() >= 2) {
    const double dt = 1e-9 * static_cast<double>(stamps_.back() - stamps_[stamps_.size() - 2]);
    twist = constantVelocityTwist(poses_[poses_.size() - 2], poses_.back(), dt);
  }
  if (!poses_.empty())
    predicted = poses_.back() * SE3::exp(twist * (1e-9 * static_cast<double>(out.t_ns - stamps_.back())));
  const PointCloud deskewed = params_.deskew ? deskew(scan, twist) : scan.points;
  const PointCloud source =
      prepareScan(deskewed, params_.min_range_m, params_.max_range_m, params_.scan_voxel_m,
                  params_.min_scan_points, params_.min_scan_voxel_m);
  out.registered_points = static_cast<int>(source.size());

  if (map_.empty()) {
    out.first = true;
    out.T_map_sensor = predicted;
  } else {
    RegistrationParams rp = params_.registration;
    rp.keep_correspondences =
        rp.keep_correspondences || params_.point_factors || params_.min_aligned_fraction > 0.0;
    out.registration = registerToMap(source, map_, predicted, rp);
    out.T_map_sensor = out.registration.T_map_source;
    if (params_.min_aligned_fraction > 0.0)
      addInlierLocalizability(out.registration.degeneracy, source, out.registration, SE3(),
                              out.registration.T_map_source.rotation(), params_.min_aligned_fraction);
    Matrix6 info = out.registration.hessian;
    info.diagonal().array() +=
        params_.information_ridge * std::max(1.0, out.registration.degeneracy.eigenvalues(5));
    out.pose_factor =
        std::make_shared<PriorFactor<SE3>>(X(out.index), out.T_map_sensor, NoiseModel::information(info));
    if (params_.point_factors) {
      const NoiseModel noise = NoiseModel::isotropic(1, rp.sigma_m).robust(rp.kernel);
      for (const Correspondence& c : out.registration.inliers)
        out.point_factors.push_back(
            std::make_shared<PointToPlaneFactor>(X(out.index), source[c.source_index], c.plane, noise));
    }
  }

  extendMap(map_, source, out.T_map_sensor);
  poses_.push_back(out.T_map_sensor);
  stamps_.push_back(out.t_ns);
  out.time_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace strata::lidar
