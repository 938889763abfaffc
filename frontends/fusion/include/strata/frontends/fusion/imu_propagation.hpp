// The IMU propagation between two estimator states: the preintegrated measurement for the
// ImuFactor and, from the same samples, the predicted state at every sample time, so that a LiDAR
// sweep can be deskewed with the pose at each point's own time (not a constant twist).
#pragma once

#include <cstdint>
#include <vector>

#include <strata/factors/imu_nav_state.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata::fusion {

/// Predicted states at increasing times (the first at the propagation start).
struct ImuTrack {
  std::vector<std::int64_t> t_ns;
  std::vector<NavState> states;

  /// T_W_B at t: geodesic interpolation between the neighbouring states, the end state held
  /// outside the track (points of a sweep that started before the previous state are rare and
  /// within one IMU period). The track must not be empty.
  SE3 poseAt(std::int64_t t) const;
  const NavState& back() const { return states.back(); }
};

/// Integrates `samples` (sorted, strictly increasing, covering [t_from, t_to]) into `pim` (whose
/// bias estimate is the one used) from `start`, and returns the predicted state at t_from, at
/// every sample time inside (t_from, t_to) and at t_to. Throws InputError as integrateImuInterval.
ImuTrack propagateImu(const std::vector<ImuSample>& samples, std::int64_t t_from, std::int64_t t_to,
                      const NavState& start, ImuPreintegrator& pim);

/// The largest interval between consecutive samples that overlaps [t_from, t_to] (ns; 0 when
/// fewer than two samples).
std::int64_t largestSampleGap(const std::vector<ImuSample>& samples, std::int64_t t_from, std::int64_t t_to);

}  // namespace strata::fusion
