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

#include <nlohmann/json.hpp>

namespace strata::testing {

struct ProgramRun {
  int exit_code = -1;
  std::string out, err;
  /// The last non-empty line of stdout (where --json puts its object).
  std::string lastLine() const {
    std::istringstream in(out);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return last;
  }
  /// The --json object of the last line, parsed (nlohmann::json::parse_error when it is not JSON).
  nlohmann::json json() const { return nlohmann::json::parse(lastLine()); }
};

inline ProgramRun runProgram(const std::string& program, const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string out = (dir / ("strata_run_" + program + ".out")).string();
  const std::string err = (dir / ("strata_run_" + program + ".err")).string();
  const std::string cmd = std::string(STRATA_BIN_DIR) + "/" + program + " " + args + " >" + out + " 2>" + err;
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
