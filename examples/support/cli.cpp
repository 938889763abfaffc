#include <cli.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <strata/core/errors.hpp>

namespace strata::examples {

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";  // JSON has no NaN / Inf
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::add(const std::string& key, double v) { return addRaw(key, jsonNumber(v)); }
JsonObject& JsonObject::add(const std::string& key, int v) { return addRaw(key, std::to_string(v)); }
JsonObject& JsonObject::add(const std::string& key, long v) { return addRaw(key, std::to_string(v)); }
JsonObject& JsonObject::add(const std::string& key, bool v) { return addRaw(key, v ? "true" : "false"); }
JsonObject& JsonObject::add(const std::string& key, const std::string& v) { return addRaw(key, jsonString(v)); }
JsonObject& JsonObject::add(const std::string& key, const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + jsonNumber(v[i]);
  return addRaw(key, s + "]");
}
JsonObject& JsonObject::add(const std::string& key, const std::vector<std::vector<double>>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += i ? ", [" : "[";
    for (std::size_t j = 0; j < v[i].size(); ++j) s += (j ? ", " : "") + jsonNumber(v[i][j]);
    s += "]";
  }
  return addRaw(key, s + "]");
}
JsonObject& JsonObject::addRaw(const std::string& key, const std::string& json) {
  fields_.emplace_back(key, json);
  return *this;
}
std::string JsonObject::str() const {
  std::string s = "{";
  for (std::size_t i = 0; i < fields_.size(); ++i)
    s += (i ? ", " : "") + jsonString(fields_[i].first) + ": " + fields_[i].second;
  return s + "}";
}

int runProgram(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << ", command line (see --help)\n";
    return 2;
  }
  try {
    return body();
  } catch (const BadInput& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    // A parameter the library refused (a sigma of zero, an empty range): bad input too.
    std::cerr << "error: " << e.what() << ", command line or configuration\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

std::string sharedDataDir() { return STRATA_DATA_DIR; }

}  // namespace strata::examples
