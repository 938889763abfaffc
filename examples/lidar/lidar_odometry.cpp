// lidar_odometry INPUT [--trajectory FILE] [--csv FILE] [--period S] [--min-scan-points N] [--json]
// Scan-to-map LiDAR odometry over a sequence: INPUT is a dataset folder with mav0/lidar0/ (read by
// loadEuroc: scans and stamps from lidar0/data.csv), or a folder of .bin / .pcd / .ply scans (name
// order) whose stamps are the file names when they are stamps (ns, or decimal seconds), else
// KITTI's times.txt (in the folder or its parent), else index · --period. Writes a TUM trajectory
// (pose of the sensor at each scan end in the frame of the first scan) and a per-scan CSV.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include <cli.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/datasets/trajectory.hpp>
#include <strata/frontends/lidar/lidar_odometry.hpp>

using namespace strata;
using namespace strata::lidar;
namespace fs = std::filesystem;

namespace {
std::vector<datasets::LidarScanRef> scanList(const std::string& input, double period) {
  if (fs::is_directory(fs::path(input) / "mav0" / "lidar0") || fs::is_directory(fs::path(input) / "lidar0")) {
    auto refs = datasets::loadEuroc(input).lidar0;
    if (refs.empty()) throw examples::BadInput("lidar0/ has no data.csv or no scans", input);
    return refs;
  }
  if (!fs::is_directory(input)) throw examples::BadInput("input folder not found", input);
  return datasets::scanFolder(input, period);
}

// A write that failed part-way (disk full) must not leave a truncated result behind unnoticed.
void finish(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw std::runtime_error("write failed, " + path);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Scan-to-map LiDAR odometry with degeneracy analysis"};
  std::string input, trajectory_path = "lidar_trajectory.tum", csv_path = "lidar_scans.csv";
  double period = 0.1;
  bool json = false;
  LidarOdometryParams params;
  app.add_option("INPUT", input, "folder of scans, or dataset folder with mav0/lidar0/")->required();
  app.add_option("--trajectory", trajectory_path, "TUM trajectory output (default lidar_trajectory.tum)");
  app.add_option("--csv", csv_path, "per-scan CSV output (default lidar_scans.csv)");
  app.add_option(
      "--period", period,
      "scan period in s when file names are frame indices and there is no times.txt (default 0.1)");
  app.add_option("--scan-voxel", params.scan_voxel_m, "voxel size of the registered scan in m (default 0.5)");
  app.add_option(
      "--min-scan-points", params.min_scan_points,
      "halve the scan voxel (down to 1/8 of it) while fewer points remain, 0 = fixed voxel (default 500)");
  app.add_option("--max-range", params.max_range_m, "maximum point range in m (default 100)");
  app.add_option("--map-voxel", params.map.voxel_m, "voxel size of the local map in m (default 1.0)");
  app.add_option("--min-plane-spread", params.map.min_spread,
                 "minimum λ1/λ2 of a map plane's neighbours: higher rejects scanner rings (default 0.05)");
  app.add_option("--sparse-plane-radius", params.map.sparse_plane_radius_m,
                 "a map plane too sparse within the map voxel (one ring arc) is fitted again from the points "
                 "this near in m, 0 = off (default 0)");
  app.add_option("--max-condition", params.registration.degeneracy.max_condition,
                 "eigenvalue ratio beyond which a direction is degenerate (default 1000)");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(period > 0.0)) throw examples::BadInput("period must be positive", "--period");
    if (!(params.scan_voxel_m > 0.0)) throw examples::BadInput("voxel size must be positive", "--scan-voxel");
    params.min_scan_voxel_m = params.scan_voxel_m / 8;
    if (!(params.map.voxel_m > 0.0)) throw examples::BadInput("voxel size must be positive", "--map-voxel");
    if (!(params.registration.degeneracy.max_condition > 1.0))
      throw examples::BadInput("must be greater than 1", "--max-condition");
    const std::vector<datasets::LidarScanRef> scans = scanList(input, period);

    std::ofstream csv(csv_path);
    if (!csv) throw examples::BadInput("cannot write", csv_path);
    csv << std::setprecision(10);
    datasets::Trajectory trajectory;
    csv << "time_s,condition_number,condition_number_rotation,condition_number_translation,degenerate_count,"
           "degenerate_directions,correspondences,iterations,ms\n";

    LidarOdometry odometry(params);
    double sum_ms = 0.0, max_ms = 0.0;
    int degenerate_scans = 0, vertical_degenerate_scans = 0;
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const std::string& file = scans[k].scan_path;
      const LidarScan scan = datasets::readScan(scans[k]);
      if (scan.points.empty()) throw examples::BadInput("scan has no points", file);
      LidarOdometryResult r;
      try {
        r = odometry.process(scan);
      } catch (const InputError& e) {
        throw examples::BadInput(e.what(), file);  // bad data in this scan: exit code 2
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string(e.what()) + ", " + file);
      }
      sum_ms += r.time_ms;
      max_ms = std::max(max_ms, r.time_ms);
      const DegeneracyReport& d = r.registration.degeneracy;
      const std::vector<Vector6> degenerate = degenerateDirections(r);
      degenerate_scans += !degenerate.empty();
      vertical_degenerate_scans += translationDegenerateAlong(r, Vector3::UnitZ());
      const double t = 1e-9 * static_cast<double>(r.t_ns);
      trajectory.push_back({r.t_ns, r.T_map_sensor});
      std::string dirs;
      for (const Vector6& v : degenerate) {
        if (!dirs.empty()) dirs += ';';
        for (int i = 0; i < 6; ++i) dirs += (i ? " " : "") + nlohmann::json(v(i)).dump();
      }
      csv << t << ',' << (r.first ? 0.0 : d.condition_number) << ','
          << (r.first ? 0.0 : d.condition_number_rotation) << ','
          << (r.first ? 0.0 : d.condition_number_translation) << ',' << degenerate.size() << ",\"" << dirs
          << "\"," << r.registration.correspondences << ',' << r.registration.iterations << ',' << r.time_ms
          << '\n';
      if ((k + 1) % 10 == 0 || k + 1 == scans.size())
        std::cerr << "scan " << k + 1 << "/" << scans.size() << ", " << r.time_ms << " ms\n";
    }
    datasets::writeTum(trajectory_path, trajectory);
    finish(csv, csv_path);
    std::cout << "scans " << scans.size() << ", mean " << sum_ms / scans.size() << " ms, max " << max_ms
              << " ms, degenerate " << degenerate_scans << " (vertical " << vertical_degenerate_scans
              << ")\ntrajectory: " << trajectory_path << "\nper scan: " << csv_path << "\n";
    if (json) {
      examples::JsonObject o;
      o.add("scans", scans.size())
          .add("mean_ms", sum_ms / static_cast<double>(scans.size()))
          .add("max_ms", max_ms)
          .add("degenerate_scans", degenerate_scans)
          .add("vertical_degenerate_scans", vertical_degenerate_scans);
      std::cout << o.str() << "\n";
    }
    return 0;
  });
}
