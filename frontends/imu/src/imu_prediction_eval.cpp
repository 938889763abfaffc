#include <algorithm>
#include <cmath>
#include <strata/core/errors.hpp>
#include <strata/core/statistics.hpp>
#include <strata/frontends/imu/imu_prediction_eval.hpp>

namespace strata::imu {

PredictionErrorStats evaluateImuPrediction(const std::vector<ImuSample>& imu, const datasets::GroundTruth& gt,
                                           const ImuParams& params, std::int64_t horizon_ns,
                                           ImuInterpolation mode) {
  if (!gt.has_velocity || !gt.has_bias)
    throw InputError("the IMU prediction needs ground truth with velocity and bias (17 columns)");
  if (imu.empty()) throw InputError("no IMU samples");
  validateImuStream(imu, params, "imu");
  PredictionErrorStats out;
  const auto& s = gt.states;
  constexpr std::int64_t kTolerance = 10'000'000;
  std::size_t j = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::int64_t target = s[i].t_ns + horizon_ns;
    while (j + 1 < s.size() && std::llabs(s[j + 1].t_ns - target) <= std::llabs(s[j].t_ns - target)) ++j;
    if (std::llabs(s[j].t_ns - target) > kTolerance || j <= i) continue;
    if (s[i].t_ns < imu.front().t_ns || s[j].t_ns > imu.back().t_ns) continue;
    ImuPreintegrator pim(params, s[i].bias);
    integrateImuInterval(imu, s[i].t_ns, s[j].t_ns, pim, mode);
    const NavState predicted = predictNavState(s[i].state, pim, s[i].bias);
    const NavState& truth = s[j].state;
    out.rot_deg.push_back(predicted.pose.rotation().localCoordinates(truth.pose.rotation()).norm() * 180.0 / M_PI);
    out.pos_m.push_back((predicted.pose.translation() - truth.pose.translation()).norm());
  }
  out.count = out.rot_deg.size();
  if (out.count == 0) throw InputError("no ground-truth time has a state one horizon later inside the IMU span");
  out.rot_median_deg = quantile(out.rot_deg, 0.5);
  out.rot_p95_deg = quantile(out.rot_deg, 0.95);
  out.pos_median_m = quantile(out.pos_m, 0.5);
  out.pos_p95_m = quantile(out.pos_m, 0.95);
  return out;
}

}  // namespace strata::imu
