#include <algorithm>
#include <cmath>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/time_alignment.hpp>

namespace strata::datasets {

std::vector<std::int64_t> triggerStamps(std::int64_t pps_imu_ns, double rate_hz, const std::vector<std::int64_t>& n) {
  if (!(rate_hz > 0.0)) throw InputError("trigger rate must be > 0 Hz, rate_hz");
  std::vector<std::int64_t> out;
  for (std::size_t k = 0; k < n.size(); ++k) {
    if (k > 0 && n[k] <= n[k - 1])
      throw InputError("trigger index " + std::to_string(n[k]) + " is not after " + std::to_string(n[k - 1]) + ", frame " + std::to_string(k));
    // Rounded per frame (not accumulated): 15 Hz has a non-integer period in ns.
    out.push_back(pps_imu_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(n[k]) * 1e9 / rate_hz)));
  }
  return out;
}

TriggeredFrames cameraStampsOnImuClock(const std::vector<std::int64_t>& c, std::int64_t pps_imu_ns, double rate_hz,
                                       double tolerance) {
  if (!(rate_hz > 0.0)) throw InputError("camera rate must be > 0 Hz, rate_hz");
  if (!(tolerance > 0.0 && tolerance < 0.5)) throw InputError("tolerance must be in (0, 0.5) periods, tolerance");
  const double period = 1e9 / rate_hz;
  TriggeredFrames out;
  std::int64_t n = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (k > 0) {
      const double periods = static_cast<double>(c[k] - c[k - 1]) / period;
      const double whole = std::round(periods);
      if (whole < 1.0 || std::abs(periods - whole) > tolerance)
        throw InputError("camera-clock increment of " + std::to_string(periods) + " periods is not a whole number >= 1, frame " +
                         std::to_string(k) + " stamp " + std::to_string(c[k]) + " ns");
      out.dropped += static_cast<std::size_t>(whole) - 1;
      n += static_cast<std::int64_t>(whole);
    }
    out.trigger_index.push_back(n);
  }
  out.t_ns = triggerStamps(pps_imu_ns, rate_hz, out.trigger_index);
  return out;
}

SampledSignal gyroRateMagnitude(const std::vector<ImuSample>& imu) {
  SampledSignal s;
  for (const auto& m : imu) {
    s.t_ns.push_back(m.t_ns);
    s.value.push_back(m.gyro.norm());
  }
  return s;
}

SampledSignal rotationRateMagnitude(const Trajectory& tr) {
  SampledSignal s;
  for (std::size_t k = 1; k < tr.size(); ++k) {
    const double dt = 1e-9 * static_cast<double>(tr[k].t_ns - tr[k - 1].t_ns);
    if (!(dt > 0.0)) throw InputError("orientation stamps not increasing, sample " + std::to_string(k));
    s.t_ns.push_back(tr[k - 1].t_ns + (tr[k].t_ns - tr[k - 1].t_ns) / 2);
    s.value.push_back((tr[k - 1].T_W_B.rotation().inverse() * tr[k].T_W_B.rotation()).log().norm() / dt);
  }
  return s;
}

namespace {
// Linear interpolation of `s` on the grid t0 + k·dt, k = 0..n−1 (the signal must cover the grid).
std::vector<double> resample(const SampledSignal& s, std::int64_t t0, std::int64_t dt, std::size_t n) {
  std::vector<double> out(n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t t = t0 + static_cast<std::int64_t>(k) * dt;
    while (j + 2 < s.t_ns.size() && s.t_ns[j + 1] < t) ++j;
    const double a = static_cast<double>(t - s.t_ns[j]) / static_cast<double>(s.t_ns[j + 1] - s.t_ns[j]);
    out[k] = (1.0 - a) * s.value[j] + a * s.value[j + 1];
  }
  return out;
}

void checkSignal(const SampledSignal& s, const char* name) {
  if (s.t_ns.size() != s.value.size() || s.t_ns.size() < 2)
    throw InputError(std::string("signal needs at least 2 samples and one value per stamp, ") + name);
  for (std::size_t k = 1; k < s.t_ns.size(); ++k)
    if (s.t_ns[k] <= s.t_ns[k - 1])
      throw InputError(std::string("stamps not strictly increasing at sample ") + std::to_string(k) + ", " + name);
}
}  // namespace

TimeOffset estimateTimeOffset(const SampledSignal& ref, const SampledSignal& other, std::int64_t max_offset_ns,
                              std::int64_t resolution_ns) {
  checkSignal(ref, "reference signal");
  checkSignal(other, "other signal");
  if (resolution_ns <= 0 || max_offset_ns < 0) throw InputError("resolution must be > 0 and max offset >= 0, time offset search");
  // other(τ) is compared with ref(τ + d); τ runs over the part of `other` for which τ + d stays
  // inside `ref` for every d in the search range.
  const std::int64_t lo = std::max(other.t_ns.front(), ref.t_ns.front() + max_offset_ns);
  const std::int64_t hi = std::min(other.t_ns.back(), ref.t_ns.back() - max_offset_ns);
  if (hi - lo < 1000000000LL)
    throw InputError("signals overlap for less than 1 s once shifted by the largest offset, time offset search");
  const std::size_t n = static_cast<std::size_t>((hi - lo) / resolution_ns) + 1;
  const std::int64_t lags = max_offset_ns / resolution_ns;
  const std::vector<double> b = resample(other, lo, resolution_ns, n);
  const std::vector<double> a = resample(ref, lo - lags * resolution_ns, resolution_ns, n + 2 * static_cast<std::size_t>(lags));
  auto stats = [](const double* x, std::size_t m, double& mean, double& sd) {
    double s = 0, s2 = 0;
    for (std::size_t i = 0; i < m; ++i) { s += x[i]; s2 += x[i] * x[i]; }
    mean = s / static_cast<double>(m);
    sd = std::sqrt(std::max(0.0, s2 / static_cast<double>(m) - mean * mean));
  };
  double mb, sb;
  stats(b.data(), n, mb, sb);
  if (!(sb > 1e-12)) throw InputError("the other signal is constant, time offset search");
  std::vector<double> corr(static_cast<std::size_t>(2 * lags + 1), -2.0);
  for (std::int64_t L = -lags; L <= lags; ++L) {
    const double* x = a.data() + (L + lags);
    double ma, sa;
    stats(x, n, ma, sa);
    if (!(sa > 1e-12)) continue;
    double c = 0.0;
    for (std::size_t i = 0; i < n; ++i) c += (x[i] - ma) * (b[i] - mb);
    corr[static_cast<std::size_t>(L + lags)] = c / (static_cast<double>(n) * sa * sb);
  }
  const auto best = static_cast<std::size_t>(std::max_element(corr.begin(), corr.end()) - corr.begin());
  if (corr[best] < -1.5) throw InputError("the reference signal is constant, time offset search");
  double frac = 0.0;
  if (best > 0 && best + 1 < corr.size()) {
    const double cm = corr[best - 1], c0 = corr[best], cp = corr[best + 1];
    const double den = cm - 2.0 * c0 + cp;
    if (den < 0.0) frac = 0.5 * (cm - cp) / den;  // vertex of the parabola through the three
  }
  TimeOffset out;
  out.offset_ns = static_cast<std::int64_t>(std::llround((static_cast<double>(best) - static_cast<double>(lags) + frac) *
                                                         static_cast<double>(resolution_ns)));
  out.correlation = corr[best];
  return out;
}

MonotonicFilter rejectNonMonotonic(const std::vector<std::int64_t>& s) {
  // Longest strictly increasing subsequence, patience sorting in O(n log n); ties keep the earliest.
  std::vector<std::size_t> tails, parent(s.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    auto it = std::lower_bound(tails.begin(), tails.end(), s[i], [&](std::size_t k, std::int64_t v) { return s[k] < v; });
    if (it != tails.end() && s[*it] == s[i]) continue;  // a duplicate: the earlier one stays
    if (it != tails.begin()) parent[i] = *std::prev(it);
    if (it == tails.end()) tails.push_back(i);
    else *it = i;
  }
  MonotonicFilter out;
  std::vector<bool> keep(s.size(), false);
  for (std::size_t k = tails.empty() ? s.size() : tails.back(); k < s.size(); k = parent[k]) keep[k] = true;
  for (std::size_t i = 0; i < s.size(); ++i) (keep[i] ? out.kept : out.rejected).push_back(i);
  return out;
}

}  // namespace strata::datasets
