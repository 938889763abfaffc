// Putting every sensor on the IMU clock (the time server of the target drones).
//  - Camera frames are triggered at a fixed rate starting on a PPS edge; the camera stamps them with
//    its own, jittery clock. The IMU-time stamp of frame k is pps + n_k / rate, where the trigger
//    count n_k advances by round(Δc / period) between frames (Δc the camera-clock increment), so
//    jitter below half a period vanishes and dropped frames are counted.
//  - A constant offset between two streams by cross-correlating angular-rate magnitudes (IMU gyro vs
//    a rotation-only visual estimate); cf. Kelly & Sukhatme, "A general framework for temporal
//    calibration of multiple proprioceptive and exteroceptive sensors", ISER 2010.
//  - Rejection of stamps that break monotonicity: keep the longest strictly increasing subsequence,
//    so one stamp glitched forward does not throw away all the good stamps after it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::datasets {

struct TriggeredFrames {
  std::vector<std::int64_t> t_ns;            ///< IMU-clock stamps, one per input frame
  std::vector<std::int64_t> trigger_index;   ///< n_k, 0 for the first frame
  std::size_t dropped = 0;                   ///< trigger pulses without a frame
};

/// `camera_clock_ns` are the camera's own stamps of consecutive frames; the first frame was triggered
/// on the PPS edge at `pps_imu_ns` (IMU time). InputError naming the frame when an increment is not
/// within `tolerance` periods of a whole number ≥ 1 (a duplicate, reordered or corrupt stamp).
TriggeredFrames cameraStampsOnImuClock(const std::vector<std::int64_t>& camera_clock_ns, std::int64_t pps_imu_ns,
                                       double rate_hz, double tolerance = 0.25);

/// Stamps pps + n / rate for known trigger counts n (strictly increasing).
std::vector<std::int64_t> triggerStamps(std::int64_t pps_imu_ns, double rate_hz, const std::vector<std::int64_t>& trigger_index);

/// A scalar signal sampled at strictly increasing stamps.
struct SampledSignal {
  std::vector<std::int64_t> t_ns;
  std::vector<double> value;
};
SampledSignal gyroRateMagnitude(const std::vector<ImuSample>& imu);
/// |Log(R_kᵀ R_{k+1})| / Δt at the midpoint stamps of an orientation track.
SampledSignal rotationRateMagnitude(const Trajectory& orientations);

struct TimeOffset {
  std::int64_t offset_ns = 0;  ///< t_reference = t_other + offset_ns
  double correlation = 0.0;    ///< Pearson correlation at the peak
};

/// Maximises the normalised cross-correlation of the two signals (resampled at `resolution_ns`) over
/// offsets in [−max_offset_ns, max_offset_ns], refined by a parabola through the peak.
/// InputError when the signals overlap for less than 1 s at some offset or are constant.
TimeOffset estimateTimeOffset(const SampledSignal& reference, const SampledSignal& other, std::int64_t max_offset_ns,
                              std::int64_t resolution_ns = 1000000);

struct MonotonicFilter {
  std::vector<std::size_t> kept;      ///< indices, increasing, stamps strictly increasing
  std::vector<std::size_t> rejected;  ///< the others
};
MonotonicFilter rejectNonMonotonic(const std::vector<std::int64_t>& stamps);

}  // namespace strata::datasets
