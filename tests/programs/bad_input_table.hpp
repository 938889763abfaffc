// The bad-input table of the example programs (issue 23): each row damages one input of one
// program and names the error the program must print. test_bad_input runs every row; the same rows
// make docs/bad-input.md (test_bad_input "[.write-doc]" writes it, a test checks it is current).
//
// Arguments and expected places use placeholders, replaced when a row runs:
//   {d}    the row's own folder (its files are made there),
//   {ds}   {d}/ds, a copy of a short simulated dataset (room, 2 s, IMU + LiDAR + camera + truth),
//   {data} the shared data folder (../shared/data).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace strata::testing {

/// One damaged input of one program.
struct BadInputCase {
  std::string program;  ///< in build/bin
  std::string kind;     ///< one of kBadInputKinds
  std::string input;    ///< what is damaged, in words (the docs' "input" column)
  std::string args;     ///< command line, with placeholders
  std::string error;    ///< the error line must contain this ...
  std::string where;    ///< ... and name this place (file:line, stamp or option), with placeholders
  std::function<void(const std::string& d)> make;  ///< makes the row's files in {d} (may be empty)
  bool needs_shared_data = false;                  ///< skipped (with a message) without ../shared/data
};

inline const std::vector<std::string> kBadInputKinds = {
    "missing file", "empty file",          "truncated file",      "NaN or Inf value",
    "wrong format", "backwards timestamp", "out-of-range option",
};

/// Every row, in the docs' order.
std::vector<BadInputCase> badInputCases();

/// The rows every program reading an EuRoC-layout folder through loadEuroc shares (missing folder;
/// empty, truncated, NaN, backwards IMU csv; wrong-format LiDAR index; Inf in the ground truth),
/// run as `program {ds} <extra_args>`. Adding such a program is one line: `add(datasetCases(...))`.
std::vector<BadInputCase> datasetCases(const std::string& program, const std::string& extra_args);

/// The folder {ds} rows copy: simulated once per test process (test_bad_input.cpp).
const std::string& simulatedDataset();

/// The table in Markdown (docs/bad-input.md), placeholders kept.
std::string badInputMarkdown(const std::vector<BadInputCase>& cases);

}  // namespace strata::testing
