#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <strata/core/errors.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets {

void throwInput(const std::string& what, const std::string& where) { throw InputError(what + ", " + where); }

namespace {
InputWarningSink& warningSink() {
  static InputWarningSink sink;
  return sink;
}
}  // namespace

InputWarningSink setInputWarningSink(InputWarningSink sink) {
  InputWarningSink previous = std::move(warningSink());
  warningSink() = std::move(sink);
  return previous;
}

void warnInput(const std::string& what, const std::string& where) {
  const std::string text = what + ", " + where;
  if (warningSink())
    warningSink()(text);
  else
    std::cerr << "warning: " << text << "\n";
}

bool StampOrder::keep(std::int64_t t_ns, const std::string& where) {
  if (last_ && t_ns < *last_)
    throwInput("timestamp " + formatNsAsSeconds(t_ns) + " s goes backwards (previous " +
                   formatNsAsSeconds(*last_) + " s)",
               where);
  if (last_ && t_ns == *last_) {
    ++dropped_;
    warnInput("repeated timestamp " + formatNsAsSeconds(t_ns) + " s, row dropped (the first row of a stamp is kept)",
              where);
    return false;
  }
  last_ = t_ns;
  return true;
}

std::FILE* openForWrite(const std::string& path, const char* mode) {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (!f)
    throw std::runtime_error("cannot open file for writing (" + std::string(std::strerror(errno)) + "), " +
                             path);
  return f;
}

void closeWritten(std::FILE* f, const std::string& path) {
  // Buffered writes fail at the flush (ENOSPC shows up here, not at fprintf).
  const bool failed = std::fflush(f) != 0 || std::ferror(f) != 0;
  const int err = errno;
  if (std::fclose(f) != 0 || failed)
    throw std::runtime_error("write failed (" + std::string(std::strerror(failed ? err : errno)) + "), " +
                             path);
}

void writeTextFile(const std::string& path, const std::string& text) {
  std::FILE* f = openForWrite(path, "wb");
  std::fwrite(text.data(), 1, text.size(), f);
  closeWritten(f, path);
}

LineReader::LineReader(const std::string& path) : path_(path), in_(path) {
  if (!in_) throwInput("cannot open file", path);
}

bool LineReader::next(std::string& line) {
  while (std::getline(in_, line)) {
    ++line_number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    return true;
  }
  return false;
}

std::string LineReader::where() const { return path_ + ":" + std::to_string(line_number_); }

std::vector<std::string> splitFields(const std::string& line, bool comma) {
  std::vector<std::string> out;
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return std::string();
    const auto e = s.find_last_not_of(" \t");
    return s.substr(b, e - b + 1);
  };
  if (comma) {
    std::size_t start = 0;
    while (true) {
      const auto pos = line.find(',', start);
      out.push_back(trim(line.substr(start, pos == std::string::npos ? std::string::npos : pos - start)));
      if (pos == std::string::npos) break;
      start = pos + 1;
    }
    // A trailing comma leaves an empty last field; tolerate it.
    if (out.size() > 1 && out.back().empty()) out.pop_back();
  } else {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      out.push_back(line.substr(i, j - i));
      i = j;
    }
  }
  return out;
}

double parseDouble(const std::string& field, const std::string& what, const std::string& where) {
  if (field.empty()) throwInput("empty field '" + what + "'", where);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(v))
    throwInput("field '" + what + "' is not a finite number: '" + field + "'", where);
  return v;
}

std::int64_t parseInt64(const std::string& field, const std::string& what, const std::string& where) {
  if (field.empty()) throwInput("empty field '" + what + "'", where);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(field.c_str(), &end, 10);
  if (end != field.c_str() + field.size() || errno == ERANGE)
    throwInput("field '" + what + "' is not an integer: '" + field + "'", where);
  return static_cast<std::int64_t>(v);
}

std::int64_t parseSecondsToNs(const std::string& field, const std::string& where) {
  const std::string bad = "timestamp is not a decimal number of seconds: '" + field + "'" +
                          (field.size() >= 16 && field.find('.') == std::string::npos ? " (nanoseconds? TUM stamps are seconds)" : "");
  if (field.empty()) throwInput(bad, where);
  // Exponent notation (1.4e9) is valid TUM too; it goes through double (µs precision at 1e9 s).
  if (field.find_first_of("eE") != std::string::npos) {
    const double s = parseDouble(field, "timestamp", where);
    if (std::abs(s) > 9.2e9) throwInput("timestamp out of range: '" + field + "'", where);
    return static_cast<std::int64_t>(std::llround(s * 1e9));
  }
  std::size_t i = 0;
  bool negative = false;
  if (field[i] == '-' || field[i] == '+') negative = field[i++] == '-';
  std::int64_t whole = 0, frac = 0;
  int digits = 0, frac_digits = 0;
  for (; i < field.size() && field[i] != '.'; ++i, ++digits) {
    if (field[i] < '0' || field[i] > '9' || digits >= 10) throwInput(bad, where);
    whole = whole * 10 + (field[i] - '0');
  }
  if (i < field.size()) ++i;  // the '.'
  bool round_up = false;
  for (; i < field.size(); ++i) {
    if (field[i] < '0' || field[i] > '9') throwInput(bad, where);
    if (frac_digits < 9) {
      frac = frac * 10 + (field[i] - '0');
      ++frac_digits;
    } else if (frac_digits == 9) {
      round_up = field[i] >= '5';
      ++frac_digits;
    }
  }
  if (digits == 0 && frac_digits == 0) throwInput(bad, where);
  // int64 ns reach 9223372036.854775807 s (year 2262); 11 digits would overflow (fuzz_tum).
  if (whole > 9223372035) throwInput("timestamp out of range: '" + field + "'", where);
  for (int k = std::min(frac_digits, 9); k < 9; ++k) frac *= 10;
  const std::int64_t ns = whole * 1000000000LL + frac + (round_up ? 1 : 0);
  return negative ? -ns : ns;
}

std::int64_t parseStampNs(const std::string& field, const std::string& where) {
  if (field.find_first_of(".eE") != std::string::npos) return parseSecondsToNs(field, where);
  return parseInt64(field, "timestamp", where);
}

std::string formatNsAsSeconds(std::int64_t t_ns) {
  char buf[40];
  const bool negative = t_ns < 0;
  const std::uint64_t a = negative ? static_cast<std::uint64_t>(-(t_ns + 1)) + 1 : static_cast<std::uint64_t>(t_ns);
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", negative ? "-" : "", static_cast<unsigned long long>(a / 1000000000ULL),
                static_cast<unsigned long long>(a % 1000000000ULL));
  return buf;
}

}  // namespace strata::datasets
