// lidar_odometry INPUT [--trajectory FILE] [--csv FILE] [--period S] [--json]
// Scan-to-map LiDAR odometry over a sequence: INPUT is a folder of .bin / .pcd / .ply scans (name
// order), or a dataset folder with mav0/lidar0/ (scans in mav0/lidar0/data/ or mav0/lidar0/).
// Scan times come from the file names when they are all integers (ns, EuRoC style), else from
// --period. Writes a TUM trajectory (pose of the sensor at each scan end in the frame of the
// first scan) and a per-scan CSV.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include <cli.hpp>
#include <strata/frontends/lidar/lidar_odometry.hpp>
#include <strata/frontends/lidar/scan_io.hpp>

using namespace strata;
using namespace strata::lidar;
namespace fs = std::filesystem;

namespace {
std::string scanFolder(const std::string& input) {
  const fs::path lidar = fs::path(input) / "mav0" / "lidar0";
  if (fs::is_directory(lidar)) return fs::is_directory(lidar / "data") ? (lidar / "data").string() : lidar.string();
  return input;
}

// The file stems as ns stamps, when every one is an integer.
bool stampsFromNames(const std::vector<std::string>& files, std::vector<int64_t>& stamps) {
  stamps.clear();
  for (const auto& f : files) {
    const std::string stem = fs::path(f).stem().string();
    if (stem.empty() || stem.size() > 19 || stem.find_first_not_of("0123456789") != std::string::npos) return false;
    stamps.push_back(std::stoll(stem));
  }
  return true;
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
  app.add_option("--period", period, "scan period in s when file names are not ns stamps (default 0.1)");
  app.add_option("--scan-voxel", params.scan_voxel_m, "voxel size of the registered scan in m (default 0.5)");
  app.add_option("--max-range", params.max_range_m, "maximum point range in m (default 100)");
  app.add_option("--map-voxel", params.map.voxel_m, "voxel size of the local map in m (default 1.0)");
  app.add_option("--min-plane-spread", params.map.min_spread,
                 "minimum λ1/λ2 of a map plane's neighbours: higher rejects scanner rings (default 0.05)");
  app.add_option("--max-condition", params.registration.degeneracy.max_condition,
                 "eigenvalue ratio beyond which a direction is degenerate (default 1000)");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(period > 0.0)) throw examples::BadInput("period must be positive", "--period");
    if (!(params.scan_voxel_m > 0.0)) throw examples::BadInput("voxel size must be positive", "--scan-voxel");
    if (!(params.map.voxel_m > 0.0)) throw examples::BadInput("voxel size must be positive", "--map-voxel");
    if (!(params.registration.degeneracy.max_condition > 1.0))
      throw examples::BadInput("must be greater than 1", "--max-condition");
    const std::string folder = scanFolder(input);
    if (!fs::is_directory(folder)) throw examples::BadInput("input folder not found", input);
    const std::vector<std::string> files = listScans(folder);
    std::vector<int64_t> stamps;
    if (!stampsFromNames(files, stamps)) {
      stamps.clear();
      for (std::size_t k = 0; k < files.size(); ++k) stamps.push_back(static_cast<int64_t>(k * period * 1e9 + 0.5));
    }
    for (std::size_t k = 1; k < stamps.size(); ++k)
      if (stamps[k] <= stamps[k - 1])
        throw examples::BadInput("scan stamps are not strictly increasing (" + std::to_string(stamps[k]) + " ns)", files[k]);

    std::ofstream traj(trajectory_path), csv(csv_path);
    if (!traj) throw examples::BadInput("cannot write", trajectory_path);
    if (!csv) throw examples::BadInput("cannot write", csv_path);
    traj << std::setprecision(12);
    csv << std::setprecision(10);
    csv << "time_s,condition_number,condition_number_rotation,condition_number_translation,degenerate_count,"
           "degenerate_directions,correspondences,iterations,ms\n";

    LidarOdometry odometry(params);
    double sum_ms = 0.0, max_ms = 0.0;
    int degenerate_scans = 0;
    for (std::size_t k = 0; k < files.size(); ++k) {
      LidarScan scan = readScan(files[k]);
      scan.stamp_ns = stamps[k];
      if (scan.points.empty()) throw examples::BadInput("scan has no points", files[k]);
      LidarOdometryResult r;
      try {
        r = odometry.process(scan);
      } catch (const InputError& e) {
        throw examples::BadInput(e.what(), files[k]);  // bad data in this scan: exit code 2
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string(e.what()) + ", " + files[k]);
      }
      sum_ms += r.time_ms;
      max_ms = std::max(max_ms, r.time_ms);
      const DegeneracyReport& d = r.registration.degeneracy;
      degenerate_scans += d.degenerate();
      const double t = 1e-9 * static_cast<double>(r.stamp_ns);
      const Eigen::Quaterniond q = r.T_map_sensor.quaternion();
      const Eigen::Vector3d p = r.T_map_sensor.translation();
      traj << t << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' '
           << q.w() << '\n';
      std::string dirs;
      for (const Vector6& v : d.degenerate_directions) {
        if (!dirs.empty()) dirs += ';';
        for (int i = 0; i < 6; ++i) dirs += (i ? " " : "") + nlohmann::json(v(i)).dump();
      }
      csv << t << ',' << (r.first ? 0.0 : d.condition_number) << ',' << (r.first ? 0.0 : d.condition_number_rotation)
          << ',' << (r.first ? 0.0 : d.condition_number_translation) << ',' << d.numDegenerate() << ",\"" << dirs
          << "\"," << r.registration.correspondences << ',' << r.registration.iterations << ',' << r.time_ms << '\n';
      if ((k + 1) % 10 == 0 || k + 1 == files.size())
        std::cerr << "scan " << k + 1 << "/" << files.size() << ", " << r.time_ms << " ms\n";
    }
    std::cout << "scans " << files.size() << ", mean " << sum_ms / files.size() << " ms, max " << max_ms
              << " ms, degenerate " << degenerate_scans << "\ntrajectory: " << trajectory_path << "\nper scan: " << csv_path
              << "\n";
    if (json) {
      examples::JsonObject o;
      o.add("scans", files.size())
          .add("mean_ms", sum_ms / static_cast<double>(files.size()))
          .add("max_ms", max_ms)
          .add("degenerate_scans", degenerate_scans);
      std::cout << o.str() << "\n";
    }
    return 0;
  });
}
