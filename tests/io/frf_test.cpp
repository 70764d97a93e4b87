// Tests of FRF table interpretation (frf.hpp): header units and forms, FRF selection,
// coherence, every refusal with its location, and the shared FRF files.
#include "sdofid/io/frf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "nlohmann/json.hpp"

namespace sdofid {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kShared = SDOFID_SHARED_DIR;

FrfRecord record_of(std::string_view text, std::string_view spec = {}) {
  auto table = parse_csv(text, "t.csv");
  EXPECT_TRUE(table.has_value()) << (table ? "" : table.error().to_string());
  if (!table) return {};
  auto rec = to_frf_record(*table, spec);
  EXPECT_TRUE(rec.has_value()) << (rec ? "" : rec.error().to_string());
  return rec ? *rec : FrfRecord{};
}

Error error_of(std::string_view text, std::string_view spec = {}) {
  auto table = parse_csv(text, "t.csv");
  EXPECT_TRUE(table.has_value()) << (table ? "" : table.error().to_string());
  if (!table) return {};
  auto rec = to_frf_record(*table, spec);
  EXPECT_FALSE(rec.has_value());
  return rec ? Error{} : rec.error();
}

TEST(FrfTable, FrequencyHeaders) {
  const double rad = 1.0 / (2.0 * std::numbers::pi);
  const std::pair<const char*, double> cases[] = {
      {"frequency_hz", 1.0},
      {"freq_Hz", 1.0},
      {"freq", 1.0},
      {"f", 1.0},
      {"Frequency (Hz)", 1.0},
      {"Hz", 1.0},
      {"Frequency [kHz]", 1000.0},
      {"omega_rad_s", rad},
      {"w [rad/s]", rad},
      {"omega", rad},
      {"w", rad},
      {"Freq.", 1.0},
      {"frequency_rad/s", rad},
  };
  for (const auto& [header, factor] : cases) {
    const auto got = frequency_unit_to_hz(header);
    ASSERT_TRUE(got.has_value()) << header;
    EXPECT_DOUBLE_EQ(*got, factor) << header;
  }
  for (const char* header : {"time", "t", "H_re", "magnitude", "freq (cpm)", "coherence", ""})
    EXPECT_FALSE(frequency_unit_to_hz(header).has_value()) << header;
}

TEST(FrfTable, LooksLikeFrfTable) {
  EXPECT_TRUE(looks_like_frf_table(*parse_csv("freq_Hz,H_re,H_im\n1,2,3\n", "a")));
  EXPECT_FALSE(looks_like_frf_table(*parse_csv("time_s,x\n0,1\n1,2\n", "a")));
  EXPECT_FALSE(looks_like_frf_table(*parse_csv("1,2,3\n2,3,4\n", "a")));  // no header
  EXPECT_FALSE(looks_like_frf_table(*parse_csv("frequency_hz\n1\n2\n", "a")));
}

TEST(FrfTable, RealImaginaryPairs) {
  for (const char* header : {"frequency_hz,H_re,H_im", "freq,real,imag", "f,Re(H),Im(H)",
                             "Frequency (Hz),H_real,H_imag", "freq_Hz,re,im"}) {
    const FrfRecord r = record_of(std::string(header) + "\n1,0.5,-2\n2,1.5,3\n");
    ASSERT_EQ(r.size(), 2u) << header;
    EXPECT_EQ(r.name, "H") << header;
    EXPECT_TRUE(r.has_phase);
    EXPECT_EQ(r.response[0], std::complex<double>(0.5, -2.0)) << header;
    EXPECT_EQ(r.response[1], std::complex<double>(1.5, 3.0)) << header;
    EXPECT_TRUE(r.coherence.empty());
    EXPECT_EQ(r.source, "t.csv");
  }
}

TEST(FrfTable, SecondFrequencyColumnIsIgnored) {
  const FrfRecord r = record_of("freq_Hz,omega_rad_s,H_re,H_im\n1,6.28,1,2\n2,12.57,3,4\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.frequency_hz[1], 2.0);
  EXPECT_EQ(r.response[1], std::complex<double>(3.0, 4.0));
}

TEST(FrfTable, AngularFrequencyIsConvertedToHz) {
  const FrfRecord r =
      record_of("omega_rad_s,H_re,H_im\n6.283185307179586,1,0\n12.56637061435917,1,0\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r.frequency_hz[0], 1.0, 1e-15);
  EXPECT_NEAR(r.frequency_hz[1], 2.0, 1e-15);
}

TEST(FrfTable, MagnitudeAndPhase) {
  const double deg = std::numbers::pi / 180.0;
  FrfRecord r = record_of("frequency_hz,magnitude,phase_deg\n1,2,-90\n2,4,30\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(std::abs(r.response[0] - std::polar(2.0, -90 * deg)), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(r.response[1] - std::polar(4.0, 30 * deg)), 0.0, 1e-15);
  r = record_of("freq,H_mag,H phase (rad)\n1,2,-1.5\n2,4,0.5\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(std::abs(r.response[0] - std::polar(2.0, -1.5)), 0.0, 1e-15);
  r = record_of("freq,magnitude,phase (rad)\n1,2,-1.5\n2,4,0.5\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(std::abs(r.response[0] - std::polar(2.0, -1.5)), 0.0, 1e-15);
  r = record_of("freq,|H|,Phase(H) [deg]\n1,2,-1.5\n2,4,0.5\n");  // the unit overrides the values
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(std::abs(r.response[0] - std::polar(2.0, -1.5 * deg)), 0.0, 1e-15);
  // No unit: degrees when some |phase| exceeds 2 pi, radians otherwise.
  r = record_of("freq,mag,phase\n1,1,-170\n2,1,-10\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(std::arg(r.response[0]), -170 * deg, 1e-14);
  r = record_of("freq,mag,phase\n1,1,-3\n2,1,-1\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(std::arg(r.response[0]), -3.0, 1e-14);
}

TEST(FrfTable, MagnitudeInDecibels) {
  for (const char* header :
       {"frequency_hz,magnitude_db,phase_deg", "f,mag [dB],phase_deg", "freq,H_dB,H_phase_deg"}) {
    const FrfRecord r = record_of(std::string(header) + "\n1,20,0\n2,-6,90\n");
    ASSERT_EQ(r.size(), 2u) << header;
    EXPECT_NEAR(r.response[0].real(), 10.0, 1e-12) << header;
    EXPECT_NEAR(std::abs(r.response[1]), std::pow(10.0, -0.3), 1e-12) << header;
  }
}

TEST(FrfTable, MagnitudeOnly) {
  FrfRecord r = record_of("frequency_hz,magnitude\n1,2\n2,3\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_FALSE(r.has_phase);
  EXPECT_EQ(r.response[1], std::complex<double>(3.0, 0.0));
  r = record_of("freq_Hz,mag [dB]\n1,0\n2,20\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_FALSE(r.has_phase);
  EXPECT_NEAR(r.response[1].real(), 10.0, 1e-12);
  // A column of no known form, when nothing else is an FRF: a magnitude named by its header.
  r = record_of("freq_Hz,accel_per_force\n1,2\n2,3\n");
  EXPECT_FALSE(r.has_phase);
  EXPECT_EQ(r.name, "accel_per_force");
}

constexpr const char* kMulti =
    "# two FRFs and coherences\n"
    "freq_Hz,H1_re,H1_im,H2_mag,H2_phase_deg,H2_coh,coherence\n"
    "1,1,2,3,0,0.5,0.9\n"
    "2,4,5,6,90,0.25,1.25\n";

TEST(FrfTable, SeveralFrfsChosenByStemOrIndex) {
  auto table = parse_csv(kMulti, "multi.csv");
  ASSERT_TRUE(table.has_value());
  auto list = list_frf_columns(*table);
  ASSERT_TRUE(list.has_value());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].name, "H1");
  EXPECT_EQ((*list)[0].form, "re/im");
  EXPECT_EQ((*list)[0].file_columns, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ((*list)[1].name, "H2");
  EXPECT_EQ((*list)[1].form, "magnitude/phase");
  EXPECT_EQ((*list)[1].coherence_column, std::optional<std::size_t>(6));
  EXPECT_EQ((*list)[0].coherence_column, std::optional<std::size_t>(7));  // the shared one

  for (const char* spec : {"H1", "h1", "1", " H1 ", "H1_re"}) {
    auto r = to_frf_record(*table, spec);
    ASSERT_TRUE(r.has_value()) << spec;
    EXPECT_EQ(r->name, "H1");
    EXPECT_EQ(r->response[1], std::complex<double>(4.0, 5.0));
    // The shared coherence, clamped to [0, 1] (analysers write 1.25 at DC).
    EXPECT_EQ(r->coherence, (std::vector<double>{0.9, 1.0}));
  }
  for (const char* spec : {"H2", "2"}) {
    auto r = to_frf_record(*table, spec);
    ASSERT_TRUE(r.has_value()) << spec;
    EXPECT_EQ(r->name, "H2");
    EXPECT_NEAR(std::abs(r->response[1] - std::complex<double>(0.0, 6.0)), 0.0, 1e-14);
    EXPECT_EQ(r->coherence, (std::vector<double>{0.5, 0.25}));  // its own "<stem>_coh"
  }
}

TEST(FrfTable, AmbiguousOrUnknownSpecListsTheFrfs) {
  auto table = parse_csv(kMulti, "multi.csv");
  ASSERT_TRUE(table.has_value());
  for (const char* spec : {"", "H3", "3", "0", "x"}) {
    auto r = to_frf_record(*table, spec);
    ASSERT_FALSE(r.has_value()) << spec;
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_THAT(r.error().message, HasSubstr("1: H1 (re/im, columns 2,3)")) << spec;
    EXPECT_THAT(r.error().message, HasSubstr("2: H2 (magnitude/phase, columns 4,5)")) << spec;
    EXPECT_EQ(r.error().file, "multi.csv");
  }
}

TEST(FrfTable, ErrorsNameLineAndColumn) {
  // Header on line 1, a comment on line 2, data from line 3.
  Error e = error_of("freq_Hz,H_re,H_im\n# c\n1,1,1\n2,1,1\n2,1,1\n");
  EXPECT_EQ(e.code, ErrorCode::kMalformedInput);
  EXPECT_THAT(e.message, HasSubstr("does not increase"));
  EXPECT_EQ(e.file, "t.csv");
  EXPECT_EQ(e.line, 5u);
  EXPECT_EQ(e.column, 1u);

  e = error_of("freq_Hz,H_re,H_im\n-1,1,1\n2,1,1\n");
  EXPECT_THAT(e.message, HasSubstr("negative frequency"));
  EXPECT_EQ(e.line, 2u);
  EXPECT_EQ(e.column, 1u);

  e = error_of("freq_Hz,coh,H_mag\n1,1,1\n2,1,-3\n");
  EXPECT_THAT(e.message, HasSubstr("negative magnitude"));
  EXPECT_EQ(e.line, 3u);
  EXPECT_EQ(e.column, 3u);

  e = error_of("freq_Hz,H_re,H_im,coherence\n1,1,1,0.5\n2,1,1,3\n");
  EXPECT_THAT(e.message, HasSubstr("coherence"));
  EXPECT_EQ(e.line, 3u);
  EXPECT_EQ(e.column, 4u);

  e = error_of("freq_Hz,H_re,G_im\n1,1,1\n", "H");
  EXPECT_THAT(e.message, HasSubstr("no matching imaginary part"));
  EXPECT_EQ(e.column, 2u);

  e = error_of("freq_Hz,H_phase_deg\n1,1\n");
  EXPECT_THAT(e.message, HasSubstr("no magnitude"));

  e = error_of("freq_Hz,H_re,H_re\n1,1,1\n");
  EXPECT_THAT(e.message, HasSubstr("repeats"));
  EXPECT_EQ(e.column, 3u);

  e = error_of("time_s,H_re,H_im\n1,1,1\n");
  EXPECT_THAT(e.message, HasSubstr("does not name a frequency"));
  EXPECT_EQ(e.column, 1u);

  e = error_of("1,1,1\n2,1,1\n");
  EXPECT_THAT(e.message, HasSubstr("no header"));

  e = error_of("freq_Hz,coherence\n1,1\n");
  EXPECT_THAT(e.message, HasSubstr("no FRF column"));
}

TEST(FrfTable, LoadFileErrors) {
  auto r = load_frf(kShared / "cases" / "does_not_exist.csv");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
}

TEST(FrfTable, SharedCaseFilesLoad) {
  std::ifstream in(kShared / "cases" / "manifest.json");
  ASSERT_TRUE(in) << "no manifest";
  const auto manifest = nlohmann::json::parse(in);
  int checked = 0;
  for (const auto& c : manifest) {
    const std::string name = c["name"];
    if (name.rfind("frf_", 0) != 0) continue;
    auto r = load_frf(kShared / "cases" / c["file"].get<std::string>());
    ASSERT_TRUE(r.has_value()) << name << ": " << r.error().to_string();
    EXPECT_EQ(r->size(), c["n"].get<std::size_t>()) << name;
    EXPECT_TRUE(r->has_phase) << name;
    ++checked;
  }
  EXPECT_GE(checked, 7);
  auto bad = load_frf(kShared / "cases" / "bad_frf_no_peak.csv");
  ASSERT_TRUE(bad.has_value());  // a valid table; identify_frf refuses it
  EXPECT_EQ(bad->size(), 99u);
}

TEST(FrfTable, RealRecordsLoad) {
  const fs::path dir = kShared / "real_records" / "frf";
  auto r = load_frf(dir / "vtb_case1_frf.csv");
  ASSERT_TRUE(r.has_value()) << r.error().to_string();
  EXPECT_EQ(r->size(), 1601u);
  EXPECT_EQ(r->coherence.size(), 1601u);
  EXPECT_EQ(r->coherence[0], 1.0);  // 1.2462 in the file, clamped
  EXPECT_NEAR(r->frequency_hz[1], 0.3125, 1e-12);

  auto h5 = load_frf(dir / "vtb7_3_cantilever_frf_6pts.csv", "H5");
  ASSERT_TRUE(h5.has_value()) << h5.error().to_string();
  EXPECT_EQ(h5->name, "H5");
  EXPECT_EQ(h5->size(), 801u);

  auto pyuff = load_frf(dir / "pyuff_beam_accelerance_3pts.csv");
  ASSERT_FALSE(pyuff.has_value());
  EXPECT_THAT(pyuff.error().message, HasSubstr("3: H3"));
}

}  // namespace
}  // namespace sdofid
