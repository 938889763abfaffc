// simulate --scenario NAME --seed N --duration S [--rest S] [--lidar-tilt DEG] [--beams N]
// [--horizontal-resolution DEG] [--range-noise M] [--camera-blank T0:T1] [--lidar-drop T0:T1] --out DIR:
// a SubT-like dataset (IMU, 16-beam LiDAR, fisheye camera, ground truth) in the EuRoC / ASL layout,
// deterministic for a seed. The sensor-loss options damage only the data inside their windows: the
// dataset can be re-run by any program, and compared with the run without the loss.
#include <chrono>
#include <cli.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <strata/frontends/datasets/simulator.hpp>
#include <string>
#include <vector>

using namespace strata::datasets;

namespace {
// "T0:T1" (seconds since the dataset's first sample) → a window; BadInput naming the option.
sim::TimeWindow parseWindow(const std::string& text, const std::string& option) {
  const std::size_t colon = text.find(':');
  double a = std::nan(""), b = std::nan("");
  try {
    std::size_t na = 0, nb = 0;
    if (colon != std::string::npos) {
      a = std::stod(text.substr(0, colon), &na);
      b = std::stod(text.substr(colon + 1), &nb);
      if (na != colon || nb != text.size() - colon - 1) a = std::nan("");
    }
  } catch (const std::exception&) {
    a = std::nan("");
  }
  if (!(std::isfinite(a) && std::isfinite(b) && a >= 0.0 && a < b))
    throw strata::examples::BadInput("'" + text + "' is not T0:T1 seconds with 0 <= T0 < T1", option);
  return {a, b};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulate a SubT-like drone flight and write it in the EuRoC / ASL layout"};
  std::string scenario_name, out, config_path;
  std::uint64_t seed = 0;
  double duration = 60.0, rest = 0.0;
  bool json = false, no_camera = false, no_lidar = false;
  std::string names;
  for (const auto& n : sim::scenarioNames()) names += (names.empty() ? "" : ", ") + n;
  app.add_option("--scenario", scenario_name, names)->required();
  app.add_option("--seed", seed, "random seed (noise, biases)")->capture_default_str();
  app.add_option("--duration", duration, "flight duration [s], after the rest")->capture_default_str();
  auto* rest_opt =
      app.add_option("--rest", rest,
                     "seconds still at the first pose before the flight (the run lasts rest + duration; "
                     "overrides the config's rest_s, default 0)");
  app.add_option("--out", out, "output folder (DIR/mav0/...)")->required();
  app.add_option("--config", config_path,
                 "YAML parameters overriding the defaults (" + sim::defaultSimConfigPath() + ")");
  double tilt_deg = 0.0;
  app.add_option("--lidar-tilt", tilt_deg,
                 "tilt the LiDAR mount by this pitch [deg] about the body y axis (after --config's T_B_L)")
      ->capture_default_str();
  int beams = 0;
  double resolution_deg = 0.0, range_noise = -1.0;
  auto* beams_opt = app.add_option("--beams", beams, "LiDAR beams (overrides the config; default 16)");
  auto* res_opt = app.add_option("--horizontal-resolution", resolution_deg,
                                 "LiDAR azimuth step [deg], i.e. points per ring = 360 / it (default 0.2)");
  auto* noise_opt =
      app.add_option("--range-noise", range_noise, "LiDAR range noise sigma [m] (default 0.03)");
  std::vector<std::string> camera_blank, lidar_drop;
  int blank_level = 0;
  app.add_option("--camera-blank", camera_blank,
                 "sensor loss: frames in T0:T1 (s since the first sample, rest included) are written "
                 "blank; repeatable");
  auto* level_opt = app.add_option("--camera-blank-level", blank_level,
                                   "pixel value of the blank frames: 0 black (default), 255 saturated");
  app.add_option("--lidar-drop", lidar_drop,
                 "sensor loss: no sweep starting in T0:T1 (s since the first sample) is written; repeatable");
  app.add_flag("--no-camera", no_camera, "skip the camera");
  app.add_flag("--no-lidar", no_lidar, "skip the LiDAR");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return strata::examples::runProgram(app, argc, argv, [&] {
    if (!(duration > 0.0 && duration <= 3600.0))
      throw strata::examples::BadInput("duration must be in (0, 3600] s", "--duration");
    const sim::Scenario scenario = sim::makeScenario(scenario_name);
    sim::SimConfig config = config_path.empty() ? sim::SimConfig{} : sim::loadSimConfig(config_path);
    if (rest_opt->count() > 0) {
      if (!(rest >= 0.0 && rest <= 3600.0))
        throw strata::examples::BadInput("rest must be in [0, 3600] s", "--rest");
      config.rest_s = rest;
    }
    if (!(std::abs(tilt_deg) <= 90.0))
      throw strata::examples::BadInput("tilt must be in [-90, 90] deg", "--lidar-tilt");
    if (tilt_deg != 0.0) sim::tiltLidar(config.lidar, tilt_deg);
    if (beams_opt->count() > 0) {
      if (beams < 1 || beams > 512) throw strata::examples::BadInput("beams must be in [1, 512]", "--beams");
      config.lidar.beams = beams;
    }
    if (res_opt->count() > 0) {
      if (!(resolution_deg >= 0.01 && resolution_deg <= 10.0))
        throw strata::examples::BadInput("resolution must be in [0.01, 10] deg", "--horizontal-resolution");
      config.lidar.horizontal_resolution_deg = resolution_deg;
    }
    if (noise_opt->count() > 0) {
      if (!(range_noise >= 0.0 && range_noise <= 1.0))
        throw strata::examples::BadInput("range noise must be in [0, 1] m", "--range-noise");
      config.lidar.range_noise_sigma_m = range_noise;
    }
    for (const std::string& w : camera_blank) config.camera.blank.push_back(parseWindow(w, "--camera-blank"));
    for (const std::string& w : lidar_drop) config.lidar.drop.push_back(parseWindow(w, "--lidar-drop"));
    if (level_opt->count() > 0) {
      if (blank_level < 0 || blank_level > 255)
        throw strata::examples::BadInput("must be in [0, 255]", "--camera-blank-level");
      config.camera.blank_level = blank_level;
    }
    if (no_camera) config.camera.enabled = false;
    if (no_lidar) config.lidar.enabled = false;
    const auto t0 = std::chrono::steady_clock::now();
    const auto s = sim::runSimulation(scenario, config, seed, duration, out, [](double f) {
      std::fprintf(stderr, "\rsimulating %3.0f %%", 100.0 * f);
    });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\rsimulating 100 %%\n");
    std::printf("%s, seed %llu, %.1f s rest + %.1f s: path %.1f m, max speed %.2f m/s\n",
                scenario_name.c_str(), static_cast<unsigned long long>(seed), config.rest_s, duration,
                s.path_length_m, s.max_speed_mps);
    std::printf("imu %zu samples, lidar %zu scans (%zu points), camera %zu frames -> %s/mav0\n",
                s.imu_samples, s.lidar_scans, s.lidar_points, s.camera_frames, out.c_str());
    if (s.lidar_dropped + s.camera_blanked > 0)
      std::printf("sensor loss: %zu sweeps not written, %zu frames blank (level %d)\n", s.lidar_dropped,
                  s.camera_blanked, config.camera.blank_level);
    std::printf("time: imu %.2f s, lidar %.2f s, camera %.2f s, writing %.2f s, total %.2f s\n", s.imu_s,
                s.lidar_s, s.camera_s, s.write_s, wall);
    if (json) {
      strata::examples::JsonObject j;
      j.add("scenario", scenario_name).add("seed", static_cast<long>(seed)).add("duration_s", duration);
      j.add("rest_s", config.rest_s);
      j.add("imu_samples", s.imu_samples)
          .add("lidar_scans", s.lidar_scans)
          .add("lidar_points", s.lidar_points);
      j.add("lidar_dropped", s.lidar_dropped).add("camera_blanked", s.camera_blanked);
      j.add("camera_frames", s.camera_frames)
          .add("path_length_m", s.path_length_m)
          .add("max_speed_mps", s.max_speed_mps);
      j.add("imu_time_s", s.imu_s).add("lidar_time_s", s.lidar_s).add("camera_time_s", s.camera_s);
      j.add("write_time_s", s.write_s).add("total_time_s", wall);
      std::cout << j.str() << std::endl;
    }
    return 0;
  });
}
