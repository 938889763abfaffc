// Time-ordered merge of several sensor streams (IMU, camera, LiDAR) into one event sequence, the
// order in which an estimator consumes them. Each stream must be strictly increasing; equal stamps
// across streams are legal (EuRoC stamps camera frames on IMU samples) and are ordered IMU first,
// then camera, then LiDAR, so that the IMU measurements up to a frame are in before the frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace strata::datasets {

struct EurocDataset;

enum class SensorKind { Imu = 0, Camera = 1, Lidar = 2 };
const char* sensorKindName(SensorKind k);

struct SensorEvent {
  std::int64_t t_ns = 0;
  SensorKind kind = SensorKind::Imu;
  int stream = 0;          ///< index of the stream in the order added
  std::size_t index = 0;   ///< sample index within its stream
};

class SensorStreamMerger {
 public:
  /// Adds a stream; InputError naming `name`, the sample and stamp when it is not strictly increasing.
  int add(const std::string& name, SensorKind kind, const std::vector<std::int64_t>& stamps);
  /// All events, ordered by (t, kind, stream).
  std::vector<SensorEvent> merged() const;
  const std::string& name(int stream) const { return streams_[static_cast<std::size_t>(stream)].name; }

 private:
  struct Stream {
    std::string name;
    SensorKind kind;
    std::vector<std::int64_t> stamps;
  };
  std::vector<Stream> streams_;
};

/// imu0, cam0, lidar0 of a dataset as one event sequence.
std::vector<SensorEvent> mergedEvents(const EurocDataset& d);

}  // namespace strata::datasets
