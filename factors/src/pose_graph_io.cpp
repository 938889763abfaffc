#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <queue>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/factors/between_factor.hpp>
#include <strata/factors/pose_graph_io.hpp>
#include <unordered_map>

namespace strata {

namespace {

class LineReader {
 public:
  LineReader(const std::string& path, int line, const std::string& text) : path_(path), line_(line), in_(text) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(what + ", " + path_ + ":" + std::to_string(line_));
  }
  double number(const char* what) {
    std::string tok;
    if (!(in_ >> tok)) fail(std::string("missing ") + what);
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
      fail(std::string("bad number '") + tok.substr(0, 40) + "' for " + what);
    return v;
  }
  std::uint64_t id(const char* what) {
    const double v = number(what);
    if (v < 0 || v != std::floor(v) || v > 1e15) fail(std::string("bad vertex id for ") + what);
    return static_cast<std::uint64_t>(v);
  }
  void expectEnd() {
    std::string extra;
    if (in_ >> extra) fail("unexpected extra field '" + extra.substr(0, 40) + "'");
  }

 private:
  std::string path_;
  int line_;
  std::istringstream in_;
};

Eigen::MatrixXd readUpperTriangle(LineReader& r, int n) {
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) m(i, j) = m(j, i) = r.number("information entry");
  return m;
}

/// Fields in order (function arguments would be evaluated in an unspecified order).
Vector3 readVector3(LineReader& r) {
  Vector3 v;
  v.x() = r.number("x");
  v.y() = r.number("y");
  v.z() = r.number("z");
  return v;
}

Eigen::Quaterniond readQuaternion(LineReader& r) {
  const double x = r.number("qx"), y = r.number("qy"), z = r.number("qz"), w = r.number("qw");
  const Eigen::Quaterniond q(w, x, y, z);
  if (q.norm() < 1e-9) r.fail("quaternion has zero norm");
  return q.normalized();
}

/// Rz(yaw)·Ry(pitch)·Rx(roll), TORO's (and GTSAM's Rot3::Ypr) convention.
SO3 fromRollPitchYaw(double roll, double pitch, double yaw) {
  return SO3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())));
}

template <int N>
Eigen::Matrix<double, N, N> checkedInformation(LineReader& r, const Eigen::MatrixXd& info) {
  Eigen::LLT<Eigen::MatrixXd> llt(info);
  if (llt.info() != Eigen::Success) r.fail("information matrix is not positive definite");
  return info;
}

/// g2o [t; r] ↔ our [r; t].
Matrix6 swapBlocks(const Matrix6& m) {
  Matrix6 out;
  out << m.block<3, 3>(3, 3), m.block<3, 3>(3, 0), m.block<3, 3>(0, 3), m.block<3, 3>(0, 0);
  return out;
}

}  // namespace

PoseGraphFile readPoseGraph(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open file, " + path);
  PoseGraphFile f;
  f.path = path;
  bool seen2d = false, seen3d = false;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find('\0') != std::string::npos) throw InputError("binary data, " + path + ":" + std::to_string(line));
    std::istringstream probe(text);
    std::string tag;
    if (!(probe >> tag) || tag[0] == '#') continue;
    LineReader r(path, line, text.substr(text.find(tag) + tag.size()));
    auto set2d = [&] {
      if (seen3d) r.fail("2D record in a 3D pose graph");
      seen2d = true;
    };
    auto set3d = [&] {
      if (seen2d) r.fail("3D record in a 2D pose graph");
      seen3d = true;
    };
    auto addVertex = [&](std::uint64_t id, auto pose) {
      if (f.vertices.exists(X(id))) r.fail("vertex " + std::to_string(id) + " defined twice");
      f.vertices.insert(X(id), pose);
    };
    if (tag == "VERTEX_SE2" || tag == "VERTEX2") {
      set2d();
      const std::uint64_t id = r.id("vertex id");
      const double x = r.number("x"), y = r.number("y"), th = r.number("theta");
      r.expectEnd();
      addVertex(id, SE2(x, y, th));
    } else if (tag == "VERTEX_SE3:QUAT") {
      set3d();
      const std::uint64_t id = r.id("vertex id");
      const Vector3 t = readVector3(r);
      const Eigen::Quaterniond q = readQuaternion(r);
      r.expectEnd();
      addVertex(id, SE3(q, t));
    } else if (tag == "VERTEX3") {
      set3d();
      const std::uint64_t id = r.id("vertex id");
      const Vector3 t = readVector3(r);
      const double roll = r.number("roll"), pitch = r.number("pitch"), yaw = r.number("yaw");
      r.expectEnd();
      addVertex(id, SE3(fromRollPitchYaw(roll, pitch, yaw), t));
    } else if (tag == "EDGE_SE2" || tag == "EDGE2") {
      set2d();
      PoseEdge<SE2> e;
      e.line = line;
      e.from = r.id("first vertex id");
      e.to = r.id("second vertex id");
      const double x = r.number("x"), y = r.number("y"), th = r.number("theta");
      e.measured = SE2(x, y, th);
      Eigen::MatrixXd m(3, 3);
      if (tag == "EDGE2") {
        // TORO orders the six numbers I11 I12 I22 I33 I13 I23; some files (w20000.txt) write the
        // upper triangle row by row instead. Take TORO's order unless only the other one gives a
        // positive-definite matrix. Like GTSAM 4.3, read the result as a covariance.
        double v[6];
        for (double& x : v) x = r.number("covariance entry");
        m << v[0], v[1], v[4], v[1], v[2], v[5], v[4], v[5], v[3];
        Eigen::LLT<Eigen::MatrixXd> llt(m);
        if (llt.info() != Eigen::Success) {
          m << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
          llt.compute(m);
        }
        if (llt.info() != Eigen::Success) r.fail("covariance matrix is not positive definite");
        m = llt.solve(Eigen::MatrixXd::Identity(3, 3));
        m = 0.5 * (m + m.transpose());
      } else {
        m = readUpperTriangle(r, 3);
      }
      r.expectEnd();
      e.information = checkedInformation<3>(r, m);
      f.edges2.push_back(e);
    } else if (tag == "EDGE_SE3:QUAT" || tag == "EDGE3") {
      set3d();
      PoseEdge<SE3> e;
      e.line = line;
      e.from = r.id("first vertex id");
      e.to = r.id("second vertex id");
      const Vector3 t = readVector3(r);
      if (tag == "EDGE3") {
        const double roll = r.number("roll"), pitch = r.number("pitch"), yaw = r.number("yaw");
        e.measured = SE3(fromRollPitchYaw(roll, pitch, yaw), t);
        e.information = checkedInformation<6>(r, readUpperTriangle(r, 6));
      } else {
        e.measured = SE3(readQuaternion(r), t);
        e.information = swapBlocks(checkedInformation<6>(r, readUpperTriangle(r, 6)));
      }
      r.expectEnd();
      f.edges3.push_back(e);
    } else if (tag == "EQUIV") {
      // TORO: two ids are the same place. GTSAM ignores these; so do we, but count them.
      r.id("first vertex id");
      r.id("second vertex id");
      r.expectEnd();
      ++f.ignored_equivalences;
    } else if (tag == "FIX") {
      const std::uint64_t id = r.id("vertex id");
      r.expectEnd();
      f.fixed.insert(X(id));
    } else {
      r.fail("unsupported record '" + tag.substr(0, 40) + "' (supported: VERTEX_SE2, EDGE_SE2, VERTEX_SE3:QUAT, "
             "EDGE_SE3:QUAT, VERTEX2, EDGE2, VERTEX3, EDGE3, FIX, EQUIV)");
    }
  }
  if (in.bad()) throw InputError("read error, " + path);
  f.is3d = seen3d;
  if (f.numEdges() == 0) throw InputError("no edges (not a pose graph?), " + path);
  if (!f.vertices.empty()) {
    auto check = [&](std::uint64_t id, int l) {
      if (!f.vertices.exists(X(id)))
        throw InputError("edge refers to vertex " + std::to_string(id) + ", which is not defined, " + path + ":" + std::to_string(l));
    };
    for (const auto& e : f.edges2) check(e.from, e.line), check(e.to, e.line);
    for (const auto& e : f.edges3) check(e.from, e.line), check(e.to, e.line);
  }
  return f;
}

FactorGraph PoseGraphFile::factors() const {
  FactorGraph g;
  for (const auto& e : edges2)
    g.emplace<BetweenFactor<SE2>>(X(e.from), X(e.to), e.measured, NoiseModel::information(e.information));
  for (const auto& e : edges3)
    g.emplace<BetweenFactor<SE3>>(X(e.from), X(e.to), e.measured, NoiseModel::information(e.information));
  return g;
}

std::vector<Key> PoseGraphFile::poseKeys() const {
  std::set<Key> ks;
  for (const auto& kv : vertices) ks.insert(kv.first);
  for (const auto& e : edges2) ks.insert(X(e.from)), ks.insert(X(e.to));
  for (const auto& e : edges3) ks.insert(X(e.from)), ks.insert(X(e.to));
  return {ks.begin(), ks.end()};
}

namespace {
/// The odometry chain: x_{i+1} = x_i · Z_{i,i+1} along sequential edges from the smallest id; then
/// a breadth-first pass over any edge for poses the chain does not reach.
template <class T>
void composeChain(const std::vector<PoseEdge<T>>& edges, const std::vector<Key>& keys, Values& out) {
  std::unordered_map<Key, std::vector<std::size_t>> adj;
  std::unordered_map<std::uint64_t, std::size_t> sequential;  // from id → edge (from, from + 1)
  for (std::size_t i = 0; i < edges.size(); ++i) {
    adj[X(edges[i].from)].push_back(i);
    adj[X(edges[i].to)].push_back(i);
    if (edges[i].to == edges[i].from + 1) sequential.emplace(edges[i].from, i);
  }
  if (!out.exists(keys.front())) out.insert(keys.front(), T());
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    const auto it = sequential.find(keyIndex(keys[i]));
    if (it == sequential.end() || !out.exists(keys[i]) || out.exists(keys[i + 1]) || X(edges[it->second].to) != keys[i + 1])
      continue;
    out.insert(keys[i + 1], out.at<T>(keys[i]) * edges[it->second].measured);
  }
  std::queue<Key> q;
  for (const auto& kv : out) q.push(kv.first);
  while (!q.empty()) {
    const Key k = q.front();
    q.pop();
    const T xk = out.at<T>(k);
    for (std::size_t i : adj[k]) {
      const auto& e = edges[i];
      const bool forward = X(e.from) == k;
      const Key other = forward ? X(e.to) : X(e.from);
      if (out.exists(other)) continue;
      out.insert(other, forward ? xk * e.measured : xk * e.measured.inverse());
      q.push(other);
    }
  }
}
}  // namespace

Values PoseGraphFile::initialGuess() const {
  Values out = vertices;
  const std::vector<Key> keys = poseKeys();
  if (keys.empty()) return out;
  if (is3d) composeChain(edges3, keys, out);
  else composeChain(edges2, keys, out);
  // Without vertices the chain starts at the smallest id alone; poses elsewhere stay absent.
  return out;
}

std::vector<Key> PoseGraphFile::unreachableFrom(Key anchor) const {
  std::unordered_map<Key, std::vector<Key>> adj;
  auto link = [&](std::uint64_t a, std::uint64_t b) {
    adj[X(a)].push_back(X(b));
    adj[X(b)].push_back(X(a));
  };
  for (const auto& e : edges2) link(e.from, e.to);
  for (const auto& e : edges3) link(e.from, e.to);
  std::set<Key> seen{anchor};
  std::vector<Key> stack{anchor};
  while (!stack.empty()) {
    const Key k = stack.back();
    stack.pop_back();
    for (Key o : adj[k])
      if (seen.insert(o).second) stack.push_back(o);
  }
  std::vector<Key> out;
  for (Key k : poseKeys())
    if (!seen.count(k)) out.push_back(k);
  return out;
}

void writeG2o(const std::string& path, const PoseGraphFile& file, const Values& values) {
  std::ofstream out(path);
  if (!out) throw InputError("cannot write file, " + path);
  out << std::setprecision(17);
  for (Key k : file.poseKeys()) {
    if (!values.exists(k)) continue;
    if (file.is3d) {
      const SE3& T = values.at<SE3>(k);
      const Eigen::Quaterniond q = T.quaternion();
      out << "VERTEX_SE3:QUAT " << keyIndex(k) << ' ' << T.translation().x() << ' ' << T.translation().y() << ' '
          << T.translation().z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
    } else {
      const SE2& T = values.at<SE2>(k);
      out << "VERTEX_SE2 " << keyIndex(k) << ' ' << T.x() << ' ' << T.y() << ' ' << T.theta() << '\n';
    }
  }
  for (const auto& e : file.edges2) {
    out << "EDGE_SE2 " << e.from << ' ' << e.to << ' ' << e.measured.x() << ' ' << e.measured.y() << ' '
        << e.measured.theta();
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) out << ' ' << e.information(i, j);
    out << '\n';
  }
  for (const auto& e : file.edges3) {
    const Eigen::Quaterniond q = e.measured.quaternion();
    const Vector3& t = e.measured.translation();
    out << "EDGE_SE3:QUAT " << e.from << ' ' << e.to << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x()
        << ' ' << q.y() << ' ' << q.z() << ' ' << q.w();
    const Matrix6 g2o = swapBlocks(e.information);  // the swap is its own inverse
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) out << ' ' << g2o(i, j);
    out << '\n';
  }
  if (!out) throw InputError("write failed, " + path);
}

}  // namespace strata
