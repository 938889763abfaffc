// Shared plumbing of the example programs (CONVENTIONS.md, "Programs and output"):
// bad input → one line "error: <what>, <where>" on stderr and exit code 2; any other failure →
// exit code 1; --json → one JSON object as the last line of stdout.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace strata::examples {

/// Bad input: the message says what is wrong, `where` names the file / line / option.
class BadInput : public std::runtime_error {
 public:
  BadInput(const std::string& what, const std::string& where) : std::runtime_error(what + ", " + where) {}
};

/// An ordered, flat JSON object.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, double v);
  JsonObject& add(const std::string& key, int v);
  JsonObject& add(const std::string& key, long v);
  JsonObject& add(const std::string& key, std::size_t v) { return add(key, static_cast<long>(v)); }
  JsonObject& add(const std::string& key, bool v);
  JsonObject& add(const std::string& key, const std::string& v);
  JsonObject& add(const std::string& key, const char* v) { return add(key, std::string(v)); }
  JsonObject& add(const std::string& key, const std::vector<double>& v);
  JsonObject& add(const std::string& key, const std::vector<std::vector<double>>& v);
  /// A value that is JSON already (a nested object).
  JsonObject& addRaw(const std::string& key, const std::string& json);
  std::string str() const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

std::string jsonNumber(double v);
std::string jsonString(const std::string& s);

/// Parses the command line with CLI11 and runs `body`, mapping errors to the exit codes above:
/// CLI11 usage errors, strata::InputError, BadInput and std::invalid_argument (parameters the
/// library refuses) → 2; any other exception → 1.
int runProgram(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// The shared data folder (../shared/data), compiled in by CMake.
std::string sharedDataDir();

}  // namespace strata::examples
