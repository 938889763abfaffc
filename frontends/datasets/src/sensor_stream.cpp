#include <algorithm>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/sensor_stream.hpp>

namespace strata::datasets {

const char* sensorKindName(SensorKind k) {
  switch (k) {
    case SensorKind::Imu: return "imu";
    case SensorKind::Camera: return "camera";
    case SensorKind::Lidar: return "lidar";
  }
  return "?";
}

int SensorStreamMerger::add(const std::string& name, SensorKind kind, const std::vector<std::int64_t>& stamps) {
  requireStrictlyIncreasing(stamps, name);
  streams_.push_back({name, kind, stamps});
  return static_cast<int>(streams_.size()) - 1;
}

std::vector<SensorEvent> SensorStreamMerger::merged() const {
  std::vector<SensorEvent> out;
  std::size_t total = 0;
  for (const auto& s : streams_) total += s.stamps.size();
  out.reserve(total);
  for (std::size_t k = 0; k < streams_.size(); ++k)
    for (std::size_t i = 0; i < streams_[k].stamps.size(); ++i)
      out.push_back({streams_[k].stamps[i], streams_[k].kind, static_cast<int>(k), i});
  // Each stream is sorted already; a stable sort on the key keeps index order within a stream.
  std::stable_sort(out.begin(), out.end(), [](const SensorEvent& a, const SensorEvent& b) {
    if (a.t_ns != b.t_ns) return a.t_ns < b.t_ns;
    if (a.kind != b.kind) return a.kind < b.kind;
    return a.stream < b.stream;
  });
  return out;
}

std::vector<SensorEvent> mergedEvents(const EurocDataset& d) {
  SensorStreamMerger m;
  std::vector<std::int64_t> t;
  for (const auto& s : d.imu) t.push_back(s.t_ns);
  m.add("imu0", SensorKind::Imu, t);
  t.clear();
  for (const auto& s : d.cam0) t.push_back(s.t_ns);
  m.add("cam0", SensorKind::Camera, t);
  t.clear();
  for (const auto& s : d.lidar0) t.push_back(s.t_ns);
  m.add("lidar0", SensorKind::Lidar, t);
  return m.merged();
}

}  // namespace strata::datasets
