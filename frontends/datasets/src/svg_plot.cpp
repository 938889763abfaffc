#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <strata/frontends/datasets/svg_canvas.hpp>
#include <strata/frontends/datasets/svg_plot.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets {
namespace {

using svg::num;
using svg::Panel;

void trajectoryView(std::ostream& o, const EvaluationResult& r, int a, int b, const Panel& p,
                    std::size_t worst) {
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
    o << "<line x1='" << num(p.X(gu[i])) << "' y1='" << num(p.Y(gv[i])) << "' x2='" << num(p.X(eu[i]))
      << "' y2='" << num(p.Y(ev[i])) << "' stroke='#aaa' stroke-width='0.8'/>\n";
  p.polyline(o, gu, gv, "stroke='#1f3fbf' stroke-width='1.6'");
  p.polyline(o, eu, ev, "stroke='#d62728' stroke-width='1.3'");
  if (!gu.empty()) {
    o << "<circle cx='" << num(p.X(gu[0])) << "' cy='" << num(p.Y(gv[0])) << "' r='4' fill='#1f3fbf'/>\n";
    o << "<circle cx='" << num(p.X(eu[worst])) << "' cy='" << num(p.Y(ev[worst]))
      << "' r='7' fill='none' stroke='black' stroke-width='1.5'/>\n";
  }
}

}  // namespace

std::string trajectoryPlotSvg(const EvaluationResult& r, const std::string& title) {
  std::ostringstream o;
  const double W = 1200, H = 920;
  svg::begin(o, W, H);
  o << "<text x='" << W / 2 << "' y='28' text-anchor='middle' font-size='18' font-weight='bold'>"
    << svg::escape(title) << "</text>\n";
  char summary[256];
  std::snprintf(
      summary, sizeof(summary),
      "matched %zu   ATE rmse %.4f m  mean %.4f m  max %.4f m   RPE %.3f %%  %.4f deg/m   scale %.4f",
      r.matched, r.ate_rmse_m, r.ate_mean_m, r.ate_max_m, r.rpe.trans_pct, r.rpe.rot_deg_per_m,
      r.alignment.scale());
  o << "<text x='" << W / 2 << "' y='50' text-anchor='middle' font-size='13'>" << summary << "</text>\n";
  // Legend.
  o << "<line x1='80' y1='72' x2='110' y2='72' stroke='#1f3fbf' stroke-width='2'/><text x='115' y='76' "
       "font-size='12'>ground truth</text>\n"
    << "<line x1='220' y1='72' x2='250' y2='72' stroke='#d62728' stroke-width='2'/><text x='255' y='76' "
       "font-size='12'>estimate (aligned)</text>\n"
    << "<line x1='390' y1='72' x2='420' y2='72' stroke='#aaa'/><text x='425' y='76' font-size='12'>error at "
       "matched poses</text>\n"
    << "<circle cx='590' cy='72' r='6' fill='none' stroke='black'/><text x='600' y='76' "
       "font-size='12'>largest error</text>\n"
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
  err.frame(o, "position error over time", r.by_index ? "pose index" : "time since first matched pose [s]",
            "error [m]");
  err.polyline(o, t, e, "stroke='#d62728' stroke-width='1.2'");
  o << "<line x1='" << num(err.X(0)) << "' y1='" << num(err.Y(r.ate_rmse_m)) << "' x2='" << num(err.X(tmax))
    << "' y2='" << num(err.Y(r.ate_rmse_m)) << "' stroke='black' stroke-dasharray='6,4'/>\n<text x='"
    << num(err.X(tmax) - 4) << "' y='" << num(err.Y(r.ate_rmse_m) - 4)
    << "' text-anchor='end' font-size='11'>RMSE " << num(r.ate_rmse_m) << " m</text>\n";
  if (!t.empty())
    o << "<circle cx='" << num(err.X(t[worst])) << "' cy='" << num(err.Y(e[worst]))
      << "' r='6' fill='none' stroke='black'/>\n"
      << "<text x='" << num(err.X(t[worst]) + 8) << "' y='" << num(err.Y(e[worst]) + 12)
      << "' font-size='11'>max " << num(e[worst]) << " m at " << num(t[worst]) << (r.by_index ? "" : " s")
      << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

void writeTrajectoryPlot(const std::string& path, const EvaluationResult& r, const std::string& title) {
  writeTextFile(path, trajectoryPlotSvg(r, title));
}

}  // namespace strata::datasets
