// End-to-end tests of sdof-id on several records: the table, JSON Lines, --summary, --plot,
// --report, directories, exit codes, and output files that never overwrite an input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "cli_support.hpp"
#include "xml_check.hpp"

namespace sdofid::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool has(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("sdofid-clib-" + tag + "-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  [[nodiscard]] std::string operator/(const std::string& name) const {
    return (path / name).string();
  }
};

const std::string kDecay = shared("cases/decay_03.csv");
const std::string kBad = shared("cases/bad_text.csv");
const std::string kFrf = shared("cases/frf_receptance.csv");

TEST(CliBatch, ABadRecordInTheMiddleIsReportedInItsRowAndTheOthersGoOn) {
  const CliRun r = run_cli({kDecay, kBad, kFrf});
  EXPECT_EQ(r.exit_code, 4) << r.err;  // malformed input: the worst (only) failure
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_TRUE(lines[0].starts_with("file")) << lines[0];
  EXPECT_TRUE(has(lines[0], "f_n [Hz]") && has(lines[0], "zeta") && has(lines[0], "R^2") &&
              has(lines[0], "status"));
  EXPECT_TRUE(lines[1].starts_with(kDecay));
  EXPECT_TRUE(has(lines[1], "free_decay") && has(lines[1], " ok")) << lines[1];
  EXPECT_TRUE(has(lines[1], "47.8")) << lines[1];
  EXPECT_TRUE(lines[2].starts_with(kBad));
  EXPECT_TRUE(has(lines[2], "error (exit 4): ") && has(lines[2], "bad_text.csv:3:2:") &&
              has(lines[2], "not a number"))
      << lines[2];
  EXPECT_TRUE(lines[3].starts_with(kFrf));
  EXPECT_TRUE(has(lines[3], "frf") && has(lines[3], " ok")) << lines[3];
  EXPECT_TRUE(has(r.err, "1 of 3 records failed")) << r.err;
  // stderr is not a terminal here: no progress line.
  EXPECT_FALSE(has(r.err, "records,")) << r.err;
  EXPECT_FALSE(has(r.err, "\r")) << r.err;
}

TEST(CliBatch, WorstExitCodeOfTheFailures) {
  // Unreadable (3) and not identifiable (5): 5.
  const CliRun r = run_cli({"/nonexistent/a.csv", kDecay, shared("cases/bad_flat.csv")});
  EXPECT_EQ(r.exit_code, 5) << r.out << r.err;
  const CliRun ok = run_cli({kDecay, kFrf, "--quiet"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(ok.err.empty()) << ok.err;
}

TEST(CliBatch, JsonLinesOneObjectPerRecord) {
  const CliRun r = run_cli({kDecay, kBad, kFrf, "--json"});
  EXPECT_EQ(r.exit_code, 4);
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  std::vector<json> j;
  for (const auto& l : lines) {
    j.push_back(json::parse(l, nullptr, false));
    ASSERT_FALSE(j.back().is_discarded()) << l;
  }
  EXPECT_EQ(j[0]["kind"], "free_decay");
  EXPECT_NEAR(j[0]["natural_frequency_hz"].get<double>(), 47.8704, 0.005 * 47.8704);
  ASSERT_TRUE(j[1].contains("error"));
  EXPECT_EQ(j[1]["line"], 3);  // bad_text.csv: "abc" in row 3, column 2
  EXPECT_EQ(j[1]["column"], 2);
  EXPECT_EQ(j[1]["exit_code"], 4);
  EXPECT_TRUE(has(j[1]["file"].get<std::string>(), "bad_text.csv"));
  EXPECT_EQ(j[2]["kind"], "frf");
}

TEST(CliBatch, SingleRecordJsonIsStillOneObject) {
  TempDir d("single");
  const CliRun r = run_cli({kDecay, "--json", "--plot", d / "p.svg", "--summary", d / "s.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_TRUE(j.is_object());
  EXPECT_EQ(j["method"], "time_fit");
  EXPECT_TRUE(fs::exists(d / "p.svg"));
  EXPECT_EQ(lines_of(test::slurp(d / "s.csv")).size(), 2u);
}

TEST(CliBatch, SummaryCsvNamesTheError) {
  TempDir d("summary");
  const CliRun r = run_cli({kDecay, kBad, kFrf, "--summary", d / "summary.csv"});
  EXPECT_EQ(r.exit_code, 4);
  const auto rows = lines_of(test::slurp(d / "summary.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_TRUE(rows[0].starts_with(
      "file,kind,natural_frequency_hz,natural_frequency_hz_std,damping_ratio,"));
  EXPECT_TRUE(has(rows[1], ",ok,"));
  EXPECT_TRUE(has(rows[2], ",error,") && has(rows[2], "bad_text.csv:3:2")) << rows[2];
  EXPECT_TRUE(has(rows[3], ",frf,") && has(rows[3], ",ok,"));
}

TEST(CliBatch, RefusesToOverwriteAnInput) {
  TempDir d("refuse");
  const std::string input = d / "decay.csv";
  fs::copy_file(kDecay, input);
  const std::string before = test::slurp(input);
  for (const char* opt : {"--summary", "--plot", "--report"}) {
    const CliRun r = run_cli({input, kFrf, opt, input});
    EXPECT_EQ(r.exit_code, 2) << opt << ": " << r.err;
    EXPECT_TRUE(has(r.err, "refusing to overwrite the input")) << r.err;
    EXPECT_EQ(test::slurp(input), before) << opt;
  }
  // The same file under another name.
  const CliRun r = run_cli({input, "--summary", (d.path / "." / "decay.csv").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(test::slurp(input), before);
  // Two outputs on one file.
  const CliRun two = run_cli({input, "--summary", d / "x", "--report", d / "x"});
  EXPECT_EQ(two.exit_code, 2) << two.err;
}

TEST(CliBatch, AnOutputThatCannotBeWrittenFailsWithoutAPartialFile) {
  TempDir d("fail");
  const CliRun r = run_cli({kDecay, kFrf, "--summary", d / "no/such/dir/s.csv"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(has(r.err, "--summary")) << r.err;
  EXPECT_EQ(lines_of(r.out).size(), 3u);  // the table is still printed
  EXPECT_FALSE(fs::exists(d / "no"));
}

TEST(CliBatch, DirectoryWithTrailingSlashMeansEveryRecordInIt) {
  TempDir d("dir");
  fs::create_directories(d.path / "in");
  fs::create_symlink(kFrf, d.path / "in" / "b_frf.csv");
  fs::create_symlink(kDecay, d.path / "in" / "a_decay.csv");
  std::ofstream(d.path / "in" / "notes.txt") << "not a record\n";
  const CliRun r =
      run_cli({(d.path / "in").string() + "/", "--plot", d / "plots", "--report", d / "r.html"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_TRUE(has(lines[1], "a_decay.csv"));
  EXPECT_TRUE(has(lines[2], "b_frf.csv"));
  for (const char* svg : {"plots/a_decay.svg", "plots/b_frf.svg"}) {
    const XmlDocument doc = parse_xml(test::slurp(d / svg));
    ASSERT_TRUE(doc.ok) << svg << ": " << doc.error;
    EXPECT_TRUE(has(doc.all_text("text"), "f_n = ")) << svg;
  }
  const std::string html = test::slurp(d / "r.html");
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>"));
  EXPECT_TRUE(has(html, "a_decay.csv") && has(html, "b_frf.csv"));
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1))
    ++svgs;
  EXPECT_EQ(svgs, 2u);
  EXPECT_FALSE(has(html, "<script"));
  // Without the slash the directory means the same (issue 23 item 3).
  const CliRun plain = run_cli({(d.path / "in").string()});
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(lines_of(plain.out), lines) << plain.out;
  // A directory without records.
  fs::create_directories(d.path / "empty");
  const CliRun empty = run_cli({(d.path / "empty").string() + "/"});
  EXPECT_EQ(empty.exit_code, 3);
  EXPECT_TRUE(has(empty.err, "no record")) << empty.err;
}

TEST(CliBatch, PlotOfOneRecordIsOneSvgFile) {
  TempDir d("plot");
  const CliRun r = run_cli({kFrf, "--plot", d / "frf.svg"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.starts_with("sdof-id: "));  // the readable report, as without --plot
  const XmlDocument doc = parse_xml(test::slurp(d / "frf.svg"));
  ASSERT_TRUE(doc.ok) << doc.error;
  const std::string text = doc.all_text("text");
  EXPECT_TRUE(has(text, "Magnitude |H|") && has(text, "Nyquist plot") &&
              has(text, "frequency [Hz]"));
  // A failed record writes no plot.
  const CliRun bad = run_cli({kBad, "--plot", d / "bad.svg"});
  EXPECT_EQ(bad.exit_code, 4);
  EXPECT_FALSE(fs::exists(d / "bad.svg"));
}

}  // namespace
}  // namespace sdofid::test
