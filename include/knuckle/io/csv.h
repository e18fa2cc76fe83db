// The one CSV reader: the tables knuckle writes (trace.csv, trials.csv, a plan's trace), read by
// column name. Their fields never hold commas or quotes, so neither does this format: a line is
// split at every comma. Every error names the file, the line and the column.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace knuckle {

// Whether the text's last line must end with a newline. knuckle's writers end every line, so a
// table of theirs whose text does not was cut off, perhaps inside a number that still parses.
enum class LastLine { may_be_open, must_end };

class CsvTable {
 public:
  // Parses `text`; `source` names it in errors. Throws InputError: no header, a column named
  // twice or left unnamed, a row whose field count differs from the header's, and with
  // LastLine::must_end a text that does not end with a newline (naming the line and the column
  // it ends in).
  CsvTable(const std::string& text, std::string source, LastLine last = LastLine::may_be_open);

  size_t rows() const { return rows_.size(); }
  int line(size_t row) const { return lines_[row]; }  // 1-based line in the file
  bool has(const std::string& column) const;
  // The index of a column that must be there; InputError naming `expected` otherwise.
  size_t column(const std::string& name, const std::string& expected) const;

  const std::string& text(size_t row, size_t col) const { return rows_[row][col]; }
  // A finite number (InputError naming line and column otherwise).
  double number(size_t row, size_t col) const;
  // A number in [lo, hi], `unit` for the message.
  double number_in(size_t row, size_t col, double lo, double hi, const std::string& unit) const;
  long long integer(size_t row, size_t col, long long lo, long long hi) const;
  // Space-separated finite numbers in one field (the MuJoCo state of a trace).
  std::vector<double> numbers(size_t row, size_t col) const;

  const std::string& source() const { return source_; }
  [[noreturn]] void fail(size_t row, size_t col, const std::string& what) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

}  // namespace knuckle
