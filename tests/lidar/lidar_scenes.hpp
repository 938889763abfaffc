// The LiDAR tests' and benchmark's scenes and scanner, built from the simulator's world
// (datasets/sim: Scene, its ray caster, the spinning-LiDAR model): one synthetic world for the
// simulator, the tests and the benchmark. Only the dimensions and the motion model live here.
#pragma once

#include <random>

#include <strata/core/se3.hpp>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/lidar/lidar_scan.hpp>

namespace strata::lidar::scenes {

namespace sim = datasets::sim;
using sim::Scene;

/// A box room: six walls.
inline Scene boxRoom() { return sim::boxScene({-6, -4, -1.5}, {5, 3.5, 1.7}); }
/// A corridor along x whose ends lie far beyond the sensor range: floor, ceiling, two walls.
inline Scene corridor() { return sim::boxScene({-1000, -1.1, -1.2}, {1000, 1.0, 1.4}); }
/// An elevator shaft: four vertical walls, open far above and below the sensor.
inline Scene elevatorShaft() { return sim::boxScene({-1.2, -1.0, -1000}, {1.1, 1.3, 1000}); }
/// One horizontal plane below the sensor (the other walls far beyond the sensor range).
inline Scene groundPlane() { return sim::boxScene({-1000, -1000, -1.5}, {1000, 1000, 1000}); }

/// The tests' scanner: 16 beams over ±15°, 0.5° columns, 10 Hz, 50 m, no minimum range or noise.
inline sim::LidarConfig scanner() {
  sim::LidarConfig c;
  c.horizontal_resolution_deg = 0.5;
  c.min_range_m = 0.0;
  c.max_range_m = 50.0;
  c.range_noise_sigma_m = 0.0;
  return c;
}

/// A sweep by a sensor moving with the constant body twist ξ̇ and at T_W_end at the sweep's end:
/// T_W(τ) = T_W_end·Exp((τ − sweep)·ξ̇), τ from the sweep start (deskew.hpp's model).
inline LidarScan scanMoving(const Scene& scene, const SE3& T_W_end, const Vector6& twist,
                            const sim::LidarConfig& c, std::mt19937_64& rng) {
  const double sweep = 1.0 / c.rate_hz;
  return sim::simulateLidarSweep(
      scene, [&](double tau) { return T_W_end * SE3::exp((tau - sweep) * twist); }, c, 0, rng);
}
/// A sweep from a static pose.
inline LidarScan scan(const Scene& scene, const SE3& T_W_L, const sim::LidarConfig& c, std::mt19937_64& rng) {
  return scanMoving(scene, T_W_L, Vector6::Zero(), c, rng);
}

}  // namespace strata::lidar::scenes
