#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <strata/core/errors.hpp>
#include <strata/core/key.hpp>
#include <strata/factors/bal_problem.hpp>

namespace strata {

namespace {

/// Whitespace-separated tokens with line numbers, for messages that point at the culprit.
class Tokens {
 public:
  explicit Tokens(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw InputError("cannot open BAL file, " + path);
  }
  double number(const char* what) {
    std::string tok;
    while (!(line_stream_ >> tok)) {
      std::string line;
      if (!std::getline(in_, line))
        throw InputError(line_no_ == 0 ? "empty BAL file, " + path_
                                       : std::string("unexpected end of file reading ") + what + ", " + where());
      ++line_no_;
      line_stream_.clear();
      line_stream_.str(line);
    }
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0')
      throw InputError(std::string("not a number '") + tok + "' reading " + what + ", " + where());
    if (!std::isfinite(v)) throw InputError(std::string("non-finite ") + what + ", " + where());
    return v;
  }
  int index(const char* what, int limit) {
    const double v = number(what);
    if (v != std::floor(v) || v < 0 || v >= limit)
      throw InputError(std::string(what) + " " + std::to_string(v) + " out of range [0, " +
                       std::to_string(limit) + "), " + where());
    return static_cast<int>(v);
  }
  std::string where() const { return path_ + ":" + std::to_string(line_no_); }

 private:
  std::string path_;
  std::ifstream in_;
  std::istringstream line_stream_;
  int line_no_ = 0;
};

}  // namespace

BalProblem readBal(const std::string& path) {
  Tokens t(path);
  const int nc = t.index("camera count", 1 << 30), np = t.index("point count", 1 << 30),
            no = t.index("observation count", 1 << 30);
  if (nc == 0 || np == 0 || no == 0) throw InputError("BAL header has a zero count, " + t.where());
  // Grown as the numbers are read, not sized from the header: a corrupt count then ends in
  // "unexpected end of file" instead of allocating what the header claims (2^30 cameras: 77 GB).
  BalProblem p;
  for (int k = 0; k < no; ++k) {
    BalObservation o;
    o.camera = t.index("camera index", nc);
    o.point = t.index("point index", np);
    o.uv.x() = t.number("u");
    o.uv.y() = t.number("v");
    p.observations.push_back(o);
  }
  for (int k = 0; k < nc; ++k) {
    Vector9 c;
    for (int i = 0; i < 9; ++i) c(i) = t.number("camera parameter");
    p.cameras.push_back(c);
  }
  for (int k = 0; k < np; ++k) {
    Vector3 x;
    for (int i = 0; i < 3; ++i) x(i) = t.number("point coordinate");
    p.points.push_back(x);
  }
  return p;
}

void writeBal(const std::string& path, const BalProblem& p) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << p.cameras.size() << ' ' << p.points.size() << ' ' << p.observations.size() << '\n'
      << std::setprecision(17);
  for (const auto& o : p.observations)
    out << o.camera << ' ' << o.point << ' ' << o.uv.x() << ' ' << o.uv.y() << '\n';
  for (const auto& c : p.cameras)
    for (int i = 0; i < 9; ++i) out << c(i) << '\n';
  for (const auto& x : p.points)
    for (int i = 0; i < 3; ++i) out << x(i) << '\n';
  if (!out) throw std::runtime_error("error writing " + path);
}

BalCamera balCameraFromParams(const Vector9& c) {
  return {SE3(SO3::exp(c.head<3>()), c.segment<3>(3)), c(6), c(7), c(8)};
}

Vector9 balCameraToParams(const BalCamera& c) {
  Vector9 v;
  v << c.T_C_W.rotation().log(), c.T_C_W.translation(), c.f, c.k1, c.k2;
  return v;
}

FactorGraph balGraph(const BalProblem& p) {
  FactorGraph g;
  for (const auto& o : p.observations) g.emplace<BalReprojectionFactor>(X(o.camera), L(o.point), o.uv);
  return g;
}

Values balValues(const BalProblem& p) {
  Values v;
  for (std::size_t i = 0; i < p.cameras.size(); ++i) v.insert(X(i), balCameraFromParams(p.cameras[i]));
  for (std::size_t j = 0; j < p.points.size(); ++j) v.insert(L(j), p.points[j]);
  return v;
}

BalProblem balWithValues(const BalProblem& p, const Values& v) {
  BalProblem out = p;
  for (std::size_t i = 0; i < p.cameras.size(); ++i)
    out.cameras[i] = balCameraToParams(v.at<BalCamera>(X(i)));
  for (std::size_t j = 0; j < p.points.size(); ++j) out.points[j] = v.at<Vector3>(L(j));
  return out;
}

}  // namespace strata
