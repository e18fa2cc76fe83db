#include "knuckle/io/csv.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "knuckle/io/errors.h"

namespace knuckle {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  size_t from = 0;
  for (size_t comma; (comma = line.find(',', from)) != std::string::npos; from = comma + 1)
    f.push_back(line.substr(from, comma - from));
  f.push_back(line.substr(from));
  return f;
}

// strtod over the whole field, or false. (std::stod accepts a trailing tail and throws bare.)
bool parse_double(const std::string& s, double& v) {
  if (s.empty() || s.size() > 64 || std::isspace(static_cast<unsigned char>(s[0]))) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

std::string shown(const std::string& s) { return s.size() > 40 ? "'" + s.substr(0, 40) + "…'" : "'" + s + "'"; }

}  // namespace

CsvTable::CsvTable(const std::string& text, std::string source, LastLine last) : source_(std::move(source)) {
  size_t pos = 0;
  int lineno = 0;
  auto next_line = [&](std::string& line) {
    if (pos >= text.size()) return false;
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    line = text.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    ++lineno;
    return true;
  };
  std::string line;
  if (!next_line(line) || line.empty()) throw InputError(source_, "line 1", "no header line; expected a CSV written by knuckle");
  header_ = split(line);
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i].empty()) throw InputError(source_, "line 1", "column " + std::to_string(i + 1) + " has no name");
    const auto [it, fresh] = seen.emplace(header_[i], i);
    if (!fresh)
      throw InputError(source_, "line 1, column '" + header_[i] + "'",
                       "named twice in the header (columns " + std::to_string(it->second + 1) + " and " +
                           std::to_string(i + 1) + "); expected each column once");
  }
  if (last == LastLine::must_end && text.back() != '\n') {
    // The line the text ends in and the field it ends inside.
    const size_t start = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    const std::string tail = text.substr(start);
    const size_t field = static_cast<size_t>(std::count(tail.begin(), tail.end(), ','));
    const long line_no = 1 + std::count(text.begin(), text.end(), '\n');
    const std::string column = field < header_.size() ? "column '" + header_[field] + "'" : "column " + std::to_string(field + 1);
    throw InputError(source_, "line " + std::to_string(line_no) + ", " + column,
                     "the file ends inside this line, with no newline after it (cut off?); expected every line "
                     "ended, as knuckle writes them");
  }
  while (next_line(line)) {
    if (line.empty()) continue;
    std::vector<std::string> f = split(line);
    if (f.size() != header_.size())
      throw InputError(source_, "line " + std::to_string(lineno),
                       "expected " + std::to_string(header_.size()) + " fields as in the header, got " + std::to_string(f.size()));
    rows_.push_back(std::move(f));
    lines_.push_back(lineno);
  }
}

bool CsvTable::has(const std::string& column) const {
  for (const std::string& h : header_)
    if (h == column) return true;
  return false;
}

size_t CsvTable::column(const std::string& name, const std::string& expected) const {
  for (size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw InputError(source_, "column '" + name + "'", "missing; expected " + expected);
}

void CsvTable::fail(size_t row, size_t col, const std::string& what) const {
  throw InputError(source_, "line " + std::to_string(lines_[row]) + ", column '" + header_[col] + "'", what);
}

double CsvTable::number(size_t row, size_t col) const {
  double v = 0;
  if (!parse_double(rows_[row][col], v)) fail(row, col, "expected a finite number, got " + shown(rows_[row][col]));
  return v;
}

double CsvTable::number_in(size_t row, size_t col, double lo, double hi, const std::string& unit) const {
  const double v = number(row, col);
  if (v < lo || v > hi) {
    char b[160];
    std::snprintf(b, sizeof b, "expected a value in [%g, %g] %s, got %g", lo, hi, unit.c_str(), v);
    fail(row, col, b);
  }
  return v;
}

long long CsvTable::integer(size_t row, size_t col, long long lo, long long hi) const {
  const std::string& s = rows_[row][col];
  char* end = nullptr;
  errno = 0;
  const long long v = s.empty() ? 0 : std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < lo || v > hi)
    fail(row, col, "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + shown(s));
  return v;
}

std::vector<double> CsvTable::numbers(size_t row, size_t col) const {
  std::vector<double> v;
  const std::string& s = rows_[row][col];
  size_t from = 0;
  while (from < s.size()) {
    const size_t sp = s.find(' ', from);
    const std::string part = s.substr(from, sp == std::string::npos ? std::string::npos : sp - from);
    from = sp == std::string::npos ? s.size() : sp + 1;
    if (part.empty()) continue;
    double x = 0;
    if (!parse_double(part, x)) fail(row, col, "expected space-separated finite numbers, got " + shown(part));
    v.push_back(x);
  }
  return v;
}

}  // namespace knuckle
