#include "servosim/output/run_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "test_files.hpp"

namespace servosim::output {
namespace {

std::string temp_path(const std::string& name) { return test::temp_path("run_log_test", name); }
using test::read_file;

RunLog small_log() {
  RunLog log;
  log.add_column("iteration", ColumnType::integer);
  log.add_column("time");
  log.add_column("error_norm");
  log.reserve(3);
  double* r = log.append_row();
  r[0] = 0;
  r[1] = 0.0;
  r[2] = 0.1;
  log.append(std::vector<double>{1, 0.04, 1.0 / 3.0});
  const double row3[3] = {2, 0.08, std::numeric_limits<double>::quiet_NaN()};
  log.append(row3);
  return log;
}

TEST(RunLog, ColumnsAndCells) {
  const RunLog log = small_log();
  ASSERT_EQ(log.num_columns(), 3u);
  ASSERT_EQ(log.num_rows(), 3u);
  EXPECT_EQ(log.index("time"), 1u);
  EXPECT_FALSE(log.find("nope").has_value());
  EXPECT_THROW(log.index("nope"), std::invalid_argument);
  EXPECT_EQ(log.at(1, "time"), 0.04);
  EXPECT_EQ(log(1, 2), 1.0 / 3.0);
  EXPECT_TRUE(std::isnan(log.at(2, 2)));
  EXPECT_THROW(log.at(3, 0), std::out_of_range);
  EXPECT_EQ(log.column("iteration"), (std::vector<double>{0, 1, 2}));
}

TEST(RunLog, AppendRowStartsAsNaN) {
  RunLog log;
  log.add_column("a");
  log.add_column("b");
  double* r = log.append_row();
  r[0] = 1.0;
  EXPECT_EQ(log(0, 0), 1.0);
  EXPECT_TRUE(std::isnan(log(0, 1)));
}

TEST(RunLog, NoAllocationAfterReserve) {
  RunLog log;
  for (int i = 0; i < 20; ++i) log.add_column("c" + std::to_string(i));
  log.reserve(1000);
  const double* data = log.values().data();
  for (int i = 0; i < 1000; ++i) log.append_row()[0] = i;
  EXPECT_EQ(log.values().data(), data);  // never moved: no reallocation
  EXPECT_EQ(log.num_rows(), 1000u);
}

TEST(RunLog, RejectsBadColumns) {
  RunLog log;
  log.add_column("a");
  EXPECT_THROW(log.add_column("a"), std::invalid_argument);
  EXPECT_THROW(log.add_column(""), std::invalid_argument);
  EXPECT_THROW(log.add_column("a,b"), std::invalid_argument);
  EXPECT_THROW(log.add_column("a b"), std::invalid_argument);
  EXPECT_THROW(log.add_column("q\""), std::invalid_argument);
  log.append_row();
  EXPECT_THROW(log.add_column("late"), std::invalid_argument);
  EXPECT_THROW(log.append(std::vector<double>{1, 2}), std::invalid_argument);
  RunLog none;
  EXPECT_THROW(none.append_row(), std::logic_error);
}

TEST(CsvFormat, ShortestRoundTripAndIntegers) {
  auto real = [](double v) {
    std::string s;
    append_real(s, v);
    return s;
  };
  auto integer = [](double v) {
    std::string s;
    append_integer(s, v);
    return s;
  };
  EXPECT_EQ(real(0.1), "0.1");
  EXPECT_EQ(real(-3.25), "-3.25");
  EXPECT_EQ(real(1e-5), "1e-05");
  EXPECT_EQ(real(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(real(0.0), "0");
  EXPECT_EQ(real(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(real(-std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(real(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(real(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(integer(42.0), "42");
  EXPECT_EQ(integer(-7.0), "-7");
  EXPECT_EQ(integer(1e15), "1000000000000000");
  EXPECT_EQ(integer(2.5), "2.5");  // not integral: kept exact
  EXPECT_EQ(integer(std::numeric_limits<double>::quiet_NaN()), "nan");
  // Every double reads back exactly.
  for (double v : {0.1, 1.0 / 3.0, 6.02214076e23, -1.2345678901234567e-300, 5e-324, 1.7976931348623157e308}) {
    const std::string s = real(v);
    EXPECT_EQ(parse_csv("v\n" + s + "\n")(0, 0), v) << s;
  }
}

TEST(RunLog, CsvTextIsExact) {
  const RunLog log = small_log();
  EXPECT_EQ(log.to_csv(),
            "iteration,time,error_norm\n"
            "0,0,0.1\n"
            "1,0.04,0.3333333333333333\n"
            "2,0.08,nan\n");
}

TEST(RunLog, CsvFileIsByteIdenticalAndParsesBack) {
  RunLog log;
  log.add_column("iteration", ColumnType::integer);
  log.add_column("x");
  log.add_column("rank", ColumnType::integer);
  unsigned state = 12345;
  for (int i = 0; i < 200; ++i) {
    state = state * 1103515245u + 12345u;
    const double x = (static_cast<double>(state % 100000) - 50000.0) / 7.0 * std::pow(10.0, i % 9 - 4);
    log.append(std::vector<double>{static_cast<double>(i), x, 6.0});
  }
  const std::string a = temp_path("a.csv"), b = temp_path("b.csv");
  log.write_csv(a);
  log.write_csv(b);
  const std::string bytes_a = read_file(a);
  EXPECT_EQ(bytes_a, read_file(b));
  EXPECT_EQ(bytes_a.substr(0, bytes_a.find('\n')), "iteration,x,rank");
  EXPECT_NE(bytes_a.find("\n199,"), std::string::npos);
  EXPECT_NE(bytes_a.find(",6\n"), std::string::npos);  // integer column, no ".0"

  const RunLog back = read_csv(a, {"iteration", "rank"});
  ASSERT_EQ(back.num_rows(), log.num_rows());
  ASSERT_EQ(back.num_columns(), log.num_columns());
  EXPECT_EQ(back.columns()[0].type, ColumnType::integer);
  EXPECT_EQ(back.columns()[1].type, ColumnType::real);
  EXPECT_EQ(back.columns()[2].type, ColumnType::integer);
  EXPECT_EQ(back.values(), log.values());  // exact, bit for bit
  // Written again, the same bytes.
  const std::string c = temp_path("c.csv");
  back.write_csv(c);
  EXPECT_EQ(read_file(c), bytes_a);
}

TEST(RunLog, ParseCsvReportsLineAndColumn) {
  try {
    parse_csv("a,b\n1,2\n3,x\n", {}, "log.csv");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("log.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_csv("a,b\n1\n"), std::runtime_error);
  EXPECT_THROW(parse_csv("a,b\n1,2\n", {"c"}), std::runtime_error);
  const RunLog log = parse_csv("a,b\r\n1,\r\n-inf,+2\r\n");
  ASSERT_EQ(log.num_rows(), 2u);
  EXPECT_TRUE(std::isnan(log(0, 1)));
  EXPECT_EQ(log(1, 0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(log(1, 1), 2.0);
}

TEST(RunLog, WriteCsvNamesThePathOnFailure) {
  const RunLog log = small_log();
  try {
    log.write_csv("/nonexistent-dir/x/log.csv");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x/log.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace servosim::output
