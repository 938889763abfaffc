#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <strata/core/errors.hpp>
#include <strata/core/key.hpp>
#include <strata/factors/imu_factor.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/frontends/fusion/estimator.hpp>
#include <strata/frontends/fusion/map_relative_factor.hpp>
#include <strata/frontends/lidar/deskew.hpp>
#include <strata/frontends/lidar/scan_to_map.hpp>

namespace strata::fusion {

namespace {
std::string stampText(std::int64_t t_ns) { return std::to_string(t_ns) + " ns"; }
double seconds(std::int64_t dt_ns) { return 1e-9 * static_cast<double>(dt_ns); }
double msSince(std::chrono::steady_clock::time_point t0) {
  return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

FixedLagSmootherParams smootherParams(const EstimatorParams& p) {
  if (p.window_states < 2) throw std::invalid_argument("EstimatorParams: window_states must be at least 2");
  FixedLagSmootherParams s;
  s.max_states = p.window_states;
  s.optimizer.max_iterations = p.max_iterations;
  // Every state is tied to the marginal prior through IMU factors by construction; after seconds
  // of rejected sweeps the undamped window Hessian can still be numerically singular along
  // position and yaw (only the frozen prior holds them), which the check would report as an
  // error where LM's damping solves it.
  s.optimizer.check_underconstrained = false;
  // Not warm-started: converged fully, the shaft's window lets the height run away (10 m in the
  // 15 s test_estimator_sim shaft, against 0.08 m): LM's damping from lambda_initial holds it.
  s.warm_start_damping = false;
  return s;
}

// x minus its orthogonal projection onto span(dirs): the smallest member of x + span(dirs).
Vector6 withoutSpan(const Vector6& x, const std::vector<Vector6>& dirs) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> U(6, static_cast<Eigen::Index>(dirs.size()));
  for (std::size_t i = 0; i < dirs.size(); ++i) U.col(static_cast<Eigen::Index>(i)) = dirs[i];
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, Eigen::Dynamic>> svd(U, Eigen::ComputeThinU);
  Vector6 out = x;
  for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i)
    if (svd.singularValues()(i) > 1e-9 * svd.singularValues()(0))
      out -= svd.matrixU().col(i) * svd.matrixU().col(i).dot(x);
  return out;
}
}  // namespace

GatePolicy lidarGatePolicy() {
  GatePolicy p;
  p.signal = GatePolicy::Signal::kEither;
  // Gravity's axis is what the IMU observes: a withheld translation near the world vertical is
  // withheld exactly along it (GatePolicy::reference_translation).
  p.reference_translation = Vector3::UnitZ();
  return p;
}

Estimator::Estimator(EstimatorParams params)
    : params_(std::move(params)),
      smoother_(smootherParams(params_)),
      gate_(params_.gate),
      map_(params_.lidar.map) {
  params_.imu.validate();
  if (!(params_.max_state_interval_s > 0.0) || !(params_.sensor_timeout_s > 0.0))
    throw std::invalid_argument(
        "EstimatorParams: max_state_interval_s and sensor_timeout_s must be positive");
}

void Estimator::message(const std::string& text) const {
  if (params_.on_message)
    params_.on_message(text);
  else
    std::cerr << text << "\n";
}

// ---------------------------------------------------------------------------------------------
// Initialisation.

void Estimator::initialize(const EstimatorState& state) {
  if (initialized_ || !imu_.empty() || !pending_.empty())
    throw std::logic_error("Estimator::initialize: call it before the first measurement");
  if (!state.nav.pose.matrix().allFinite() || !state.nav.velocity.allFinite() || !state.bias.allFinite())
    throw InputError("Estimator::initialize: non-finite initial state at " + stampText(state.t_ns));
  startAt(state, params_.prior_accel_bias_sigma);
  message("initialised from the given state at " + stampText(state.t_ns));
}

// Static start (e.g. Forster et al. / VINS-Mono): at rest the accelerometer measures −g in the
// body, f = R_W_Bᵀ·(−g), so R_W_B is the rotation taking f̂ onto −ĝ (yaw is unobservable: 0); the
// mean rate is the gyro bias. The accelerometer bias is not separable from tilt here: 0.
void Estimator::tryInitializeStatic() {
  const std::int64_t t0 = imu_.front().t_ns;
  const std::int64_t t1 = t0 + static_cast<std::int64_t>(params_.static_init.duration_s * 1e9);
  if (imu_.back().t_ns < t1) return;
  Vector3 mg = Vector3::Zero(), ma = Vector3::Zero();
  int n = 0;
  for (const ImuSample& s : imu_)
    if (s.t_ns <= t1) mg += s.gyro, ma += s.accel, ++n;
  mg /= n;
  ma /= n;
  double vg = 0.0, va = 0.0;
  for (const ImuSample& s : imu_)
    if (s.t_ns <= t1) vg += (s.gyro - mg).squaredNorm(), va += (s.accel - ma).squaredNorm();
  const double sg = std::sqrt(vg / n), sa = std::sqrt(va / n);
  if (sg > params_.static_init.max_gyro_std || sa > params_.static_init.max_accel_std) {
    std::ostringstream os;
    os << "static initialisation: the IMU is not at rest in its first " << params_.static_init.duration_s
       << " s (gyro std " << sg << " rad/s, limit " << params_.static_init.max_gyro_std << "; accel std "
       << sa << " m/s², limit " << params_.static_init.max_accel_std << "), from " << stampText(t0)
       << "; start from a given state instead";
    throw std::runtime_error(os.str());
  }
  const Matrix3 R_B_S = params_.imu.T_B_S.rotation().matrix();
  const Vector3 f_B = R_B_S * ma;
  EstimatorState s;
  s.t_ns = imu_.back().t_ns;
  s.nav.pose = SE3(SO3(Eigen::Quaterniond::FromTwoVectors(f_B, -params_.imu.gravity).toRotationMatrix()),
                   Vector3::Zero());
  s.bias = makeImuBias(mg, Vector3::Zero());
  startAt(s, params_.static_init.accel_bias_sigma);
  std::ostringstream os;
  os << "initialised from a static start: " << n << " IMU samples over " << params_.static_init.duration_s
     << " s, gyro bias " << mg.transpose() << " rad/s, tilt "
     << std::acos(std::min(1.0, f_B.normalized().dot(-params_.imu.gravity.normalized()))) * 180.0 / M_PI
     << " deg, at " << stampText(s.t_ns);
  message(os.str());
}

void Estimator::startAt(const EstimatorState& s, double accel_bias_sigma) {
  const Vector6 pose_sigma = (Vector6() << Vector3::Constant(params_.prior_rotation_sigma),
                              Vector3::Constant(params_.prior_position_sigma))
                                 .finished();
  const Vector6 bias_sigma =
      (Vector6() << Vector3::Constant(params_.prior_gyro_bias_sigma), Vector3::Constant(accel_bias_sigma))
          .finished();
  FactorGraph priors;
  priors.emplace<PriorFactor<SE3>>(X(0), s.nav.pose, NoiseModel::diagonal(pose_sigma));
  priors.emplace<PriorFactor<Vector3>>(V(0), s.nav.velocity,
                                       NoiseModel::isotropic(3, params_.prior_velocity_sigma));
  priors.emplace<PriorFactor<ImuBias>>(B(0), s.bias, NoiseModel::diagonal(bias_sigma));
  Values values;
  values.insert(X(0), s.nav.pose);
  values.insert(V(0), s.nav.velocity);
  values.insert(B(0), s.bias);
  smoother_.update(priors, values, {{X(0), s.t_ns}, {V(0), s.t_ns}, {B(0), s.t_ns}});
  last_ = s;
  next_state_ = 1;
  trajectory_.push_back({s.t_ns, s.nav.pose});
  initialized_ = true;
}

// ---------------------------------------------------------------------------------------------
// Measurements in.

void Estimator::addImu(const ImuSample& sample) {
  if (!sample.gyro.allFinite() || !sample.accel.allFinite())
    throw InputError("imu: non-finite sample at " + stampText(sample.t_ns) + " refused");
  if (last_imu_ns_ >= 0 && sample.t_ns <= last_imu_ns_)
    throw InputError("imu: stamp " + stampText(sample.t_ns) + " is not after the previous " +
                     stampText(last_imu_ns_) + ", sample refused");
  if (last_imu_ns_ >= 0 && sample.t_ns - last_imu_ns_ > params_.imu.max_sample_gap_ns) {
    message("imu: no sample for " + std::to_string(seconds(sample.t_ns - last_imu_ns_)) + " s (" +
            stampText(last_imu_ns_) + " to " + stampText(sample.t_ns) +
            "): bridged by samples interpolated across the gap, LiDAR carries the pose");
    bridgeImuGap(sample);
  }
  // A first sample after the given initial state is held back to it (zero-order hold), so that
  // the first interval is covered.
  if (initialized_ && imu_.empty() && sample.t_ns > last_.t_ns) {
    imu_.push_back(sample);
    imu_.back().t_ns = last_.t_ns;
  }
  imu_.push_back(sample);
  last_imu_ns_ = sample.t_ns;
  if (!initialized_) {
    tryInitializeStatic();
    if (!initialized_) return;
  }
  const std::int64_t last_lidar = std::max(last_scan_end_ns_, trajectory_.front().t_ns);
  if (!lidar_silent_ &&
      sample.t_ns - last_lidar > static_cast<std::int64_t>(params_.sensor_timeout_s * 1e9)) {
    lidar_silent_ = true;
    message("lidar: no sweep since " + stampText(last_lidar) + " (" +
            std::to_string(params_.sensor_timeout_s) + " s): the states continue on the IMU" +
            (visual_ ? " and the camera" : " alone"));
  }
  processReady();
}

// A gap in the IMU stream (a dropped USB packet, a driver restart) is filled at the stream's own
// spacing with samples interpolated linearly between the two around it: holding the last sample
// instead extrapolates the last turn rate across the whole gap (0.5 s into a turn: ~0.5 rad off,
// beyond what the registration may correct from the prediction).
void Estimator::bridgeImuGap(const ImuSample& next) {
  if (imu_.empty()) return;
  const ImuSample a = imu_.back();
  const std::int64_t spacing =
      imu_.size() >= 2 ? imu_.back().t_ns - imu_[imu_.size() - 2].t_ns : params_.imu.max_sample_gap_ns / 2;
  for (std::int64_t t = a.t_ns + spacing; t < next.t_ns - spacing / 2; t += spacing) {
    const double u = static_cast<double>(t - a.t_ns) / static_cast<double>(next.t_ns - a.t_ns);
    imu_.push_back({t, (1.0 - u) * a.gyro + u * next.gyro, (1.0 - u) * a.accel + u * next.accel});
  }
}

void Estimator::addLidarScan(datasets::LidarScan scan) {
  // Resolved once: endOffsetNs() scans every point time when the sweep does not carry it, and the
  // queued sweep's end is read on every IMU sample until the IMU covers it.
  scan.end_offset_ns = scan.endOffsetNs();
  const std::int64_t t_end = scan.t_ns + scan.end_offset_ns;
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    if (!scan.points[i].allFinite())
      throw InputError("lidar: non-finite point " + std::to_string(i) + " in the sweep at " +
                       stampText(scan.t_ns) + ", sweep refused");
  if (scan.hasTimes() && scan.t_offset_ns.size() != scan.points.size())
    throw InputError("lidar: " + std::to_string(scan.t_offset_ns.size()) + " point times for " +
                     std::to_string(scan.points.size()) + " points in the sweep at " + stampText(scan.t_ns) +
                     ", sweep refused");
  const std::int64_t previous =
      pending_.empty() ? last_scan_end_ns_ : pending_.back().t_ns + pending_.back().endOffsetNs();
  if (previous >= 0 && t_end <= previous)
    throw InputError("lidar: sweep ending at " + stampText(t_end) + " does not end after the previous one (" +
                     stampText(previous) + "), sweep refused");
  pending_.push_back(std::move(scan));
  processReady();
}

void Estimator::processReady() {
  if (!initialized_) return;
  // Sweeps (at their end) and camera frames in time order, each once the IMU covers it.
  const auto scanEnd = [&] { return pending_.front().t_ns + pending_.front().endOffsetNs(); };
  for (;;) {
    const bool scan = !pending_.empty() && last_imu_ns_ >= scanEnd();
    const bool frame = !pending_frames_.empty() && last_imu_ns_ >= pending_frames_.front().t_ns;
    if (frame && (!scan || pending_frames_.front().t_ns < scanEnd())) {
      const VisualFrame f = std::move(pending_frames_.front());
      pending_frames_.pop_front();
      processFrame(f);
    } else if (scan) {
      const datasets::LidarScan s = std::move(pending_.front());
      pending_.pop_front();
      processScan(s);
    } else {
      break;
    }
  }
  if (pending_.empty() && pending_frames_.empty() &&
      last_imu_ns_ - last_.t_ns > static_cast<std::int64_t>(params_.max_state_interval_s * 1e9))
    addImuOnlyState(last_imu_ns_);
}

// ---------------------------------------------------------------------------------------------
// One state.

Estimator::Prediction Estimator::predict(std::int64_t t_ns) {
  ImuParams ip = params_.imu;
  // A gap (reported when it arrived) is bridged by holding the sample before it.
  ip.max_sample_gap_ns = std::max(ip.max_sample_gap_ns, largestSampleGap(imu_, last_.t_ns, t_ns));
  Prediction p{t_ns, next_state_, ImuPreintegrator(ip, last_.bias), {}};
  p.track = propagateImu(imu_, last_.t_ns, t_ns, last_.nav, p.pim);
  return p;
}

void Estimator::commit(const Prediction& p, const FactorGraph& source_factors, const Values& source_values,
                       const std::map<Key, std::int64_t>& source_stamps) {
  const std::uint64_t i = p.k - 1, j = p.k;
  FactorGraph g;
  g.emplace<ImuFactor>(X(i), V(i), X(j), V(j), B(i), p.pim);
  g.emplace<BiasRandomWalkFactor>(B(i), B(j), params_.imu, seconds(p.t_ns - last_.t_ns));
  g.add(source_factors);
  Values v;
  v.insert(X(j), p.track.back().pose);
  v.insert(V(j), p.track.back().velocity);
  v.insert(B(j), last_.bias);
  v.insert(source_values);
  std::map<Key, std::int64_t> stamps{{X(j), p.t_ns}, {V(j), p.t_ns}, {B(j), p.t_ns}};
  stamps.insert(source_stamps.begin(), source_stamps.end());
  const FixedLagUpdateResult r = smoother_.update(g, v, stamps);
  if (visual_ && !r.marginalized.empty()) visual_->onMarginalized(r.marginalized);
  last_.t_ns = p.t_ns;
  last_.nav.pose = smoother_.estimate<SE3>(X(j));
  last_.nav.velocity = smoother_.estimate<Vector3>(V(j));
  last_.bias = smoother_.estimate<ImuBias>(B(j));
  next_state_ = j + 1;
  trajectory_.push_back({p.t_ns, last_.nav.pose});
  recordWindow();
  trimImu();
}

void Estimator::recordWindow() {
  const std::uint64_t n = next_state_;
  const std::uint64_t first =
      n > static_cast<std::uint64_t>(params_.window_states) ? n - params_.window_states : 0;
  for (std::uint64_t k = first; k < n; ++k)
    if (smoother_.estimate().exists(X(k))) trajectory_[k].T_W_B = smoother_.estimate<SE3>(X(k));
}

// Keeps the last sample at or before the newest state (the zero-order hold of the next interval).
void Estimator::trimImu() {
  std::size_t j = 0;
  while (j + 1 < imu_.size() && imu_[j + 1].t_ns <= last_.t_ns) ++j;
  imu_.erase(imu_.begin(), imu_.begin() + static_cast<std::ptrdiff_t>(j));
}

void Estimator::addImuOnlyState(std::int64_t t_ns) { commit(predict(t_ns), FactorGraph()); }

// ---------------------------------------------------------------------------------------------
// The LiDAR source.

void Estimator::processScan(const datasets::LidarScan& scan) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t t_end = scan.t_ns + scan.endOffsetNs();
  if (t_end <= last_.t_ns) {
    message("lidar: sweep ending at " + stampText(t_end) + " is not after the newest state (" +
            stampText(last_.t_ns) + "): skipped");
    return;
  }
  std::string back_note;  // the first sweep after an outage says so in the log (updates.csv)
  if (lidar_silent_) {
    back_note = "first sweep after " +
                std::to_string(seconds(t_end - std::max(last_scan_end_ns_, trajectory_.front().t_ns))) +
                " s without (states on the IMU and the other sources meanwhile)";
    message("lidar: sweeps again at " + stampText(t_end) + ": " + back_note);
    lidar_silent_ = false;
  }
  last_scan_end_ns_ = t_end;
  const LidarSourceParams& lp = params_.lidar;

  // 1–2. Predict, and deskew with the predicted pose of each point's time.
  const Prediction p = predict(t_end);
  LidarRecord rec;
  rec.t_ns = t_end;
  rec.state = p.k;
  rec.points = static_cast<int>(scan.points.size());
  const lidar::PointCloud deskewed =
      lidar::deskew(scan, [&](std::int64_t t) { return p.track.poseAt(t) * lp.T_B_L; });
  const lidar::PointCloud source = lidar::prepareScan(
      deskewed, lp.min_range_m, lp.max_range_m, lp.scan_voxel_m, lp.min_scan_points, lp.min_scan_voxel_m);

  // 3–4. Register from the prediction and gate.
  FactorGraph factors;
  if (source.empty()) {
    rec.note = "empty sweep";
    if (!lidar_silent_)
      message("lidar: empty sweep at " + stampText(scan.t_ns) + ": the state continues on the IMU");
  } else if (!map_.empty()) {
    factors = gateRegistration(source, p, rec);
  } else {
    rec.note = "map started";
  }

  // 5. Smooth.
  commit(p, factors);

  // 6. Extend the map with a trusted pose only.
  const bool trusted = rec.outcome != GateOutcome::kReject && rec.registered;
  if (rec.gated) failed_registrations_ = rec.registered ? 0 : failed_registrations_ + 1;
  if (failed_registrations_ >= lp.restart_map_after_failures) {
    message("lidar: " + std::to_string(failed_registrations_) + " registrations failed in a row (last: " +
            rec.note + "): map restarted at the estimated pose, " + stampText(t_end));
    map_.clear();
    map_anchor_.reset();
    failed_registrations_ = 0;
  }
  const SE3 T_W_B_map = params_.evaluation_map_pose ? params_.evaluation_map_pose(t_end) : last_.nav.pose;
  if (!source.empty() && (trusted || map_.empty())) {
    lidar::extendMap(map_, source, T_W_B_map * lp.T_B_L);
    map_anchor_ = p.k;
  }
  rec.update_ms = msSince(t0);
  if (!back_note.empty()) rec.note = rec.note.empty() ? back_note : back_note + "; " + rec.note;
  lidar_log_.push_back(rec);
}

FactorGraph Estimator::gateRegistration(const lidar::PointCloud& source, const Prediction& p,
                                        LidarRecord& rec) {
  const LidarSourceParams& lp = params_.lidar;
  GateInput in;
  in.source = "lidar";
  in.stamp_ns = p.t_ns;
  in.key = X(p.k);
  const SE3 T_W_B_pred = p.track.back().pose;
  Matrix6 H_B = Matrix6::Zero();
  try {
    const lidar::RegistrationResult reg =
        lidar::registerToMap(source, map_, T_W_B_pred * lp.T_B_L, lp.registration);
    rec.registered = true;
    rec.correspondences = reg.correspondences;
    rec.iterations = reg.iterations;
    rec.registration_ms = 1e3 * reg.time_s;
    // The registration's information is about T_W_L; X is T_W_B = T_W_L·T_L_B. With
    // T_W_B·Exp(δ_B)·T_B_L = T_W_L·Exp(Adj(T_L_B)·δ_B), H_B = Adj(T_L_B)ᵀ H_L Adj(T_L_B).
    const Matrix6 A = lp.T_B_L.inverse().Adj();
    H_B = A.transpose() * reg.hessian * A;
    H_B = 0.5 * (H_B + H_B.transpose()).eval();
    in.degeneracy = analyzeDegeneracy(H_B, lp.registration.degeneracy);
    in.pose = reg.T_map_source * lp.T_B_L.inverse();
    lidar::addInlierLocalizability(*in.degeneracy, source, reg, lp.T_B_L, in.pose->rotation(),
                                   lp.min_aligned_fraction);
    rec.correction = (T_W_B_pred.inverse() * *in.pose).log();
  } catch (const std::runtime_error& e) {
    in.health = Health::kFailed;
    rec.note = e.what();
  }
  GateDecision d = gate_.submit(in);
  rec.gated = true;
  // A registration that jumps far beyond what the IMU can have drifted in one sweep has converged
  // elsewhere, measured in what enters the graph: all six directions with the gate off, the kept
  // ones of a partial factor. Along a withheld direction a degenerate registration slides freely
  // (a shaft's vertical), and that slide carries nothing into the graph: a partial factor sees the
  // correction only up to span(U) of the withheld U, so its smallest representative is measured.
  const bool partial = params_.gate_enabled && d.outcome == GateOutcome::kPartial;
  const Vector6 c = partial ? withoutSpan(rec.correction, d.record.withheld) : rec.correction;
  if (rec.registered &&
      (c.head<3>().norm() > lp.max_correction_rad || c.tail<3>().norm() > lp.max_correction_m)) {
    rec.note = "registration moved " + std::to_string(c.tail<3>().norm()) + " m / " +
               std::to_string(c.head<3>().norm()) + " rad from the prediction in the kept directions";
    rec.registered = false;
    gate_.refuseLast(in.source, "registration moved too far from the prediction");
    d.outcome = GateOutcome::kReject;
    d.factors.clear();
  }
  FactorGraph factors;
  if (!params_.gate_enabled) {
    rec.outcome = rec.registered ? GateOutcome::kAccept : GateOutcome::kReject;
    if (rec.registered)
      factors.add(relativeToMap(std::make_shared<PartialPoseFactor>(X(p.k), *in.pose, H_B)));
    return factors;
  }
  rec.outcome = d.outcome;
  if (d.outcome == GateOutcome::kPartial) rec.withheld = 6 - d.record.directions_kept;
  if (d.outcome == GateOutcome::kReject && rec.note.empty()) rec.note = d.record.reason;
  for (const FactorPtr& f : d.factors) factors.add(relativeToMap(f));
  return factors;
}

// LidarSourceParams::map_relative: the gate's PartialPoseFactor on X(k) re-expressed relative to
// the map's anchor (map_relative_factor.hpp); unchanged while off, without an anchor in the window,
// or for a factor of another kind.
FactorPtr Estimator::relativeToMap(const FactorPtr& f) const {
  const auto* registered = dynamic_cast<const PartialPoseFactor*>(f.get());
  if (!params_.lidar.map_relative || !registered || !map_anchor_ ||
      !smoother_.estimate().exists(X(*map_anchor_)))
    return f;
  return std::make_shared<MapRelativeFactor>(X(*map_anchor_), smoother_.estimate<SE3>(X(*map_anchor_)),
                                             *registered);
}

EstimatorState Estimator::estimate() const {
  if (!initialized_) throw std::logic_error("Estimator::estimate: not initialised yet");
  return last_;
}

}  // namespace strata::fusion
