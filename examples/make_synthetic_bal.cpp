// make_synthetic_bal OUT: writes a synthetic BAL problem for the bundle-adjustment benchmark:
// cameras on a ring looking at its centre (f = 500, k1 = −0.05, k2 = 0.01), points inside the ring,
// each seen by a run of consecutive cameras (so the reduced camera system is sparse, as in real
// sequences), pixel noise σ, and a perturbed initial estimate.
#include <cli.hpp>
#include <cmath>
#include <iostream>
#include <random>
#include <strata/factors/bal_problem.hpp>

using namespace strata;

int main(int argc, char** argv) {
  CLI::App app{"Write a synthetic BAL problem"};
  std::string out;
  int cameras = 200, points = 50000, min_views = 3, max_views = 8;
  unsigned seed = 1;
  double noise_px = 1.0, rot_perturb = 2e-3, trans_perturb = 0.05, point_perturb = 0.05;
  bool json = false;
  app.add_option("out", out, "output BAL file")->required();
  app.add_option("--cameras", cameras, "number of cameras")->check(CLI::Range(3, 100000));
  app.add_option("--points", points, "number of points")->check(CLI::Range(1, 100000000));
  app.add_option("--min-views", min_views, "fewest cameras seeing a point")->check(CLI::Range(2, 1000));
  app.add_option("--max-views", max_views, "most cameras seeing a point")->check(CLI::Range(2, 1000));
  app.add_option("--noise", noise_px, "pixel noise sigma")->check(CLI::NonNegativeNumber);
  app.add_option("--rotation-perturbation", rot_perturb, "initial camera rotation error sigma, rad")->check(CLI::NonNegativeNumber);
  app.add_option("--translation-perturbation", trans_perturb, "initial camera translation error sigma, m")->check(CLI::NonNegativeNumber);
  app.add_option("--point-perturbation", point_perturb, "initial point error sigma, m")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "random seed");
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&] {
    if (min_views > max_views) throw examples::BadInput("--min-views exceeds --max-views", "--min-views " + std::to_string(min_views));
    if (max_views > cameras) throw examples::BadInput("--max-views exceeds --cameras", "--max-views " + std::to_string(max_views));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::normal_distribution<double> N(0.0, 1.0);
    const double R = 50.0;
    std::vector<BalCamera> truth;
    for (int i = 0; i < cameras; ++i) {
      const double a = 2.0 * M_PI * i / cameras;
      const Vector3 c(R * std::cos(a), R * std::sin(a), 0.0);
      const Vector3 back = c.normalized(), up = Vector3::UnitZ(), right = up.cross(back);
      Matrix3 Rcw;  // rows: camera axes in the world; the camera looks down −z (BAL)
      Rcw.row(0) = right.transpose();
      Rcw.row(1) = up.transpose();
      Rcw.row(2) = back.transpose();
      truth.push_back({SE3(SO3(Rcw), -(Rcw * c)), 500.0, -0.05, 0.01});
    }
    BalProblem p;
    for (int j = 0; j < points; ++j) {
      const int views = min_views + static_cast<int>(U(rng) * (max_views - min_views + 1)) % (max_views - min_views + 1);
      const int c0 = static_cast<int>(U(rng) * cameras) % cameras;
      // Inside the ring, opposite the middle of the run of cameras that see it.
      const double a = 2.0 * M_PI * (c0 + 0.5 * (views - 1)) / cameras + 0.02 * N(rng);
      const double rad = 15.0 + 20.0 * U(rng);
      const double height = 10.0 * (U(rng) - 0.5);
      const Vector3 X(rad * std::cos(a), rad * std::sin(a), height);
      Vector3 e;  // one draw per statement: argument order is unspecified
      for (int k = 0; k < 3; ++k) e(k) = N(rng);
      p.points.push_back(X + point_perturb * e);
      for (int k = 0; k < views; ++k) {
        const int ci = (c0 + k) % cameras;
        const BalReprojectionFactor f(0, 0, Eigen::Vector2d::Zero());
        const Eigen::Vector2d uv = f.evaluate(truth[ci], X, nullptr, nullptr);
        const double nu = N(rng), nv = N(rng);
        p.observations.push_back({ci, j, uv + noise_px * Eigen::Vector2d(nu, nv)});
      }
    }
    for (const auto& c : truth) {
      Vector9 d = Vector9::Zero();
      for (int i = 0; i < 3; ++i) d(i) = rot_perturb * N(rng);
      for (int i = 3; i < 6; ++i) d(i) = trans_perturb * N(rng);
      d(6) = 0.005 * c.f * N(rng);
      p.cameras.push_back(balCameraToParams(c.retract(d)));
    }
    writeBal(out, p);
    std::cout << "wrote " << out << ": " << cameras << " cameras, " << points << " points, " << p.observations.size()
              << " observations\n";
    if (json) {
      examples::JsonObject o;
      o.add("cameras", cameras).add("points", points).add("observations", p.observations.size()).add("file", out);
      std::cout << o.str() << std::endl;
    }
    return 0;
  });
}
