// Test main: every test process gets its own temporary directory (TMPDIR, which
// std::filesystem::temp_directory_path() and the programs it runs follow), because ctest runs the
// test cases of one executable as parallel processes that would otherwise share file names.
#define CATCH_CONFIG_RUNNER
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {
std::string g_tmp_dir;
void removeTmpDir() {
  std::error_code ec;
  if (!g_tmp_dir.empty()) std::filesystem::remove_all(g_tmp_dir, ec);
}
}  // namespace

int main(int argc, char** argv) {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base && *base ? base : "/tmp") + "/strata_test_XXXXXX";
  if (char* dir = mkdtemp(pattern.data())) {
    g_tmp_dir = dir;
    setenv("TMPDIR", dir, 1);
    std::atexit(removeTmpDir);  // also when a test skips for missing data through std::exit
  }
  return Catch::Session().run(argc, argv);
}
