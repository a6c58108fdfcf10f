#include "servosim/output/run_log.hpp"

#include "servosim/output/file_io.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace servosim::output {

namespace {

bool valid_column_name(std::string_view name) {
  if (name.empty()) return false;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f || c == ',' || c == '"') return false;
  }
  return true;
}

}  // namespace

RunLog::RunLog(const std::vector<Column>& columns) {
  for (const Column& c : columns) add_column(c.name, c.type);
}

std::size_t RunLog::add_column(std::string name, ColumnType type) {
  if (rows_ != 0)
    throw std::invalid_argument("RunLog: cannot add column '" + name + "' after " + std::to_string(rows_) +
                                " rows were appended");
  if (!valid_column_name(name))
    throw std::invalid_argument("RunLog: column name '" + name +
                                "' must be non-empty, without spaces, commas, quotes or control characters");
  if (find(name))
    throw std::invalid_argument("RunLog: duplicate column '" + name + "'");
  columns_.push_back(Column{std::move(name), type});
  return columns_.size() - 1;
}

std::optional<std::size_t> RunLog::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == name) return i;
  return std::nullopt;
}

std::size_t RunLog::index(std::string_view name) const {
  if (const auto i = find(name)) return *i;
  throw std::invalid_argument("RunLog: no column '" + std::string(name) + "'");
}

void RunLog::reserve(std::size_t rows) {
  values_.reserve(rows * columns_.size());
  // Touch the new memory now, so that its page faults are not paid inside
  // the run loop by append_row().
  const std::size_t used = values_.size();
  values_.resize(values_.capacity());
  values_.resize(used);
}

void RunLog::throw_no_columns() { throw std::logic_error("RunLog: append_row() on a log without columns"); }

void RunLog::append(const double* values) {
  double* row = append_row();
  std::copy(values, values + columns_.size(), row);
}

void RunLog::set_row_limit(std::size_t max_rows) {
  if (max_rows == 1) throw std::invalid_argument("RunLog: a row limit must be 0 (none) or at least 2");
  max_rows_ = max_rows;
}

bool RunLog::offer(const double* values) {
  const std::size_t index = offered_++;
  if (max_rows_ == 0) {
    append(values);
    return true;
  }
  if (index % stride_ != 0) return false;
  if (rows_ == max_rows_) {  // full: keep every other row, take every 2 stride-th from now on
    const std::size_t n = columns_.size();
    std::size_t kept = 0;
    for (std::size_t r = 0; r < rows_; r += 2, ++kept)
      std::copy(values_.begin() + static_cast<std::ptrdiff_t>(r * n),
                values_.begin() + static_cast<std::ptrdiff_t>((r + 1) * n),
                values_.begin() + static_cast<std::ptrdiff_t>(kept * n));
    rows_ = kept;
    values_.resize(kept * n);
    stride_ *= 2;
    if (index % stride_ != 0) return false;
  }
  append(values);
  return true;
}

void RunLog::append(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("RunLog: append of " + std::to_string(values.size()) + " values to a log of " +
                                std::to_string(columns_.size()) + " columns");
  append(values.data());
}

double RunLog::at(std::size_t r, std::size_t col) const {
  if (r >= rows_ || col >= columns_.size())
    throw std::out_of_range("RunLog: cell (" + std::to_string(r) + ", " + std::to_string(col) +
                            ") outside a log of " + std::to_string(rows_) + " rows x " +
                            std::to_string(columns_.size()) + " columns");
  return (*this)(r, col);
}

std::vector<double> RunLog::column(std::size_t col) const {
  if (col >= columns_.size())
    throw std::out_of_range("RunLog: column " + std::to_string(col) + " outside a log of " +
                            std::to_string(columns_.size()) + " columns");
  std::vector<double> out(rows_);
  for (std::size_t r = 0; r < rows_; ++r) out[r] = (*this)(r, col);
  return out;
}

// ---------------------------------------------------------------- formats --

void append_real(std::string& out, double value) {
  if (std::isnan(value)) {  // one spelling for every NaN: x86's default NaN is negative
    out += "nan";
    return;
  }
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, value);  // shortest round-trip
  out.append(buf, res.ptr);
}

void append_integer(std::string& out, double value) {
  constexpr double kExact = 9007199254740992.0;  // 2^53
  if (std::isfinite(value) && std::abs(value) <= kExact && value == std::trunc(value)) {
    char buf[24];
    const auto res = std::to_chars(buf, buf + sizeof buf, static_cast<std::int64_t>(value));
    out.append(buf, res.ptr);
    return;
  }
  append_real(out, value);
}

void format_cell(std::string& out, double value, ColumnType type) {
  if (type == ColumnType::integer)
    append_integer(out, value);
  else
    append_real(out, value);
}

// Formats the CSV text and hands it to `sink(const std::string&)` in chunks
// of about `chunk` bytes, so that a large log never needs one large buffer.
template <typename Sink>
void RunLog::emit_csv(std::size_t chunk, Sink&& sink) const {
  std::string out;
  out.reserve(chunk + 4096);
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) out += ',';
    out += columns_[c].name;
  }
  out += '\n';
  for (std::size_t r = 0; r < rows_; ++r) {
    const double* v = row(r);
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      if (c) out += ',';
      format_cell(out, v[c], columns_[c].type);
    }
    out += '\n';
    if (out.size() >= chunk) {
      sink(out);
      out.clear();
    }
  }
  if (!out.empty()) sink(out);
}

std::string RunLog::to_csv() const {
  std::string text;
  emit_csv(1 << 16, [&](const std::string& part) { text += part; });
  return text;
}

void RunLog::write_csv(const std::string& path) const {
  AtomicFile f(path);
  emit_csv(1 << 20, [&](const std::string& part) { f.write(part); });
  f.commit();
}

// ---------------------------------------------------------------- reading --

namespace {

[[noreturn]] void csv_error(const std::string& source, std::size_t line, const std::string& what) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string_view> split_line(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return cells;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

bool parse_number(std::string_view cell, double& value) {
  if (cell.empty()) {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (*first == '+') ++first;  // from_chars takes no '+'
  const auto res = std::from_chars(first, last, value);
  return res.ec == std::errc() && res.ptr == last;
}

}  // namespace

RunLog parse_csv(std::string_view text, const std::vector<std::string>& integer_columns, const std::string& source) {
  std::size_t pos = 0;
  std::size_t line_no = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    ++line_no;
    return true;
  };

  std::string_view line;
  if (!next_line(line)) csv_error(source, 1, "empty file, expected a header row");
  RunLog log;
  for (std::string_view name : split_line(line)) {
    try {
      log.add_column(std::string(name));
    } catch (const std::invalid_argument& e) {
      csv_error(source, line_no, std::string("bad header: ") + e.what());
    }
  }
  std::vector<Column> columns = log.columns();
  for (const std::string& name : integer_columns) {
    const auto i = log.find(name);
    if (!i) csv_error(source, 1, "no column '" + name + "' (asked for as an integer column)");
    columns[*i].type = ColumnType::integer;
  }
  log = RunLog(columns);

  std::vector<double> row(columns.size());
  while (next_line(line)) {
    if (line.empty() && pos >= text.size()) break;  // a final blank line
    // A last line without its newline that does not parse was cut by a run
    // killed while writing (LogStream): the rows before it are the log.
    const bool cut = pos > text.size();
    const auto cells = split_line(line);
    if (cells.size() != columns.size()) {
      if (cut) break;
      csv_error(source, line_no,
                "expected " + std::to_string(columns.size()) + " cells, found " + std::to_string(cells.size()));
    }
    bool ok = true;
    for (std::size_t c = 0; c < cells.size() && ok; ++c) {
      if (parse_number(cells[c], row[c])) continue;
      if (cut) {
        ok = false;
        break;
      }
      csv_error(source, line_no, "column '" + columns[c].name + "': '" + std::string(cells[c]) + "' is not a number");
    }
    if (!ok) break;
    log.append(row.data());
  }
  return log;
}

RunLog read_csv(const std::string& path, const std::vector<std::string>& integer_columns) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("read_csv: cannot open '" + path + "': " + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_csv(buf.str(), integer_columns, path);
}

}  // namespace servosim::output
