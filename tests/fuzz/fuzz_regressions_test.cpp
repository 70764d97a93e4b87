// The fuzz harnesses (harness.hpp) over the committed seed corpus (tests/fuzz/corpus/<harness>/)
// and every reproducer found (tests/fuzz/regressions/<harness>/: inputs of that harness;
// regressions/findings/: the records of ../shared/fuzz_findings as files), with the invariant
// checks turned into test failures; then each finding's documented error or correct result.
// Run by the normal suite and by the ASan/UBSan build (-DSDOFID_SANITIZE=ON).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "fuzz/harness.hpp"
#include "fuzz/invariants.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/io/uff.hpp"
#include "sdofid/output/plot.hpp"
#include "sdofid/pipeline/api.hpp"
#include "sdofid/pipeline/batch.hpp"
#include "xml_check.hpp"

namespace fs = std::filesystem;
using namespace sdofid;
using sdofid::test::run_cli;
using sdofid::test::slurp;

namespace {

const fs::path kFuzzDir = SDOFID_FUZZ_DIR;
const fs::path kFindings = kFuzzDir / "regressions" / "findings";

std::string g_input;  // the input being run, for the failure message
void record_violation(const std::string& what) { ADD_FAILURE() << g_input << ": " << what; }

class Harnesses : public ::testing::Test {
 protected:
  void SetUp() override { fuzz::set_violation_handler(&record_violation); }
  void TearDown() override { fuzz::set_violation_handler(nullptr); }

  static void run(const fuzz::Harness& h, const std::string& name, const std::string& bytes) {
    g_input = std::string(h.name) + " <- " + name;
    try {
      h.run(fuzz::Bytes(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    } catch (const std::exception& e) {
      ADD_FAILURE() << g_input << ": exception " << e.what();
    }
  }
  static const fuzz::Harness& harness(std::string_view name) {
    for (const auto& h : fuzz::harnesses())
      if (h.name == name) return h;
    throw std::runtime_error("no harness " + std::string(name));
  }
};

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_F(Harnesses, EveryCommittedCorpusFileAndReproducerHoldsTheInvariants) {
  std::size_t ran = 0;
  for (const auto& h : fuzz::harnesses()) {
    for (const char* dir : {"corpus", "regressions"}) {
      for (const fs::path& p : files_in(kFuzzDir / dir / h.name)) {
        run(h, p.string(), slurp(p));
        ++ran;
      }
    }
  }
  EXPECT_GE(ran, 60u) << "the corpus is missing: run sdofid-fuzz-corpus (tests/fuzz/README.md)";
}

TEST_F(Harnesses, TheSharedFindingsThroughEveryHarnessThatReadsThem) {
  const auto findings = files_in(kFindings);
  ASSERT_EQ(findings.size(), 6u);
  for (const fs::path& p : findings) {
    const std::string bytes = slurp(p), name = p.filename().string();
    if (name.starts_with("csv_")) run(harness("csv"), name, bytes);
    if (name.starts_with("frf_")) run(harness("frf"), name, bytes);
    if (name.starts_with("uff_")) run(harness("uff"), name, bytes);
    const std::uint8_t uff = name.starts_with("uff_") ? 1 : 0;
    // The file's shape (0) and every FRF shape (the segfault needed base-relative, ...).
    for (std::uint8_t model = 0; model < 10; ++model) {
      run(harness("file"), name, fuzz::encode_file_input(uff, model, bytes));
    }
    run(harness("plot"), name, fuzz::encode_file_input(uff, 0, bytes));
  }
}

// frf_subnormal_magnitude_segv.csv: Release segfault (exit 139) with --model base-relative and
// four other shapes (Ceres' covariance on a NaN Jacobian). Now: an answer or a refusal.
TEST(FuzzFindings, SubnormalMagnitudesNeverCrashTheCli) {
  const std::string file = (kFindings / "frf_subnormal_magnitude_segv.csv").string();
  for (const char* model : {"base-relative", "accelerance", "eccentric-mass", "transmitted-force",
                            "seismometer", "receptance"}) {
    const auto r = run_cli({file, "--model", model, "--json"});
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 5 || r.exit_code == 6)
        << model << ": exit " << r.exit_code << "\n" << r.err;
    EXPECT_EQ(r.err.find("ResidualBlock"), std::string::npos) << model << ": glog's screen";
  }
}

// frf_subnormal_magnitude_plot.csv: -inf cast to int in log_ticks; the |H| axis had no ticks.
TEST(FuzzFindings, SubnormalMagnitudeGetsALogAxisWithTicks) {
  const fs::path file = kFindings / "frf_subnormal_magnitude_plot.csv";
  FileOptions o;
  o.identify.keep_curves = true;
  const auto id = identify_file(file, o);
  ASSERT_TRUE(id) << id.error().to_string();
  const std::string svg = plot_svg(*id, load_plot_extras(file, o, *id));
  const auto doc = test::parse_xml(svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  // The log axis' labels ("1e-307", "1e-260", ...): at least two, from finite exponents.
  std::size_t powers = 0;
  for (const auto& e : doc.elements) {
    powers += e.name == "text" && std::regex_match(e.text, std::regex("[125]e-?[0-9]+"));
  }
  EXPECT_GE(powers, 2u) << "no log ticks";
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf\""), std::string::npos);
}

// csv_mixed_decimal_*: parse_csv detected a decimal comma, read_csv refused "3,5" (it held the
// unterminated last line back from detection). Now both read 3.5.
TEST(FuzzFindings, MixedDecimalSeparatorsReadTheSameFromMemoryAndFromAFile) {
  const fs::path no_newline = kFindings / "csv_mixed_decimal_no_final_newline.csv";
  const fs::path shortest = kFindings / "csv_mixed_decimal_short.csv";
  for (const auto& [path, col, row] : {std::tuple{no_newline, 1u, 2u}, {shortest, 0u, 1u}}) {
    const auto from_file = read_csv(path);
    const auto from_memory = parse_csv(slurp(path), path.string());
    ASSERT_TRUE(from_file) << from_file.error().to_string();
    ASSERT_TRUE(from_memory) << from_memory.error().to_string();
    EXPECT_TRUE(from_file->decimal_comma);
    EXPECT_TRUE(from_memory->decimal_comma);
    EXPECT_EQ(from_file->columns[col][row], 3.5);
    EXPECT_EQ(from_file->columns, from_memory->columns);
  }
}

// The README's wide table: 34 lines of 20 000 ';' fields, the first "3,5" on line 28, with a
// final newline: the first 1 MiB block held fewer than 32 lines, read_csv detected on them and
// parse_csv on 32. Both now analyse the same first MiB (csv_head.cpp), which ends before line
// 28: both refuse the same cell the same way.
TEST(FuzzFindings, AWideTableIsDetectedOnTheSameLinesFromAFile) {
  std::string text;
  for (int line = 1; line <= 34; ++line) {
    for (int f = 0; f < 20000; ++f) {
      if (f) text += ';';
      text += line == 28 && f == 0 ? "3,5" : "1";
    }
    text += '\n';
  }
  const std::string path = fuzz::temp_path("-wide.csv");
  std::ofstream(path, std::ios::binary) << text;
  const auto from_file = read_csv(path);
  const auto from_memory = parse_csv(text, path);
  fs::remove(path);
  ASSERT_EQ(from_file.has_value(), from_memory.has_value());
  if (from_file) {
    EXPECT_EQ(from_file->columns, from_memory->columns);
    EXPECT_EQ(from_file->decimal_comma, from_memory->decimal_comma);
  } else {
    EXPECT_EQ(from_file.error().to_string(), from_memory.error().to_string());
    EXPECT_EQ(from_file.error().line, 28u);
    EXPECT_EQ(from_file.error().column, 1u);
  }
}

// frf_khz_overflow_inf.csv: 2e305 kHz became +inf Hz, passed "increasing", and was refused later
// with the wrong line. Now refused where it is: line 3, column 1.
TEST(FuzzFindings, AKilohertzFrequencyBeyondTheDoubleRangeIsRefusedAtItsCell) {
  const fs::path file = kFindings / "frf_khz_overflow_inf.csv";
  const auto frf = load_frf(file);
  ASSERT_FALSE(frf);
  EXPECT_EQ(frf.error().code, ErrorCode::kMalformedInput);
  EXPECT_EQ(frf.error().line, 3u);
  EXPECT_EQ(frf.error().column, 1u);
  EXPECT_NE(frf.error().message.find("2e+305 (f_kHz) is out of range"), std::string::npos)
      << frf.error().message;
  const auto r = run_cli({file.string(), "--frf"});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find(":3:1:"), std::string::npos) << r.err;
}

// uff_subnormal_increment_inf_fs.uff: increment 1e-310 s gave sample rate +inf.
TEST(FuzzFindings, AUffIncrementWithoutAFiniteSampleRateIsRefused) {
  const fs::path file = kFindings / "uff_subnormal_increment_inf_fs.uff";
  const auto blocks = read_uff58(file);
  ASSERT_TRUE(blocks) << blocks.error().to_string();
  ASSERT_EQ(blocks->size(), 1u);
  const auto rec = to_time_record(blocks->front(), file.string());
  ASSERT_FALSE(rec);
  EXPECT_EQ(rec.error().code, ErrorCode::kMalformedInput);
  EXPECT_EQ(rec.error().line, 1u);
  EXPECT_NE(rec.error().message.find("record 7 field 5"), std::string::npos)
      << rec.error().message;
  const auto r = run_cli({file.string()});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("record 7 field 5"), std::string::npos) << r.err;
  // The same increment in a longer block: refused for the same reason, not "not positive".
  UffFunction f = blocks->front();
  f.values.assign(64, {1.0, 0.0});
  const auto longer = to_time_record(f, "longer.uff");
  ASSERT_FALSE(longer);
  EXPECT_NE(longer.error().message.find("record 7 field 5"), std::string::npos);
}

// `--band 0:1e-16`: UBSan float-cast-overflow in the decay route's settling skip. Now the band
// is checked at the library's entry against the record's resolution 1 / T.
TEST(FuzzFindings, ABandNarrowerThanTheRecordCanResolveIsAnErrorNamingTheBand) {
  const std::string file = test::samples("decay_light.csv");
  for (const Band band : {Band{0.0, 1e-16}, Band{1e-17, 2e-17}, Band{0.0, kNaN},
                          Band{0.0, std::numeric_limits<double>::infinity()}, Band{-1.0, 10.0},
                          Band{300.0, 400.0}}) {
    FileOptions o;
    o.identify.band = band;
    const auto id = identify_file(file, o);
    ASSERT_FALSE(id) << band.low_hz << ":" << band.high_hz;
    EXPECT_EQ(id.error().code, ErrorCode::kInvalidArgument);
    EXPECT_TRUE(id.error().message.starts_with("band: ")) << id.error().message;
  }
  const auto r = run_cli({file, "--band", "0:1e-16"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("frequency resolution"), std::string::npos) << r.err;
  // A band of a few lines is still accepted (1 / T = 0.17 Hz for this 6 s record).
  FileOptions o;
  o.identify.band = Band{5.0, 40.0};
  EXPECT_TRUE(identify_file(file, o));
}

TEST(FuzzFindings, OptionsOutsideTheirRangeAreErrorsNamingTheOption) {
  const std::string decay = test::samples("decay_light.csv");
  const std::string frf = test::samples("frf_receptance.csv");
  for (const std::string& file : {decay, frf}) {
    FileOptions o;
    o.identify.mass_kg = -1.0;
    auto id = identify_file(file, o);
    ASSERT_FALSE(id);
    EXPECT_TRUE(id.error().message.starts_with("mass: ")) << id.error().message;
    o = FileOptions{};
    o.identify.max_iterations = 0;
    id = identify_file(file, o);
    ASSERT_FALSE(id);
    EXPECT_TRUE(id.error().message.starts_with("max_iterations: ")) << id.error().message;
    o = FileOptions{};
    o.identify.band = Band{10.0, std::numeric_limits<double>::infinity()};
    id = identify_file(file, o);
    ASSERT_FALSE(id);
    EXPECT_TRUE(id.error().message.starts_with("band: ")) << id.error().message;
  }
}

// Also seen: time steps of 1e-300 s or 1e300 s gave "valid": true and R^2 = 1.027 on a fit that
// did not converge. Now a sample rate outside kMinSampleRateHz .. kMaxSampleRateHz (1e-12 ..
// 1e12 Hz) is refused, and inside it the answer does not depend on the time unit.
TEST(FuzzFindings, TheSampleRateMustLieInTheRangeTheFitsHandle) {
  const auto base = load_time_record(test::samples("decay_light.csv"));
  ASSERT_TRUE(base) << base.error().to_string();
  const auto scaled = [&](double dt) {
    std::vector<double> t(base->size());
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) * dt;
    return identify_decay_data(t, base->channels[0].values);
  };
  const auto reference = scaled(1.0 / base->sample_rate_hz);
  ASSERT_TRUE(reference) << reference.error().to_string();
  const double fn_dt = reference->recommended.natural_frequency_hz / base->sample_rate_hz;
  for (const double dt : {1e-300, 1e-200, 1e-13, 1e13, 1e200, 1e300}) {
    const auto id = scaled(dt);
    ASSERT_FALSE(id) << dt;
    EXPECT_EQ(id.error().code, ErrorCode::kMalformedInput);
    EXPECT_TRUE(id.error().message.starts_with("sample rate: ")) << id.error().message;
  }
  for (const double dt : {1e-12, 1e-6, 1e-3, 1.0, 1e6, 1e12}) {
    const auto id = scaled(dt);
    ASSERT_TRUE(id) << dt << ": " << id.error().to_string();
    EXPECT_NEAR(id->recommended.natural_frequency_hz * dt / fn_dt, 1.0, 1e-8) << dt;
    EXPECT_NEAR(id->recommended.damping_ratio / reference->recommended.damping_ratio, 1.0, 1e-8)
        << dt;
    EXPECT_LE(id->fit.r_squared, 1.0);
  }
}
