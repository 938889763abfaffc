// Access to ../shared/data from tests: a test that needs a missing file is reported as skipped
// (ctest's SKIP_REGULAR_EXPRESSION matches the message below; the exit code stays non-zero so that
// a test run without that property fails rather than passing silently).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace strata::testing {

inline std::string dataPath(const std::string& relative) {
  return std::string(STRATA_DATA_DIR) + "/" + relative;
}

/// Returns the absolute path, or skips the whole test executable when the file is absent.
inline std::string requireData(const std::string& relative) {
  const std::string p = dataPath(relative);
  if (!std::filesystem::exists(p)) {
    std::cerr << "SKIPPED: shared data file not found: " << p << "\n";
    std::exit(1);
  }
  return p;
}

}  // namespace strata::testing
