// parse_lvm / read_lvm and the .lvm route: files written here from seeded simulated decays in
// the layouts LabVIEW writes (X_Columns One/No/Multi, tab or comma, decimal comma), read back
// and identified; malformed headers and rows refused with the line.
#include "sdofid/io/lvm.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "io/lvm_writer.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::test {
namespace {

namespace fs = std::filesystem;

// A velocity decay at f_n 62.5 Hz, zeta 0.02, 2000 Hz, 45 dB SNR (seed 5).
TimeRecord decay() {
  DecaySimulation s;
  s.natural_frequency_hz = 62.5;
  s.damping_ratio = 0.02;
  s.sample_rate_hz = 2000.0;
  s.samples = 3000;
  s.pretrigger_samples = 100;
  s.quantity = Quantity::kVelocity;
  s.amplitude = 12.0;
  s.noise_std = 12.0 * 0.0056;
  s.seed = 5;
  return simulate_free_decay(s);
}

TEST(Lvm, LayoutsAreReadWithNamesUnitsAndInterval) {
  const TimeRecord sim = decay();
  const auto& v = sim.channels[0].values;
  std::vector<double> w(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) w[i] = -2.0 * v[i];
  for (const LvmLayout& l : {LvmLayout{"One", '\t', '.', 1}, LvmLayout{"No", '\t', '.', 1},
                          LvmLayout{"Multi", ',', '.', 1}, LvmLayout{"One", '\t', ',', 1},
                          LvmLayout{"One", '\t', '.', 3}}) {
    const std::string text = lvm_text({v, w}, {"vel", "vel 2"}, {"mm/s", "mm/s"}, 0.0005, l);
    auto r = parse_lvm(text, "t.lvm");
    ASSERT_TRUE(r) << l.x_columns << ": " << r.error().to_string();
    ASSERT_EQ(r->record.channels.size(), 2u) << l.x_columns;
    EXPECT_EQ(r->record.channels[1].name, "vel 2");
    EXPECT_EQ(r->record.channels[0].unit, "mm/s");
    EXPECT_DOUBLE_EQ(r->record.sample_rate_hz, 2000.0);
    ASSERT_EQ(r->record.size(), v.size());
    EXPECT_DOUBLE_EQ(r->record.time_s[10], 10 * 0.0005);
    EXPECT_NEAR(r->record.channels[1].values[700], w[700], 1e-8 * std::abs(w[700]) + 1e-12);
    EXPECT_EQ(r->segments, static_cast<std::size_t>(l.segments));
    if (l.segments > 1) {
      EXPECT_NE(r->describe().find("only the first"), std::string::npos);
    }
  }
}

TEST(Lvm, FileIsIdentifiedAndTheCliSaysWhatItRead) {
  const fs::path dir = fs::temp_directory_path() / ("sdofid-lvm-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const TimeRecord sim = decay();
  const fs::path p = dir / "decay.lvm", bad = dir / "bad.lvm";
  std::ofstream(p) << lvm_text({sim.channels[0].values}, {"Velocity"}, {"mm/s"}, 0.0005, LvmLayout{});
  std::string broken = lvm_text({sim.channels[0].values}, {"Velocity"}, {"mm/s"}, 0.0005, LvmLayout{});
  broken.replace(broken.rfind('\n', broken.size() - 2) + 1, 4, "abc\t");  // the last row's X
  std::ofstream(bad) << broken;
  auto id = identify_file(p, FileOptions{});
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 62.5, 1.0, 2e-3);
  EXPECT_NEAR(id->recommended.damping_ratio / 0.02, 1.0, 0.05);
  const CliRun ok = run_cli({p.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("read as LabVIEW measurement: 1 channel(s) (Velocity [mm/s])"),
            std::string::npos) << ok.out;
  const CliRun no = run_cli({bad.string()});
  EXPECT_EQ(no.exit_code, 4) << no.err;
  EXPECT_NE(no.err.find("bad.lvm:"), std::string::npos) << no.err;
  EXPECT_NE(no.err.find("not a number"), std::string::npos) << no.err;
  fs::remove_all(dir);
}

// One malformed file per failure class of parse_lvm: the message, the line, and the CLI's exit
// code (4, malformed input) with the file named; a file that cannot be read exits 3.
TEST(Lvm, MalformedFilesAreRefusedWithTheLineAndTheirExitCode) {
  const TimeRecord sim = decay();
  const std::string good = lvm_text({sim.channels[0].values}, {"x"}, {"m"}, 0.0005, LvmLayout{});
  const std::string two = lvm_text({sim.channels[0].values, sim.channels[0].values}, {"x", "y"},
                                   {"m", "m"}, 0.0005, LvmLayout{});
  struct Case {
    std::string text;
    const char* says;
    std::size_t line;
  };
  auto edit = [](std::string t, const std::string& from, const std::string& to) {
    return t.replace(t.find(from), from.size(), to);
  };
  std::string short_row = good;
  short_row.insert(short_row.find("\n", short_row.find("X_Value")) + 1, "0.0\n");
  std::string bad_cell = good;
  bad_cell.insert(bad_cell.find("\n", bad_cell.find("X_Value")) + 1, "0.0\t1.5e\n");
  const std::size_t header_lines = 21;  // 12 file-header lines, a blank, 7 segment, the names
  const std::string rows_cut = good.substr(0, good.find("\n", good.find("X_Value")) + 1) + "0\t1\n";
  std::string no_segment_end = good.substr(0, good.find("X_Dimension"));
  const std::string no_channels = edit(edit(good, "Channels\t1", "Channels\t0"), "Delta_X\t0.0005", "Delta_X");
  for (const Case& c :
       {Case{"time,x\n0,1\n", "not a LabVIEW measurement file", 1},
        Case{"LabVIEW Measurement\nWriter_Version\t2\n", "no ***End_of_Header***", 2},
        Case{edit(good, "Delta_X\t", "Delta_Y\t"), "no positive Delta_X", 21},
        Case{edit(two, "Delta_X\t0.0005\t0.0005", "Delta_X\t0.0005\t0.001"), "different Delta_X", 21},
        Case{no_segment_end, "segment header has no ***End_of_Header***", 16},
        Case{no_channels, "the segment header states no channels", 21},
        Case{short_row, "1 field(s), the header's channels need 2", header_lines + 1},
        Case{bad_cell, "not a number: \"1.5e\"", header_lines + 1},
        Case{rows_cut, "too few data rows: 1", header_lines + 1}}) {
    auto r = parse_lvm(c.text, "m.lvm");
    ASSERT_FALSE(r) << c.says;
    EXPECT_EQ(r.error().code, ErrorCode::kMalformedInput);
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().line, c.line) << c.says;
    EXPECT_EQ(r.error().file, "m.lvm");
  }
  const fs::path dir = fs::temp_directory_path() / ("sdofid-lvm-bad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto& [text, says] : {std::pair{no_segment_end, "segment header"},
                                   std::pair{bad_cell, "not a number"}, std::pair{rows_cut, "too few"}}) {
    const fs::path p = dir / "m.lvm";
    std::ofstream(p, std::ios::trunc) << text;
    const CliRun run = run_cli({p.string()});
    EXPECT_EQ(run.exit_code, 4) << says << ": " << run.err;
    EXPECT_NE(run.err.find("m.lvm:"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(says), std::string::npos) << run.err;
  }
  fs::remove_all(dir);
  auto missing = read_lvm("/nonexistent/x.lvm");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
  EXPECT_EQ(run_cli({"/nonexistent/x.lvm"}).exit_code, 3);
}

// Empty cells are gaps: the longest gap-free part is identified and the result says so
// (suspect, exit 6); a record that is mostly gaps is refused (exit 4).
TEST(Lvm, GapsAreBridgedOrRefused) {
  const TimeRecord sim = decay();
  std::vector<double> v = sim.channels[0].values;
  for (std::size_t i = 2400; i < 2410; ++i) v[i] = std::numeric_limits<double>::quiet_NaN();
  std::string text = lvm_text({v}, {"Velocity"}, {"mm/s"}, 0.0005, LvmLayout{});
  for (std::size_t at; (at = text.find("nan")) != std::string::npos;) text.erase(at, 3);
  auto r = parse_lvm(text, "g.lvm");
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_TRUE(std::isnan(r->record.channels[0].values[2405]));
  const fs::path dir = fs::temp_directory_path() / ("sdofid-lvm-gap-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "g.lvm") << text;
  auto id = identify_file(dir / "g.lvm", FileOptions{});
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_EQ(id->status, Status::kSuspect);
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 62.5, 1.0, 2e-3);
  for (std::size_t i = 100; i < 2600; ++i) v[i] = std::numeric_limits<double>::quiet_NaN();
  text = lvm_text({v}, {"Velocity"}, {"mm/s"}, 0.0005, LvmLayout{});
  for (std::size_t at; (at = text.find("nan")) != std::string::npos;) text.erase(at, 3);
  std::ofstream(dir / "mostly_gaps.lvm") << text;
  const CliRun no = run_cli({(dir / "mostly_gaps.lvm").string()});
  EXPECT_EQ(no.exit_code, 4) << no.err;
  EXPECT_NE(no.err.find("mostly_gaps.lvm"), std::string::npos) << no.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sdofid::test
