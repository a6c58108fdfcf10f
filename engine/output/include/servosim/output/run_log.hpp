// RunLog: the per-iteration table of a run (log.csv), named columns over one
// flat row-major std::vector<double>. The run loop appends one row per control
// iteration; after reserve(rows) appending never allocates (it is a resize
// within capacity and a NaN fill of one row).
//
//   RunLog log;
//   const std::size_t it = log.add_column("iteration", ColumnType::integer);
//   const std::size_t en = log.add_column("error_norm");
//   log.reserve(max_iterations);
//   double* row = log.append_row();   // every cell starts as NaN
//   row[it] = k;  row[en] = e.norm();
//
// Columns are fixed once the first row is appended.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace servosim::output {

// How a column is written to CSV. `integer`: a finite integral value is
// written as an integer ("42", never "42.0" or "4.2e+01"); any other value
// falls back to the real format, so nothing is lost.
enum class ColumnType { real, integer };

struct Column {
  std::string name;
  ColumnType type = ColumnType::real;
};

class RunLog {
 public:
  RunLog() = default;
  explicit RunLog(const std::vector<Column>& columns);

  // Adds a column and returns its index. Throws std::invalid_argument if rows
  // exist already, if the name is a duplicate, empty, or holds a character
  // that CSV would need to quote (',', '"', whitespace, control characters).
  std::size_t add_column(std::string name, ColumnType type = ColumnType::real);

  std::size_t num_columns() const { return columns_.size(); }
  std::size_t num_rows() const { return rows_; }
  bool empty() const { return rows_ == 0; }
  const std::vector<Column>& columns() const { return columns_; }

  // Index of a column, or nullopt.
  std::optional<std::size_t> find(std::string_view name) const;
  // Index of a column; throws std::invalid_argument naming the column if absent.
  std::size_t index(std::string_view name) const;
  bool has(std::string_view name) const { return find(name).has_value(); }

  // Reserves room for `rows` rows (and touches that memory): no allocation
  // and no page fault in append_row() until then.
  void reserve(std::size_t rows);

  // Appends a row of num_columns() NaNs and returns a pointer to its first
  // cell; valid until the next append or reserve. Requires >= 1 column.
  double* append_row() {
    const std::size_t n = columns_.size();
    if (n == 0) throw_no_columns();
    values_.resize(values_.size() + n, std::numeric_limits<double>::quiet_NaN());
    ++rows_;
    return values_.data() + (values_.size() - n);
  }
  // Appends a row copied from `values`, which holds num_columns() doubles.
  void append(const double* values);
  // Appends a row; throws std::invalid_argument unless values.size() == num_columns().
  void append(const std::vector<double>& values);

  // Cell access; at() checks bounds, operator() does not.
  double operator()(std::size_t row, std::size_t col) const { return values_[row * columns_.size() + col]; }
  double at(std::size_t row, std::size_t col) const;
  double at(std::size_t row, std::string_view column) const { return at(row, index(column)); }
  const double* row(std::size_t r) const { return values_.data() + r * columns_.size(); }
  // A copy of one column, num_rows() values.
  std::vector<double> column(std::size_t col) const;
  std::vector<double> column(std::string_view name) const { return column(index(name)); }
  // All cells, row-major.
  const std::vector<double>& values() const { return values_; }

  // Removes every row, keeps columns and capacity.
  void clear_rows() {
    values_.clear();
    rows_ = 0;
    offered_ = 0;
    stride_ = 1;
  }

  // Bounded memory for a long run (the CLI streams every row to log.csv and
  // keeps these for the plots): at most max_rows rows of those offered to
  // offer(), evenly spread — every stride-th one, the stride doubling (and
  // every other kept row dropped) each time the log is full. 0 (the
  // default): no limit, offer() keeps every row. max_rows must be 0 or >= 2.
  void set_row_limit(std::size_t max_rows);
  std::size_t row_limit() const { return max_rows_; }
  // Offers the next row of the run (num_columns() values); returns whether it
  // was kept. append() adds a row regardless of the limit (the run's last row).
  bool offer(const double* values);
  // Rows offered so far (kept or not).
  std::size_t rows_offered() const { return offered_; }

  // The CSV text: a header row of column names, then one line per row, "\n"
  // line ends, cells formatted by format_cell(). Same values => same bytes.
  std::string to_csv() const;
  // Writes to_csv() to `path` atomically (output/file_io.hpp); throws
  // std::runtime_error naming the path and the system's reason if it cannot.
  void write_csv(const std::string& path) const;

 private:
  [[noreturn]] static void throw_no_columns();
  template <typename Sink>
  void emit_csv(std::size_t chunk, Sink&& sink) const;

  std::vector<Column> columns_;
  std::vector<double> values_;
  std::size_t rows_ = 0;
  std::size_t max_rows_ = 0;  // 0: unlimited
  std::size_t stride_ = 1;
  std::size_t offered_ = 0;
};

// Reads a CSV written by write_csv() (or any CSV of plain numbers with a
// header row). Columns named in `integer_columns` are typed integer, the rest
// real; a name there that the file lacks is an error. Cells must parse whole
// as numbers ("nan", "inf", "-inf" included); an empty cell is NaN. Throws
// std::runtime_error naming the file, the line and the column on bad input.
RunLog read_csv(const std::string& path, const std::vector<std::string>& integer_columns = {});
// Same, from CSV text; `source` names it in messages.
RunLog parse_csv(std::string_view text, const std::vector<std::string>& integer_columns = {},
                 const std::string& source = "<csv>");

// Locale-independent cell formats, the ones write_csv() uses.
// Real: the shortest text that reads back to the same double (std::to_chars),
// e.g. "0.1", "1e-05", "-3.25"; every NaN is "nan", infinities "inf" / "-inf".
// Integer: "42" for a finite integral value within +-2^53, else the real format.
// Each appends to `out`.
void append_real(std::string& out, double value);
void append_integer(std::string& out, double value);
void format_cell(std::string& out, double value, ColumnType type);

}  // namespace servosim::output
