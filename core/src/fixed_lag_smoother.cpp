#include <algorithm>
#include <chrono>
#include <set>
#include <stdexcept>
#include <strata/core/errors.hpp>
#include <strata/core/fixed_lag_smoother.hpp>
#include <strata/core/linearized_prior_factor.hpp>
#include <strata/core/marginalization.hpp>

namespace strata {

namespace {
double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

FixedLagSmoother::FixedLagSmoother(const FixedLagSmootherParams& params) : params_(params) {
  if (params.max_states < 0 || params.lag_ns < 0 || (params.max_states == 0 && params.lag_ns == 0))
    throw std::invalid_argument("FixedLagSmoother: set max_states > 0 and/or lag_ns > 0 (got max_states " +
                                std::to_string(params.max_states) + ", lag_ns " +
                                std::to_string(params.lag_ns) + ")");
}

FixedLagUpdateResult FixedLagSmoother::update(const FactorGraph& new_factors, const Values& new_values,
                                              const std::map<Key, std::int64_t>& timestamps) {
  const auto t0 = std::chrono::steady_clock::now();
  for (Key k : new_values.keys())
    if (values_.exists(k))
      throw ValuesError("FixedLagSmoother::update: variable " + keyName(k) + " exists already");
  for (const auto& [k, t] : timestamps)
    if (!new_values.exists(k))
      throw ValuesError("FixedLagSmoother::update: time stamp given for " + keyName(k) +
                        ", which is not a new variable of this update");
  for (const auto& f : new_factors)
    for (Key k : f->keys())
      if (!values_.exists(k) && !new_values.exists(k))
        throw ValuesError("FixedLagSmoother::update: factor " + f->describe() + " needs variable " +
                          keyName(k) + ", which is not in the window (never added, or already marginalised)");

  // Work on copies so that a throwing optimisation leaves the smoother as it was.
  FactorGraph graph = graph_;
  graph.add(new_factors);
  Values values = values_;
  values.insert(new_values);
  std::map<Key, std::int64_t> stamps = stamps_;
  std::int64_t update_stamp = has_stamp_ ? last_stamp_ + 1 : 0;
  if (!timestamps.empty()) {
    update_stamp = timestamps.begin()->second;
    for (const auto& kv : timestamps) update_stamp = std::max(update_stamp, kv.second);
  }
  for (Key k : new_values.keys()) {
    auto it = timestamps.find(k);
    stamps[k] = it != timestamps.end() ? it->second : update_stamp;
  }

  FixedLagUpdateResult result;
  const auto t_opt = std::chrono::steady_clock::now();
  OptimizerParams op = params_.optimizer;
  if (params_.warm_start_damping && last_lambda_ > 0.0)
    op.lambda_initial = std::min(std::max(last_lambda_, 1e-16), op.lambda_initial);
  OptimizerResult opt = optimize(graph, values, op);
  result.optimize_s = secondsSince(t_opt);
  result.error = opt.final_error;
  result.iterations = opt.iterations;

  graph_ = std::move(graph);
  values_ = std::move(opt.values);
  last_lambda_ = opt.final_lambda;
  stamps_ = std::move(stamps);
  for (const auto& kv : stamps_) {
    if (!has_stamp_ || kv.second > last_stamp_) last_stamp_ = kv.second;
    has_stamp_ = true;
  }

  const auto t_marg = std::chrono::steady_clock::now();
  const std::vector<Key> leaving = keysLeavingWindow();
  if (!leaving.empty()) {
    const std::vector<Key> touched_keys = graph_.keys();
    const std::set<Key> touched(touched_keys.begin(), touched_keys.end());
    std::vector<Key> to_marginalize;
    for (Key k : leaving)
      if (touched.count(k)) to_marginalize.push_back(k);
    if (!to_marginalize.empty()) {
      MarginalizationResult m = marginalize(graph_, values_, to_marginalize);
      graph_ = std::move(m.graph);
    }
    for (Key k : leaving) {
      values_.erase(k);
      stamps_.erase(k);
    }
  }
  result.marginalize_s = secondsSince(t_marg);
  result.marginalized = leaving;
  result.num_variables = static_cast<int>(values_.size());
  result.num_factors = static_cast<int>(graph_.size());
  for (const auto& f : graph_)
    if (dynamic_cast<const LinearizedPriorFactor*>(f.get())) result.prior_dim += f->dim();
  result.total_s = secondsSince(t0);
  return result;
}

std::vector<Key> FixedLagSmoother::keysLeavingWindow() const {
  std::set<std::int64_t> distinct;
  for (const auto& kv : stamps_) distinct.insert(kv.second);
  if (distinct.empty()) return {};
  const std::int64_t newest = *distinct.rbegin();
  std::int64_t cutoff = *distinct.begin();  // stamps below this leave
  if (params_.max_states > 0 && static_cast<int>(distinct.size()) > params_.max_states)
    cutoff = std::max(cutoff, *std::next(distinct.rbegin(), params_.max_states - 1));
  if (params_.lag_ns > 0) cutoff = std::max(cutoff, newest - params_.lag_ns);
  std::vector<Key> out;
  for (const auto& kv : stamps_)
    if (kv.second < cutoff) out.push_back(kv.first);
  return out;
}

}  // namespace strata
