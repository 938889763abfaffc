// Line-oriented reading of text data files, and checked writing. Every parse failure is a
// strata::InputError whose message names the file and the 1-based line ("file.csv:12"); every
// failed write a std::runtime_error naming the file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <optional>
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

/// The stamp rule of every file reader (CONVENTIONS.md, "Time"), in one place. Rows come in time
/// order; a row whose stamp repeats the previous kept row's is dropped with a warning naming the
/// file and line, so the *first* row of a stamp is the one kept (public ground truths repeat a
/// stamp now and then, TUM RGB-D's does; a later copy is no better than the first, and keeping the
/// first makes the result independent of how many copies follow). A stamp before the previous one
/// cannot be ordered: InputError naming the file and line. The row is parsed whole before the rule
/// applies, so a repeated row that cannot be read is still an error.
class StampOrder {
 public:
  /// True when the row at `where` ("file:line") with stamp `t_ns` is to be kept.
  bool keep(std::int64_t t_ns, const std::string& where);
  /// Rows dropped as repeats so far.
  std::size_t dropped() const { return dropped_; }

 private:
  std::optional<std::int64_t> last_;
  std::size_t dropped_ = 0;
};

/// Readers' warnings ("<what>, <where>"): by default one line "warning: <what>, <where>" on stderr.
/// setInputWarningSink replaces the destination (tests collect them; nullptr restores stderr) and
/// returns the previous one.
using InputWarningSink = std::function<void(const std::string&)>;
InputWarningSink setInputWarningSink(InputWarningSink sink);
void warnInput(const std::string& what, const std::string& where);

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
