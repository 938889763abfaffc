// On-manifold IMU preintegration (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", TRO 2017): the relative motion deltas
//   ΔR_ij = Π_k Exp(ω̂_k dt_k),  Δv_ij = Σ_k ΔR_ik â_k dt_k,  Δp_ij = Σ_k Δv_ik dt_k + ½ ΔR_ik â_k dt_k²
// (ω̂ = ω − b_g, â = a − b_a, in the body frame), which do not depend on the state at i.
//
// Alongside the deltas it propagates, sample by sample,
//  - the 9×9 covariance of the delta errors [δφ; δp; δv] (Forster eq. 62, reordered to the GTSAM
//    NavState order rotation, position, velocity used by ImuFactor's residual), and
//  - the first-order Jacobians of the deltas w.r.t. the bias (Forster Appendix B), so that a bias
//    change δb is applied as ΔR(b) = ΔR·Exp(∂ΔR/∂b_g δb_g), Δv(b) = Δv + ∂Δv/∂b δb, ... without
//    re-integration; above ImuParams' thresholds, `reintegrate` starts over from the stored samples.
#pragma once

#include <cstdint>
#include <vector>

#include <strata/core/so3.hpp>
#include <strata/factors/imu_bias.hpp>
#include <strata/factors/imu_params.hpp>

namespace strata {

using Matrix9 = Eigen::Matrix<double, 9, 9>;

/// Preintegrated deltas after a bias correction.
struct ImuDeltas {
  SO3 R;
  Vector3 p = Vector3::Zero();
  Vector3 v = Vector3::Zero();
};

class ImuPreintegrator {
 public:
  /// `bias_hat`: the bias estimate the raw samples are corrected with while integrating.
  explicit ImuPreintegrator(const ImuParams& params, const ImuBias& bias_hat = ImuBias::Zero());

  /// Adds one raw sample (sensor frame), held over `dt` seconds. Throws InputError when a value is
  /// NaN / Inf or dt ≤ 0; the stream-level `integrateImuInterval` names the sample's time.
  void integrateMeasurement(const Vector3& gyro, const Vector3& accel, double dt);

  /// Starts over at zero deltas with a new bias estimate (and no stored samples).
  void reset(const ImuBias& bias_hat);
  /// Re-integrates the stored samples with a new bias estimate.
  void reintegrate(const ImuBias& bias_hat);
  /// True when `bias` is so far from bias_hat that the first-order correction is not trusted.
  bool needsReintegration(const ImuBias& bias) const;

  /// Deltas corrected to first order for `bias`.
  ImuDeltas correctedDeltas(const ImuBias& bias) const;

  double deltaT() const { return delta_t_; }
  SO3 deltaR() const { return SO3(delta_R_); }
  const Vector3& deltaP() const { return delta_p_; }
  const Vector3& deltaV() const { return delta_v_; }
  /// Covariance of [δφ; δp; δv].
  Matrix9 covariance() const;
  const Matrix3& dR_dbg() const { return dR_dbg_; }
  const Matrix3& dP_dbg() const { return dp_dbg_; }
  const Matrix3& dP_dba() const { return dp_dba_; }
  const Matrix3& dV_dbg() const { return dv_dbg_; }
  const Matrix3& dV_dba() const { return dv_dba_; }
  const ImuBias& biasHat() const { return bias_hat_; }
  const ImuParams& params() const { return params_; }
  std::size_t numSamples() const { return samples_.size(); }

 private:
  struct Sample {
    Vector3 gyro, accel;
    double dt;
  };
  void integrate(const Vector3& gyro, const Vector3& accel, double dt);

  ImuParams params_;
  ImuBias bias_hat_;
  // Extrinsic, precomputed: R_B_S and the lever arm p_B_S.
  Matrix3 R_B_S_;
  Vector3 lever_;
  bool rotated_ = false, has_lever_ = false;
  double gyro_var_, accel_var_, integration_var_;  // continuous-time densities squared

  double delta_t_ = 0.0;
  // ΔR as a matrix: every step needs it, and a 3×3 product drifts off SO(3) only by ~1e-16 per step,
  // less than the quaternion round trip would cost. deltaR() projects it.
  Matrix3 delta_R_;
  Vector3 delta_p_, delta_v_;
  // Covariance blocks of [δφ; δp; δv] (the lower ones are transposes): the propagation only forms these.
  Matrix3 cov_rr_, cov_rp_, cov_rv_, cov_pp_, cov_pv_, cov_vv_;
  Matrix3 dR_dbg_, dp_dbg_, dp_dba_, dv_dbg_, dv_dba_;
  std::vector<Sample> samples_;
};

/// One raw IMU sample: time (ns), angular rate (rad/s) and specific force (m/s²) in the sensor frame.
struct ImuSample {
  std::int64_t t_ns = 0;
  Vector3 gyro = Vector3::Zero();
  Vector3 accel = Vector3::Zero();
};

/// How the measurement over an interval between two samples (or a part of one) is taken.
enum class ImuInterpolation {
  /// Sample k held over [t_k, t_k+1) — the model the covariance propagation assumes exactly.
  kZeroOrderHold,
  /// The measurement linearly interpolated at the midpoint of the (partial) interval: second-order
  /// accurate for smooth motion; neighbouring intervals share samples, which the covariance ignores.
  kLinear,
};

/// Integrates `samples` (sorted, strictly increasing) over exactly [t_start_ns, t_end_ns]: the
/// first and last partial intervals, when the ends fall between samples, are integrated for their
/// true length with the measurement interpolated as `mode` says. Throws InputError naming the
/// sample time of a NaN / Inf value, a non-increasing stamp, a gap above params.max_sample_gap_ns,
/// or an interval the stream does not cover.
void integrateImuInterval(const std::vector<ImuSample>& samples, std::int64_t t_start_ns, std::int64_t t_end_ns,
                          ImuPreintegrator& pim, ImuInterpolation mode = ImuInterpolation::kZeroOrderHold);

/// Checks a whole stream once (finite values, strictly increasing stamps, no gaps), naming `stream`
/// and the sample time in the InputError.
void validateImuStream(const std::vector<ImuSample>& samples, const ImuParams& params, const std::string& stream);

}  // namespace strata
