// Tests of the CSV loader: dialects, header units, time records, channel
// selection, every refusal, and the shared case files (SDOFID_SHARED_DIR).
#include "sdofid/io/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace sdofid {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kShared = SDOFID_SHARED_DIR;
const fs::path kCases = kShared / "cases";

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A scratch directory for this test process, removed at exit.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("sdofid_csv_test_" + std::to_string(::getpid()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const TempDir& temp() {
  static const TempDir dir;
  return dir;
}

Table parse_ok(std::string_view text, const CsvOptions& options = {}) {
  auto t = parse_csv(text, "mem.csv", options);
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().to_string());
  return t ? std::move(*t) : Table{};
}

Error parse_fail(std::string_view text, const CsvOptions& options = {}) {
  auto t = parse_csv(text, "mem.csv", options);
  EXPECT_FALSE(t.has_value()) << "parsed although it should not: " << text.substr(0, 60);
  return t ? Error{} : t.error();
}

// Eight rows "t,x" at 100 Hz: x = 10 t + 1.
std::string eight_rows(std::string_view header = "t,x") {
  std::string s = std::string(header) + "\n";
  for (int i = 0; i < 8; ++i)
    s += std::to_string(i * 0.01) + "," + std::to_string(i * 0.1 + 1) + "\n";
  return s;
}

// ---------------------------------------------------------------------------
// Dialects

TEST(CsvDialect, CommaWithHeader) {
  const Table t = parse_ok("time_s,accel_g\n0,1.5\n0.01,-2.25e-3\n0.02,+4\n");
  EXPECT_TRUE(t.has_header);
  EXPECT_EQ(t.delimiter, ',');
  EXPECT_FALSE(t.decimal_comma);
  ASSERT_EQ(t.names, (std::vector<std::string>{"time_s", "accel_g"}));
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.columns[0], (std::vector<double>{0.0, 0.01, 0.02}));
  EXPECT_EQ(t.columns[1], (std::vector<double>{1.5, -2.25e-3, 4.0}));
  EXPECT_EQ(t.first_row_line, 2u);
  EXPECT_EQ(t.line_of_row(2), 4u);
}

TEST(CsvDialect, SemicolonWithDecimalComma) {
  const Table t =
      parse_ok("Zeit [s];Beschl. [m/s^2]\n0;-1,04739007\n0,0025;-1,08333859\n0,005;-1,5e-3\n");
  EXPECT_EQ(t.delimiter, ';');
  EXPECT_TRUE(t.decimal_comma);
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.names[1], "Beschl. [m/s^2]");
  EXPECT_DOUBLE_EQ(t.columns[0][1], 0.0025);
  EXPECT_DOUBLE_EQ(t.columns[1][1], -1.08333859);
  EXPECT_DOUBLE_EQ(t.columns[1][2], -1.5e-3);
}

TEST(CsvDialect, TabWithDecimalCommaAndUnits) {
  const Table t = parse_ok("Time (s)\tCh1 (g)\n0\t1,5\n0,1\t-2,5\n");
  EXPECT_EQ(t.delimiter, '\t');
  EXPECT_TRUE(t.decimal_comma);
  EXPECT_EQ(t.names, (std::vector<std::string>{"Time (s)", "Ch1 (g)"}));
  EXPECT_EQ(t.columns[1], (std::vector<double>{1.5, -2.5}));
}

TEST(CsvDialect, TabWithDecimalPoint) {
  const Table t = parse_ok("Time (s)\tCh1 (g)\n0\t0.5\n0.0002\t-0.00670983027\n");
  EXPECT_EQ(t.delimiter, '\t');
  EXPECT_FALSE(t.decimal_comma);
  EXPECT_DOUBLE_EQ(t.columns[1][1], -0.00670983027);
}

TEST(CsvDialect, RunsOfSpaces) {
  const Table t = parse_ok("  t     x\n   0    1.5\n 0.1\t  -2e-3   \n0.2 7\n");
  EXPECT_EQ(t.delimiter, ' ');
  EXPECT_TRUE(t.has_header);
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.columns[0], (std::vector<double>{0.0, 0.1, 0.2}));
  EXPECT_EQ(t.columns[1], (std::vector<double>{1.5, -2e-3, 7.0}));
}

TEST(CsvDialect, BlanksAroundCommaFields) {
  const Table t = parse_ok("t , x\n 0 , 1 \n1,\t2\n");
  EXPECT_EQ(t.names, (std::vector<std::string>{"t", "x"}));
  EXPECT_EQ(t.columns[1], (std::vector<double>{1.0, 2.0}));
}

TEST(CsvDialect, ExplicitOptions) {
  CsvOptions options;
  options.delimiter = ';';
  options.decimal_comma = true;
  const Table t = parse_ok("1;2,5\n", options);
  EXPECT_EQ(t.columns[1], (std::vector<double>{2.5}));
  options.delimiter = ',';
  const Error e = parse_fail("1,2\n", options);
  EXPECT_EQ(e.code, ErrorCode::kInvalidArgument);
  options = {};
  options.delimiter = '|';
  EXPECT_EQ(parse_fail("1|2\n", options).code, ErrorCode::kInvalidArgument);
}

TEST(CsvDialect, CommentsAndBlankLinesAnywhere) {
  const std::string text =
      "# exported by a logger\n"  // 1
      "\n"                        // 2
      "  # another comment\n"     // 3
      "time_s,accel\n"            // 4 header
      "0,1\n"                     // 5 row 0
      "# between rows\n"          // 6
      "0.1,2\n"                   // 7 row 1
      "0.2,3\n"                   // 8 row 2
      "\n"                        // 9
      "   \n"                     // 10
      "0.3,4\n"                   // 11 row 3
      "# trailing comment\n";     // 12
  const Table t = parse_ok(text);
  ASSERT_EQ(t.rows(), 4u);
  EXPECT_TRUE(t.has_header);
  EXPECT_EQ(t.first_row_line, 5u);
  EXPECT_EQ(t.line_of_row(0), 5u);
  EXPECT_EQ(t.line_of_row(1), 7u);
  EXPECT_EQ(t.line_of_row(2), 8u);
  EXPECT_EQ(t.line_of_row(3), 11u);
  EXPECT_EQ(t.line_jumps.size(), 2u);
  EXPECT_EQ(t.columns[1], (std::vector<double>{1, 2, 3, 4}));
}

TEST(CsvDialect, CrLfAndNoFinalNewline) {
  const Table t = parse_ok("t,x\r\n0,1\r\n\r\n0.5,2\r\n1,3");
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.names[1], "x");
  EXPECT_EQ(t.columns[1], (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(t.line_of_row(1), 4u);
  EXPECT_EQ(t.line_of_row(2), 5u);
}

TEST(CsvDialect, ByteOrderMark) {
  const Table t = parse_ok("\xEF\xBB\xBFtime_s;x\n0;1\n1;2\n");
  EXPECT_EQ(t.names[0], "time_s");
  EXPECT_EQ(t.delimiter, ';');
  const Table no_header = parse_ok(
      "\xEF\xBB\xBF"
      "0,1\n1,2\n");
  EXPECT_FALSE(no_header.has_header);
  EXPECT_EQ(no_header.columns[0], (std::vector<double>{0, 1}));
}

TEST(CsvDialect, QuotedHeaderAndCells) {
  const Table t = parse_ok("\"Time (s)\",\"Accel, g\",\"say \"\"hi\"\"\"\n0,\"1.5\",2\n1,3,4\n");
  EXPECT_EQ(t.names, (std::vector<std::string>{"Time (s)", "Accel, g", "say \"hi\""}));
  EXPECT_EQ(t.columns[1], (std::vector<double>{1.5, 3}));
}

TEST(CsvDialect, NoHeader) {
  const Table t = parse_ok("0,1,2\n1,2,3\n");
  EXPECT_FALSE(t.has_header);
  EXPECT_EQ(t.names, (std::vector<std::string>{"column 1", "column 2", "column 3"}));
  EXPECT_EQ(t.first_row_line, 1u);
  EXPECT_EQ(t.columns[2], (std::vector<double>{2, 3}));
}

TEST(CsvDialect, EmptyHeaderNameGetsColumnNumber) {
  const Table t = parse_ok("time_s,,x\n0,1,2\n");
  EXPECT_EQ(t.names, (std::vector<std::string>{"time_s", "column 2", "x"}));
}

// Lines that straddle the 1 MiB read blocks, a comment line longer than a
// block, and the same values from the file as from memory.
TEST(CsvDialect, StreamedFileMatchesMemory) {
  std::string text = "# " + std::string(1500000, 'c') + "\ntime_s,accel\n";
  const int rows = 200000;
  for (int i = 0; i < rows; ++i) {
    char line[64];
    std::snprintf(line, sizeof line, "%.9g,%.9g\n", i * 1e-4, std::sin(0.01 * i));
    text += line;
    if (i == 100000) text += "# a comment in the middle\n";
  }
  const fs::path path = temp().write("streamed.csv", text);
  auto from_file = read_csv(path);
  ASSERT_TRUE(from_file) << from_file.error().to_string();
  const Table from_memory = parse_ok(text);
  ASSERT_EQ(from_file->rows(), static_cast<std::size_t>(rows));
  EXPECT_EQ(from_file->columns, from_memory.columns);
  EXPECT_EQ(from_file->first_row_line, 3u);
  EXPECT_EQ(from_file->line_of_row(100000), 100003u);
  EXPECT_EQ(from_file->line_of_row(100001), 100005u);
  EXPECT_EQ(from_file->line_of_row(rows - 1), static_cast<std::size_t>(rows + 3));
  EXPECT_DOUBLE_EQ(from_file->columns[1][12345], std::stod([&] {
                     char v[32];
                     std::snprintf(v, sizeof v, "%.9g", std::sin(0.01 * 12345));
                     return std::string(v);
                   }()));
  // The columns are not much larger than their contents.
  EXPECT_LE(from_file->columns[0].capacity(), rows + rows / 8 + 1024);
  EXPECT_EQ(from_file->source, path.string());
}

TEST(CsvDialect, FileWithBomCrLfCommentsAndNoFinalNewline) {
  const fs::path path =
      temp().write("dialect.csv", "\xEF\xBB\xBF# logger v2\r\nZeit [s];x\r\n0;1,5\r\n0,5;2,5");
  auto t = read_csv(path);
  ASSERT_TRUE(t) << t.error().to_string();
  EXPECT_EQ(t->delimiter, ';');
  EXPECT_TRUE(t->decimal_comma);
  EXPECT_EQ(t->names, (std::vector<std::string>{"Zeit [s]", "x"}));
  EXPECT_EQ(t->columns[0], (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(t->columns[1], (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(t->line_of_row(1), 4u);
}

// ---------------------------------------------------------------------------
// Header units

// The parser's fast path for plain decimals (m / 10^k) must give exactly std::from_chars'
// value, and hand everything else (long mantissas, large exponents) over unchanged.
TEST(CsvNumbers, EveryCellEqualsFromChars) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> mag(-12.0, 12.0);
  const char* formats[] = {"%.0f",  "%.3f", "%.6f", "%.7f",  "%.12f", "%.17g",
                           "%.15g", "%g",   "%.3e", "%.16e", "%.9E",  "%a"};
  std::vector<std::string> cells = {"0",
                                    "-0",
                                    "0.0",
                                    "1.",
                                    ".5",
                                    "-.25",
                                    "1e22",
                                    "1e23",
                                    "1e-22",
                                    "1e-23",
                                    "4.9e-324",
                                    "123456789012345",
                                    "9007199254740993",
                                    "1234567890123456789012",
                                    "0.000000000000000000000001"};
  for (int i = 0; i < 4000; ++i) {
    const double v = std::pow(10.0, mag(rng)) * (i % 2 ? -1.0 : 1.0);
    char buf[64];
    std::snprintf(buf, sizeof buf, formats[i % std::size(formats)], v);
    if (std::string_view(buf).find('x') != std::string_view::npos) continue;  // %a: not CSV
    cells.emplace_back(buf);
  }
  std::string text = "x\n";
  for (const auto& c : cells) text += c + "\n";
  const Table t = parse_ok(text);
  ASSERT_EQ(t.columns.size(), 1u);
  ASSERT_EQ(t.columns[0].size(), cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    double want = 0.0;
    std::from_chars(cells[i].data(), cells[i].data() + cells[i].size(), want);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(t.columns[0][i]), std::bit_cast<std::uint64_t>(want))
        << cells[i];
  }
  // Decimal comma: the same values with ',' as the decimal mark.
  std::string comma = "a;b\n";
  for (std::size_t i = 0; i < 200; ++i) {
    std::string c = cells[i];
    std::replace(c.begin(), c.end(), '.', ',');
    comma += "1;" + c + "\n";
  }
  CsvOptions o;
  o.delimiter = ';';
  o.decimal_comma = true;
  const Table tc = parse_ok(comma, o);
  ASSERT_EQ(tc.columns.size(), 2u);
  for (std::size_t i = 0; i < 200; ++i) {
    double want = 0.0;
    std::from_chars(cells[i].data(), cells[i].data() + cells[i].size(), want);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(tc.columns[1][i]), std::bit_cast<std::uint64_t>(want))
        << cells[i];
  }
}

// The eight-bytes-at-a-time path for short cells: every count of integer and fraction digits
// from 0 to 9 on either side of the mark (it takes up to 7, the general path the rest), either
// sign, in two columns with either decimal mark; bit for bit what std::from_chars reads.
TEST(CsvNumbers, ShortCellsOfEveryLengthEqualFromChars) {
  std::mt19937_64 rng(1215);
  std::uniform_int_distribution<int> digit(0, 9);
  std::vector<std::string> cells;
  for (int rep = 0; rep < 6; ++rep) {
    for (int whole = 0; whole <= 9; ++whole) {
      for (int frac = -1; frac <= 9; ++frac) {  // -1: no mark at all
        if (whole == 0 && frac <= 0) continue;
        std::string c = rng() % 2 ? "-" : "";
        for (int k = 0; k < whole; ++k) c += static_cast<char>('0' + digit(rng));
        if (frac >= 0) c += '.';
        for (int k = 0; k < frac; ++k) c += static_cast<char>('0' + digit(rng));
        cells.push_back(c);
      }
    }
  }
  for (const bool comma : {false, true}) {
    std::string text = comma ? "a;b\n" : "a,b\n";
    for (std::size_t i = 0; i < cells.size(); ++i) {
      std::string a = cells[i], b = cells[cells.size() - 1 - i];
      if (comma) {
        std::replace(a.begin(), a.end(), '.', ',');
        std::replace(b.begin(), b.end(), '.', ',');
      }
      text += a + (comma ? ";" : ",") + b + "\n";
    }
    CsvOptions o;
    if (comma) {
      o.delimiter = ';';
      o.decimal_comma = true;
    }
    const Table t = parse_ok(text, o);
    ASSERT_EQ(t.columns.size(), 2u);
    ASSERT_EQ(t.columns[0].size(), cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      for (std::size_t col = 0; col < 2; ++col) {
        const std::string& s = col == 0 ? cells[i] : cells[cells.size() - 1 - i];
        double want = 0.0;
        std::from_chars(s.data(), s.data() + s.size(), want);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(t.columns[col][i]),
                  std::bit_cast<std::uint64_t>(want))
            << s << (comma ? " (decimal comma)" : "");
      }
    }
  }
}

// Cells that look like short numbers but are not, where the fast path would otherwise take
// them: refused with the line and column, as the general path does.
TEST(CsvNumbers, ShortPathRefusesWhatIsNotANumber) {
  const char* bad[] = {"1.2.3", "12-3", "--1", "-", ".", "1..2", "1e", "0x10", "1,5"};
  for (const char* b : bad) {
    std::string text = "a,b\n";
    for (int i = 0; i < 8; ++i) text += "0.125,-1.5\n";
    text += std::string("0.25,") + b + "\n";
    for (int i = 0; i < 8; ++i) text += "0.125,-1.5\n";
    const auto t = parse_csv(text, "bad.csv");
    ASSERT_FALSE(t.has_value()) << b;
    EXPECT_EQ(t.error().line, 10u) << b;
    EXPECT_EQ(t.error().column, std::string_view(b) == "1,5" ? 0u : 2u) << b;
  }
}

// Rows the two-column short path leaves to the others, between runs it takes: exponents, a
// blank around a cell, CRLF, a comment line. Values and line bookkeeping must not change.
TEST(CsvNumbers, ShortPairRunsHandOverEveryOtherRow) {
  std::string text = "t,x\n";
  std::vector<std::pair<double, double>> want;
  const auto run = [&](int rows) {
    for (int i = 0; i < rows; ++i) {
      text += "0.125,-1.5\n";
      want.emplace_back(0.125, -1.5);
    }
  };
  run(8);
  text += "1.5e3,2.5E-2\n";
  want.emplace_back(1500.0, 0.025);
  run(8);
  text += "7.25, -3.5\n";
  want.emplace_back(7.25, -3.5);
  run(8);
  text += "# pause\n";  // a jump in the line numbers
  run(8);
  text += "0.5,0.75\r\n";
  want.emplace_back(0.5, 0.75);
  run(8);
  text += "12345678.5,1\n";  // 8 digits before the mark: not a short cell
  want.emplace_back(12345678.5, 1.0);
  run(8);
  const Table t = parse_ok(text);
  ASSERT_EQ(t.columns[0].size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(t.columns[0][i], want[i].first) << i;
    EXPECT_EQ(t.columns[1][i], want[i].second) << i;
  }
  ASSERT_EQ(t.line_jumps.size(), 1u);
  EXPECT_EQ(t.line_jumps[0].first, 26u);   // row index after the comment
  EXPECT_EQ(t.line_jumps[0].second, 29u);  // its line number
}

TEST(CsvTimeUnits, TimeHeaders) {
  const std::pair<const char*, double> cases[] = {
      {"t", 1.0},
      {"time", 1.0},
      {"Time", 1.0},
      {"time_s", 1.0},
      {"Time (s)", 1.0},
      {"Time [s]", 1.0},
      {"Zeit [s]", 1.0},
      {"t [ms]", 1e-3},
      {"Time [ms]", 1e-3},
      {"time_ms", 1e-3},
      {"ms", 1e-3},
      {"us", 1e-6},
      {"\xC2\xB5s", 1e-6},
      {"time_us", 1e-6},
      {"ns", 1e-9},
      {"sec", 1.0},
      {"seconds", 1.0},
      {"min", 60.0},
      {" TIME_S ", 1.0},
      {"t/s", 1.0},
      {"Time / ms", 1e-3},
      {"Time (sec)", 1.0},
      {"t [\xCE\xBCs]", 1e-6},
      {"time [min]", 60.0},
      {"Elapsed time (s)", 1.0},
      {"\"Time (s)\"", 1.0},
      {"time_ns", 1e-9},
  };
  for (const auto& [header, seconds] : cases) {
    const auto s = time_unit_to_seconds(header);
    ASSERT_TRUE(s.has_value()) << header;
    EXPECT_DOUBLE_EQ(*s, seconds) << header;
  }
}

TEST(CsvTimeUnits, OtherHeadersAreNotTime) {
  for (const char* header :
       {"accel_g", "accel", "Beschl. [m/s^2]", "Ch1 (g)", "frequency_hz", "voltage_V", "s", "x [s]",
        "Time (UTC)", "time_1", "", "ch2_response", "displacement_m", "force_n", "temperature"}) {
    EXPECT_FALSE(time_unit_to_seconds(header).has_value()) << header;
  }
}

// ---------------------------------------------------------------------------
// Time records

TEST(CsvTimeRecord, HeaderTimeInMilliseconds) {
  std::string text = "t [ms],x\n";
  for (int i = 0; i < 10; ++i) text += std::to_string(2 * i) + "," + std::to_string(i) + "\n";
  auto table = parse_csv(text, "ms.csv");
  ASSERT_TRUE(table);
  auto r = to_time_record(std::move(*table));
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_NEAR(r->sample_rate_hz, 500.0, 1e-9);
  EXPECT_FALSE(r->time_from_sample_rate);
  EXPECT_DOUBLE_EQ(r->time_s[9], 0.018);
  ASSERT_EQ(r->channels.size(), 1u);
  EXPECT_EQ(r->channels[0].name, "x");
  EXPECT_EQ(r->channels[0].file_column, 2u);
  EXPECT_DOUBLE_EQ(r->channels[0].values[9], 9.0);
  EXPECT_EQ(r->source, "ms.csv");
}

TEST(CsvTimeRecord, HeaderTimeInMicroseconds) {
  std::string text = "ch,time_us\n";
  for (int i = 0; i < 10; ++i) text += std::to_string(i) + "," + std::to_string(50 * i) + "\n";
  auto r = to_time_record(parse_ok(text));
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_NEAR(r->sample_rate_hz, 20000.0, 1e-6);
  ASSERT_EQ(r->channels.size(), 1u);  // the time column need not be the first
  EXPECT_EQ(r->channels[0].name, "ch");
  EXPECT_EQ(r->channels[0].file_column, 1u);
  EXPECT_DOUBLE_EQ(r->time_s[2], 100e-6);
}

TEST(CsvTimeRecord, HeaderlessUniformFirstColumnIsTime) {
  std::string text;
  for (int i = 0; i < 10; ++i)
    text += std::to_string(0.5 + 0.25 * i) + " " + std::to_string(i % 3) + "\n";
  auto r = to_time_record(parse_ok(text));
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_FALSE(r->time_from_sample_rate);
  EXPECT_NEAR(r->sample_rate_hz, 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(r->time_s[0], 0.5);
  ASSERT_EQ(r->channels.size(), 1u);
  EXPECT_EQ(r->channels[0].name, "column 2");
  EXPECT_EQ(r->channels[0].file_column, 2u);
}

TEST(CsvTimeRecord, NoTimeColumnNeedsSampleRate) {
  std::string text = "a,b\n";
  for (int i = 0; i < 10; ++i) text += std::to_string(i % 4) + "," + std::to_string(-i) + "\n";
  auto missing = to_time_record(parse_ok(text));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(missing.error().message, HasSubstr("no time column"));
  EXPECT_THAT(missing.error().message, HasSubstr("give the sample rate (--fs)"));
  EXPECT_THAT(missing.error().message, HasSubstr("\"a\""));

  TimeRecordOptions options;
  options.sample_rate_hz = 200.0;
  auto r = to_time_record(parse_ok(text), options);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_TRUE(r->time_from_sample_rate);
  EXPECT_DOUBLE_EQ(r->sample_rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(r->time_s[9], 9 / 200.0);
  ASSERT_EQ(r->channels.size(), 2u);
  EXPECT_EQ(r->channels[1].name, "b");
  EXPECT_EQ(r->channels[1].file_column, 2u);

  // A headerless first column that is not uniform is a channel, not time.
  auto headerless = to_time_record(parse_ok("0,1\n1,2\n3,3\n4,4\n5,5\n6,6\n7,7\n8,8\n"), options);
  ASSERT_TRUE(headerless);
  EXPECT_TRUE(headerless->time_from_sample_rate);
  EXPECT_EQ(headerless->channels.size(), 2u);

  options.sample_rate_hz = -1.0;
  EXPECT_EQ(to_time_record(parse_ok(text), options).error().code, ErrorCode::kInvalidArgument);
}

TEST(CsvTimeRecord, SampleRateMustAgreeWithTimeColumn) {
  TimeRecordOptions options;
  options.sample_rate_hz = 100.5;  // 0.5 % off: fine, the time column wins
  auto r = to_time_record(parse_ok(eight_rows()), options);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_NEAR(r->sample_rate_hz, 100.0, 1e-9);
  options.sample_rate_hz = 110.0;
  auto bad = to_time_record(parse_ok(eight_rows()), options);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
}

// Stamps t_n = n / fs + e_n with e_n in samples: accepted and measured up to
// the limit, refused above it with the line of the worst stamp.
TEST(CsvTimeRecord, JitteredTime) {
  auto record_with = [](double jitter_samples, std::size_t at_row) {
    std::string text = "# jittered clock\ntime_s,x\n";
    for (std::size_t i = 0; i < 50; ++i) {
      const double e = i == at_row ? jitter_samples : 0.0;
      char line[64];
      std::snprintf(line, sizeof line, "%.12g,%d\n", (static_cast<double>(i) + e) / 1000.0,
                    static_cast<int>(i % 5));
      text += line;
    }
    return to_time_record(parse_ok(text));
  };
  auto ok = record_with(0.2, 20);
  ASSERT_TRUE(ok) << ok.error().to_string();
  EXPECT_NEAR(ok->max_time_jitter, 0.2, 1e-6);
  EXPECT_NEAR(ok->sample_rate_hz, 1000.0, 1e-6);
  EXPECT_DOUBLE_EQ(ok->time_s[20], 0.0202);  // stamps are kept as measured

  auto bad = record_with(0.4, 30);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kMalformedInput);
  EXPECT_EQ(bad.error().line, 33u);  // row 30 is on line 33
  EXPECT_EQ(bad.error().column, 1u);
  EXPECT_THAT(bad.error().message, HasSubstr("not uniform"));

  TimeRecordOptions loose;
  loose.max_jitter_samples = 0.5;
  std::string text = "time_s,x\n";
  for (int i = 0; i < 20; ++i) text += std::to_string((i + (i == 7 ? 0.4 : 0.0)) / 100.0) + ",1\n";
  auto accepted = to_time_record(parse_ok(text), loose);
  ASSERT_TRUE(accepted) << accepted.error().to_string();
  EXPECT_NEAR(accepted->max_time_jitter, 0.4, 1e-4);
}

TEST(CsvTimeRecord, TimeNotIncreasing) {
  std::string text = "x,time_s\n";
  for (int i = 0; i < 10; ++i) text += "1," + std::to_string(i == 6 ? 4 : i) + "\n";
  auto r = to_time_record(parse_ok(text));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kMalformedInput);
  EXPECT_EQ(r.error().line, 8u);
  EXPECT_EQ(r.error().column, 2u);
  EXPECT_THAT(r.error().message, HasSubstr("not strictly increasing"));
  EXPECT_EQ(r.error().to_string().rfind("mem.csv:8:2: ", 0), 0u) << r.error().to_string();
}

TEST(CsvTimeRecord, TooFewRows) {
  const std::string text = "time_s,x\n0,1\n0.1,2\n0.2,3\n";
  auto r = to_time_record(parse_ok(text));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kMalformedInput);
  EXPECT_THAT(r.error().message, HasSubstr("too few rows"));
  TimeRecordOptions options;
  options.min_samples = 2;
  auto accepted = to_time_record(parse_ok(text), options);
  ASSERT_TRUE(accepted);
  EXPECT_NEAR(accepted->sample_rate_hz, 10.0, 1e-9);
  auto one = to_time_record(parse_ok("time_s,x\n0,1\n"),
                            options);  // never fewer than 2
  ASSERT_FALSE(one);
  EXPECT_THAT(one.error().message, HasSubstr("too few rows"));
}

TEST(CsvTimeRecord, OnlyATimeColumn) {
  auto r = to_time_record(parse_ok("time_s\n0\n1\n2\n3\n4\n5\n6\n7\n"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kMalformedInput);
  EXPECT_THAT(r.error().message, HasSubstr("no data column"));
  // With two time-like names the first is the time axis, the second a channel.
  auto two = to_time_record(parse_ok(eight_rows("time_s,t")));
  ASSERT_TRUE(two) << two.error().to_string();
  ASSERT_EQ(two->channels.size(), 1u);
  EXPECT_EQ(two->channels[0].name, "t");
  EXPECT_EQ(two->channels[0].file_column, 2u);
}

// ---------------------------------------------------------------------------
// Channel and column selection

TimeRecord three_channels() {
  std::string text = "time_s,Force,accel,accel\n";
  for (int i = 0; i < 8; ++i) text += std::to_string(i) + ",1,2,3\n";
  auto r = to_time_record(parse_ok(text));
  EXPECT_TRUE(r);
  return r ? std::move(*r) : TimeRecord{};
}

TEST(CsvSelect, ByNameOrFileColumn) {
  const TimeRecord r = three_channels();
  ASSERT_EQ(r.channels.size(), 3u);
  EXPECT_EQ(select_channel(r, "force").value(), 0u);
  EXPECT_EQ(select_channel(r, "  FORCE ").value(), 0u);
  EXPECT_EQ(select_channel(r, "2").value(), 0u);  // the file's second column
  EXPECT_EQ(select_channel(r, "4").value(), 2u);
  auto time = select_channel(r, "1");
  ASSERT_FALSE(time);
  EXPECT_EQ(time.error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(select_channel(r, "9"));
}

TEST(CsvSelect, AmbiguousAndMissingListTheColumns) {
  const TimeRecord r = three_channels();
  for (const char* spec : {"", "accel", "velocity"}) {
    auto e = select_channel(r, spec);
    ASSERT_FALSE(e) << spec;
    EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.error().message, HasSubstr("2 \"Force\", 3 \"accel\", 4 \"accel\"")) << spec;
  }
  EXPECT_THAT(select_channel(r, "").error().message, HasSubstr("ambiguous"));
  EXPECT_THAT(select_channel(r, "accel").error().message, HasSubstr("ambiguous"));
  EXPECT_THAT(select_channel(r, "velocity").error().message, HasSubstr("no channel named"));
}

TEST(CsvSelect, SingleChannelNeedsNoSpec) {
  auto r = to_time_record(parse_ok(eight_rows()));
  ASSERT_TRUE(r);
  EXPECT_EQ(select_channel(*r, "").value(), 0u);
}

TEST(CsvFindColumn, NameIndexAndStem) {
  const Table t = parse_ok("freq_Hz,H_re,H_im,coherence\n1,2,3,0.5\n");
  EXPECT_EQ(find_column(t, "FREQ_HZ").value(), 0u);
  EXPECT_EQ(find_column(t, " coherence").value(), 3u);
  EXPECT_EQ(find_column(t, "3").value(), 2u);
  EXPECT_EQ(find_column(t, "H").value(), 1u);
  EXPECT_EQ(find_column(t, "h_im").value(), 2u);
  for (const char* spec : {"5", "0", "phase", ""}) {
    auto e = find_column(t, spec);
    ASSERT_FALSE(e) << spec;
    EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.error().message,
                HasSubstr("1 \"freq_Hz\", 2 \"H_re\", 3 \"H_im\", 4 \"coherence\""));
  }
  const Table dup = parse_ok("x,X\n1,2\n");
  auto e = find_column(dup, "x");
  ASSERT_FALSE(e);
  EXPECT_THAT(e.error().message, HasSubstr("ambiguous"));
}

// ---------------------------------------------------------------------------
// Refusals

TEST(CsvErrors, MissingFileAndDirectory) {
  auto missing = read_csv(temp().path() / "no_such_file.csv");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
  EXPECT_THAT(missing.error().file, HasSubstr("no_such_file.csv"));
  auto dir = read_csv(temp().path());
  ASSERT_FALSE(dir);
  EXPECT_EQ(dir.error().code, ErrorCode::kIo);
  EXPECT_THAT(dir.error().message, HasSubstr("directory"));
  auto record = load_time_record(temp().path() / "no_such_file.csv");
  ASSERT_FALSE(record);
  EXPECT_EQ(record.error().code, ErrorCode::kIo);
}

TEST(CsvErrors, UnreadableFile) {
  const fs::path p = temp().write("unreadable.csv", "t,x\n0,1\n");
  fs::permissions(p, fs::perms::none);
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (f == nullptr) {
    auto t = read_csv(p);
    ASSERT_FALSE(t);
    EXPECT_EQ(t.error().code, ErrorCode::kIo);
  } else {
    std::fclose(f);  // permissions are not enforced for this user (root)
  }
  // A file that opens but cannot be read (reading address 0 of the process
  // fails).
  if (!fs::exists("/proc/self/mem")) GTEST_SKIP() << "no /proc/self/mem";
  auto t = read_csv("/proc/self/mem");
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code, ErrorCode::kIo) << t.error().to_string();
  EXPECT_THAT(t.error().message, HasSubstr("cannot read"));
}

TEST(CsvErrors, EmptyHeaderOnlyAndCommentsOnly) {
  Error e = parse_fail("");
  EXPECT_EQ(e.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(e.message, "file is empty");
  e = parse_fail("time_s,accel_g\n");
  EXPECT_EQ(e.code, ErrorCode::kMalformedInput);
  EXPECT_THAT(e.message, HasSubstr("no data rows"));
  e = parse_fail("# only\n\n# comments\n");
  EXPECT_EQ(e.code, ErrorCode::kMalformedInput);
  EXPECT_THAT(e.message, HasSubstr("no data rows"));
  auto empty_file = read_csv(temp().write("empty.csv", ""));
  ASSERT_FALSE(empty_file);
  EXPECT_EQ(empty_file.error().message, "file is empty");
}

TEST(CsvErrors, BadCells) {
  Error e = parse_fail("t,x\n0,1\n1,abc\n");
  EXPECT_EQ(e.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(e.line, 3u);
  EXPECT_EQ(e.column, 2u);
  EXPECT_THAT(e.message, HasSubstr("\"abc\""));
  EXPECT_EQ(e.to_string(), "mem.csv:3:2: not a number: \"abc\"");

  for (const char* cell : {"inf", "-Infinity"}) {
    e = parse_fail(std::string("t,x\n0,1\n# c\n") + cell + ",2\n");
    EXPECT_EQ(e.line, 4u) << cell;
    EXPECT_EQ(e.column, 1u) << cell;
    EXPECT_THAT(e.message, HasSubstr("non-finite value")) << cell;
  }
  // NaN and empty cells are gaps (issue 23): kept as NaN, counted, the first one located.
  for (const char* cell : {"nan", "NaN", "", "N/A"}) {
    const Table t = parse_ok(std::string("t,x,y\n0,1,2\n# c\n1,") + cell + ",2\n2,3,4\n");
    ASSERT_EQ(t.rows(), 3u) << cell;
    EXPECT_TRUE(std::isnan(t.columns[1][1])) << cell;
    EXPECT_EQ(t.gap_cells, 1u) << cell;
    EXPECT_EQ(t.first_gap_line, 4u) << cell;
    EXPECT_EQ(t.first_gap_column, 2u) << cell;
  }
  e = parse_fail("t;x\n0;1,5\n1;1.5,5\n");  // decimal comma and point in one cell
  EXPECT_EQ(e.line, 3u);
  EXPECT_EQ(e.column, 2u);
  e = parse_fail("t;x\n0;1,5\n1;2.5\n");  // a decimal point and a decimal comma
  EXPECT_EQ(e.line, 2u);
  EXPECT_EQ(e.column, 2u);
  CsvOptions comma;
  comma.decimal_comma = true;
  e = parse_fail("t;x\n0;1,5\n1;2.5\n", comma);
  EXPECT_EQ(e.line, 3u);
  EXPECT_EQ(e.column, 2u);
  e = parse_fail("t,x\n0,1e999\n");
  EXPECT_EQ(e.line, 2u);
  EXPECT_EQ(e.column, 2u);
  e = parse_fail("t,x\n0,+-1\n");
  EXPECT_EQ(e.column, 2u);
  EXPECT_THAT(e.message, HasSubstr("not a number"));
}

TEST(CsvErrors, RaggedRows) {
  Error e = parse_fail("t,x\n0,1\n1,2,3\n");
  EXPECT_EQ(e.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(e.line, 3u);
  EXPECT_THAT(e.message, HasSubstr("has 3 fields, expected 2"));
  e = parse_fail("t x\n0 1\n\n1\n");
  EXPECT_EQ(e.line, 4u);
  EXPECT_THAT(e.message, HasSubstr("has 1 field, expected 2"));
}

TEST(CsvErrors, BinaryData) {
  const std::string cases[] = {
      std::string("\0\x01\x02garbage\0\n\a\b", 14),  // NUL bytes
      "t,x\n0,1\n1,\x07\x08\n",                      // control characters in a row
      "t\x81\x8d,x\n0,1\n",  // neither UTF-8 nor Windows-1252 in the header (0x81, 0x8D unassigned)
      "t,x\n0,1\n# \xc3\x28 bad\n1,2\n",             // invalid UTF-8 in a comment
      "t,x\n0,1\n1,2\xc0\xaf\n",                     // overlong encoding in a row
  };
  const std::size_t lines[] = {1, 3, 1, 3, 3};
  for (std::size_t i = 0; i < std::size(cases); ++i) {
    const Error e = parse_fail(cases[i]);
    EXPECT_EQ(e.code, ErrorCode::kMalformedInput) << i;
    EXPECT_EQ(e.message, "binary data, not a text table") << i;
    EXPECT_EQ(e.line, lines[i]) << i;
  }
  // Valid UTF-8 names are fine.
  const Table t = parse_ok("Zeit [s];Beschleunigung [m/s\xc2\xb2]\n0;1\n");
  EXPECT_EQ(t.names[1], "Beschleunigung [m/s\xc2\xb2]");
}

// ---------------------------------------------------------------------------
// Shared cases (SDOFID_SHARED_DIR/cases/manifest.json)

struct ManifestCase {
  std::string name, file, kind, expect;
  double fs = 0.0;
  std::size_t n = 0;
};

// The fields used here from each flat JSON object of the manifest.
std::vector<ManifestCase> read_manifest() {
  const std::string text = slurp(kCases / "manifest.json");
  std::vector<ManifestCase> cases;
  auto field = [](std::string_view obj, std::string_view key) -> std::string {
    std::string quoted(1, '"');  // "key":
    quoted.append(key).append("\":");
    std::size_t at = obj.find(quoted);
    if (at == std::string_view::npos) return {};
    at = obj.find_first_not_of(' ', at + quoted.size());
    if (obj[at] == '"') return std::string(obj.substr(at + 1, obj.find('"', at + 1) - at - 1));
    return std::string(obj.substr(at, obj.find_first_of(",\n}", at) - at));
  };
  std::size_t pos = 0;
  while ((pos = text.find('{', pos)) != std::string::npos) {
    const std::size_t end = text.find('}', pos);
    const std::string_view obj(text.data() + pos, end - pos);
    ManifestCase c{field(obj, "name"), field(obj, "file"), field(obj, "kind"),
                   field(obj, "expect")};
    if (const std::string fs_text = field(obj, "fs"); !fs_text.empty()) c.fs = std::stod(fs_text);
    if (const std::string n_text = field(obj, "n"); !n_text.empty()) c.n = std::stoul(n_text);
    cases.push_back(c);
    pos = end;
  }
  return cases;
}

TEST(CsvShared, ManifestIsRead) {
  const auto cases = read_manifest();
  ASSERT_GE(cases.size(), 40u);
  EXPECT_EQ(cases.front().file, "decay_00.csv");
  EXPECT_DOUBLE_EQ(cases.front().fs, 527.67);
  EXPECT_EQ(cases.front().n, 400u);
}

TEST(CsvShared, EveryDecayCaseLoadsWithTheManifestSampleRate) {
  std::size_t checked = 0;
  for (const ManifestCase& c : read_manifest()) {
    if (c.kind != "free_decay" && c.kind != "sweep") continue;
    TimeRecordOptions options;
    if (c.name == "decay_no_time_col") options.sample_rate_hz = 2048.0;
    auto r = load_time_record(kCases / c.file, options);
    ASSERT_TRUE(r) << c.name << ": " << r.error().to_string();
    EXPECT_EQ(r->size(), c.n) << c.name;
    // The manifest gives fs to 0.01 Hz.
    EXPECT_NEAR(r->sample_rate_hz, c.fs, 0.005 + 1e-6 * c.fs) << c.name;
    EXPECT_LT(r->max_time_jitter, 0.01) << c.name;
    EXPECT_EQ(r->channels.size(), c.kind == "sweep" ? 2u : 1u) << c.name;
    for (const Channel& ch : r->channels) {
      ASSERT_EQ(ch.values.size(), c.n) << c.name;
      EXPECT_EQ(ch.file_column, r->time_from_sample_rate ? 1u : 2u + (&ch - &r->channels[0]));
    }
    EXPECT_EQ(r->time_from_sample_rate, c.name == "decay_no_time_col") << c.name;
    ++checked;
  }
  EXPECT_GE(checked, 26u);
}

TEST(CsvShared, SpecialDialectCases) {
  auto semi = read_csv(kCases / "decay_semicolon_comma.csv");
  ASSERT_TRUE(semi) << semi.error().to_string();
  EXPECT_EQ(semi->delimiter, ';');
  EXPECT_TRUE(semi->decimal_comma);
  EXPECT_EQ(semi->names[0], "Zeit [s]");
  EXPECT_DOUBLE_EQ(semi->columns[0][1], 0.0025);
  EXPECT_DOUBLE_EQ(semi->columns[1][1], -1.08333859);

  auto tab = read_csv(kCases / "decay_tab_units.csv");
  ASSERT_TRUE(tab) << tab.error().to_string();
  EXPECT_EQ(tab->delimiter, '\t');
  EXPECT_FALSE(tab->decimal_comma);
  EXPECT_EQ(tab->names, (std::vector<std::string>{"Time (s)", "Ch1 (g)"}));
  EXPECT_EQ(tab->rows(), 60000u);

  auto no_time = load_time_record(kCases / "decay_no_time_col.csv");
  ASSERT_FALSE(no_time);
  EXPECT_EQ(no_time.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(no_time.error().message, HasSubstr("--fs"));
}

TEST(CsvShared, FrfTablesLoad) {
  for (const ManifestCase& c : read_manifest()) {
    if (c.kind != "frf") continue;
    auto t = read_csv(kCases / c.file);
    ASSERT_TRUE(t) << c.name << ": " << t.error().to_string();
    EXPECT_EQ(t->rows(), c.n) << c.name;
    EXPECT_EQ(find_column(*t, "frequency_hz").value(), 0u) << c.name;
  }
}

TEST(CsvShared, RealFreeDecayRecordsLoad) {
  std::size_t count = 0;
  for (const auto& entry : fs::directory_iterator(kShared / "real_records" / "free_decay")) {
    if (entry.path().extension() != ".csv") continue;
    auto r = load_time_record(entry.path());
    ASSERT_TRUE(r) << entry.path() << ": " << r.error().to_string();
    EXPECT_GT(r->size(), 500u);
    if (entry.path().filename().string().starts_with("seismometer")) {
      EXPECT_NEAR(r->sample_rate_hz, 10.0, 1e-6) << entry.path();
      ASSERT_EQ(r->channels.size(), 1u);
      EXPECT_EQ(r->channels[0].name, "voltage_V");
    }
    ++count;
  }
  EXPECT_EQ(count, 5u);

  auto vtb = load_time_record(kShared / "real_records/free_decay/vtb_case1_impact_timeseries.csv");
  ASSERT_TRUE(vtb) << vtb.error().to_string();
  EXPECT_NEAR(vtb->sample_rate_hz, 1280.0, 1e-6);
  EXPECT_EQ(vtb->size(), 4096u);
  ASSERT_EQ(vtb->channels.size(), 2u);
  EXPECT_EQ(vtb->channels[0].name, "ch1_excitation");
  EXPECT_EQ(vtb->channels[1].name, "ch2_response");
  EXPECT_EQ(vtb->channels[1].file_column, 3u);
  EXPECT_DOUBLE_EQ(vtb->channels[1].values[2], 3.7165799);
  EXPECT_EQ(select_channel(*vtb, "ch2_response").value(), 1u);
  EXPECT_EQ(select_channel(*vtb, "3").value(), 1u);
  auto ambiguous = select_channel(*vtb, "");
  ASSERT_FALSE(ambiguous);
  EXPECT_THAT(ambiguous.error().message, HasSubstr("ch1_excitation"));
  EXPECT_THAT(ambiguous.error().message, HasSubstr("ch2_response"));
}

struct BadCase {
  const char* file;
  ErrorCode code;
  std::size_t line;    // 0: no line applies
  std::size_t column;  // 0: no column applies
  const char* message;
};

TEST(CsvShared, BadCasesAreRefusedWithTheRightLocation) {
  const BadCase cases[] = {
      {"bad_empty.csv", ErrorCode::kMalformedInput, 0, 0, "file is empty"},
      {"bad_header_only.csv", ErrorCode::kMalformedInput, 1, 0, "no data rows"},
      {"bad_text.csv", ErrorCode::kMalformedInput, 3, 2, "\"abc\""},
      {"bad_time_backwards.csv", ErrorCode::kMalformedInput, 72, 1, "not strictly increasing"},
      {"bad_too_short.csv", ErrorCode::kMalformedInput, 0, 0, "too few rows"},
      {"bad_ragged.csv", ErrorCode::kMalformedInput, 3, 0, "has 1 field, expected 2"},
      {"bad_no_fs.csv", ErrorCode::kInvalidArgument, 0, 0, "give the sample rate (--fs)"},
      {"bad_binary.csv", ErrorCode::kMalformedInput, 1, 0, "binary data, not a text table"},
  };
  for (const BadCase& c : cases) {
    auto r = load_time_record(kCases / c.file);
    ASSERT_FALSE(r) << c.file;
    EXPECT_EQ(r.error().code, c.code) << c.file << ": " << r.error().to_string();
    EXPECT_EQ(r.error().line, c.line) << c.file << ": " << r.error().to_string();
    EXPECT_EQ(r.error().column, c.column) << c.file << ": " << r.error().to_string();
    EXPECT_THAT(r.error().message, HasSubstr(c.message)) << c.file;
    EXPECT_EQ(r.error().file, (kCases / c.file).string());
  }
}

// Every bad_* case of the manifest fails to load, except the two that are valid
// tables and are refused by the identification.
TEST(CsvShared, EveryManifestBadCaseFailsToLoad) {
  std::size_t refused = 0;
  for (const ManifestCase& c : read_manifest()) {
    if (c.expect != "refuse") continue;
    auto r = load_time_record(kCases / c.file);
    if (c.name == "bad_flat" || c.name == "bad_nan") {  // bad_nan: one gap (issue 23)
      EXPECT_TRUE(r) << r.error().to_string();
    } else if (c.name == "bad_frf_no_peak") {
      EXPECT_TRUE(read_csv(kCases / c.file));
    } else {
      EXPECT_FALSE(r) << c.name;
      ++refused;
    }
  }
  EXPECT_EQ(refused, 8u);
}

}  // namespace
}  // namespace sdofid
