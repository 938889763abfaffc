// Pose-graph files: parsing conventions, clear errors on bad input, and the real benchmark graphs.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <strata/core/errors.hpp>
#include <strata/core/optimizer.hpp>
#include <strata/factors/pose_graph_initialization.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <strata/frontends/datasets/pose_graph_replay.hpp>
#include <temp_files.hpp>
#include <test_data.hpp>

using namespace strata;

namespace {
std::string writeTemp(const std::string& name, const std::string& text) {
  return testing::writeTempFile(name, text);
}
}  // namespace

TEST_CASE("g2o SE3 records: translation first, quaternion x y z w, information permuted to [r; t]", "[io]") {
  const std::string p = writeTemp("se3.g2o",
                                  "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"
                                  "VERTEX_SE3:QUAT 1 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n"
                                  "# a comment\n"
                                  "EDGE_SE3:QUAT 0 1 1 2 3 0 0 0.7071067811865476 0.7071067811865476 "
                                  "1 0 0 0 0 0 2 0 0 0 0 3 0 0 0 4 0 0 5 0 6\n");
  const PoseGraphFile f = readPoseGraph(p);
  REQUIRE(f.is3d);
  REQUIRE(f.edges3.size() == 1);
  const SE3& z = f.edges3[0].measured;
  CHECK((z.translation() - Vector3(1, 2, 3)).norm() < 1e-12);
  CHECK(z.rotation().log().z() == Approx(M_PI / 2));
  // g2o diag(1, 2, 3 | 4, 5, 6) over [t; r] → ours diag(4, 5, 6 | 1, 2, 3) over [r; t].
  Vector6 expected;
  expected << 4, 5, 6, 1, 2, 3;
  CHECK((f.edges3[0].information.diagonal() - expected).norm() < 1e-12);
  CHECK(f.vertices.at<SE3>(X(1)).isApprox(z, 1e-12));
  CHECK(f.factors().error(f.vertices) == Approx(0.0).margin(1e-20));
}

TEST_CASE("Malformed pose-graph lines are reported with file and line", "[io]") {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "missing theta, |:2"},
      {"VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "edge refers to vertex 1|:2"},
      {"EDGE_SE2 0 1 1 0 zero 1 0 0 1 0 1\n", "bad number 'zero'|:1"},
      {"EDGE_SE2 0 1 1 0 0 1 0 0 -1 0 1\n", "information matrix is not positive definite|:1"},
      {"EDGE_SE2 0 1 1 0 nan 1 0 0 1 0 1\n", "bad number 'nan'|:1"},
      {"EDGE_SE3:QUAT 0 1 0 0 0 0 0 0 0 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n",
       "quaternion has zero norm|:1"},
      {"EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1 7\n", "unexpected extra field '7'|:1"},
      {"LANDMARK 3 4\n", "unsupported record 'LANDMARK'|:1"},
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n", "3D record in a 2D pose graph|:2"},
      {"# only a comment\n", "no edges|"},
  };
  int n = 0;
  for (const Case& c : cases) {
    const std::string p = writeTemp("bad" + std::to_string(n++) + ".g2o", c.text);
    INFO(c.text);
    // "<what>, <file>:<line>": the message, then where.
    const std::string expect = c.expect;
    const std::string what = expect.substr(0, expect.find('|')), line = expect.substr(expect.find('|') + 1);
    CHECK_THROWS_WITH(readPoseGraph(p), Catch::Contains(what) && Catch::EndsWith(p + line));
  }
  CHECK_THROWS_WITH(readPoseGraph("/nonexistent/graph.g2o"), Catch::Contains("cannot open"));
}

TEST_CASE("Arbitrary bytes give an InputError, never a crash", "[io]") {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 400);
  const std::string valid = "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n";
  for (int trial = 0; trial < 300; ++trial) {
    std::string text;
    if (trial % 2) {
      text = valid;  // mutate a valid file
      for (int k = 0; k < 1 + trial % 5; ++k) text[rng() % text.size()] = static_cast<char>(byte(rng));
    } else {
      for (int k = len(rng); k > 0; --k) text += static_cast<char>(byte(rng));
    }
    const std::string p = writeTemp("fuzz.g2o", text);
    try {
      const PoseGraphFile f = readPoseGraph(p);
      CHECK(f.numEdges() >= 1);  // parsed: must be a real graph
    } catch (const InputError&) {
      SUCCEED();
    }
  }
}

TEST_CASE("TORO and g2o versions of sphere2500 and w20000 define the same problem", "[io][data]") {
  for (const auto& [toro, g2o] :
       {std::pair<const char*, const char*>{"gtsam_graphs/sphere2500.txt", "pose_graphs/sphere2500.g2o"},
        {"gtsam_graphs/w20000.txt", "pose_graphs/w20000.g2o"}}) {
    const PoseGraphFile a = readPoseGraph(testing::requireData(toro));
    const PoseGraphFile b = readPoseGraph(testing::requireData(g2o));
    CHECK(a.numEdges() == b.numEdges());
    CHECK(a.vertices.empty());
    // The g2o vertices are the odometry chain; ours, composed from the TORO edges, must match.
    const Values chain = a.initialGuess();
    REQUIRE(chain.size() == b.vertices.size());
    const double ea = a.factors().error(chain), eb = b.factors().error(b.vertices);
    INFO(toro << " " << ea << " vs " << eb);
    // The g2o vertices are printed with six digits, hence the tolerance.
    CHECK(ea == Approx(eb).epsilon(1e-5));
  }
}

TEST_CASE("Written g2o files read back to the same graph", "[io]") {
  const std::string p = writeTemp("loop.g2o",
                                  "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0.5\nVERTEX_SE2 2 1 1 1.5\n"
                                  "EDGE_SE2 0 1 1 0 0.5 10 1 0 10 0 20\nEDGE_SE2 1 2 1 0 1 10 0 0 10 0 20\n"
                                  "EDGE_SE2 2 0 0.2 1.3 -2.0 5 0 0 5 0 5\n");
  const PoseGraphFile f = readPoseGraph(p);
  const std::string out = writeTemp("loop_out.g2o", "");
  writeG2o(out, f, f.vertices);
  const PoseGraphFile g = readPoseGraph(out);
  REQUIRE(g.numEdges() == 3);
  CHECK(g.factors().error(g.vertices) == Approx(f.factors().error(f.vertices)).epsilon(1e-12));
  CHECK((g.edges2[0].information - f.edges2[0].information).norm() < 1e-12);
}

TEST_CASE("Disconnected poses are named", "[io]") {
  const std::string p =
      writeTemp("split.g2o", "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 5 6 1 0 0 1 0 0 1 0 1\n");
  const PoseGraphFile f = readPoseGraph(p);
  CHECK(f.unreachableFrom(X(0)) == std::vector<Key>{X(5), X(6)});
  CHECK_THROWS_WITH(chordalInitialization(f, X(0), f.initialGuess()), Catch::Contains("x5"));
}

TEST_CASE("Chordal initialisation recovers noise-free poses exactly", "[io]") {
  // A 3D loop with measurements from known poses: the chordal relaxation is then exact.
  std::vector<SE3> truth;
  for (int i = 0; i < 30; ++i)
    truth.push_back(
        SE3::exp((Vector6() << 0.3 * std::sin(i), 0.2 * i, 0.1, i * 0.5, std::cos(i), 0.1 * i).finished()));
  PoseGraphFile f;
  f.is3d = true;
  for (int i = 0; i < 30; ++i)
    for (int j : {i + 1, i + 7})
      if (j < 30)
        f.edges3.push_back({std::uint64_t(i), std::uint64_t(j), truth[i].inverse() * truth[j],
                            Matrix6::Identity() * 10.0, 0});
  Values anchor;
  anchor.insert(X(0), truth[0]);
  const Values init = chordalInitialization(f, X(0), anchor);
  for (int i = 0; i < 30; ++i) CHECK(init.at<SE3>(X(i)).isApprox(truth[i], 1e-6));
}

TEST_CASE("sphere2500: chordal start and LM reach the known optimum region",
          "[optimizer][data][sanitizer_slow]") {
  const PoseGraphFile f = readPoseGraph(testing::requireData("pose_graphs/sphere2500.g2o"));
  const Values init = chordalInitialization(f, X(0), f.vertices);
  OptimizerParams p;
  p.fixed = {X(0)};
  for (OptimizerMethod m : {OptimizerMethod::kLevenbergMarquardt, OptimizerMethod::kDogleg}) {
    p.method = m;
    const OptimizerResult r = optimize(f.factors(), init, p);
    INFO(toString(m) << ": " << r.final_error << " after " << r.iterations << " iterations, "
                     << r.termination);
    // Published optima of this problem: Ceres 1136.29, GTSAM 1136.95 (GTSAM's error convention).
    CHECK(r.converged);
    CHECK(r.final_error < 1137.0);
    CHECK(r.final_error > 1100.0);
  }
}

TEST_CASE("A one-pose-at-a-time replay step reads only the earlier poses its edges reach", "[io]") {
  // Poses 0-1-2-3 in a chain, with a loop closure 3→0 and a duplicate odometry edge 2→3.
  const std::string p = writeTemp("replay.g2o",
                                  "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 2 2 0 0\n"
                                  "VERTEX_SE2 3 3 0 0\n"
                                  "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
                                  "EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\nEDGE_SE2 3 0 -3 0 0 1 0 0 1 0 1\n"
                                  "EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n");
  const PoseGraphFile f = readPoseGraph(p);
  datasets::PoseGraphReplay replay(f);
  REQUIRE(replay.numSteps() == 4);
  CHECK(replay.earlierPoses(0).empty());
  CHECK(replay.earlierPoses(1) == std::vector<Key>{X(0)});
  std::vector<Key> last = replay.earlierPoses(3);
  std::sort(last.begin(), last.end());
  CHECK(last == std::vector<Key>{X(0), X(2)});
  // Those poses' estimates are all the step needs: its guess comes from the newest of them.
  Values earlier;
  earlier.insert(X(0), SE2(0.0, 0.0, 0.0));
  earlier.insert(X(2), SE2(2.0, 0.5, 0.0));
  const datasets::PoseGraphReplay::Step step = replay.step(3, earlier);
  CHECK(step.factors.size() == 3);
  CHECK(step.dropped_edges == 0);
  CHECK((step.values.at<SE2>(X(3)).translation() - Eigen::Vector2d(3.0, 0.5)).norm() < 1e-12);
}
