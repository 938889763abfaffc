// Sample-by-sample propagation of the preintegrated deltas, their covariance and bias Jacobians.
// References: Forster et al., TRO 2017, eqs. 38 (deltas), 62–63 (covariance), Appendix B (bias
// Jacobians); the lever-arm correction follows GTSAM's PreintegrationBase::correctMeasurementsBySensorPose.
#include <algorithm>
#include <cmath>
#include <string>
#include <strata/core/errors.hpp>
#include <strata/factors/imu_preintegrator.hpp>

namespace strata {

ImuPreintegrator::ImuPreintegrator(const ImuParams& params, const ImuBias& bias_hat) : params_(params) {
  params_.validate();
  R_B_S_ = params_.T_B_S.rotation().matrix();
  lever_ = params_.T_B_S.translation();
  rotated_ = !R_B_S_.isIdentity(0.0);
  has_lever_ = !lever_.isZero(0.0);
  gyro_var_ = params_.gyro_noise_density * params_.gyro_noise_density;
  accel_var_ = params_.accel_noise_density * params_.accel_noise_density;
  integration_var_ = params_.integration_noise_density * params_.integration_noise_density;
  reset(bias_hat);
}

void ImuPreintegrator::reset(const ImuBias& bias_hat) {
  if (!bias_hat.allFinite()) throw InputError("ImuPreintegrator: bias estimate is not finite");
  bias_hat_ = bias_hat;
  delta_t_ = 0.0;
  delta_R_.setIdentity();
  delta_p_.setZero();
  delta_v_.setZero();
  cov_rr_.setZero();
  cov_rp_.setZero();
  cov_rv_.setZero();
  cov_pp_.setZero();
  cov_pv_.setZero();
  cov_vv_.setZero();
  dR_dbg_.setZero();
  dp_dbg_.setZero();
  dp_dba_.setZero();
  dv_dbg_.setZero();
  dv_dba_.setZero();
  samples_.clear();
}

void ImuPreintegrator::reintegrate(const ImuBias& bias_hat) {
  std::vector<Sample> samples;
  samples.swap(samples_);
  reset(bias_hat);
  samples_.reserve(samples.size());
  for (const Sample& s : samples) integrateMeasurement(s.gyro, s.accel, s.dt);
}

bool ImuPreintegrator::needsReintegration(const ImuBias& bias) const {
  const ImuBias d = bias - bias_hat_;
  return d.head<3>().norm() > params_.reintegration_gyro_bias || d.tail<3>().norm() > params_.reintegration_accel_bias;
}

Matrix9 ImuPreintegrator::covariance() const {
  Matrix9 c;
  c << cov_rr_, cov_rp_, cov_rv_, cov_rp_.transpose(), cov_pp_, cov_pv_, cov_rv_.transpose(), cov_pv_.transpose(), cov_vv_;
  return c;
}

ImuDeltas ImuPreintegrator::correctedDeltas(const ImuBias& bias) const {
  const ImuBias d = bias - bias_hat_;
  const Vector3 dbg = d.head<3>(), dba = d.tail<3>();
  ImuDeltas out;
  out.R = deltaR() * SO3::exp(dR_dbg_ * dbg);
  out.p = delta_p_ + dp_dbg_ * dbg + dp_dba_ * dba;
  out.v = delta_v_ + dv_dbg_ * dbg + dv_dba_ * dba;
  return out;
}

void ImuPreintegrator::integrateMeasurement(const Vector3& gyro, const Vector3& accel, double dt) {
  if (!(gyro.allFinite() && accel.allFinite() && std::isfinite(dt) && dt > 0.0))
    throw InputError("ImuPreintegrator: sample " + std::string(!(std::isfinite(dt) && dt > 0.0) ? "interval dt" : "value") +
                     " is not finite / positive (dt = " + std::to_string(dt) + " s)");
  samples_.push_back({gyro, accel, dt});
  integrate(gyro, accel, dt);
}

namespace {
/// Exp(θ)ᵀ and Jr(θ) from one sincos of θ/2 (sin θ = 2 s c, 1 − cos θ = 2 s²):
///   Exp(θ)ᵀ = I − (sin θ/θ) W + ((1 − cos θ)/θ²) W²,  Jr(θ) = I − ((1 − cos θ)/θ²) W + ((θ − sin θ)/θ³) W²,
/// W = [θ]×, W² = θθᵀ − θ² I; separate SO3::exp / rightJacobian / matrix() calls would repeat the
/// trigonometry three times.
void expWithRightJacobian(const Vector3& theta, Matrix3& Jr, Matrix3& D) {
  const double t2 = theta.squaredNorm();
  double a, b, c;  // sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³
  if (t2 < 1e-3) {
    // Taylor series to θ⁶; the first omitted terms are below 3e-18 for θ² < 1e-3, which covers
    // every sample of a 200 Hz IMU below 6 rad/s and saves the sqrt and sincos.
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0));
    b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0));
    c = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0));
  } else {
    const double t = std::sqrt(t2);
    const double sh = std::sin(0.5 * t), ch = std::cos(0.5 * t);
    const double s = 2.0 * sh * ch;
    a = s / t;
    b = 2.0 * sh * sh / t2;
    c = (t - s) / (t2 * t);
  }
  const Matrix3 W = hat3(theta);
  Matrix3 W2 = theta * theta.transpose();
  W2.diagonal().array() -= t2;
  D = Matrix3::Identity() - a * W + b * W2;
  Jr = Matrix3::Identity() - b * W + c * W2;
}
}  // namespace

// flatten: GCC otherwise leaves the many 3×3 Eigen products of this large function as out-of-line calls.
#if defined(__GNUC__)
__attribute__((flatten))
#endif
void ImuPreintegrator::integrate(const Vector3& gyro, const Vector3& accel, double dt) {
  // Bias-corrected measurement in the body frame, and its Jacobians w.r.t. the bias: ω = R_BS(ω_S − b_g),
  // a = R_BS(a_S − b_a) − ω×(ω×p_BS). Measurement noise enters with the opposite sign, which the
  // covariance does not see.
  Vector3 w = gyro - bias_hat_.head<3>();
  Vector3 a = accel - bias_hat_.tail<3>();
  Matrix3 a_bg = Matrix3::Zero();  // ∂a/∂b_g, non-zero with a lever arm only
  if (rotated_) {
    w = R_B_S_ * w;
    a = R_B_S_ * a;
  }
  if (has_lever_) {
    // f(ω) = ω×(ω×p): ∂f/∂ω = −[ω×p]× − [ω]×[p]×; ∂a/∂b_g = ∂f/∂ω·R_BS.
    const Vector3 wxp = w.cross(lever_);
    a -= w.cross(wxp);
    a_bg = (-hat3(wxp) - hat3(w) * hat3(lever_)) * R_B_S_;
  }

  const Vector3 theta = w * dt;
  Matrix3 Jr, D;  // right Jacobian of Exp at θ, and Exp(θ)ᵀ
  expWithRightJacobian(theta, Jr, D);
  const Matrix3& R = delta_R_;
  const Vector3 Ra = R * a;
  const Matrix3 RaHat = R * hat3(a);  // ΔR_ik [â]×
  const double dt2 = dt * dt;

  // Bias Jacobians (Forster Appendix B), with the values before this step. ∂ω/∂b_g = ∂a/∂b_a = −R_BS.
  const Matrix3 RaHat_dRdbg = RaHat * dR_dbg_;
  if (rotated_ || has_lever_) {
    const Matrix3 R_RBS = R * R_B_S_;
    const Matrix3 R_abg = R * a_bg;
    dp_dbg_ += dv_dbg_ * dt + 0.5 * dt2 * (R_abg - RaHat_dRdbg);
    dp_dba_ += dv_dba_ * dt - 0.5 * dt2 * R_RBS;
    dv_dbg_ += dt * (R_abg - RaHat_dRdbg);
    dv_dba_ -= dt * R_RBS;
    dR_dbg_ = D * dR_dbg_ - (Jr * dt) * R_B_S_;
  } else {
    dp_dbg_ += dv_dbg_ * dt - 0.5 * dt2 * RaHat_dRdbg;
    dp_dba_ += dv_dba_ * dt - 0.5 * dt2 * R;
    dv_dbg_ -= dt * RaHat_dRdbg;
    dv_dba_ -= dt * R;
    dR_dbg_ = D * dR_dbg_ - Jr * dt;
  }

  // Covariance Σ ← A Σ Aᵀ + noise, blocks [φ, p, v], with
  //   φ' = D φ,  p' = q + P φ (q = p + dt v),  v' = v + V φ,   V = −ΔR[â]× dt,  P = ½ dt V.
  // Only the six upper blocks are formed (8 products of 3×3 matrices instead of two 9×9 ones):
  //   U = Σrr Vᵀ, X = Σrp + dt Σrv = E[φ qᵀ],
  //   Σ'rr = D Σrr Dᵀ, Σ'rp = D (½dt U + X), Σ'rv = D (U + Σrv),
  //   Σ'pp = Σqq + P X + (P X)ᵀ + P Σrr Pᵀ,  Σ'pv = Σqv + Xᵀ Vᵀ + P Σrv + P Σrr Vᵀ,
  //   Σ'vv = Σvv + V Σrv + (V Σrv)ᵀ + V Σrr Vᵀ,
  // Σqq = Σpp + dt (Σpv + Σpvᵀ) + dt² Σvv, Σqv = Σpv + dt Σvv.
  const Matrix3 V = -dt * RaHat;
  const double hdt = 0.5 * dt;
  const Matrix3 U = cov_rr_ * V.transpose();
  const Matrix3 VU = V * U;
  const Matrix3 X = cov_rp_ + dt * cov_rv_;
  const Matrix3 VX = V * X;
  const Matrix3 VSrv = V * cov_rv_;
  const Matrix3 Spv_dt = cov_pv_ + dt * cov_vv_;  // Σqv
  cov_pp_ += dt * (cov_pv_ + cov_pv_.transpose()) + (dt * dt) * cov_vv_ + hdt * (VX + VX.transpose()) + (hdt * hdt) * VU;
  cov_pv_ = Spv_dt + VX.transpose() + hdt * (VSrv + VU);
  cov_vv_ += VSrv + VSrv.transpose() + VU;
  const Matrix3 rp = D * (hdt * U + X);
  cov_rv_ = D * (U + cov_rv_);
  cov_rp_ = rp;
  cov_rr_ = D * cov_rr_ * D.transpose();

  // Discrete noise: gyro σ_g²/dt, accel σ_a²/dt (per axis) through
  //   B_g = [Jr dt R_BS; ½dt² ΔR ∂a/∂ω; dt ΔR ∂a/∂ω],  B_a = [0; ½dt² ΔR R_BS; dt ΔR R_BS].
  if (has_lever_) {
    const Matrix3 Gr = Jr * dt * R_B_S_, Gv = dt * (R * a_bg), Gp = hdt * Gv;
    const Matrix3 Av = dt * (R * R_B_S_), Ap = hdt * Av;
    const double qg = gyro_var_ / dt, qa = accel_var_ / dt;
    cov_rr_ += qg * Gr * Gr.transpose();
    cov_rp_ += qg * Gr * Gp.transpose();
    cov_rv_ += qg * Gr * Gv.transpose();
    cov_pp_ += qg * Gp * Gp.transpose() + qa * Ap * Ap.transpose();
    cov_pv_ += qg * Gp * Gv.transpose() + qa * Ap * Av.transpose();
    cov_vv_ += qg * Gv * Gv.transpose() + qa * Av * Av.transpose();
  } else {
    // Isotropic noise through rotations stays isotropic: only Jr Jrᵀ remains.
    cov_rr_.noalias() += (gyro_var_ * dt) * Jr * Jr.transpose();
    const double qa = accel_var_ * dt;
    cov_pp_.diagonal().array() += 0.25 * qa * dt2;
    cov_pv_.diagonal().array() += 0.5 * qa * dt;
    cov_vv_.diagonal().array() += qa;
  }
  if (integration_var_ > 0.0) cov_pp_.diagonal().array() += integration_var_ * dt;

  // Deltas (Forster eq. 38), position first since it uses the old ΔR and Δv; ΔR ← ΔR Exp(θ) = ΔR Dᵀ.
  delta_p_ += delta_v_ * dt + (0.5 * dt2) * Ra;
  delta_v_ += dt * Ra;
  delta_R_ = delta_R_ * D.transpose();
  delta_t_ += dt;
}

namespace {
std::string sampleWhere(const std::string& stream, std::int64_t t_ns) {
  return stream + " sample at t=" + std::to_string(t_ns) + " ns";
}

void checkSample(const std::vector<ImuSample>& s, std::size_t k, const ImuParams& params, const std::string& stream) {
  if (!(s[k].gyro.allFinite() && s[k].accel.allFinite()))
    throw InputError("imu value is NaN or Inf, " + sampleWhere(stream, s[k].t_ns));
  if (k > 0) {
    if (s[k].t_ns <= s[k - 1].t_ns)
      throw InputError("imu timestamps are not strictly increasing (previous t=" + std::to_string(s[k - 1].t_ns) +
                       " ns), " + sampleWhere(stream, s[k].t_ns));
    if (s[k].t_ns - s[k - 1].t_ns > params.max_sample_gap_ns)
      throw InputError("imu gap of " + std::to_string((s[k].t_ns - s[k - 1].t_ns) * 1e-9) + " s exceeds max_sample_gap_ns (" +
                       std::to_string(params.max_sample_gap_ns * 1e-9) + " s), " + sampleWhere(stream, s[k].t_ns));
  }
}
}  // namespace

void validateImuStream(const std::vector<ImuSample>& samples, const ImuParams& params, const std::string& stream) {
  for (std::size_t k = 0; k < samples.size(); ++k) checkSample(samples, k, params, stream);
}

void integrateImuInterval(const std::vector<ImuSample>& samples, std::int64_t t_start_ns, std::int64_t t_end_ns,
                          ImuPreintegrator& pim, ImuInterpolation mode) {
  const std::string stream = "imu stream";
  if (t_end_ns <= t_start_ns)
    throw InputError("imu interval end " + std::to_string(t_end_ns) + " ns is not after its start " +
                     std::to_string(t_start_ns) + " ns");
  if (samples.empty() || samples.front().t_ns > t_start_ns || samples.back().t_ns < t_end_ns)
    throw InputError("imu stream " +
                     (samples.empty() ? std::string("is empty")
                                      : "covers [" + std::to_string(samples.front().t_ns) + ", " +
                                            std::to_string(samples.back().t_ns) + "] ns") +
                     ", not the interval [" + std::to_string(t_start_ns) + ", " + std::to_string(t_end_ns) + "] ns");
  // Last sample at or before the start.
  auto it = std::upper_bound(samples.begin(), samples.end(), t_start_ns,
                             [](std::int64_t t, const ImuSample& s) { return t < s.t_ns; });
  std::size_t k = static_cast<std::size_t>(it - samples.begin()) - 1;
  checkSample(samples, k, pim.params(), stream);
  while (samples[k].t_ns < t_end_ns) {
    checkSample(samples, k + 1, pim.params(), stream);
    const ImuSample& s0 = samples[k];
    const ImuSample& s1 = samples[k + 1];
    const std::int64_t a = std::max(s0.t_ns, t_start_ns), b = std::min(s1.t_ns, t_end_ns);
    const double dt = static_cast<double>(b - a) * 1e-9;
    if (mode == ImuInterpolation::kZeroOrderHold) {
      pim.integrateMeasurement(s0.gyro, s0.accel, dt);
    } else {
      // Value at the midpoint of [a, b]: its integral over [a, b] is exact for a linear signal.
      const double u = (0.5 * static_cast<double>(a + b - 2 * s0.t_ns)) / static_cast<double>(s1.t_ns - s0.t_ns);
      pim.integrateMeasurement((1.0 - u) * s0.gyro + u * s1.gyro, (1.0 - u) * s0.accel + u * s1.accel, dt);
    }
    ++k;
  }
}

}  // namespace strata
