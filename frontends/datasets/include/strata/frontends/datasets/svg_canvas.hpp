// The small SVG toolkit the plots share (trajectory evaluation report, vlio_run's run picture):
// a document header, number formatting and escaping, and a Panel that maps data coordinates into a
// pixel box with a frame, grid, tick labels and axis titles (linear or log10 vertical axis).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace strata::datasets::svg {

/// Fixed-point with 2 decimals: pixel coordinates.
std::string num(double v);
/// Escapes < > & for SVG text.
std::string escape(const std::string& s);
/// Tick spacing 1, 2 or 5 × 10^k giving about `target` ticks over `span`.
double niceStep(double span, int target);

/// `<?xml …><svg …>` with a light background; close with `</svg>`.
void begin(std::ostream& o, double width, double height);
/// A legend entry at (x, y): a short line (or a filled square when `square`) and its label.
/// Returns the x where the next entry may start.
double legendEntry(std::ostream& o, double x, double y, const std::string& colour, const std::string& label,
                   bool square = false, const std::string& dash = "");

/// Maps data (u, v) into the pixel box (x0, y0, w, h). The ranges are padded by 5 %;
/// `equal_aspect` widens one of them so that metres are square (trajectory views). With
/// `log_v` the vertical data are given as log10 values and the ticks are labelled 10^k.
struct Panel {
  double x0 = 0, y0 = 0, w = 1, h = 1;
  double umin = 0, umax = 1, vmin = 0, vmax = 1;
  bool log_v = false;
  bool v_ticks = true;  ///< false: no vertical grid or tick labels (rows of events)

  Panel(double px, double py, double pw, double ph, double u0, double u1, double v0, double v1,
        bool equal_aspect, bool log_vertical = false);
  double X(double u) const;
  double Y(double v) const;

  /// White box, grid, ticks, title above, axis labels below and left.
  void frame(std::ostream& o, const std::string& title, const std::string& ulabel,
             const std::string& vlabel) const;
  /// At most ~4000 vertices (enough for the eye, keeps the file small); `style` is raw attributes.
  void polyline(std::ostream& o, const std::vector<double>& u, const std::vector<double>& v,
                const std::string& style) const;
  /// A filled rectangle spanning [u0, u1] in data and [v0, v1] in data (clipped to the box).
  void band(std::ostream& o, double u0, double u1, double v0, double v1, const std::string& fill,
            double opacity = 1.0) const;
};

}  // namespace strata::datasets::svg
