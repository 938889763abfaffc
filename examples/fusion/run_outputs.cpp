#include "run_outputs.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include <strata/frontends/datasets/text_parsing.hpp>
#include <strata/frontends/datasets/trajectory.hpp>

namespace strata::examples {
namespace {

using datasets::throwInput;

// Commas split fields except inside double quotes; the quotes are removed, blanks around a field
// are trimmed.
std::vector<std::string> splitQuoted(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      out.emplace_back();
    else
      out.back() += c;
  }
  for (std::string& f : out) {
    const auto a = f.find_first_not_of(" \t"), b = f.find_last_not_of(" \t");
    f = a == std::string::npos ? "" : f.substr(a, b - a + 1);
  }
  return out;
}

// An optional number: empty → NaN, inf / -inf as written by the gate log, else a finite number.
double optionalNumber(const CsvTable& t, std::size_t row, int col, const std::string& what) {
  if (col < 0) return std::numeric_limits<double>::quiet_NaN();
  const std::string& f = t.rows[row][static_cast<std::size_t>(col)];
  if (f.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (f == "inf") return std::numeric_limits<double>::infinity();
  if (f == "-inf") return -std::numeric_limits<double>::infinity();
  return datasets::parseDouble(f, what, t.where(row));
}

std::string optionalText(const CsvTable& t, std::size_t row, int col) {
  return col < 0 ? std::string() : t.rows[row][static_cast<std::size_t>(col)];
}

void requireOneOf(const std::string& value, const std::vector<std::string>& allowed, const std::string& what,
                  const std::string& where) {
  for (const std::string& a : allowed)
    if (value == a) return;
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throwInput(what + " '" + value + "' is not one of " + list, where);
}

}  // namespace

int CsvTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::require(const std::string& name) const {
  const int i = find(name);
  if (i < 0) throwInput("no column '" + name + "' in the header", path + ":1");
  return i;
}

CsvTable readCsvTable(const std::string& path) {
  datasets::LineReader reader(path);
  CsvTable t;
  t.path = path;
  std::string line;
  if (!reader.next(line)) throwInput("empty file (no header line)", path);
  t.columns = splitQuoted(line);
  while (reader.next(line)) {
    auto fields = splitQuoted(line);
    if (fields.size() != t.columns.size())
      throwInput("expected " + std::to_string(t.columns.size()) + " fields as in the header, got " +
                     std::to_string(fields.size()),
                 reader.where());
    t.rows.push_back(std::move(fields));
    t.lines.push_back(reader.lineNumber());
  }
  return t;
}

std::vector<GateEvent> readGateCsv(const std::string& path) {
  const CsvTable t = readCsvTable(path);
  const int stamp = t.require("stamp_ns"), source = t.require("source"), decision = t.require("decision");
  const int health = t.find("health"), kappa = t.find("condition_number");
  std::vector<GateEvent> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    GateEvent e;
    e.t_ns = datasets::parseInt64(t.rows[r][stamp], "stamp_ns", t.where(r));
    e.source = t.rows[r][source];
    if (e.source.empty()) throwInput("empty source", t.where(r));
    e.decision = t.rows[r][decision];
    requireOneOf(e.decision, {"accept", "partial", "reject"}, "decision", t.where(r));
    e.health = optionalText(t, r, health);
    if (!e.health.empty()) requireOneOf(e.health, {"healthy", "degraded", "failed"}, "health", t.where(r));
    e.condition_number = optionalNumber(t, r, kappa, "condition_number");
    out.push_back(e);
  }
  return out;
}

std::vector<UpdateEvent> readUpdatesCsv(const std::string& path) {
  const CsvTable t = readCsvTable(path);
  const int stamp = t.require("t_s"), update = t.find("update_ms"), health = t.find("visual_health");
  std::vector<UpdateEvent> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    UpdateEvent e;
    e.t_ns = datasets::parseSecondsToNs(t.rows[r][stamp], t.where(r));
    e.update_ms = optionalNumber(t, r, update, "update_ms");
    e.visual_health = optionalText(t, r, health);
    if (!e.visual_health.empty())
      requireOneOf(e.visual_health, {"healthy", "degraded", "failed"}, "visual_health", t.where(r));
    out.push_back(e);
  }
  return out;
}

RunOutputs readRunOutputs(const std::string& name, const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throwInput("run folder not found", dir);
  RunOutputs run;
  run.name = name;
  run.dir = dir;
  run.trajectory = datasets::readTum((fs::path(dir) / "trajectory.tum").string());
  if (run.trajectory.empty()) throwInput("no poses", (fs::path(dir) / "trajectory.tum").string());
  run.gate = readGateCsv((fs::path(dir) / "gate.csv").string());
  const fs::path updates = fs::path(dir) / "updates.csv";
  if (fs::exists(updates)) run.updates = readUpdatesCsv(updates.string());
  return run;
}

}  // namespace strata::examples
