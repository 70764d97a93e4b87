// CSV as DAQ software exports it (issue 23 item 1): preamble and metadata, units rows,
// trailing delimiters, comment styles, date-time and index columns, encodings, gaps; and
// parse_csv and read_csv reading the same bytes the same way.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sdofid/io/csv.hpp"
#include "sdofid/io/gaps.hpp"

namespace sdofid {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kShared = SDOFID_SHARED_DIR;

// `n` rows of "t<delim>x" at `fs` Hz, x = sin(2 pi 5 t), with `t_prefix` before each time.
std::string rows(std::size_t n, double fs, std::string_view delim = ",", bool time = true,
                 std::string_view trailing = "") {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    char line[96];
    if (time) {
      std::snprintf(line, sizeof line, "%.6f%.*s%.6f%.*s\n", t, static_cast<int>(delim.size()),
                    delim.data(), std::sin(2 * M_PI * 5 * t), static_cast<int>(trailing.size()),
                    trailing.data());
    } else {
      std::snprintf(line, sizeof line, "%.6f\n", std::sin(2 * M_PI * 5 * t));
    }
    out += line;
  }
  return out;
}

Table parse_ok(std::string_view text) {
  auto t = parse_csv(text, "mem.csv");
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().to_string());
  return t ? std::move(*t) : Table{};
}

TimeRecord record_ok(std::string_view text) {
  auto r = to_time_record(parse_ok(text));
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().to_string());
  return r ? std::move(*r) : TimeRecord{};
}

fs::path write_temp(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::temp_directory_path() / ("sdofid_dialects_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
  return dir / name;
}

TEST(CsvDialects, PreambleIsSkippedAndItsSampleRateUsed) {
  const std::string text = "Sample rate: 2000 Hz\nDate: 2026-03-04\nTime: 10:15:30\n"
                           "Sensor: accelerometer SN 4, 10.2 mV/(m/s^2)\nChannel: 1\n\nacc\n" +
                           rows(64, 2000, ",", false);
  const Table t = parse_ok(text);
  EXPECT_EQ(t.preamble_lines, 6u);
  ASSERT_TRUE(t.stated_sample_rate_hz.has_value());
  EXPECT_DOUBLE_EQ(*t.stated_sample_rate_hz, 2000.0);
  ASSERT_EQ(t.names.size(), 1u);
  EXPECT_EQ(t.names[0], "acc");
  const TimeRecord r = record_ok(text);
  EXPECT_TRUE(r.time_from_sample_rate);
  EXPECT_DOUBLE_EQ(r.sample_rate_hz, 2000.0);
  EXPECT_EQ(r.size(), 64u);
}

TEST(CsvDialects, SampleRateFromIntervalOrCommentAndAmbiguityIgnored) {
  EXPECT_DOUBLE_EQ(*parse_ok("# dt = 0.5 ms\nx\n" + rows(16, 2000, ",", false)).stated_sample_rate_hz,
                   2000.0);
  EXPECT_DOUBLE_EQ(*parse_ok("% fs = 12.8 kHz\nx\n" + rows(16, 100, ",", false)).stated_sample_rate_hz,
                   12800.0);
  const Table two = parse_ok("Sample rate: 2000 Hz\nSampling rate: 1000 Hz\nx\n" +
                             rows(16, 100, ",", false));
  EXPECT_FALSE(two.stated_sample_rate_hz.has_value());
  auto r = to_time_record(two);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("--fs"));
}

TEST(CsvDialects, UnitsRowUnderTheHeader) {
  const Table t = parse_ok("time,disp\nms,um\n" + rows(32, 0.5));  // time in ms
  ASSERT_EQ(t.units.size(), 2u);
  EXPECT_EQ(t.units[0], "ms");
  EXPECT_EQ(t.units[1], "um");
  EXPECT_EQ(t.rows(), 32u);
  const TimeRecord r = record_ok("time,disp\nms,um\n" + rows(32, 0.5));
  EXPECT_NEAR(r.sample_rate_hz, 500.0, 1e-6);  // 2 ms steps
  ASSERT_EQ(r.channels.size(), 1u);
  EXPECT_EQ(r.channels[0].unit, "um");
  // A unit in the name is the channel's unit too.
  const TimeRecord named = record_ok("Time [s],Displacement [mm]\n" + rows(16, 100));
  EXPECT_EQ(named.channels[0].unit, "mm");
}

TEST(CsvDialects, TrailingDelimiter) {
  const Table t = parse_ok("time_s,acc,\n" + rows(40, 100, ",", true, ","));
  EXPECT_TRUE(t.trailing_delimiter);
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.rows(), 40u);
  EXPECT_EQ(t.gap_cells, 0u);
  const Table semi = parse_ok("t;x;\n" + rows(40, 100, ";", true, ";"));
  EXPECT_EQ(semi.columns.size(), 2u);
}

TEST(CsvDialects, CommentStyles) {
  const Table t = parse_ok("% exported by acquire.m\n; channel 3\n# note\nt,x\n" + rows(8, 100) +
                           "% a comment between rows\n" + rows(2, 100));
  EXPECT_EQ(t.rows(), 10u);
  EXPECT_EQ(t.names[1], "x");
}

TEST(CsvDialects, IsoTimestampsAreSecondsFromTheFirstSample) {
  std::string text = "timestamp,disp_um\n";
  for (int i = 0; i < 20; ++i) {
    char line[80];
    std::snprintf(line, sizeof line, "2026-03-04T10:19:59.%06dZ,%d\n", i * 100000 % 1000000, i % 3);
    if (i >= 10) std::snprintf(line, sizeof line, "2026-03-04T10:20:00.%06dZ,%d\n",
                               (i - 10) * 100000, i % 3);
    text += line;
  }
  const TimeRecord r = record_ok(text);
  ASSERT_EQ(r.size(), 20u);
  EXPECT_DOUBLE_EQ(r.time_s[0], 0.0);
  EXPECT_NEAR(r.time_s[19], 1.9, 1e-9);
  EXPECT_NEAR(r.sample_rate_hz, 10.0, 1e-9);
  // Zone offsets and a blank between date and time.
  const Table z = parse_ok("t,x\n2026-01-01 00:00:00+01:00,1\n2025-12-31 23:00:00.5Z,2\n"
                           "2025-12-31T23:00:01Z,3\n");
  ASSERT_EQ(z.rows(), 3u);
  EXPECT_TRUE(z.datetime[0]);
  EXPECT_DOUBLE_EQ(z.columns[0][1] - z.columns[0][0], 0.5);
  EXPECT_DOUBLE_EQ(z.columns[0][2] - z.columns[0][0], 1.0);
}

TEST(CsvDialects, IndexColumnIsNeitherTimeNorSignal) {
  std::string text = "Sample,Time (s),accel_g\n";
  for (int i = 0; i < 16; ++i) text += std::to_string(i) + "," + std::to_string(i * 0.004) + ",0." +
                                       std::to_string(i % 7) + "\n";
  const TimeRecord r = record_ok(text);
  ASSERT_EQ(r.channels.size(), 1u);
  EXPECT_EQ(r.channels[0].name, "accel_g");
  EXPECT_NEAR(r.sample_rate_hz, 250.0, 1e-9);
  // Headerless: a first column counting up, then a time column, then data.
  std::string bare;
  for (int i = 1; i <= 16; ++i) bare += std::to_string(i) + " " + std::to_string(i * 0.01) + " 0." +
                                        std::to_string(i % 5) + "\n";
  const TimeRecord b = record_ok(bare);
  ASSERT_EQ(b.channels.size(), 1u);
  EXPECT_EQ(b.channels[0].file_column, 3u);
}

TEST(CsvDialects, Encodings) {
  // Windows-1252 / Latin-1 micro sign: read as UTF-8 "µm".
  const Table cp = parse_ok("Time [s],Displacement [\xb5m]\n" + rows(8, 100));
  EXPECT_EQ(cp.names[1], "Displacement [\xc2\xb5m]");
  EXPECT_EQ(cp.units[1], "\xc2\xb5m");
  // UTF-8 with a BOM.
  EXPECT_EQ(parse_ok("\xef\xbb\xbft,x\n" + rows(8, 100)).names[0], "t");
  // UTF-16 with a BOM, both byte orders.
  const std::string ascii = "t,x\n" + rows(8, 100);
  std::string le = "\xff\xfe", be = "\xfe\xff";
  for (char c : ascii) {
    le += c, le += '\0';
    be += '\0', be += c;
  }
  for (const std::string& bytes : {le, be}) {
    const Table t = parse_ok(bytes);
    EXPECT_EQ(t.rows(), 8u);
    EXPECT_EQ(t.names[1], "x");
    auto f = read_csv(write_temp("utf16.csv", bytes));
    ASSERT_TRUE(f) << f.error().to_string();
    EXPECT_EQ(f->rows(), 8u);
  }
  auto odd = parse_csv("\xff\xfet\0,", "mem.csv");  // a cut UTF-16 unit
  ASSERT_FALSE(odd);
  EXPECT_THAT(odd.error().message, HasSubstr("UTF-16"));
}

TEST(CsvDialects, GapsAreBridgedOrCutAndMostlyGapsRefused) {
  std::string text = "t,x\n";
  for (int i = 0; i < 100; ++i) {
    const std::string v = (i == 10) ? "NaN" : (i >= 60 && i < 65) ? "" : std::to_string(i % 9);
    text += std::to_string(i * 0.01) + "," + v + "\n";
  }
  TimeRecord r = record_ok(text);
  ASSERT_EQ(r.size(), 100u);
  auto report = bridge_gaps(r);
  ASSERT_TRUE(report) << report.error().to_string();
  EXPECT_EQ(report->gap_samples, 6u);
  EXPECT_EQ(report->bridged_samples, 0u);  // max_bridged_samples 0: the longest part is kept
  EXPECT_TRUE(report->trimmed);
  EXPECT_EQ(report->first_row, 11u);  // rows 11..59
  EXPECT_EQ(report->rows, 49u);
  EXPECT_EQ(r.size(), 49u);
  EXPECT_NEAR(r.time_s.front(), 0.11, 1e-12);
  EXPECT_THAT(report->describe(), HasSubstr("longest gap-free part"));

  TimeRecord s = record_ok(text);
  GapOptions bridge;
  bridge.max_bridged_samples = 5;
  auto filled = bridge_gaps(s, bridge);
  ASSERT_TRUE(filled);
  EXPECT_EQ(filled->bridged_samples, 6u);
  EXPECT_FALSE(filled->trimmed);
  EXPECT_DOUBLE_EQ(s.channels[0].values[10], (s.channels[0].values[9] + s.channels[0].values[11]) / 2);

  std::string mostly = "t,x\n";
  for (int i = 0; i < 40; ++i) mostly += std::to_string(i * 0.01) + "," + (i % 3 ? "" : "1") + "\n";
  TimeRecord m = record_ok(mostly);
  auto refused = bridge_gaps(m);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kMalformedInput);
  EXPECT_THAT(refused.error().message, HasSubstr("mostly gaps"));
  // A gap in the time column is an error with its place.
  auto t_gap = to_time_record(parse_ok("t,x\n0,1\n,2\n0.02,3\n" + rows(8, 100)));
  ASSERT_FALSE(t_gap);
  EXPECT_EQ(t_gap.error().line, 3u);
  EXPECT_EQ(t_gap.error().column, 1u);
}

// The same bytes, in memory and from a file: the same table or the same error.
void expect_same_reading(const std::string& bytes, const std::string& name) {
  const auto mem = parse_csv(bytes, name);
  const auto file = read_csv(write_temp(name, bytes));
  ASSERT_EQ(mem.has_value(), file.has_value())
      << name << ": " << (mem ? file.error().to_string() : mem.error().to_string());
  if (!mem) {
    EXPECT_EQ(mem.error().message, file.error().message) << name;
    EXPECT_EQ(mem.error().line, file.error().line) << name;
    return;
  }
  EXPECT_EQ(mem->delimiter, file->delimiter) << name;
  EXPECT_EQ(mem->decimal_comma, file->decimal_comma) << name;
  EXPECT_EQ(mem->columns, file->columns) << name;
}

TEST(CsvDialects, InMemoryAndFileChooseTheSameDialect) {
  for (const char* f : {"csv_mixed_decimal_no_final_newline.csv", "csv_mixed_decimal_short.csv"}) {
    std::ifstream in(kShared / "fuzz_findings" / f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    expect_same_reading(ss.str(), f);
    expect_same_reading(ss.str() + "\n", std::string(f) + ".nl");
  }
  // A wide table: fewer than 32 lines in the first MiB, the first decimal comma on line 28.
  std::string wide;
  for (int line = 1; line <= 34; ++line) {
    for (int c = 0; c < 20000; ++c) wide += (c ? ";" : "") + std::string(line == 28 && c == 5 ? "3,5" : "1");
    wide += "\n";
  }
  expect_same_reading(wide, "wide.csv");
}

TEST(CsvDialects, FieldCasesRead) {
  // Every dialects_* field case reads as a time record with no options.
  for (const auto& e : fs::directory_iterator(kShared / "field_cases")) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with("dialects_")) continue;
    auto r = load_time_record(e.path());
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_GE(r->size(), 500u) << name;
    EXPECT_EQ(r->channels.size(), 1u) << name;
  }
}

}  // namespace
}  // namespace sdofid
