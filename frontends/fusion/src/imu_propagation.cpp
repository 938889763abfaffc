#include <algorithm>

#include <strata/frontends/fusion/imu_propagation.hpp>

namespace strata::fusion {

SE3 ImuTrack::poseAt(std::int64_t t) const {
  if (t <= t_ns.front()) return states.front().pose;
  if (t >= t_ns.back()) return states.back().pose;
  const std::size_t j =
      static_cast<std::size_t>(std::upper_bound(t_ns.begin(), t_ns.end(), t) - t_ns.begin());
  const double u = static_cast<double>(t - t_ns[j - 1]) / static_cast<double>(t_ns[j] - t_ns[j - 1]);
  return interpolate(states[j - 1].pose, states[j].pose, u);
}

ImuTrack propagateImu(const std::vector<ImuSample>& samples, std::int64_t t_from, std::int64_t t_to,
                      const NavState& start, ImuPreintegrator& pim) {
  ImuTrack track;
  track.t_ns.push_back(t_from);
  track.states.push_back(start);
  auto it = std::upper_bound(samples.begin(), samples.end(), t_from,
                             [](std::int64_t t, const ImuSample& s) { return t < s.t_ns; });
  std::int64_t a = t_from;
  for (;; ++it) {
    const std::int64_t b = (it == samples.end() || it->t_ns >= t_to) ? t_to : it->t_ns;
    integrateImuInterval(samples, a, b, pim);
    track.t_ns.push_back(b);
    track.states.push_back(predictNavState(start, pim, pim.biasHat()));
    if (b == t_to) break;
    a = b;
  }
  return track;
}

std::int64_t largestSampleGap(const std::vector<ImuSample>& samples, std::int64_t t_from, std::int64_t t_to) {
  std::int64_t gap = 0;
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (samples[i].t_ns > t_from && samples[i - 1].t_ns < t_to)
      gap = std::max(gap, samples[i].t_ns - samples[i - 1].t_ns);
  return gap;
}

}  // namespace strata::fusion
