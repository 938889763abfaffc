// Every example program, fed every bad input of the table (bad_input_table.cpp), answers with exit
// code 2 and `error: <what>, <where>` naming the file and line, stamp or option: never a crash, a
// hang or a NaN in its output. docs/bad-input.md is this table (`test_bad_input "[.write-doc]"`
// writes it).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <strata/frontends/datasets/simulator.hpp>

#include <run_program.hpp>
#include "bad_input_table.hpp"

using namespace strata;
namespace fs = std::filesystem;

namespace strata::testing {
const std::string& simulatedDataset() {
  static const std::string dir = [] {
    const std::string d = (fs::temp_directory_path() / "bad_input_fixture").string();
    datasets::sim::runSimulation(datasets::sim::makeScenario("room"), datasets::sim::SimConfig{}, 0, 2.0, d);
    return d;
  }();
  return dir;
}
}  // namespace strata::testing

namespace {
const int kTimeoutS = 60;  // far above any row's run time (a hang, not a slow machine)
const fs::path kDoc = fs::path(STRATA_SOURCE_DIR) / "docs" / "bad-input.md";

std::string substituted(std::string s, const std::string& d) {
  const std::vector<std::pair<std::string, std::string>> subs = {
      {"{ds}", d + "/ds"}, {"{d}", d}, {"{data}", STRATA_DATA_DIR}};
  for (const auto& [from, to] : subs)
    for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size())
      s.replace(p, from.size(), to);
  return s;
}

std::set<std::string> examplePrograms() {
  std::set<std::string> out;
  std::stringstream s(STRATA_EXAMPLE_PROGRAMS);
  for (std::string p; std::getline(s, p, ',');) out.insert(p);
  return out;
}
}  // namespace

TEST_CASE("every example program has rows in the bad-input table, and only those programs do") {
  const std::set<std::string> programs = examplePrograms();
  std::map<std::string, int> rows;
  for (const auto& c : testing::badInputCases()) {
    INFO(c.program << ": " << c.input);
    CHECK(programs.count(c.program) == 1);
    CHECK(std::find(testing::kBadInputKinds.begin(), testing::kBadInputKinds.end(), c.kind) !=
          testing::kBadInputKinds.end());
    CHECK_FALSE(c.where.empty());
    ++rows[c.program];
  }
  for (const auto& p : programs) {
    INFO(p << " is in build/bin: add its rows to bad_input_table.cpp");
    CHECK(rows[p] > 0);
  }
}

TEST_CASE("every program answers every bad input with exit code 2 and error: <what>, <where>") {
  const std::regex non_finite(R"(\b(nan|inf|infinity)\b)", std::regex::icase);
  const bool have_data = fs::exists(STRATA_DATA_DIR);
  int ran = 0, skipped = 0;
  for (const auto& c : testing::badInputCases()) {
    if (c.needs_shared_data && !have_data) {
      ++skipped;
      continue;
    }
    const std::string d = (fs::temp_directory_path() / ("row" + std::to_string(ran + skipped))).string();
    fs::create_directories(d);
    if (c.make) c.make(d);
    const std::string args = substituted(c.args, d), where = substituted(c.where, d);
    const testing::ProgramRun r = testing::runProgram(c.program, args, kTimeoutS);
    const std::string line = r.lastErrorLine();
    INFO(c.program << " " << args << "  [" << c.kind << ": " << c.input << "]\nstderr: " << r.err);
    CHECK(r.exit_code != 124);  // the timeout: a hang
    CHECK(r.exit_code == 2);
    CHECK(line.rfind("error: ", 0) == 0);
    CHECK_THAT(line, Catch::Contains(c.error) && Catch::Contains(where));
    CHECK_FALSE(std::regex_search(r.out, non_finite));
    fs::remove_all(d);
    ++ran;
  }
  if (skipped > 0) WARN(skipped << " rows skipped: shared data not found at " << STRATA_DATA_DIR);
  CHECK(ran > 0);
}

TEST_CASE("docs/bad-input.md is the table of this test") {
  std::ifstream in(kDoc);
  std::stringstream s;
  s << in.rdbuf();
  INFO("regenerate with: build/tests/test_bad_input \"[.write-doc]\"");
  CHECK(s.str() == testing::badInputMarkdown(testing::badInputCases()));
}

TEST_CASE("write docs/bad-input.md from the table", "[.write-doc]") {
  std::ofstream(kDoc) << testing::badInputMarkdown(testing::badInputCases());
  REQUIRE(fs::file_size(kDoc) > 0);
}

TEST_CASE("evaluate_trajectory takes a ground truth that repeats a stamp, warning with the file and line") {
  // TUM RGB-D ground truths repeat a stamp now and then; the first row of a stamp is kept.
  const std::string gt = testing::writeTempFile(
      "gt.tum",
      "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n3.0 2 0 0 0 0 0 1\n4.0 3 1 0 0 0 0 1\n");
  const std::string est = testing::writeTempFile(
      "est.tum", "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n3.0 2 0 0 0 0 0 1\n4.0 3 1 0 0 0 0 1\n");
  const testing::ProgramRun r =
      testing::runProgram("evaluate_trajectory", gt + " " + est + " --json", kTimeoutS);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err,
             Catch::Contains("warning: repeated timestamp 2.000000000 s") && Catch::Contains(gt + ":3"));
  CHECK(r.json().at("matched").get<int>() == 4);
  CHECK(r.json().at("ate_rmse_m").get<double>() < 1e-9);
}
