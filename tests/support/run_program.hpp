// Runs an example program from build/bin and captures its exit code, stdout and stderr, so tests
// can check the program conventions (--help, --json last line, "error: …" and exit code 2).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "temp_files.hpp"
#include <nlohmann/json.hpp>

namespace strata::testing {

struct ProgramRun {
  int exit_code = -1;
  std::string out, err;
  /// The last non-empty line of stdout (where --json puts its object).
  std::string lastLine() const { return lastLineOf(out); }
  /// The last non-empty line of stderr (where a failing program puts "error: <what>, <where>").
  std::string lastErrorLine() const { return lastLineOf(err); }
  static std::string lastLineOf(const std::string& text) {
    std::istringstream in(text);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return last;
  }
  /// The --json object of the last line, parsed (nlohmann::json::parse_error when it is not JSON).
  nlohmann::json json() const { return nlohmann::json::parse(lastLine()); }
};

/// With `timeout_s` > 0 the program is killed after that many seconds (exit code 124: a hang).
inline ProgramRun runProgram(const std::string& program, const std::string& args, int timeout_s = 0) {
  static int run = 0;  // several runs in one case keep their outputs apart too
  const std::string stem = "run" + std::to_string(++run) + "_" + program;
  const std::string out = testing::tempPath(stem + ".out"), err = testing::tempPath(stem + ".err");
  const std::string limit = timeout_s > 0 ? "timeout -k 5 " + std::to_string(timeout_s) + " " : "";
  const std::string cmd = limit + std::string(STRATA_BIN_DIR) + "/" + program + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  ProgramRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace strata::testing
