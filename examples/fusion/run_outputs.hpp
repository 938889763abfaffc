// Reading a vlio_run output folder for plots and tables: trajectory.tum, gate.csv (core
// FactorGate::writeCsv) and updates.csv (vlio_run, one row per sweep). Columns are found by their
// header name, so files from newer versions with extra columns read as well, and optional columns
// (the gate's health, the visual ones to come) may be missing. Errors are strata::InputError naming
// the file and line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <strata/frontends/datasets/sensor_types.hpp>

namespace strata::examples {

/// A comma-separated file whose first line names its columns; fields may be "quoted" (commas
/// inside quotes belong to the field). Every row must have as many fields as the header.
struct CsvTable {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  ///< 1-based line of each row, for messages

  /// Index of `name`, or -1 when the file has no such column.
  int find(const std::string& name) const;
  /// Index of `name`; InputError naming the file when it is missing.
  int require(const std::string& name) const;
  std::string where(std::size_t row) const { return path + ":" + std::to_string(lines[row]); }
};
CsvTable readCsvTable(const std::string& path);

/// One gate decision. Optional columns read as NaN / empty when the file lacks them.
struct GateEvent {
  std::int64_t t_ns = 0;
  std::string source;             ///< "lidar", "visual", …
  std::string decision;           ///< accept | partial | reject
  std::string health;             ///< healthy | degraded | failed, or empty (no verdict)
  double condition_number = 0.0;  ///< NaN without a Hessian report
};
/// Required columns: stamp_ns, source, decision; optional: health, condition_number.
std::vector<GateEvent> readGateCsv(const std::string& path);

/// One estimator update (a LiDAR sweep today). Optional columns read as NaN / empty.
struct UpdateEvent {
  std::int64_t t_ns = 0;
  double update_ms = 0.0;     ///< estimator time of the update
  std::string visual_health;  ///< from a visual_health column, when the file has one
};
/// Required column: t_s (seconds); optional: update_ms, visual_health.
std::vector<UpdateEvent> readUpdatesCsv(const std::string& path);

/// A run folder: trajectory.tum and gate.csv are required, updates.csv is optional.
struct RunOutputs {
  std::string name, dir;
  datasets::Trajectory trajectory;
  std::vector<GateEvent> gate;
  std::vector<UpdateEvent> updates;
};
RunOutputs readRunOutputs(const std::string& name, const std::string& dir);

}  // namespace strata::examples
