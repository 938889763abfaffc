#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <strata/frontends/datasets/svg_plot.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", v);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

// Tick spacing 1, 2 or 5 × 10^k giving about `target` ticks over `span`.
double niceStep(double span, int target) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

// A panel maps data (u, v) into a pixel box; equal_aspect keeps metres square in the views.
struct Panel {
  double x0, y0, w, h;     // pixel box
  double umin, umax, vmin, vmax;

  Panel(double px, double py, double pw, double ph, double u0, double u1, double v0, double v1, bool equal_aspect)
      : x0(px), y0(py), w(pw), h(ph) {
    if (u1 - u0 < 1e-9) { u0 -= 0.5; u1 += 0.5; }
    if (v1 - v0 < 1e-9) { v0 -= 0.5; v1 += 0.5; }
    const double pu = 0.05 * (u1 - u0), pv = 0.05 * (v1 - v0);
    u0 -= pu; u1 += pu; v0 -= pv; v1 += pv;
    if (equal_aspect) {
      const double scale = std::max((u1 - u0) / w, (v1 - v0) / h);
      const double cu = 0.5 * (u0 + u1), cv = 0.5 * (v0 + v1);
      u0 = cu - 0.5 * scale * w; u1 = cu + 0.5 * scale * w;
      v0 = cv - 0.5 * scale * h; v1 = cv + 0.5 * scale * h;
    }
    umin = u0; umax = u1; vmin = v0; vmax = v1;
  }
  double X(double u) const { return x0 + (u - umin) / (umax - umin) * w; }
  double Y(double v) const { return y0 + h - (v - vmin) / (vmax - vmin) * h; }

  void frame(std::ostream& o, const std::string& title, const std::string& ulabel, const std::string& vlabel) const {
    o << "<rect x='" << num(x0) << "' y='" << num(y0) << "' width='" << num(w) << "' height='" << num(h)
      << "' fill='white' stroke='#444'/>\n";
    o << "<text x='" << num(x0 + w / 2) << "' y='" << num(y0 - 8) << "' text-anchor='middle' font-size='15' font-weight='bold'>"
      << escape(title) << "</text>\n";
    o << "<text x='" << num(x0 + w / 2) << "' y='" << num(y0 + h + 36) << "' text-anchor='middle' font-size='13'>" << ulabel << "</text>\n";
    o << "<text transform='translate(" << num(x0 - 46) << "," << num(y0 + h / 2) << ") rotate(-90)' text-anchor='middle' font-size='13'>"
      << vlabel << "</text>\n";
    const double su = niceStep(umax - umin, 6), sv = niceStep(vmax - vmin, 5);
    for (double u = std::ceil(umin / su) * su; u <= umax; u += su) {
      o << "<line x1='" << num(X(u)) << "' y1='" << num(y0) << "' x2='" << num(X(u)) << "' y2='" << num(y0 + h)
        << "' stroke='#eee'/>\n<text x='" << num(X(u)) << "' y='" << num(y0 + h + 16) << "' text-anchor='middle' font-size='11'>"
        << (std::abs(u) < 1e-9 * su ? 0.0 : u) << "</text>\n";
    }
    for (double v = std::ceil(vmin / sv) * sv; v <= vmax; v += sv) {
      o << "<line x1='" << num(x0) << "' y1='" << num(Y(v)) << "' x2='" << num(x0 + w) << "' y2='" << num(Y(v))
        << "' stroke='#eee'/>\n<text x='" << num(x0 - 6) << "' y='" << num(Y(v) + 4) << "' text-anchor='end' font-size='11'>"
        << (std::abs(v) < 1e-9 * sv ? 0.0 : v) << "</text>\n";
    }
  }

  void polyline(std::ostream& o, const std::vector<double>& u, const std::vector<double>& v, const std::string& style) const {
    o << "<polyline fill='none' " << style << " points='";
    // At most ~4000 vertices: enough for the eye, keeps the file small.
    const std::size_t stride = std::max<std::size_t>(1, u.size() / 4000);
    for (std::size_t i = 0; i < u.size(); i += stride) o << num(X(u[i])) << "," << num(Y(v[i])) << " ";
    if (!u.empty()) o << num(X(u.back())) << "," << num(Y(v.back()));
    o << "'/>\n";
  }
};

void trajectoryView(std::ostream& o, const EvaluationResult& r, int a, int b, const Panel& p, std::size_t worst) {
  std::vector<double> gu, gv, eu, ev;
  for (std::size_t i = 0; i < r.gt.size(); ++i) {
    gu.push_back(r.gt[i].translation()(a));
    gv.push_back(r.gt[i].translation()(b));
    eu.push_back(r.est_aligned[i].translation()(a));
    ev.push_back(r.est_aligned[i].translation()(b));
  }
  // Error whiskers: about 150 of them, so a drift shows as a fan of growing grey lines.
  const std::size_t stride = std::max<std::size_t>(1, gu.size() / 150);
  for (std::size_t i = 0; i < gu.size(); i += stride)
    o << "<line x1='" << num(p.X(gu[i])) << "' y1='" << num(p.Y(gv[i])) << "' x2='" << num(p.X(eu[i])) << "' y2='"
      << num(p.Y(ev[i])) << "' stroke='#aaa' stroke-width='0.8'/>\n";
  p.polyline(o, gu, gv, "stroke='#1f3fbf' stroke-width='1.6'");
  p.polyline(o, eu, ev, "stroke='#d62728' stroke-width='1.3'");
  if (!gu.empty()) {
    o << "<circle cx='" << num(p.X(gu[0])) << "' cy='" << num(p.Y(gv[0])) << "' r='4' fill='#1f3fbf'/>\n";
    o << "<circle cx='" << num(p.X(eu[worst])) << "' cy='" << num(p.Y(ev[worst])) << "' r='7' fill='none' stroke='black' stroke-width='1.5'/>\n";
  }
}

}  // namespace

std::string trajectoryPlotSvg(const EvaluationResult& r, const std::string& title) {
  std::ostringstream o;
  const double W = 1200, H = 920;
  o << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' viewBox='0 0 " << W << " " << H << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='#fafafa'/>\n";
  o << "<text x='" << W / 2 << "' y='28' text-anchor='middle' font-size='18' font-weight='bold'>" << escape(title) << "</text>\n";
  char summary[256];
  std::snprintf(
      summary, sizeof(summary),
      "matched %zu   ATE rmse %.4f m  mean %.4f m  max %.4f m   RPE %.3f %%  %.4f deg/m   scale %.4f",
      r.matched, r.ate_rmse_m, r.ate_mean_m, r.ate_max_m, r.rpe.trans_pct, r.rpe.rot_deg_per_m,
      r.alignment.scale());
  o << "<text x='" << W / 2 << "' y='50' text-anchor='middle' font-size='13'>" << summary << "</text>\n";
  // Legend.
  o << "<line x1='80' y1='72' x2='110' y2='72' stroke='#1f3fbf' stroke-width='2'/><text x='115' y='76' font-size='12'>ground truth</text>\n"
    << "<line x1='220' y1='72' x2='250' y2='72' stroke='#d62728' stroke-width='2'/><text x='255' y='76' font-size='12'>estimate (aligned)</text>\n"
    << "<line x1='390' y1='72' x2='420' y2='72' stroke='#aaa'/><text x='425' y='76' font-size='12'>error at matched poses</text>\n"
    << "<circle cx='590' cy='72' r='6' fill='none' stroke='black'/><text x='600' y='76' font-size='12'>largest error</text>\n"
    << "<circle cx='720' cy='72' r='4' fill='#1f3fbf'/><text x='728' y='76' font-size='12'>start</text>\n";

  std::size_t worst = 0;
  for (std::size_t i = 0; i < r.position_error_m.size(); ++i)
    if (r.position_error_m[i] > r.position_error_m[worst]) worst = i;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (std::size_t i = 0; i < r.gt.size(); ++i) {
    lo = lo.cwiseMin(r.gt[i].translation()).cwiseMin(r.est_aligned[i].translation());
    hi = hi.cwiseMax(r.gt[i].translation()).cwiseMax(r.est_aligned[i].translation());
  }
  if (r.gt.empty()) lo = hi = Eigen::Vector3d::Zero();
  const Panel top(80, 110, 500, 440, lo.x(), hi.x(), lo.y(), hi.y(), true);
  const Panel side(670, 110, 500, 440, lo.x(), hi.x(), lo.z(), hi.z(), true);
  top.frame(o, "top view", "x [m]", "y [m]");
  trajectoryView(o, r, 0, 1, top, worst);
  side.frame(o, "side view", "x [m]", "z [m]");
  trajectoryView(o, r, 0, 2, side, worst);

  std::vector<double> t, e;
  for (std::size_t i = 0; i < r.t_ns.size(); ++i) {
    t.push_back((r.by_index ? 1.0 : 1e-9) * static_cast<double>(r.t_ns[i] - r.t_ns.front()));
    e.push_back(r.position_error_m[i]);
  }
  const double tmax = t.empty() ? 1.0 : t.back();
  const Panel err(80, 640, 1090, 220, 0.0, tmax, 0.0, std::max(r.ate_max_m, 1e-6), false);
  err.frame(o, "position error over time", r.by_index ? "pose index" : "time since first matched pose [s]", "error [m]");
  err.polyline(o, t, e, "stroke='#d62728' stroke-width='1.2'");
  o << "<line x1='" << num(err.X(0)) << "' y1='" << num(err.Y(r.ate_rmse_m)) << "' x2='" << num(err.X(tmax)) << "' y2='"
    << num(err.Y(r.ate_rmse_m)) << "' stroke='black' stroke-dasharray='6,4'/>\n<text x='" << num(err.X(tmax) - 4) << "' y='"
    << num(err.Y(r.ate_rmse_m) - 4) << "' text-anchor='end' font-size='11'>RMSE " << num(r.ate_rmse_m) << " m</text>\n";
  if (!t.empty())
    o << "<circle cx='" << num(err.X(t[worst])) << "' cy='" << num(err.Y(e[worst])) << "' r='6' fill='none' stroke='black'/>\n"
      << "<text x='" << num(err.X(t[worst]) + 8) << "' y='" << num(err.Y(e[worst]) + 12) << "' font-size='11'>max "
      << num(e[worst]) << " m at " << num(t[worst]) << (r.by_index ? "" : " s") << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

void writeTrajectoryPlot(const std::string& path, const EvaluationResult& r, const std::string& title) {
  writeTextFile(path, trajectoryPlotSvg(r, title));
}

}  // namespace strata::datasets
