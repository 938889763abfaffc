// lidar_registration SOURCE TARGET [--init x,y,z,qx,qy,qz,qw] [--voxel M] [--json]
// Registers SOURCE to TARGET (.pcd / .ply / KITTI .bin) by point-to-plane Gauss-Newton on a voxel
// map of TARGET, and prints T_target_source with the degeneracy analysis of its Hessian.
// time_s covers everything after loading: downsampling, the target map, registration.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <cli.hpp>
#include <strata/frontends/datasets/scan_io.hpp>
#include <strata/frontends/lidar/pair_registration.hpp>

using namespace strata;
using namespace strata::lidar;

namespace {
SE3 parseInit(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw examples::BadInput("'" + item + "' is not a number", "--init");
    }
  }
  if (v.size() != 7)
    throw examples::BadInput(
        "need 7 comma-separated numbers x,y,z,qx,qy,qz,qw, got " + std::to_string(v.size()), "--init");
  for (double x : v)
    if (!std::isfinite(x)) throw examples::BadInput("non-finite number", "--init");
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (q.norm() < 1e-9) throw examples::BadInput("quaternion has zero norm", "--init");
  return SE3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Point-to-plane registration of two LiDAR scans with Hessian degeneracy analysis"};
  std::string source_path, target_path, init_text;
  double voxel = 0.25;
  bool json = false;
  app.add_option("SOURCE", source_path, "scan to align (.pcd, .ply, .bin)")->required();
  app.add_option("TARGET", target_path, "reference scan (.pcd, .ply, .bin)")->required();
  app.add_option("--init", init_text, "initial T_target_source as x,y,z,qx,qy,qz,qw (default identity)");
  app.add_option("--voxel", voxel, "downsampling voxel size in m (default 0.25)");
  app.add_flag("--json", json, "print one JSON object as the last line");
  bool verbose = false;
  lidar::RegistrationParams rp;
  app.add_option("--sigma", rp.sigma_m, "point-to-plane standard deviation in m (default 0.05)");
  app.add_option("--gate-max", rp.max_correspondence_m, "initial correspondence distance in m (default 2)");
  app.add_option("--gate-min", rp.min_correspondence_m, "final correspondence distance in m (default 0.5)");
  app.add_option("--gate-decay", rp.gate_decay, "per-iteration factor on the distance (default 0.8)");
  double map_factor = 2.0;
  app.add_option("--map-voxel-factor", map_factor, "target map voxel / downsampling voxel (default 2)");
  app.add_flag("--verbose", verbose, "one line per iteration on stderr");
  return examples::runProgram(app, argc, argv, [&]() {
    if (!(voxel > 0.0 && std::isfinite(voxel)))
      throw examples::BadInput("voxel size must be positive", "--voxel");
    const SE3 init = init_text.empty() ? SE3() : parseInit(init_text);
    const LidarScan source = datasets::readScan(source_path);
    const LidarScan target = datasets::readScan(target_path);
    if (source.points.empty()) throw examples::BadInput("scan has no points", source_path);
    if (target.points.empty()) throw examples::BadInput("scan has no points", target_path);
    PairRegistrationParams params;
    params.voxel_m = voxel;
    params.registration = rp;
    params.registration.verbose = verbose;
    params.map_voxel_factor = map_factor;
    const PairRegistrationResult res = registerScans(source.points, target.points, init, params);
    const RegistrationResult& r = res.registration;
    const Eigen::Matrix4d T = r.T_map_source.matrix();
    std::vector<double> Tv;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) Tv.push_back(T(i, j));
    std::vector<std::vector<double>> dirs;
    for (const Vector6& d : r.degeneracy.degenerate_directions) dirs.emplace_back(d.data(), d.data() + 6);

    std::cout << "T_target_source:\n"
              << std::setprecision(9) << T << "\n"
              << "points: source " << res.source_points << ", target " << res.target_points << " (voxel "
              << voxel << " m)\n"
              << "iterations " << r.iterations
              << (r.converged ? " (converged)"
                  : r.cycled  ? " (association cycle)"
                              : " (iteration limit)")
              << ", " << r.correspondences << " correspondences, rms " << r.rms_residual_m << " m, time "
              << res.time_s << " s\n"
              << "condition number " << r.degeneracy.condition_number << " (rotation "
              << r.degeneracy.condition_number_rotation << ", translation "
              << r.degeneracy.condition_number_translation << ", rotation scale "
              << r.degeneracy.params.rotation_scale_m << " m)\n"
              << "degenerate directions: " << dirs.size()
              << (r.remapped ? " (updates restricted to the rest)" : "") << "\n";
    for (const Vector6& d : r.degeneracy.degenerate_directions) std::cout << "  [" << d.transpose() << "]\n";
    if (json) {
      examples::JsonObject o;
      o.add("T", Tv)
          .add("iterations", r.iterations)
          .add("time_s", res.time_s)
          .add("correspondences", r.correspondences)
          .add("condition_number", r.degeneracy.condition_number)
          .add("condition_number_translation", r.degeneracy.condition_number_translation)
          .add("condition_number_rotation", r.degeneracy.condition_number_rotation)
          .add("degenerate_directions", dirs);
      std::cout << o.str() << "\n";
    }
    return 0;
  });
}
