// Shared by the fuzz targets (libFuzzer): the input bytes as the file a reader opens, and the rule
// that decides what is a finding. A reader may refuse an input with strata::InputError (a clean
// refusal, the documented behaviour); a crash, a sanitizer report, any other exception, or a
// non-finite number in what it accepted is a finding and aborts the run with a message.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include <Eigen/Core>

#include <strata/core/errors.hpp>

namespace strata::fuzz {

/// A scratch folder of this process (libFuzzer's -jobs/-fork workers each get their own),
/// removed at exit.
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("strata_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the input to scratchDir()/name (sub-folders created) and returns its path.
inline std::string writeInput(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto path = scratchDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path.string();
}

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs `read()`: InputError is a clean refusal; any other exception is a finding.
template <class F>
void refuseCleanly(F&& read) {
  try {
    read();
  } catch (const strata::InputError&) {
  } catch (const std::exception& e) {
    finding(std::string("exception other than InputError (") + typeid(e).name() + "): " + e.what());
  } catch (...) {
    finding("non-standard exception");
  }
}

/// A value the reader accepted must be finite.
inline void requireFinite(double v, const char* what) {
  if (!std::isfinite(v)) finding(std::string("accepted a non-finite ") + what);
}
template <class Derived>
void requireFinite(const Eigen::DenseBase<Derived>& m, const char* what) {
  if (!m.allFinite()) finding(std::string("accepted a non-finite ") + what);
}

}  // namespace strata::fuzz
