// Trajectory evaluation against hand-computed cases: known transforms, known offsets and noise,
// known scale and rotation drift for the KITTI RPE; and the evaluate_trajectory program end to end.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <run_program.hpp>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/svg_plot.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>

using namespace strata;
using namespace strata::datasets;
namespace fs = std::filesystem;

namespace {
// A wavy 3-D flight, 10 Hz, with varying orientation.
Trajectory wavyTrajectory(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * i;
    const Vector3 p(3.0 * std::cos(0.2 * s), 2.0 * std::sin(0.3 * s), 1.0 + 0.5 * std::sin(0.5 * s));
    t.push_back({1000000000LL + i * 100000000LL, SE3(SO3::exp(Vector3(0.1 * std::sin(s), 0.2 * std::cos(s), 0.3 * s)), p)});
  }
  return t;
}

Trajectory transformed(const Trajectory& t, const Similarity3& S) {
  Trajectory out = t;
  for (auto& p : out) p.T_W_B = S.transformPose(p.T_W_B);
  return out;
}

Similarity3 someSim3(double s) {
  return Similarity3(s, SO3::exp(Vector3(0.3, -0.7, 1.9)), Vector3(4.0, -2.0, 7.5));
}

}  // namespace

TEST_CASE("Umeyama recovers a known similarity and a known rigid transform exactly", "[datasets][eval]") {
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 3.0);
  std::vector<Vector3> src, dst;
  const Similarity3 S = someSim3(2.5);
  for (int i = 0; i < 40; ++i) {
    src.emplace_back(g(rng), g(rng), g(rng));
    dst.push_back(S * src.back());
  }
  const Similarity3 A = umeyamaAlignment(src, dst, true);
  CHECK(A.scale() == Approx(2.5).epsilon(1e-12));
  CHECK(A.rotation().isApprox(S.rotation(), 1e-10));
  CHECK((A.translation() - S.translation()).norm() < 1e-9);
  // Without scale on a rigid pair: the same R, t; s stays 1.
  for (std::size_t i = 0; i < src.size(); ++i) dst[i] = S.rotation() * src[i] + S.translation();
  const Similarity3 B = umeyamaAlignment(src, dst, false);
  CHECK(B.scale() == 1.0);
  CHECK(B.rotation().isApprox(S.rotation(), 1e-10));
  CHECK((B.translation() - S.translation()).norm() < 1e-9);
  // Planar points whose best fit would be a reflection still give a rotation.
  std::vector<Vector3> a = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, b = a;
  for (auto& p : b) p.y() = -p.y();
  CHECK(umeyamaAlignment(a, b, false).rotation().matrix().determinant() == Approx(1.0));
}

TEST_CASE("ATE of a known transform, a constant offset and known noise", "[datasets][eval]") {
  const Trajectory gt = wavyTrajectory(500);
  EvaluationOptions o;
  SECTION("a rigidly moved estimate has zero ATE after SE3 alignment, and the inverse transform") {
    const Similarity3 S = someSim3(1.0);
    const auto r = evaluateTrajectory(gt, transformed(gt, S), o);
    CHECK(r.matched == 500);
    CHECK(r.ate_rmse_m < 1e-9);
    CHECK(r.ate_rot_rmse_deg < 1e-6);
    CHECK(r.alignment.rotation().isApprox(S.rotation().inverse(), 1e-9));
    CHECK(r.rpe.trans_pct < 1e-7);
  }
  SECTION("a constant offset (0.3, 0.4, 0) gives rmse = mean = max = 0.5 m unaligned, 0 aligned") {
    Trajectory est = gt;
    for (auto& p : est) p.T_W_B = SE3(p.T_W_B.rotation(), p.T_W_B.translation() + Vector3(0.3, 0.4, 0.0));
    o.alignment = Alignment::None;
    auto r = evaluateTrajectory(gt, est, o);
    CHECK(r.ate_rmse_m == Approx(0.5).epsilon(1e-12));
    CHECK(r.ate_mean_m == Approx(0.5).epsilon(1e-12));
    CHECK(r.ate_max_m == Approx(0.5).epsilon(1e-12));
    CHECK(r.rpe.trans_pct < 1e-9);  // relative motion is untouched
    o.alignment = Alignment::SE3;
    r = evaluateTrajectory(gt, est, o);
    CHECK(r.ate_rmse_m < 1e-9);
  }
  SECTION("isotropic noise σ per axis gives ATE rmse ≈ σ√3") {
    const Trajectory long_gt = wavyTrajectory(20000);
    std::mt19937 rng(11);
    std::normal_distribution<double> g(0.0, 0.05);
    Trajectory est = long_gt;
    for (auto& p : est) p.T_W_B = SE3(p.T_W_B.rotation(), p.T_W_B.translation() + Vector3(g(rng), g(rng), g(rng)));
    o.alignment = Alignment::None;
    const auto r = evaluateTrajectory(long_gt, est, o);
    // rmse² is a mean of 60000 squared N(0, σ²): relative sd of rmse ≈ 1/√(2·60000) ≈ 0.3 %.
    CHECK(r.ate_rmse_m == Approx(0.05 * std::sqrt(3.0)).epsilon(0.015));
    o.alignment = Alignment::SE3;
    CHECK(evaluateTrajectory(long_gt, est, o).ate_rmse_m == Approx(0.05 * std::sqrt(3.0)).epsilon(0.015));
  }
}

TEST_CASE("Sim3 removes a scale error, posyaw removes yaw but not roll", "[datasets][eval]") {
  const Trajectory gt = wavyTrajectory(300);
  EvaluationOptions o;
  const Trajectory scaled = transformed(gt, someSim3(0.5));
  o.alignment = Alignment::Sim3;
  auto r = evaluateTrajectory(gt, scaled, o);
  CHECK(r.ate_rmse_m < 1e-9);
  CHECK(r.alignment.scale() == Approx(2.0).epsilon(1e-10));
  o.alignment = Alignment::SE3;
  CHECK(evaluateTrajectory(gt, scaled, o).ate_rmse_m > 0.1);

  const Similarity3 yaw(1.0, SO3::exp(Vector3(0, 0, 2.0)), Vector3(1, 2, 3));
  o.alignment = Alignment::PosYaw;
  r = evaluateTrajectory(gt, transformed(gt, yaw), o);
  CHECK(r.ate_rmse_m < 1e-9);
  CHECK(r.alignment.rotation().isApprox(yaw.rotation().inverse(), 1e-9));
  const Similarity3 roll(1.0, SO3::exp(Vector3(0.3, 0, 0)), Vector3::Zero());
  CHECK(evaluateTrajectory(gt, transformed(gt, roll), o).ate_rmse_m > 0.05);
  o.alignment = Alignment::SE3;
  CHECK(evaluateTrajectory(gt, transformed(gt, roll), o).ate_rmse_m < 1e-9);
}

TEST_CASE("KITTI RPE: 1 % scale error gives 1 %, a yaw drift of c rad per metre gives c in deg/m", "[datasets][eval]") {
  // Straight 100 m line, 1 m between poses.
  std::vector<SE3> gt, scaled, drifting;
  const double c = 0.002;
  for (int i = 0; i <= 100; ++i) {
    gt.emplace_back(SO3(), Vector3(i, 0, 0));
    scaled.emplace_back(SO3(), Vector3(1.01 * i, 0, 0));
    drifting.emplace_back(SO3::exp(Vector3(0, 0, c * i)), Vector3(i, 0, 0));
  }
  const auto a = kittiRelativePoseError(gt, scaled, {10.0, 20.0}, 1);
  CHECK(a.segments == 91 + 81);
  CHECK(a.trans_pct == Approx(1.0).epsilon(1e-9));
  CHECK(a.rot_deg_per_m < 1e-12);
  const auto b = kittiRelativePoseError(gt, drifting, {10.0}, 1);
  CHECK(b.rot_deg_per_m == Approx(c * 180.0 / M_PI).epsilon(1e-9));
  // Default lengths are 10..50 % of the 100 m path.
  const auto d = kittiRelativePoseError(gt, scaled);
  REQUIRE(d.lengths_m.size() == 5);
  CHECK(d.lengths_m[4] == Approx(50.0));
  CHECK(d.trans_pct == Approx(1.0).epsilon(1e-9));
  CHECK(std::isnan(kittiRelativePoseError(gt, scaled, {500.0}).trans_pct));
}

TEST_CASE("Association by time: nearest stamp within max-dt, each ground-truth pose once", "[datasets][eval]") {
  Trajectory gt, est;
  for (int i = 0; i < 100; ++i) gt.push_back({i * 10000000LL, SE3()});        // 100 Hz
  for (int i = 0; i < 100; ++i) est.push_back({i * 10000000LL + 3000000LL, SE3()});  // +3 ms
  auto p = associate(gt, est, 10000000LL, false);
  REQUIRE(p.size() == 100);
  CHECK(p[5] == std::make_pair(std::size_t(5), std::size_t(5)));
  CHECK(associate(gt, est, 2000000LL, false).empty());
  // Estimate at 400 Hz: each ground-truth pose matched once, by the estimate nearest to it.
  Trajectory dense;
  for (int i = 0; i < 400; ++i) dense.push_back({i * 2500000LL + 100LL, SE3()});
  p = associate(gt, dense, 10000000LL, false);
  REQUIRE(p.size() == 100);
  for (const auto& [g, e] : p) CHECK(e == 4 * g);
  EvaluationOptions o;
  o.max_dt_s = 0.002;
  CHECK_THROWS_AS(evaluateTrajectory(gt, est, o), InputError);
}

TEST_CASE("KITTI files are associated by index", "[datasets][eval]") {
  const fs::path dir = fs::temp_directory_path() / "strata_test_eval_kitti";
  fs::create_directories(dir);
  const Trajectory gt = wavyTrajectory(120);
  Trajectory est = transformed(gt, someSim3(1.0));
  est.erase(est.begin() + 100, est.end());  // a shorter estimate: the first 100 frames are compared
  writeKitti((dir / "gt.txt").string(), gt);
  writeKitti((dir / "est.txt").string(), est);
  EvaluationOptions o;
  o.associate_by_index = true;
  const auto r = evaluateTrajectory(readTrajectory((dir / "gt.txt").string()), readTrajectory((dir / "est.txt").string()), o);
  CHECK(r.matched == 100);
  CHECK(r.by_index);
  CHECK(r.ate_rmse_m < 1e-6);
  CHECK(trajectoryPlotSvg(r, "kitti").find("pose index") != std::string::npos);
}

TEST_CASE("Drift from the start: the first pose put on the truth, no fit", "[datasets][eval]") {
  // The estimate is the ground truth in another frame (any rigid transform) with a drift that
  // grows linearly to (0.4, 0, 0.3) m at the end, expressed in the ground-truth frame: the drift
  // must come out exactly, whatever the estimate's frame.
  const Trajectory gt = wavyTrajectory(100);
  const SE3 T_est_W = SE3(SO3::exp(Vector3(0.3, -0.7, 1.9)), Vector3(4.0, -2.0, 7.5));
  Trajectory est = gt;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(est.size() - 1);
    est[i].T_W_B =
        T_est_W * SE3(gt[i].T_W_B.rotation(), gt[i].T_W_B.translation() + f * Vector3(0.4, 0.0, 0.3));
  }
  const DriftFromStart d = driftFromStart(gt, est);
  CHECK(d.matched == 100);
  CHECK(d.final_m == Approx(0.5).epsilon(1e-9));
  CHECK(d.final_horizontal_m == Approx(0.4).epsilon(1e-9));
  CHECK(d.max_horizontal_m == Approx(0.4).epsilon(1e-9));
  CHECK(d.max_vertical_m == Approx(0.3).epsilon(1e-9));
  // An estimate whose first pose is off only by the frame has no drift at all.
  const DriftFromStart none =
      driftFromStart(gt, transformed(gt, Similarity3(1.0, T_est_W.rotation(), T_est_W.translation())));
  CHECK(none.final_m < 1e-9);
  CHECK(none.max_vertical_m < 1e-9);
  // Nothing within max-dt: a clear error, not a zero.
  Trajectory late = gt;
  for (auto& p : late) p.t_ns += 3600000000000LL;
  CHECK_THROWS_AS(driftFromStart(gt, late), InputError);
}

TEST_CASE("evaluate_trajectory program: formats, JSON keys, plot, exit codes", "[datasets][eval][program]") {
  if (!fs::exists(std::string(STRATA_BIN_DIR) + "/evaluate_trajectory"))
    FAIL("build the evaluate_trajectory target first: " + std::string(STRATA_BIN_DIR));
  const fs::path dir = testing::testTempDir();
  const Trajectory gt = wavyTrajectory(200);
  Trajectory est = gt;
  for (auto& p : est) p.T_W_B = SE3(p.T_W_B.rotation(), p.T_W_B.translation() + Vector3(0.0, 0.3, 0.4));
  writeTum((dir / "gt.txt").string(), gt);
  writeTum((dir / "est.txt").string(), est);
  const auto run = testing::runProgram("evaluate_trajectory",
                                       (dir / "gt.txt").string() + " " + (dir / "est.txt").string() +
                                           " --align none --json --plot " + (dir / "p.svg").string());
  INFO(run.out << run.err);
  CHECK(run.exit_code == 0);
  const nlohmann::json last = run.json();
  CHECK(last.at("ate_rmse_m").get<double>() == Approx(0.5).epsilon(1e-9));
  CHECK(last.at("ate_max_m").get<double>() == Approx(0.5).epsilon(1e-9));
  CHECK(last.contains("rpe_trans_pct"));
  CHECK(last.contains("rpe_rot_deg_per_m"));
  CHECK(last.at("matched") == 200);
  std::ifstream svg(dir / "p.svg");
  const std::string s((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  CHECK(s.find("<svg") != std::string::npos);
  CHECK(s.find("</svg>") != std::string::npos);
  CHECK(s.find("top view") != std::string::npos);
  CHECK(s.find("side view") != std::string::npos);
  CHECK(s.find("position error over time") != std::string::npos);
  std::ofstream(dir / "bad.txt") << "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0\n";
  const auto bad = testing::runProgram(
      "evaluate_trajectory", (dir / "gt.txt").string() + " " + (dir / "bad.txt").string() + " --format tum");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.rfind("error: ", 0) == 0);
  CHECK(bad.err.find("bad.txt:2") != std::string::npos);
  CHECK(testing::runProgram("evaluate_trajectory",
                            (dir / "gt.txt").string() + " " + (dir / "est.txt").string() + " --align affine")
            .exit_code == 2);
}
