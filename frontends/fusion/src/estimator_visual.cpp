// The estimator's visual hooks: frames in, keyframes as states, the verdict through the gate,
// failure and recovery (visual_source.hpp has the landmark side).
#include <chrono>
#include <cmath>
#include <fstream>

#include <strata/core/errors.hpp>
#include <strata/core/key.hpp>
#include <strata/frontends/fusion/estimator.hpp>

namespace strata::fusion {

namespace {
std::string frameText(std::int64_t t_ns) { return "frame at " + std::to_string(t_ns) + " ns"; }
std::string csvField(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n' || c == '\r') c = ';';
  return s;
}
}  // namespace

void Estimator::addVisualFrame(VisualFrame frame) {
  if (!params_.visual.camera)
    throw std::logic_error("Estimator::addVisualFrame: params.visual.camera is not set");
  if (last_frame_ns_ >= 0 && frame.t_ns <= last_frame_ns_)
    throw InputError("visual: " + frameText(frame.t_ns) + " is not after the previous one (" +
                     std::to_string(last_frame_ns_) + " ns), frame refused");
  for (const VisualObservation& o : frame.features)
    if (!o.px.allFinite() || !std::isfinite(o.depth_m) || o.depth_m < 0.0 ||
        (o.depth_m > 0.0 && !(o.depth_sigma_m > 0.0 && std::isfinite(o.depth_sigma_m))))
      throw InputError("visual: track " + std::to_string(o.track) + " of the " + frameText(frame.t_ns) +
                       " has a non-finite pixel or a depth without a positive σ, frame refused");
  if (!visual_) visual_.emplace(params_.visual);
  last_frame_ns_ = frame.t_ns;
  pending_frames_.push_back(std::move(frame));
  processReady();
}

// Refused frames in a row declare the visual side failed: its tracks are dropped, and once frames
// are accepted again new landmarks are anchored at keyframes whose poses are the fused estimate
// (the re-initialisation from the fused state, not from scratch).
void Estimator::afterVisualVerdict(bool accepted, VisualRecord& rec) {
  if (accepted) {
    if (visual_failed_)
      message("visual: frames accepted again at " + std::to_string(rec.t_ns) +
              " ns: re-initialised from the fused state");
    visual_failed_ = false;
    visual_refused_ = 0;
    return;
  }
  if (++visual_refused_ < params_.visual.failed_frames_to_declare || visual_failed_) return;
  visual_failed_ = true;
  ++visual_failures_;
  visual_->reset();
  message("visual: declared failed at " + std::to_string(rec.t_ns) + " ns after " +
          std::to_string(visual_refused_) + " refused frames (last: " + toString(rec.health) +
          (rec.note.empty() ? "" : ", " + rec.note) + "): the states continue on the other sources");
  rec.note = "declared failed";
}

void Estimator::processFrame(const VisualFrame& f) {
  const auto t0 = std::chrono::steady_clock::now();
  VisualRecord rec;
  rec.t_ns = f.t_ns;
  rec.health = f.health;
  rec.features = static_cast<int>(f.features.size());
  GateInput in;
  in.source = "visual";
  in.stamp_ns = f.t_ns;
  in.health = f.health;
  in.key = X(next_state_ - 1);
  // A frame within 1 ms of the newest state (e.g. a sweep's end) makes no state of its own: an
  // IMU factor over microseconds has no usable covariance.
  const bool after = f.t_ns > last_.t_ns + 1'000'000;
  int shared = 0;
  const bool keyframe = after && visual_->isKeyframe(f, rec.parallax_px, shared);
  const VisualSourceParams& vp = params_.visual;
  rec.stationary =
      keyframe && shared >= vp.stationary_min_shared && rec.parallax_px < vp.stationary_parallax_px;
  if (!after) rec.note = "within 1 ms of the newest state";
  if (!keyframe || f.health != Health::kHealthy) {
    // Only the verdict: logged, and it advances the gate's hysteresis.
    const GateDecision d = gate_.submit(in);
    rec.outcome = d.outcome;
    if (f.health != Health::kHealthy) rec.note = f.reason;  // why the gate refused it comes first
    afterVisualVerdict(d.outcome == GateOutcome::kAccept, rec);
  } else {
    const Prediction p = predict(f.t_ns);
    VisualSource::Batch batch =
        visual_->prepare(f, p.k, p.track.back().pose, smoother_.estimate(), rec.stationary);
    in.key = X(p.k);
    for (const FactorPtr& fp : batch.factors) in.factors.push_back(fp);
    const GateDecision d = gate_.submit(in);
    rec.outcome = d.outcome;
    rec.keyframe = true;
    ++visual_keyframes_;
    if (d.outcome == GateOutcome::kAccept) {
      FactorGraph factors;
      for (const FactorPtr& fp : d.factors) factors.add(fp);
      visual_->accept(batch);  // first: the update's marginalisation then reaches the new tracks
      commit(p, factors, batch.values, batch.stamps);
      rec.state = static_cast<std::int64_t>(p.k);
      rec.observations = batch.observations;
      rec.new_landmarks = batch.new_landmarks;
      rec.depth_factors = batch.depth_factors;
      rec.outliers = batch.outliers;
    } else {
      rec.note = d.record.reason;
    }
    afterVisualVerdict(d.outcome == GateOutcome::kAccept, rec);
  }
  rec.landmarks = visual_->liveLandmarks();
  rec.update_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  visual_log_.push_back(rec);
}

void writeVisualCsv(const std::string& path, const std::vector<VisualRecord>& log) {
  std::ofstream os(path);
  if (!os) throw InputError("cannot write the visual CSV, " + path);
  os << "t_ns,state,keyframe,stationary,health,decision,features,observations,new_landmarks,depth_factors,"
        "outliers,"
        "landmarks,parallax_px,update_ms,note\n";
  for (const VisualRecord& r : log)
    os << r.t_ns << ',' << r.state << ',' << (r.keyframe ? 1 : 0) << ',' << (r.stationary ? 1 : 0) << ','
       << toString(r.health) << ',' << toString(r.outcome) << ',' << r.features << ',' << r.observations
       << ',' << r.new_landmarks << ',' << r.depth_factors << ',' << r.outliers << ',' << r.landmarks << ','
       << r.parallax_px << ',' << r.update_ms << ',' << csvField(r.note) << '\n';
  if (!os) throw InputError("cannot write the visual CSV, " + path);
}

}  // namespace strata::fusion
