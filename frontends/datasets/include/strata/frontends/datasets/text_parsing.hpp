// Line-oriented reading of text data files, and checked writing. Every parse failure is a
// strata::InputError whose message names the file and the 1-based line ("file.csv:12"); every
// failed write a std::runtime_error naming the file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace strata::datasets {

/// Reads a text file line by line, skipping blank lines and comment lines starting with '#'.
class LineReader {
 public:
  explicit LineReader(const std::string& path);
  /// Next data line (trailing '\r' removed); false at end of file.
  bool next(std::string& line);
  /// "path:line" of the line last returned.
  std::string where() const;
  const std::string& path() const { return path_; }
  int lineNumber() const { return line_number_; }

 private:
  std::string path_;
  std::ifstream in_;
  int line_number_ = 0;
};

/// Splits on commas (and surrounding blanks) when `comma` is true, else on runs of blanks.
std::vector<std::string> splitFields(const std::string& line, bool comma);

/// Strict number parsing: the whole field must be a finite number. `what` names the column.
double parseDouble(const std::string& field, const std::string& what, const std::string& where);
std::int64_t parseInt64(const std::string& field, const std::string& what, const std::string& where);

/// Decimal seconds ("1403715273.262142976") to integer nanoseconds without going through double,
/// so that stamps survive a TUM round trip exactly (up to 9 decimals).
std::int64_t parseSecondsToNs(const std::string& field, const std::string& where);
/// A csv stamp: integer nanoseconds (EuRoC), or seconds when it has a decimal point (exact, as
/// parseSecondsToNs) or an exponent.
std::int64_t parseStampNs(const std::string& field, const std::string& where);
/// Integer nanoseconds to "s.nnnnnnnnn".
std::string formatNsAsSeconds(std::int64_t t_ns);

/// fopen(path, mode) for writing; std::runtime_error naming the file when it cannot be opened.
std::FILE* openForWrite(const std::string& path, const char* mode = "w");
/// Closes a file from openForWrite; std::runtime_error naming the file when any write to it failed
/// (disk full, I/O error), so that a truncated output is never taken for a result.
void closeWritten(std::FILE* f, const std::string& path);
/// `text` (or raw bytes) into `path`, with the same checks.
void writeTextFile(const std::string& path, const std::string& text);

/// Throws InputError("<what>, <where>").
[[noreturn]] void throwInput(const std::string& what, const std::string& where);

}  // namespace strata::datasets
