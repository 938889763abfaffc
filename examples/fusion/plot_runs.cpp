// plot_runs --dataset DIR --run NAME=RUN_DIR [--run …] [--unavailable NAME=REASON …]
//           [--scenario NAME] [--title T] --out FILE.svg [--json]
// One SVG of several vlio_run runs on the same dataset: the trajectories (position + yaw aligned
// to the ground truth, as vlio_run's ATE) in a top view (x–y) and a side view (along-track
// distance of the ground truth against z), above a timeline of the LiDAR condition number, the
// visual health, the gate's decision per run and source, and the estimator's time per update.
// With --scenario (a simulator scene) the spaces are drawn in the views and the time the drone
// spends in each (room, corridor, shaft, …) shades the timeline.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <cli.hpp>
#include <strata/frontends/datasets/euroc.hpp>
#include <strata/frontends/datasets/sim_scene.hpp>
#include <strata/frontends/datasets/svg_canvas.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory_eval.hpp>
#include "run_outputs.hpp"

using namespace strata;
using datasets::svg::num;
using datasets::svg::Panel;

namespace {

const char* kRunColours[] = {"#e6550d", "#1f9e89", "#6a3d9a", "#8c564b", "#e377c2", "#7f7f7f"};
const char* kTruthColour = "#222222";
const std::map<std::string, std::string> kStateColours = {{"accept", "#2ca02c"},   {"partial", "#f0a30a"},
                                                          {"reject", "#d62728"},   {"healthy", "#2ca02c"},
                                                          {"degraded", "#f0a30a"}, {"failed", "#d62728"}};
const char* kSegmentFills[] = {"#e8eef7", "#f4efe4"};

struct RunView {
  examples::RunOutputs out;
  datasets::EvaluationResult ev;
  std::string colour;
};

struct Segment {
  std::string name;
  double t0_s = 0.0, t1_s = 0.0;
};

// The ground truth's time (seconds since its start) and along-track distance at each sample.
struct Track {
  std::int64_t t0_ns = 0;
  std::vector<std::int64_t> t_ns;
  std::vector<double> s_m;
  double seconds(std::int64_t t) const { return 1e-9 * static_cast<double>(t - t0_ns); }
  double alongTrack(std::int64_t t) const {
    const auto it = std::lower_bound(t_ns.begin(), t_ns.end(), t);
    const std::size_t i = it == t_ns.end() ? t_ns.size() - 1 : static_cast<std::size_t>(it - t_ns.begin());
    return s_m[i];
  }
};

Track makeTrack(const datasets::Trajectory& gt) {
  Track tr;
  tr.t0_ns = gt.front().t_ns;
  double s = 0.0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    if (i) s += (gt[i].T_W_B.translation() - gt[i - 1].T_W_B.translation()).norm();
    tr.t_ns.push_back(gt[i].t_ns);
    tr.s_m.push_back(s);
  }
  return tr;
}

// The space the drone is in at each ground-truth sample — the last listed space containing it, so
// a shaft wins over the corridor it opens from — merged into time segments.
std::vector<Segment> sceneSegments(const datasets::sim::Scene& scene, const datasets::Trajectory& gt,
                                   const Track& tr) {
  std::vector<Segment> out;
  for (const datasets::StampedPose& p : gt) {
    std::string name = "outside";
    for (const datasets::sim::Box& b : scene.spaces)
      if (b.contains(p.T_W_B.translation())) name = b.name;
    const double t = tr.seconds(p.t_ns);
    if (out.empty() || out.back().name != name) out.push_back({name, t, t});
    out.back().t1_s = t;
  }
  for (std::size_t i = 0; i + 1 < out.size(); ++i) out[i].t1_s = out[i + 1].t0_s;
  return out;
}

// Step 1: trajectories. Top view x–y with equal aspect (its height follows the scene's shape); side
// view along-track vs z. Returns the y below the views.
double drawViews(std::ostream& o, const datasets::Trajectory& gt, const Track& tr,
                 const std::vector<RunView>& runs, const datasets::sim::Scene* scene,
                 const std::vector<Segment>& segments, double y) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : gt) lo = lo.cwiseMin(p.T_W_B.translation()), hi = hi.cwiseMax(p.T_W_B.translation());
  for (const RunView& r : runs)
    for (const SE3& p : r.ev.est_aligned)
      lo = lo.cwiseMin(p.translation()), hi = hi.cwiseMax(p.translation());
  const double top_h = std::clamp(1250.0 * (hi.y() - lo.y() + 1.0) / (hi.x() - lo.x() + 1.0), 160.0, 420.0);
  const Panel top(110, y, 1250, top_h, lo.x(), hi.x(), lo.y(), hi.y(), true);
  const Panel side(110, y + top_h + 70, 1250, 230, 0.0, tr.s_m.back(), lo.z(), hi.z(), false);
  top.frame(o, "top view (estimates aligned to ground truth: position + yaw)", "x [m]", "y [m]");
  side.frame(o, "side view", "distance along the ground-truth path [m]", "z [m]");
  if (scene)
    for (std::size_t i = 0; i < scene->spaces.size(); ++i) {
      const datasets::sim::Box& b = scene->spaces[i];
      top.band(o, b.lo.x(), b.hi.x(), b.lo.y(), b.hi.y(), "#dfe6f0", 0.6);
      o << "<text x='"
        << num(std::clamp(top.X(0.5 * (std::max(b.lo.x(), lo.x()) + std::min(b.hi.x(), hi.x()))), top.x0 + 30,
                          top.x0 + top.w - 30))
        << "' y='" << num(top.y0 + 16 + 14.0 * static_cast<double>(i % 2))
        << "' text-anchor='middle' font-size='11' fill='#667'>" << b.name << "</text>\n";
    }
  for (std::size_t i = 0; i < segments.size(); ++i)
    side.band(o, tr.alongTrack(tr.t0_ns + static_cast<std::int64_t>(segments[i].t0_s * 1e9)),
              tr.alongTrack(tr.t0_ns + static_cast<std::int64_t>(segments[i].t1_s * 1e9)), side.vmin,
              side.vmax, kSegmentFills[i % 2]);
  std::vector<double> gx, gy, gs, gz;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    gx.push_back(gt[i].T_W_B.translation().x());
    gy.push_back(gt[i].T_W_B.translation().y());
    gs.push_back(tr.s_m[i]);
    gz.push_back(gt[i].T_W_B.translation().z());
  }
  const std::string truth =
      std::string("stroke='") + kTruthColour + "' stroke-width='2.2' stroke-dasharray='7,4'";
  top.polyline(o, gx, gy, truth);
  side.polyline(o, gs, gz, truth);
  for (const RunView& r : runs) {
    std::vector<double> x, yy, s, z;
    for (std::size_t i = 0; i < r.ev.est_aligned.size(); ++i) {
      x.push_back(r.ev.est_aligned[i].translation().x());
      yy.push_back(r.ev.est_aligned[i].translation().y());
      s.push_back(tr.alongTrack(r.ev.t_ns[i]));
      z.push_back(r.ev.est_aligned[i].translation().z());
    }
    const std::string style = "stroke='" + r.colour + "' stroke-width='1.5'";
    top.polyline(o, x, yy, style);
    side.polyline(o, s, z, style);
  }
  o << "<circle cx='" << num(top.X(gx[0])) << "' cy='" << num(top.Y(gy[0])) << "' r='4' fill='"
    << kTruthColour << "'/>\n";
  return side.y0 + side.h + 80;
}

// Segment shading and names over a time panel.
void shadeSegments(std::ostream& o, const Panel& p, const std::vector<Segment>& segments, bool label) {
  for (std::size_t i = 0; i < segments.size(); ++i) {
    p.band(o, segments[i].t0_s, segments[i].t1_s, p.vmin, p.vmax, kSegmentFills[i % 2]);
    if (label && segments[i].t1_s - segments[i].t0_s > 0.02 * (p.umax - p.umin))
      o << "<text x='" << num(p.X(0.5 * (segments[i].t0_s + segments[i].t1_s))) << "' y='" << num(p.y0 + 14)
        << "' text-anchor='middle' font-size='12' fill='#556'>" << datasets::svg::escape(segments[i].name)
        << "</text>\n";
  }
}

// Step 2: the LiDAR condition number per run (log scale).
void drawConditionNumber(std::ostream& o, const Panel& p, const Track& tr, const std::vector<RunView>& runs) {
  for (const RunView& r : runs) {
    std::vector<double> t, k;
    for (const examples::GateEvent& e : r.out.gate)
      if (e.source == "lidar" && std::isfinite(e.condition_number) && e.condition_number > 0.0) {
        t.push_back(tr.seconds(e.t_ns));
        k.push_back(std::clamp(std::log10(e.condition_number), p.vmin, p.vmax));
      }
    p.polyline(o, t, k, "stroke='" + r.colour + "' stroke-width='1.1'");
  }
}

// Step 3: one row of ticks per run and source (gate decisions) and per run with visual verdicts.
struct Row {
  std::string label;
  std::vector<std::pair<double, std::string>> events;  ///< (t [s], state)
};

std::vector<Row> decisionRows(const Track& tr, const std::vector<RunView>& runs) {
  std::vector<Row> rows;
  for (const RunView& r : runs) {
    std::map<std::string, Row> by_source;
    Row health{r.out.name + " visual health", {}};
    for (const examples::GateEvent& e : r.out.gate) {
      Row& row = by_source[e.source];
      row.label = r.out.name + " " + e.source + " gate";
      row.events.emplace_back(tr.seconds(e.t_ns), e.decision);
      if (e.source != "lidar" && !e.health.empty()) health.events.emplace_back(tr.seconds(e.t_ns), e.health);
    }
    if (health.events.empty())
      for (const examples::UpdateEvent& u : r.out.updates)
        if (!u.visual_health.empty()) health.events.emplace_back(tr.seconds(u.t_ns), u.visual_health);
    if (!health.events.empty()) rows.push_back(health);
    for (auto& [source, row] : by_source) rows.push_back(row);
  }
  return rows;
}

void drawRows(std::ostream& o, const Panel& p, const std::vector<Row>& rows, double row_h) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double y = p.y0 + 6 + row_h * static_cast<double>(i);
    o << "<text x='" << num(p.x0 - 6) << "' y='" << num(y + row_h * 0.62)
      << "' text-anchor='end' font-size='11'>" << datasets::svg::escape(rows[i].label) << "</text>\n";
    const auto& ev = rows[i].events;
    for (std::size_t k = 0; k < ev.size(); ++k) {
      // Each event holds until the next one of its row (or 0.1 s at the end).
      const double t1 = k + 1 < ev.size() ? ev[k + 1].first : ev[k].first + 0.1;
      const double xa = p.X(ev[k].first), xb = std::max(p.X(t1), xa + 0.6);
      o << "<rect x='" << num(xa) << "' y='" << num(y) << "' width='" << num(xb - xa) << "' height='"
        << num(row_h - 5) << "' fill='" << kStateColours.at(ev[k].second) << "'/>\n";
    }
  }
}

// Step 4: the estimator's time per update.
void drawUpdateTimes(std::ostream& o, const Panel& p, const Track& tr, const std::vector<RunView>& runs) {
  for (const RunView& r : runs) {
    std::vector<double> t, ms;
    for (const examples::UpdateEvent& u : r.out.updates)
      if (std::isfinite(u.update_ms)) {
        t.push_back(tr.seconds(u.t_ns));
        ms.push_back(std::min(u.update_ms, p.vmax));
      }
    p.polyline(o, t, ms, "stroke='" + r.colour + "' stroke-width='0.9'");
  }
}

std::pair<std::string, std::string> splitSpec(const std::string& spec, const std::string& option) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw examples::BadInput("expected NAME=VALUE, got '" + spec + "'", option);
  return {spec.substr(0, eq), spec.substr(eq + 1)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"One SVG of vlio_run runs: trajectories against ground truth above the gate's timeline"};
  std::string dataset, out, scenario_name, title = "Strata: runs against ground truth";
  std::vector<std::string> run_specs, unavailable;
  bool json = false;
  app.add_option("--dataset", dataset, "the dataset folder the runs used (its ground truth)")->required();
  app.add_option("--run", run_specs,
                 "NAME=DIR: a vlio_run --out folder (trajectory.tum, gate.csv, updates.csv)")
      ->required();
  app.add_option("--unavailable", unavailable,
                 "NAME=REASON: a run that could not be made, named in the legend");
  app.add_option("--scenario", scenario_name, "simulator scene: draw its spaces and the time spent in each");
  app.add_option("--title", title, "title line");
  app.add_option("--out", out, "the SVG to write")->required();
  app.add_flag("--json", json, "print one JSON object as the last line");
  return examples::runProgram(app, argc, argv, [&]() {
    const datasets::EurocDataset data = datasets::loadEuroc(dataset);
    if (data.ground_truth.states.size() < 3)
      throw examples::BadInput("no ground truth (state_groundtruth_estimate0/data.csv)", dataset);
    const datasets::Trajectory gt = datasets::toTrajectory(data.ground_truth.states);
    const Track tr = makeTrack(gt);
    std::optional<datasets::sim::Scenario> scenario;
    if (!scenario_name.empty()) scenario = datasets::sim::makeScenario(scenario_name);
    const std::vector<Segment> segments =
        scenario ? sceneSegments(scenario->scene, gt, tr) : std::vector<Segment>{};

    std::vector<RunView> runs;
    for (const std::string& spec : run_specs) {
      const auto [name, dir] = splitSpec(spec, "--run");
      RunView r;
      r.out = examples::readRunOutputs(name, dir);
      datasets::EvaluationOptions eo;
      eo.alignment = datasets::Alignment::PosYaw;
      r.ev = datasets::evaluateTrajectory(gt, r.out.trajectory, eo);
      r.colour = kRunColours[runs.size() % std::size(kRunColours)];
      runs.push_back(std::move(r));
    }
    const std::vector<Row> rows = decisionRows(tr, runs);

    // Layout: header (runs, states, unavailable runs), views, then the time panels sharing the
    // time axis, drawn top to bottom into `o`; the document's height is known at the end.
    const double t_end = tr.seconds(gt.back().t_ns), row_h = 20.0;
    std::ostringstream o;
    o << "<text x='700' y='28' text-anchor='middle' font-size='18' font-weight='bold'>"
      << datasets::svg::escape(title) << "</text>\n";
    double x = 110;
    x = datasets::svg::legendEntry(o, x, 58, kTruthColour, "ground truth", false, "7,4");
    for (const RunView& r : runs) {
      char label[160];
      std::snprintf(label, sizeof(label), "%s (ATE %.3f m)", r.out.name.c_str(), r.ev.ate_rmse_m);
      x = datasets::svg::legendEntry(o, x, 58, r.colour, label);
    }
    x = 110;
    for (const char* s : {"accept", "partial", "reject"})
      x = datasets::svg::legendEntry(o, x, 80, kStateColours.at(s), std::string("gate: ") + s, true);
    for (const char* s : {"healthy", "degraded", "failed"})
      x = datasets::svg::legendEntry(o, x, 80, kStateColours.at(s), std::string("visual: ") + s, true);
    if (!segments.empty()) datasets::svg::legendEntry(o, x, 80, kSegmentFills[0], "scene segment", true);
    double y = 102;
    for (const std::string& spec : unavailable) {
      const auto [name, reason] = splitSpec(spec, "--unavailable");
      o << "<text x='110' y='" << num(y) << "' font-size='12' fill='#a00'>" << datasets::svg::escape(name)
        << ": not available (" << datasets::svg::escape(reason) << ")</text>\n";
      y += 16;
    }

    y = drawViews(o, gt, tr, runs, scenario ? &scenario->scene : nullptr, segments, y + 28);
    double kappa_max = 3.0;  // log10 of the largest finite condition number, at least 10^3
    for (const RunView& r : runs)
      for (const examples::GateEvent& e : r.out.gate)
        if (e.source == "lidar" && std::isfinite(e.condition_number) && e.condition_number > 0.0)
          kappa_max = std::max(kappa_max, std::log10(e.condition_number));
    const Panel kappa(110, y, 1250, 150, 0.0, t_end, 0.0, std::ceil(kappa_max), false, true);
    kappa.frame(o, "LiDAR condition number of the registration Hessian", "time [s]", "condition number");
    shadeSegments(o, kappa, segments, true);
    drawConditionNumber(o, kappa, tr, runs);
    y += 150 + 70;
    Panel dec(110, y, 1250, std::max(1.0, static_cast<double>(rows.size())) * row_h + 12, 0.0, t_end, 0.0,
              1.0, false);
    dec.v_ticks = false;
    dec.frame(o, "gate decisions and visual health", "time [s]", "");
    shadeSegments(o, dec, segments, false);
    if (rows.empty())
      o << "<text x='" << num(dec.x0 + 10) << "' y='" << num(dec.y0 + 16)
        << "' font-size='12'>no gate records</text>\n";
    drawRows(o, dec, rows, row_h);
    y += dec.h + 70;
    double max_ms = 1.0;
    for (const RunView& r : runs)
      for (const examples::UpdateEvent& u : r.out.updates)
        if (std::isfinite(u.update_ms)) max_ms = std::max(max_ms, u.update_ms);
    const Panel upd(110, y, 1250, 150, 0.0, t_end, 0.0, max_ms, false);
    upd.frame(o, "estimator time per update", "time [s]", "update [ms]");
    shadeSegments(o, upd, segments, false);
    drawUpdateTimes(o, upd, tr, runs);
    std::ostringstream doc;
    datasets::svg::begin(doc, 1400, y + 150 + 60);
    doc << o.str() << "</svg>\n";
    datasets::writeTextFile(out, doc.str());

    std::cout << "wrote " << out << " (" << runs.size() << " runs, " << rows.size() << " timeline rows, "
              << segments.size() << " scene segments)\n";
    for (const RunView& r : runs) std::cout << "  " << r.out.name << ": ATE " << r.ev.ate_rmse_m << " m\n";
    if (json) {
      examples::JsonObject j;
      j.add("out", out).add("runs", runs.size()).add("timeline_rows", rows.size());
      j.add("segments", segments.size()).add("duration_s", t_end);
      for (const RunView& r : runs) j.add(r.out.name + "_ate_m", r.ev.ate_rmse_m);
      std::cout << j.str() << "\n";
    }
    return 0;
  });
}
