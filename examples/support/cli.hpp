// Shared plumbing of the example programs (CONVENTIONS.md, "Programs and output"):
// bad input → one line "error: <what>, <where>" on stderr and exit code 2; any other failure →
// exit code 1; --json → one JSON object as the last line of stdout.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace strata::examples {

/// Bad input: the message says what is wrong, `where` names the file / line / option.
class BadInput : public std::runtime_error {
 public:
  BadInput(const std::string& what, const std::string& where) : std::runtime_error(what + ", " + where) {}
};

/// A JSON object whose keys keep their insertion order (nlohmann::ordered_json underneath), built
/// by chained add() calls; str() is one line. Non-finite numbers are written as null (JSON has no
/// NaN / Inf).
class JsonObject {
 public:
  template <class T>
  JsonObject& add(const std::string& key, const T& value) {
    json_[key] = value;
    return *this;
  }
  const nlohmann::ordered_json& json() const { return json_; }
  std::string str() const { return json_.dump(); }

 private:
  nlohmann::ordered_json json_ = nlohmann::ordered_json::object();
};

/// Parses the command line with CLI11 and runs `body`, mapping errors to the exit codes above:
/// CLI11 usage errors, strata::InputError, BadInput and std::invalid_argument (parameters the
/// library refuses) → 2; any other exception → 1.
int runProgram(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// The shared data folder (../shared/data), compiled in by CMake.
std::string sharedDataDir();

}  // namespace strata::examples
