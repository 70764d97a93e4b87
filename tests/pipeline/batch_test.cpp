// Tests of identify_batch and the batch outputs: order, failures that do not stop the others,
// the thread pool against a serial run, the summary CSV, and writes that are whole or absent.
#include "sdofid/pipeline/batch.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

#include "sdofid/output/report.hpp"
#include "xml_check.hpp"

namespace sdofid::test {
namespace {

namespace fs = std::filesystem;

std::string shared(const std::string& rel) {
  return std::string(SDOFID_SHARED_DIR) + "/" + rel;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("sdofid-batch-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  [[nodiscard]] std::vector<fs::path> entries() const {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(path)) v.push_back(e.path().filename());
    std::sort(v.begin(), v.end());
    return v;
  }
};

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

const std::vector<fs::path> kMixed{shared("cases/decay_03.csv"), shared("cases/bad_text.csv"),
                                   shared("cases/frf_receptance.csv"), "/nonexistent/x.csv",
                                   shared("cases/decay_05.csv")};

TEST(Batch, BadRecordsAreReportedAndTheOthersGoOnInInputOrder) {
  std::mutex m;
  std::vector<std::size_t> seen_done, seen_index;
  const auto items = identify_batch(kMixed, FileOptions{}, 2, [&](const BatchProgress& p) {
    std::lock_guard lock(m);
    seen_done.push_back(p.done);
    seen_index.push_back(p.index);
    EXPECT_EQ(p.total, kMixed.size());
    ASSERT_NE(p.item, nullptr);
    EXPECT_EQ(p.item->path, kMixed[p.index]);
  });
  ASSERT_EQ(items.size(), kMixed.size());
  for (std::size_t i = 0; i < items.size(); ++i) EXPECT_EQ(items[i].path, kMixed[i]);
  ASSERT_TRUE(items[0].result.has_value());
  ASSERT_FALSE(items[1].result.has_value());
  ASSERT_TRUE(items[2].result.has_value());
  ASSERT_FALSE(items[3].result.has_value());
  ASSERT_TRUE(items[4].result.has_value());
  EXPECT_EQ(items[1].result.error().code, ErrorCode::kMalformedInput);
  EXPECT_EQ(items[1].result.error().line, 3u);  // bad_text.csv: "abc" in row 3, column 2
  EXPECT_EQ(items[1].result.error().column, 2u);
  EXPECT_EQ(items[3].result.error().code, ErrorCode::kIo);
  EXPECT_EQ(items[3].result.error().file, "/nonexistent/x.csv");
  // Truth from cases/manifest.json (decay_03: f_n 47.8704 Hz, zeta 0.03645).
  EXPECT_NEAR(items[0].result->recommended.natural_frequency_hz, 47.8704, 0.005 * 47.8704);
  EXPECT_NEAR(items[0].result->recommended.damping_ratio, 0.03645, 0.03 * 0.03645);
  // The progress callback saw every record once, with done counting up.
  EXPECT_EQ(seen_done, (std::vector<std::size_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(std::set<std::size_t>(seen_index.begin(), seen_index.end()).size(), kMixed.size());
  // Exit code: the largest of the failures' (malformed 4, unreadable 3).
  EXPECT_EQ(batch_exit_code(items), 4);
  EXPECT_EQ(batch_exit_code(std::span(items).first(1)), 0);
  EXPECT_EQ(batch_exit_code(std::span(items).subspan(3, 1)), 3);
}

TEST(Batch, ARecordWithAGapIsIdentifiedAsSuspectAndSaysSo) {
  // bad_nan.csv: one "nan" cell in row 52 (t = 0.50 s) of 200 samples at 100 Hz. The longest
  // gap-free part (t = 0.51 .. 1.99 s, 149 samples) is analysed; the record is suspect (exit 6).
  const std::vector<fs::path> paths{shared("cases/decay_03.csv"), shared("cases/bad_nan.csv")};
  const auto items = identify_batch(paths, FileOptions{}, 1);
  ASSERT_EQ(items.size(), 2u);
  ASSERT_TRUE(items[1].result.has_value()) << items[1].result.error().to_string();
  EXPECT_EQ(items[1].result->status, Status::kSuspect);
  const auto& w = items[1].result->warnings;
  EXPECT_TRUE(std::ranges::any_of(w, [](const std::string& s) {
    return s.find("1 missing sample") != std::string::npos &&
           s.find("149 of 200 samples") != std::string::npos;
  }));
  EXPECT_EQ(batch_exit_code(items), 6);
  EXPECT_EQ(batch_exit_code(std::span(items).first(1)), 0);
}

TEST(Batch, ParallelRunGivesTheSerialAnswers) {
  const std::vector<fs::path> paths{
      shared("cases/decay_00.csv"), shared("cases/frf_mobility.csv"),
      shared("cases/decay_07.csv"), shared("cases/frf_log_spaced.csv"),
      shared("cases/decay_11.csv"), shared("cases/decay_heavy.csv")};
  const auto serial = identify_batch(paths, FileOptions{}, 1);
  const auto parallel = identify_batch(paths, FileOptions{}, 4);
  ASSERT_EQ(serial.size(), parallel.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    ASSERT_EQ(serial[i].result.has_value(), parallel[i].result.has_value()) << paths[i];
    if (!serial[i].result) continue;
    EXPECT_EQ(to_json(*serial[i].result), to_json(*parallel[i].result)) << paths[i];
  }
}

TEST(Batch, PlotsAreMadeAndCurvesDropped) {
  std::optional<PlotOptions> plot{PlotOptions{}};
  const std::vector<fs::path> paths{shared("cases/decay_pretrigger.csv"),
                                    shared("cases/bad_flat.csv"),
                                    shared("cases/frf_receptance.csv")};
  const auto items = identify_batch(paths, FileOptions{}, 2, {}, plot);
  ASSERT_TRUE(items[0].result && items[2].result);
  EXPECT_TRUE(items[1].svg.empty());
  for (std::size_t i : {0u, 2u}) {
    const XmlDocument doc = parse_xml(items[i].svg);
    ASSERT_TRUE(doc.ok) << doc.error;
    EXPECT_TRUE(items[i].result->curves.x.empty());  // dropped after plotting
    // Clip path ids carry the record's position, so the HTML report can inline them all.
    bool prefixed = false;
    for (const auto& e : doc.elements)
      if (e.name == "clipPath")
        prefixed |= e.attributes.at("id").starts_with("sdofid-" + std::to_string(i + 1) + "-");
    EXPECT_TRUE(prefixed);
  }
  // The record of a decay, read again for the plot, spans more than the analysed window (which
  // starts after the pre-trigger and ends 2^12 samples later).
  const PlotExtras ex = load_plot_extras(paths[0], FileOptions{}, *items[0].result);
  ASSERT_EQ(ex.record_time_s.size(), 6000u);
  EXPECT_LT(ex.record_time_s.front(), items[0].result->window_start_s);
  EXPECT_GT(ex.record_time_s.back(), items[0].result->window_end_s);

  const std::string html = html_report(items, "report <test>");
  EXPECT_NE(html.find("<title>report &lt;test&gt;</title>"), std::string::npos);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1))
    ++svgs;
  EXPECT_EQ(svgs, 2u);
  // Self-contained: no external resource.
  for (const char* s : {"src=", "<link", "@import", "url(http", "href=\"http"}) {
    EXPECT_EQ(html.find(s), std::string::npos) << s;
  }
  std::size_t http = 0, ns = 0;
  for (std::size_t p = html.find("http"); p != std::string::npos; p = html.find("http", p + 1))
    ++http;
  for (std::size_t p = html.find("xmlns=\"http://www.w3.org/2000/svg\""); p != std::string::npos;
       p = html.find("xmlns=\"http://www.w3.org/2000/svg\"", p + 1))
    ++ns;
  EXPECT_EQ(http, ns);  // the only URIs are the SVG namespace's
  EXPECT_NE(html.find("bad_flat.csv"), std::string::npos);
  EXPECT_NE(html.find("class=\"failed\""), std::string::npos);
}

TEST(Batch, SweepExtrasCarryTheFrfAndItsCoherence) {
  const fs::path p = shared("cases/sweep_force_disp.csv");
  FileOptions o;
  const auto items = identify_batch(std::vector<fs::path>{p}, o, 1);
  ASSERT_TRUE(items[0].result) << items[0].result.error().to_string();
  const PlotExtras ex = load_plot_extras(p, o, *items[0].result);
  ASSERT_GT(ex.frf_frequency_hz.size(), 100u);
  EXPECT_EQ(ex.frf_real.size(), ex.frf_frequency_hz.size());
  EXPECT_EQ(ex.frf_imag.size(), ex.frf_frequency_hz.size());
  ASSERT_EQ(ex.coherence.size(), ex.frf_frequency_hz.size());
  for (double c : ex.coherence) {
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 1.0);
  }
}

TEST(Batch, SummaryCsvHasOneRowPerRecord) {
  const auto items = identify_batch(kMixed, FileOptions{}, 2);
  const auto rows = lines_of(summary_csv(items));
  ASSERT_EQ(rows.size(), kMixed.size() + 1);
  EXPECT_EQ(
      rows[0],
      "file,kind,natural_frequency_hz,natural_frequency_hz_std,damping_ratio,damping_ratio_std,"
      "method,r_squared,status,error");
  EXPECT_EQ(rows[1].rfind(kMixed[0].string() + ",free_decay,", 0), 0u) << rows[1];
  EXPECT_NE(rows[1].find(",time_fit,"), std::string::npos);
  EXPECT_EQ(rows[1].substr(rows[1].size() - 4), ",ok,");
  // The numbers parse back to the identification's, to 10 significant digits.
  std::vector<std::string> f;
  std::stringstream ss(rows[1]);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  ASSERT_GE(f.size(), 9u);
  const double fn = items[0].result->recommended.natural_frequency_hz;
  EXPECT_NEAR(std::stod(f[2]), fn, 1e-9 * fn);
  EXPECT_NEAR(std::stod(f[4]), items[0].result->recommended.damping_ratio, 1e-9);
  // The bad rows name their error (quotes in the message doubled, the field quoted).
  EXPECT_NE(rows[2].find(",error,"), std::string::npos) << rows[2];
  EXPECT_NE(rows[2].find("bad_text.csv:3:2: not a number: \"\"abc\"\""), std::string::npos)
      << rows[2];
  EXPECT_NE(rows[4].find(",error,/nonexistent/x.csv: no such file"), std::string::npos) << rows[4];
}

TEST(Batch, TableLinesAndJsonLines) {
  const auto items = identify_batch(kMixed, FileOptions{}, 2);
  const std::size_t w = 60;
  EXPECT_EQ(format_batch_header(w).rfind("file", 0), 0u);
  const std::string ok = format_batch_line(items[0], w);
  EXPECT_NE(ok.find("free_decay"), std::string::npos);
  EXPECT_NE(ok.find(" +- "), std::string::npos);
  EXPECT_NE(ok.find("ok"), std::string::npos);
  const std::string bad = format_batch_line(items[1], w);
  EXPECT_NE(bad.find("error (exit 4): "), std::string::npos) << bad;
  EXPECT_NE(bad.find("bad_text.csv:3:2:"), std::string::npos) << bad;
  // Columns line up with the header.
  EXPECT_EQ(format_batch_header(w).find("kind"), ok.find("free_decay"));
  const std::string j = batch_json_line(items[1]);
  EXPECT_EQ(j.find('\n'), std::string::npos);
  EXPECT_NE(j.find("\"error\""), std::string::npos);
  EXPECT_NE(batch_json_line(items[0]).find("\"natural_frequency_hz\""), std::string::npos);
}

TEST(Batch, ListRecordsTakesRecordFilesSortedAndRefusesAnEmptyDirectory) {
  TempDir d;
  for (const char* n : {"b.csv", "a.UFF", "c.unv", "notes.txt", "z.csv.bak"})
    std::ofstream(d.path / n) << "x";
  fs::create_directories(d.path / "sub.csv");
  const auto list = list_records(d.path);
  ASSERT_TRUE(list.has_value()) << list.error().to_string();
  std::vector<std::string> names;
  for (const auto& p : *list) names.push_back(p.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"a.UFF", "b.csv", "c.unv"}));
  TempDir empty;
  const auto none = list_records(empty.path);
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().code, ErrorCode::kIo);
  EXPECT_FALSE(list_records(d.path / "missing").has_value());
}

TEST(AtomicWrite, WritesAndReplacesWhole) {
  TempDir d;
  const fs::path f = d.path / "out.csv";
  ASSERT_TRUE(write_file_atomic(f, "first\n").has_value());
  EXPECT_EQ(slurp(f), "first\n");
  ASSERT_TRUE(write_file_atomic(f, "second, longer\n").has_value());
  EXPECT_EQ(slurp(f), "second, longer\n");
  EXPECT_EQ(d.entries(), (std::vector<fs::path>{"out.csv"}));  // no temporary file left
  EXPECT_EQ(fs::status(f).permissions() & fs::perms::owner_read, fs::perms::owner_read);
}

TEST(AtomicWrite, AFailedWriteLeavesNoPartialFileAndKeepsTheOldOne) {
  TempDir d;
  const fs::path f = d.path / "summary.csv";
  ASSERT_TRUE(write_file_atomic(f, "old content\n").has_value());
  // A write that fails half-way: the file size limit stops it after 4 KiB (SIGXFSZ ignored, so
  // write() fails with EFBIG, as on a full disk).
  struct rlimit old {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* previous = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const auto r = write_file_atomic(f, std::string(100'000, 'x'));
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  ::signal(SIGXFSZ, previous);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  EXPECT_EQ(r.error().file, f.string());
  EXPECT_EQ(slurp(f), "old content\n");
  EXPECT_EQ(d.entries(), (std::vector<fs::path>{"summary.csv"}));
  // A file in a directory that does not exist: an error, and nothing is created.
  const auto missing = write_file_atomic(d.path / "no" / "such.csv", "x");
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message.find("temporary"), std::string::npos);
  EXPECT_FALSE(fs::exists(d.path / "no"));
  // A directory in the way.
  fs::create_directories(d.path / "dir");
  EXPECT_FALSE(write_file_atomic(d.path / "dir", "x").has_value());
  EXPECT_TRUE(fs::is_directory(d.path / "dir"));
}

TEST(SameFile, ThroughLinksAndRelativePaths) {
  TempDir d;
  const fs::path a = d.path / "a.csv";
  std::ofstream(a) << "x";
  fs::create_symlink(a, d.path / "link.csv");
  EXPECT_TRUE(same_file(a, d.path / "link.csv"));
  EXPECT_TRUE(same_file(a, d.path / "." / "a.csv"));
  EXPECT_FALSE(same_file(a, d.path / "b.csv"));
  EXPECT_TRUE(same_file(d.path / "new.csv", d.path / "x" / ".." / "new.csv"));
  const fs::path cwd = fs::current_path();
  fs::current_path(d.path);
  EXPECT_TRUE(same_file("a.csv", a));
  fs::current_path(cwd);
}

}  // namespace
}  // namespace sdofid::test
