#include <algorithm>
#include <cmath>
#include <cstdio>
#include <strata/frontends/datasets/svg_canvas.hpp>

namespace strata::datasets::svg {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", v);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

double niceStep(double span, int target) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

void begin(std::ostream& o, double width, double height) {
  o << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" << width
    << "' height='" << height << "' viewBox='0 0 " << width << " " << height
    << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='#fafafa'/>\n";
}

double legendEntry(std::ostream& o, double x, double y, const std::string& colour, const std::string& label,
                   bool square, const std::string& dash) {
  if (square)
    o << "<rect x='" << num(x) << "' y='" << num(y - 9) << "' width='22' height='11' fill='" << colour
      << "'/>";
  else
    o << "<line x1='" << num(x) << "' y1='" << num(y - 4) << "' x2='" << num(x + 22) << "' y2='" << num(y - 4)
      << "' stroke='" << colour << "' stroke-width='2.5'"
      << (dash.empty() ? "" : " stroke-dasharray='" + dash + "'") << "/>";
  o << "<text x='" << num(x + 27) << "' y='" << num(y) << "' font-size='12'>" << escape(label) << "</text>\n";
  return x + 40 + 6.8 * static_cast<double>(label.size());
}

Panel::Panel(double px, double py, double pw, double ph, double u0, double u1, double v0, double v1,
             bool equal_aspect, bool log_vertical)
    : x0(px), y0(py), w(pw), h(ph), log_v(log_vertical) {
  if (u1 - u0 < 1e-9) {
    u0 -= 0.5;
    u1 += 0.5;
  }
  if (v1 - v0 < 1e-9) {
    v0 -= 0.5;
    v1 += 0.5;
  }
  const double pu = 0.05 * (u1 - u0), pv = 0.05 * (v1 - v0);
  u0 -= pu;
  u1 += pu;
  v0 -= pv;
  v1 += pv;
  if (equal_aspect) {
    const double scale = std::max((u1 - u0) / w, (v1 - v0) / h);
    const double cu = 0.5 * (u0 + u1), cv = 0.5 * (v0 + v1);
    u0 = cu - 0.5 * scale * w;
    u1 = cu + 0.5 * scale * w;
    v0 = cv - 0.5 * scale * h;
    v1 = cv + 0.5 * scale * h;
  }
  umin = u0;
  umax = u1;
  vmin = v0;
  vmax = v1;
}

double Panel::X(double u) const { return x0 + (u - umin) / (umax - umin) * w; }
double Panel::Y(double v) const { return y0 + h - (v - vmin) / (vmax - vmin) * h; }

void Panel::frame(std::ostream& o, const std::string& title, const std::string& ulabel,
                  const std::string& vlabel) const {
  o << "<rect x='" << num(x0) << "' y='" << num(y0) << "' width='" << num(w) << "' height='" << num(h)
    << "' fill='white' stroke='#444'/>\n";
  o << "<text x='" << num(x0 + w / 2) << "' y='" << num(y0 - 8)
    << "' text-anchor='middle' font-size='15' font-weight='bold'>" << escape(title) << "</text>\n";
  o << "<text x='" << num(x0 + w / 2) << "' y='" << num(y0 + h + 36)
    << "' text-anchor='middle' font-size='13'>" << ulabel << "</text>\n";
  o << "<text transform='translate(" << num(x0 - 46) << "," << num(y0 + h / 2)
    << ") rotate(-90)' text-anchor='middle' font-size='13'>" << vlabel << "</text>\n";
  const double su = niceStep(umax - umin, 6);
  const double sv = log_v ? std::max(1.0, std::round(niceStep(vmax - vmin, 5))) : niceStep(vmax - vmin, 5);
  for (double u = std::ceil(umin / su) * su; u <= umax; u += su) {
    o << "<line x1='" << num(X(u)) << "' y1='" << num(y0) << "' x2='" << num(X(u)) << "' y2='" << num(y0 + h)
      << "' stroke='#eee'/>\n<text x='" << num(X(u)) << "' y='" << num(y0 + h + 16)
      << "' text-anchor='middle' font-size='11'>" << (std::abs(u) < 1e-9 * su ? 0.0 : u) << "</text>\n";
  }
  for (double v = std::ceil(vmin / sv) * sv; v_ticks && v <= vmax; v += sv) {
    o << "<line x1='" << num(x0) << "' y1='" << num(Y(v)) << "' x2='" << num(x0 + w) << "' y2='" << num(Y(v))
      << "' stroke='#eee'/>\n<text x='" << num(x0 - 6) << "' y='" << num(Y(v) + 4)
      << "' text-anchor='end' font-size='11'>";
    if (log_v)
      o << "10<tspan dy='-5' font-size='8'>" << std::lround(v) << "</tspan>";
    else
      o << (std::abs(v) < 1e-9 * sv ? 0.0 : v);
    o << "</text>\n";
  }
}

void Panel::polyline(std::ostream& o, const std::vector<double>& u, const std::vector<double>& v,
                     const std::string& style) const {
  o << "<polyline fill='none' " << style << " points='";
  const std::size_t stride = std::max<std::size_t>(1, u.size() / 4000);
  for (std::size_t i = 0; i < u.size(); i += stride) o << num(X(u[i])) << "," << num(Y(v[i])) << " ";
  if (!u.empty()) o << num(X(u.back())) << "," << num(Y(v.back()));
  o << "'/>\n";
}

void Panel::band(std::ostream& o, double u0, double u1, double v0, double v1, const std::string& fill,
                 double opacity) const {
  const double xa = std::clamp(X(std::min(u0, u1)), x0, x0 + w),
               xb = std::clamp(X(std::max(u0, u1)), x0, x0 + w);
  const double ya = std::clamp(Y(std::max(v0, v1)), y0, y0 + h),
               yb = std::clamp(Y(std::min(v0, v1)), y0, y0 + h);
  if (xb <= xa || yb <= ya) return;
  o << "<rect x='" << num(xa) << "' y='" << num(ya) << "' width='" << num(xb - xa) << "' height='"
    << num(yb - ya) << "' fill='" << fill << "'"
    << (opacity < 1.0 ? " fill-opacity='" + num(opacity) + "'" : "") << "/>\n";
}

}  // namespace strata::datasets::svg
