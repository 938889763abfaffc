#include <cmath>
#include <strata/frontends/datasets/simulator.hpp>

namespace strata::datasets::sim {

ImuSimulation simulateImu(const SplineTrajectory& traj, const ImuConfig& c, std::int64_t start_ns,
                          std::mt19937_64& rng, bool noise) {
  ImuSimulation out;
  std::normal_distribution<double> n01(0.0, 1.0);
  auto gauss3 = [&] {
    // One draw per statement: argument evaluation order is unspecified, and the sequence must
    // not depend on the compiler for a simulation to be deterministic per seed.
    Vector3 v;
    for (int i = 0; i < 3; ++i) v(i) = n01(rng);
    return v;
  };
  const double dt = 1.0 / c.rate_hz;
  // Discrete-time equivalents of the continuous densities: white noise σ_d = σ / √Δt, bias random
  // walk step σ_b = σ_rw · √Δt (Kalibr wiki, "IMU Noise Model").
  const double sg = c.gyroscope_noise_density / std::sqrt(dt),
               sa = c.accelerometer_noise_density / std::sqrt(dt);
  const double wg = c.gyroscope_random_walk * std::sqrt(dt), wa = c.accelerometer_random_walk * std::sqrt(dt);
  Vector3 bg = Vector3::Zero(), ba = Vector3::Zero();
  if (noise) {
    bg = c.initial_gyro_bias_sigma * gauss3();
    ba = c.initial_accel_bias_sigma * gauss3();
  }
  const auto n = static_cast<std::size_t>(std::floor(traj.duration() * c.rate_hz + 1e-9)) + 1;
  out.samples.reserve(n);
  out.ground_truth.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const KinematicState s = traj.state(t);
    ImuSample m;
    m.t_ns = start_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / c.rate_hz));
    m.gyro = s.omega_B + bg;
    m.accel = s.specific_force_B + ba;
    if (noise) {
      m.gyro += sg * gauss3();
      m.accel += sa * gauss3();
    }
    GroundTruthState g;
    g.t_ns = m.t_ns;
    g.state = NavState{s.T_W_B, s.v_W};
    g.bias = makeImuBias(bg, ba);
    out.samples.push_back(m);
    out.ground_truth.push_back(g);
    if (noise) {
      bg += wg * gauss3();
      ba += wa * gauss3();
    }
  }
  return out;
}

void tiltLidar(LidarConfig& c, double pitch_deg) {
  const SO3 tilt = SO3::exp(Vector3(0.0, pitch_deg * M_PI / 180.0, 0.0));
  c.T_B_L = SE3(tilt * c.T_B_L.rotation(), c.T_B_L.translation());
}

SensorReach sensorReach(const LidarConfig& c) {
  return {std::max(std::abs(c.min_elevation_deg), std::abs(c.max_elevation_deg)), c.max_range_m};
}

int lidarColumns(const LidarConfig& c) {
  return static_cast<int>(std::lround(360.0 / c.horizontal_resolution_deg));
}

double lidarElevationDeg(const LidarConfig& c, int beam) {
  return c.beams > 1
             ? c.min_elevation_deg + (c.max_elevation_deg - c.min_elevation_deg) * beam / (c.beams - 1)
             : 0.0;
}

Vector3 lidarRay(const LidarConfig& c, int beam, int column) {
  const double el = lidarElevationDeg(c, beam) * M_PI / 180.0;
  const double az = 2.0 * M_PI * column / lidarColumns(c);
  return Vector3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

LidarScan simulateLidarScan(const Scene& scene, const SplineTrajectory& traj, const LidarConfig& c,
                            double t_start, std::int64_t t_start_ns, std::mt19937_64& rng) {
  return simulateLidarSweep(
      scene, [&](double dt) { return traj.pose(t_start + dt) * c.T_B_L; }, c, t_start_ns, rng);
}

LidarScan simulateLidarSweep(const Scene& scene, const std::function<SE3(double)>& pose, const LidarConfig& c,
                             std::int64_t t_ns, std::mt19937_64& rng) {
  LidarScan scan;
  scan.t_ns = t_ns;
  std::normal_distribution<double> noise(0.0, c.range_noise_sigma_m);
  const int cols = lidarColumns(c);
  const double sweep = 1.0 / c.rate_hz;
  const auto n = static_cast<std::size_t>(cols * c.beams);
  scan.points.reserve(n);
  scan.intensity.reserve(n);
  scan.ring.reserve(n);
  scan.t_offset_ns.reserve(n);
  // All beams of a column fire at the column's time (a VLP-16 fires its 16 lasers within 55 µs,
  // 0.1 mm of motion at 2 m/s).
  for (int col = 0; col < cols; ++col) {
    const double dt = sweep * col / cols;
    const SE3 T_W_L = pose(dt);
    for (int b = 0; b < c.beams; ++b) {
      const Vector3 ray = lidarRay(c, b, col);
      const RayHit h = scene.cast(T_W_L.translation(), T_W_L.rotation() * ray, c.max_range_m);
      if (!h.hit || h.range < c.min_range_m) continue;
      const double r = h.range + (c.range_noise_sigma_m > 0.0 ? noise(rng) : 0.0);
      scan.points.push_back(ray * r);
      scan.intensity.push_back(static_cast<float>(100.0 * scene.albedo(h)));
      scan.ring.push_back(static_cast<std::uint16_t>(b));
      scan.t_offset_ns.push_back(static_cast<std::uint32_t>(std::llround(dt * 1e9)));
    }
  }
  scan.end_offset_ns = std::llround(sweep * 1e9);
  return scan;
}

bool fisheyeRay(const CameraConfig& c, double u, double v, Vector3& ray) {
  const double cu = 0.5 * (c.width - 1), cv = 0.5 * (c.height - 1);
  const double x = u - cu, y = v - cv, r = std::hypot(x, y);
  const double theta = r / c.focal_px;
  if (theta > 0.5 * c.fov_deg * M_PI / 180.0) return false;
  const double s = r > 0.0 ? std::sin(theta) / r : 0.0;
  ray = Vector3(x * s, y * s, std::cos(theta));
  return true;
}

CameraCalibration cameraCalibration(const CameraConfig& c) {
  CameraCalibration k;
  k.T_B_C = c.T_B_C;
  k.rate_hz = c.rate_hz;
  k.width = c.width;
  k.height = c.height;
  k.camera_model = "pinhole";
  k.intrinsics = Eigen::Vector4d(c.focal_px, c.focal_px, 0.5 * (c.width - 1), 0.5 * (c.height - 1));
  k.distortion_model = "equidistant";
  k.distortion = {0.0, 0.0, 0.0, 0.0};
  return k;
}

ImuCalibration imuCalibration(const ImuConfig& c) {
  ImuCalibration k;
  k.rate_hz = c.rate_hz;
  k.params.gyro_noise_density = c.gyroscope_noise_density;
  k.params.gyro_random_walk = c.gyroscope_random_walk;
  k.params.accel_noise_density = c.accelerometer_noise_density;
  k.params.accel_random_walk = c.accelerometer_random_walk;
  return k;
}

LidarCalibration lidarCalibration(const LidarConfig& c) {
  LidarCalibration k;
  k.T_B_L = c.T_B_L;
  k.rate_hz = c.rate_hz;
  for (int b = 0; b < c.beams; ++b) k.beam_elevations_deg.push_back(lidarElevationDeg(c, b));
  k.horizontal_resolution_deg = c.horizontal_resolution_deg;
  k.min_range_m = c.min_range_m;
  k.max_range_m = c.max_range_m;
  k.range_noise_sigma_m = c.range_noise_sigma_m;
  return k;
}

std::vector<std::uint8_t> renderFisheye(const Scene& scene, const CameraConfig& c, const SE3& T_W_C,
                                        std::mt19937_64& rng) {
  // The camera-frame rays depend on the intrinsics only; cache them for the last configuration.
  thread_local std::vector<Vector3> rays;
  thread_local std::vector<char> valid;
  thread_local double key[4] = {0, 0, 0, 0};
  const double k[4] = {static_cast<double>(c.width), static_cast<double>(c.height), c.focal_px, c.fov_deg};
  if (!std::equal(k, k + 4, key)) {
    rays.assign(static_cast<std::size_t>(c.width * c.height), Vector3::Zero());
    valid.assign(rays.size(), 0);
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u) {
        const auto i = static_cast<std::size_t>(v * c.width + u);
        valid[i] = fisheyeRay(c, u, v, rays[i]);
      }
    std::copy(k, k + 4, key);
  }
  std::normal_distribution<double> noise(0.0, c.read_noise_dn);
  std::vector<std::uint8_t> img(rays.size(), 0);
  const Matrix3 R = T_W_C.rotation().matrix();
  const Vector3 o = T_W_C.translation();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!valid[i]) continue;
    const Vector3 d = R * rays[i];
    const RayHit h = scene.cast(o, d, 200.0);
    double value = 0.0;
    if (h.hit) {
      // Lambertian wall under a light co-located with the camera, scaled by the room's light level.
      const double shade = 0.35 + 0.65 * std::abs(h.normal.dot(d));
      value = 255.0 * c.exposure * scene.material(h.box).illumination * scene.albedo(h) * shade;
    }
    if (c.read_noise_dn > 0.0) value += noise(rng);
    img[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return img;
}

}  // namespace strata::datasets::sim
