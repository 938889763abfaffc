// Temporary files unique per test case: named after the running Catch2 test case, in the test
// process's own temporary directory (catch_main.cpp), so that no two cases share a file whether
// ctest runs them as parallel processes or one executable runs them in sequence (where a case
// could otherwise read a file an earlier case left behind).
#pragma once

#include <catch2/catch.hpp>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace strata::testing {

/// A folder for the running test case (created on first use).
inline std::filesystem::path testTempDir() {
  const std::string& test = Catch::getResultCapture().getCurrentTestName();
  std::string name;
  for (char c : test.substr(0, 48)) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  name += "_" + std::to_string(std::hash<std::string>{}(test) % 1000000007u);
  const auto dir = std::filesystem::temp_directory_path() / ("case_" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The path of `file` in the test case's folder.
inline std::string tempPath(const std::string& file) { return (testTempDir() / file).string(); }

/// Writes `text` (binary) to tempPath(file) and returns the path.
inline std::string writeTempFile(const std::string& file, const std::string& text) {
  const std::string p = tempPath(file);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace strata::testing
