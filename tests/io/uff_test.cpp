#include "sdofid/io/uff.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace sdofid {
namespace {

namespace fs = std::filesystem;

const fs::path kShared = SDOFID_SHARED_DIR;
const fs::path kUffFile = kShared / "real_records/uff/pyuff_measurement_frf_uff58.uff";
const fs::path kCsvFile = kShared / "real_records/frf/pyuff_beam_accelerance_3pts.csv";

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("sdofid_uff_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(std::random_device{}()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

void write_bytes(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The pyuff CSV: header row, then numbers separated by commas (parsed with from_chars so that
// this test does not depend on the CSV module).
std::vector<std::vector<double>> read_simple_csv(const fs::path& path,
                                                 std::vector<std::string>& names) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  names.clear();
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::vector<std::vector<double>> columns(names.size());
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (std::size_t c = 0; c < names.size(); ++c) {
      double v = 0;
      const auto r = std::from_chars(p, end, v);
      EXPECT_EQ(r.ec, std::errc()) << line;
      columns[c].push_back(v);
      p = r.ptr + (r.ptr < end ? 1 : 0);
    }
  }
  return columns;
}

// ------------------------------------------------------------------------------------------------
// The real file: three FRFs written by pyuff (CRLF, space-padded records).

TEST(Uff58, ReadsThePyuffMeasurementFile) {
  const auto functions = read_uff58(kUffFile);
  ASSERT_TRUE(functions) << functions.error().to_string();
  ASSERT_EQ(functions->size(), 3u);
  const std::size_t block_lines[] = {1, 516, 1031};  // each block: 2 + 11 + 501 + 1 lines
  for (std::size_t b = 0; b < 3; ++b) {
    const UffFunction& f = (*functions)[b];
    SCOPED_TRACE("block " + std::to_string(b + 1));
    EXPECT_EQ(f.index, b + 1);
    EXPECT_EQ(f.line, block_lines[b]);
    EXPECT_FALSE(f.binary);
    EXPECT_EQ(f.id_lines[0], "id1");
    EXPECT_EQ(f.id_lines[1], "NONE");
    EXPECT_EQ(f.function_type, kUffFrequencyResponse);
    EXPECT_EQ(f.ordinate_data_type, 6);
    EXPECT_TRUE(f.is_complex());
    EXPECT_TRUE(f.is_double_precision());
    EXPECT_TRUE(f.even_spacing);
    EXPECT_EQ(f.size(), 1001u);
    EXPECT_TRUE(f.abscissa_values.empty());
    EXPECT_EQ(f.abscissa_start, 0.0);
    EXPECT_EQ(f.abscissa_increment, 1.0);
    EXPECT_EQ(f.response_entity, "TestCase");
    EXPECT_EQ(f.reference_entity, "TestCase");
    EXPECT_EQ(f.response_node, 1);
    EXPECT_EQ(f.response_direction, 1);
    EXPECT_EQ(f.reference_node, static_cast<int>(b + 1));
    EXPECT_EQ(f.reference_direction, 1);
    EXPECT_EQ(f.abscissa.spec_data_type, kUffSpecFrequency);
    EXPECT_EQ(f.ordinate.spec_data_type, kUffSpecAcceleration);
    EXPECT_EQ(f.denominator.spec_data_type, kUffSpecExcitationForce);
    EXPECT_EQ(f.z_axis.spec_data_type, 0);
    EXPECT_EQ(f.abscissa.label, "NONE");
    EXPECT_EQ(f.ordinate.units_label, "NONE");
  }
}

TEST(Uff58, ValuesMatchThePyuffCsv) {
  const auto functions = read_uff58(kUffFile);
  ASSERT_TRUE(functions) << functions.error().to_string();
  std::vector<std::string> names;
  const auto columns = read_simple_csv(kCsvFile, names);
  ASSERT_EQ(names.size(), 7u);
  ASSERT_EQ(columns[0].size(), 1001u);
  double worst = 0.0;
  for (std::size_t b = 0; b < 3; ++b) {
    const auto frf = to_frf_record((*functions)[b], kUffFile.string());
    ASSERT_TRUE(frf) << frf.error().to_string();
    ASSERT_EQ(names[1 + 2 * b], "H" + std::to_string(b + 1) + "_re");
    ASSERT_EQ(names[2 + 2 * b], "H" + std::to_string(b + 1) + "_im");
    ASSERT_EQ(frf->size(), 1001u);
    for (std::size_t i = 0; i < frf->size(); ++i) {
      EXPECT_EQ(frf->frequency_hz[i], columns[0][i]);
      const std::complex<double> csv(columns[1 + 2 * b][i], columns[2 + 2 * b][i]);
      const std::complex<double> uff = frf->response[i];
      if (b == 0 && i == 0) {
        // README B4: the DC line of block 1 is 0+0j in the UFF, -0.0775 in the text file.
        EXPECT_EQ(uff, std::complex<double>(0.0, 0.0));
        EXPECT_NEAR(csv.real(), -0.0775, 1e-4);
        continue;
      }
      const double rel = std::abs(uff - csv) / std::abs(csv);
      worst = std::max(worst, rel);
      EXPECT_LE(rel, 1e-9) << "block " << b + 1 << " line " << i;
    }
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_relative_difference", text);
}

TEST(Uff58, FrfRecordFromTheRealFile) {
  const auto functions = read_uff58(kUffFile);
  ASSERT_TRUE(functions) << functions.error().to_string();
  const auto frf = to_frf_record((*functions)[1], "measurement.uff");
  ASSERT_TRUE(frf) << frf.error().to_string();
  EXPECT_EQ(frf->name, "block 2 (ref 2:+1, resp 1:+1)");
  EXPECT_EQ(frf->source, "measurement.uff");
  EXPECT_TRUE(frf->has_phase);
  EXPECT_TRUE(frf->coherence.empty());
  EXPECT_EQ(frf->frequency_hz.front(), 0.0);
  EXPECT_EQ(frf->frequency_hz.back(), 1000.0);
  // An FRF is not a time record.
  const auto time = to_time_record((*functions)[1], "measurement.uff");
  ASSERT_FALSE(time);
  EXPECT_EQ(time.error().code, ErrorCode::kMalformedInput);
  EXPECT_EQ(time.error().line, 516u);
  EXPECT_NE(time.error().message.find("not a time response"), std::string::npos);
}

TEST(Uff58, LfCopyOfTheRealFileReadsTheSame) {
  TempDir dir;
  std::string text = read_bytes(kUffFile);
  std::string lf;
  for (char c : text) {
    if (c != '\r') lf += c;
  }
  // Also drop the trailing padding of every record.
  std::string trimmed;
  std::istringstream in(lf);
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && line.back() == ' ') line.pop_back();
    trimmed += line + "\n";
  }
  write_bytes(dir / "lf.unv", trimmed);
  const auto a = read_uff58(kUffFile);
  const auto b = read_uff58(dir / "lf.unv");
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t k = 0; k < a->size(); ++k) {
    EXPECT_EQ((*a)[k].values, (*b)[k].values);
    EXPECT_EQ((*a)[k].line, (*b)[k].line);
    EXPECT_EQ((*a)[k].response_entity, (*b)[k].response_entity);
  }
}

TEST(Uff58, LooksLikeUff) {
  EXPECT_TRUE(looks_like_uff(kUffFile));
  EXPECT_FALSE(looks_like_uff(kCsvFile));
  EXPECT_FALSE(looks_like_uff(kShared / "does_not_exist.uff"));
  EXPECT_TRUE(looks_like_uff_bytes("    -1\n    58\nNONE\n"));
  EXPECT_TRUE(looks_like_uff_bytes("\n\n    -1\r\n    58b     1     2          11        64"));
  EXPECT_TRUE(looks_like_uff_bytes("    -1\n   151\n"));
  EXPECT_FALSE(looks_like_uff_bytes("-1,2\n3,4\n"));
  EXPECT_FALSE(looks_like_uff_bytes("time_s,x\n0,1\n"));
  EXPECT_FALSE(looks_like_uff_bytes("    -1\n  abc\n"));
  EXPECT_FALSE(looks_like_uff_bytes("    -1"));
  EXPECT_FALSE(looks_like_uff_bytes(""));
}

// ------------------------------------------------------------------------------------------------
// Round trips

// Deterministic values over several decades, both signs.
double sample(std::size_t i, int salt) {
  const double s = std::sin(0.37 * static_cast<double>(i) + salt) * 3.0;
  return std::ldexp(std::sin(1.3 * static_cast<double>(i) * (salt + 1) + 0.1),
                    static_cast<int>(s) * 4);
}

UffFunction make_function(int ordinate_type, bool even, std::size_t n, int salt) {
  UffFunction f;
  f.id_lines = {"round trip " + std::to_string(salt), "run 7", "14-Dec-24 05:27:00",
                "load case name with blanks", ""};
  f.function_type = kUffFrequencyResponse;
  f.function_id = 12;
  f.version_number = 3;
  f.load_case = 0;
  f.response_entity = "Pt 1";
  f.response_node = 101 + salt;
  f.response_direction = -3;
  f.reference_entity = "HAMMER";
  f.reference_node = 7;
  f.reference_direction = 2;
  f.ordinate_data_type = ordinate_type;
  f.even_spacing = even;
  f.abscissa_start = even ? 2.5 : 0.0;
  f.abscissa_increment = even ? 0.3125 : 0.0;
  f.z_axis_value = -1.5;
  f.abscissa = {kUffSpecFrequency, 0, 0, 0, "Frequency", "Hz"};
  f.ordinate = {kUffSpecAcceleration, 1, 0, 0, "Accel Z", "m/s^2"};
  f.denominator = {kUffSpecExcitationForce, 0, 1, 0, "Force", "N"};
  f.z_axis = {0, 0, 0, 0, "", ""};
  const bool complex = ordinate_type == 5 || ordinate_type == 6;
  const bool single = ordinate_type == 2 || ordinate_type == 5;
  for (std::size_t i = 0; i < n; ++i) {
    double re = sample(i, salt), im = complex ? sample(i, salt + 17) : 0.0;
    if (single) {
      re = static_cast<float>(re);
      im = static_cast<float>(im);
    }
    f.values.emplace_back(re, im);
    // 0, 0.0625, 0.25, ...: exact in E13.5 and in a 4-byte float.
    if (!even) f.abscissa_values.push_back(0.0625 * static_cast<double>(i * i));
  }
  return f;
}

void expect_same(const UffFunction& a, const UffFunction& b, double rel_tol) {
  EXPECT_EQ(b.id_lines[0], a.id_lines[0]);
  EXPECT_EQ(b.id_lines[3], a.id_lines[3]);
  EXPECT_EQ(b.id_lines[4], "NONE");  // empty is written as NONE
  EXPECT_EQ(b.function_type, a.function_type);
  EXPECT_EQ(b.function_id, a.function_id);
  EXPECT_EQ(b.version_number, a.version_number);
  EXPECT_EQ(b.response_entity, a.response_entity);
  EXPECT_EQ(b.response_node, a.response_node);
  EXPECT_EQ(b.response_direction, a.response_direction);
  EXPECT_EQ(b.reference_entity, a.reference_entity);
  EXPECT_EQ(b.reference_node, a.reference_node);
  EXPECT_EQ(b.reference_direction, a.reference_direction);
  EXPECT_EQ(b.ordinate_data_type, a.ordinate_data_type);
  EXPECT_EQ(b.even_spacing, a.even_spacing);
  EXPECT_EQ(b.abscissa_start, a.abscissa_start);
  EXPECT_EQ(b.abscissa_increment, a.abscissa_increment);
  EXPECT_EQ(b.z_axis_value, a.z_axis_value);
  for (auto [x, y] : {std::pair{&a.abscissa, &b.abscissa}, std::pair{&a.ordinate, &b.ordinate},
                      std::pair{&a.denominator, &b.denominator}}) {
    EXPECT_EQ(y->spec_data_type, x->spec_data_type);
    EXPECT_EQ(y->length_exponent, x->length_exponent);
    EXPECT_EQ(y->force_exponent, x->force_exponent);
    EXPECT_EQ(y->label, x->label);
    EXPECT_EQ(y->units_label, x->units_label);
  }
  EXPECT_EQ(b.z_axis.label, "NONE");
  EXPECT_EQ(b.abscissa_values, a.abscissa_values);  // exactly representable abscissas
  ASSERT_EQ(b.values.size(), a.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (rel_tol == 0.0) {
      ASSERT_EQ(b.values[i], a.values[i]) << i;
    } else {
      ASSERT_NEAR(b.values[i].real(), a.values[i].real(), rel_tol * std::abs(a.values[i].real()))
          << i;
      ASSERT_NEAR(b.values[i].imag(), a.values[i].imag(), rel_tol * std::abs(a.values[i].imag()))
          << i;
    }
  }
}

TEST(Uff58, RoundTripEveryOrdinateTypeAndSpacing) {
  TempDir dir;
  std::vector<UffFunction> functions;
  int salt = 0;
  for (int type : {2, 4, 5, 6}) {
    for (bool even : {true, false}) {
      // Point counts that leave a partial last line in every layout.
      functions.push_back(make_function(type, even, 37 + static_cast<std::size_t>(salt), salt));
      ++salt;
    }
  }
  for (bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "58b" : "58");
    const fs::path path = dir / (binary ? "all.bin.uff" : "all.uff");
    const auto written = write_uff58(path, functions, binary);
    ASSERT_TRUE(written) << written.error().to_string();
    ASSERT_TRUE(looks_like_uff(path));
    const auto back = read_uff58(path);
    ASSERT_TRUE(back) << back.error().to_string();
    ASSERT_EQ(back->size(), functions.size());
    for (std::size_t k = 0; k < functions.size(); ++k) {
      SCOPED_TRACE("function " + std::to_string(k + 1) + " type " +
                   std::to_string(functions[k].ordinate_data_type) +
                   (functions[k].even_spacing ? " even" : " uneven"));
      EXPECT_EQ((*back)[k].binary, binary);
      EXPECT_EQ((*back)[k].index, k + 1);
      // Binary is exact; ASCII keeps 13-14 (double) or 6-7 (single) significant digits.
      const double tol = binary ? 0.0 : functions[k].is_double_precision() ? 5e-13 : 5e-6;
      expect_same(functions[k], (*back)[k], tol);
    }
  }
}

TEST(Uff58, AsciiLayoutFollowsTheStandardWidths) {
  TempDir dir;
  const std::vector<UffFunction> functions = {make_function(6, false, 3, 1),
                                              make_function(2, true, 7, 2)};
  ASSERT_TRUE(write_uff58(dir / "w.uff", functions, false));
  std::istringstream in(read_bytes(dir / "w.uff"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 17u + 16u);
  EXPECT_EQ(lines[0], "    -1");
  EXPECT_EQ(lines[1], "    58");
  EXPECT_EQ(lines[2].size(), 80u);
  // Record 6: 2(I5,I10),2(1X,10A1,I10,I4).
  EXPECT_EQ(lines[7],
            "    4        12    3         0 Pt 1             102  -3 HAMMER             7   2");
  // Record 7: 3I10,3E13.5 (7 significant digits fit for positive values).
  EXPECT_EQ(lines[8].substr(0, 30), "         6         3         0");
  EXPECT_EQ(lines[8].size(), 69u);
  // Record 8: I10,3I5,2(1X,20A1).
  EXPECT_EQ(lines[9], "        18    0    0    0 Frequency            Hz                  ");
  // Case 8 (complex double uneven): E13.5,2E20.12, one point per line.
  EXPECT_EQ(lines[13].size(), 53u);
  EXPECT_EQ(lines[13].substr(0, 13), " 0.000000E+00");
  EXPECT_EQ(lines[14].substr(0, 13), " 6.250000E-02");
  EXPECT_EQ(lines[16], "    -1");
  // Case 1 (real single even): 6E13.5, 7 values -> 6 + 1.
  EXPECT_EQ(lines[30].size(), 78u);
  EXPECT_EQ(lines[31].size(), 13u);
  EXPECT_EQ(lines[32], "    -1");
}

TEST(Uff58, BinaryLayoutFollowsThe58bDefinition) {
  TempDir dir;
  const UffFunction f = make_function(6, false, 5, 3);
  ASSERT_TRUE(write_uff58(dir / "b.uff", std::span(&f, 1), true));
  const std::string bytes = read_bytes(dir / "b.uff");
  // 5 uneven complex-double points: 4-byte abscissa + 2 x 8 bytes each.
  const std::string header =
      "    -1\n    58b     1     2          11         100     0     0           0           0\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  std::size_t data_begin = 0;
  for (int k = 0; k < 13; ++k) data_begin = bytes.find('\n', data_begin) + 1;
  EXPECT_EQ(bytes.size() - data_begin, 100u + 7u);
  EXPECT_EQ(bytes.substr(bytes.size() - 7), "    -1\n");
  // The first point: 4-byte float abscissa 0, then the real part as a little-endian double.
  float x0 = 1;
  std::memcpy(&x0, bytes.data() + data_begin, 4);
  double re0 = 0;
  std::memcpy(&re0, bytes.data() + data_begin + 4, 8);
  if constexpr (std::endian::native == std::endian::little) {
    EXPECT_EQ(x0, 0.0f);
    EXPECT_EQ(re0, f.values[0].real());
  }
}

TEST(Uff58, WriteReplacesAtomicallyAndNeverLeavesAPartialFile) {
  TempDir dir;
  const fs::path target = dir / "keep.uff";
  const UffFunction good = make_function(4, true, 10, 0);
  ASSERT_TRUE(write_uff58(target, std::span(&good, 1), false));
  const std::string before = read_bytes(target);

  // An invalid second function: nothing is written, the old file stays.
  std::vector<UffFunction> bad = {good, good};
  bad[1].ordinate_data_type = 3;
  auto r = write_uff58(target, bad, false);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("function 2"), std::string::npos);
  EXPECT_EQ(read_bytes(target), before);

  bad[1] = good;
  bad[1].values[4] = {1.0, 0.5};  // imaginary part in a real type
  EXPECT_FALSE(write_uff58(target, bad, true));
  bad[1] = good;
  bad[1].values[2] = {std::nan(""), 0.0};
  EXPECT_FALSE(write_uff58(target, bad, false));
  bad[1] = good;
  bad[1].response_entity = "longer than ten";
  EXPECT_FALSE(write_uff58(target, bad, false));
  bad[1] = good;
  bad[1].ordinate.label = "two\nlines";
  EXPECT_FALSE(write_uff58(target, bad, false));
  bad[1] = good;
  bad[1].even_spacing = false;  // no abscissa values
  EXPECT_FALSE(write_uff58(target, bad, false));
  bad[1] = make_function(2, true, 4, 0);
  bad[1].values[1] = {1e39, 0.0};  // beyond float
  EXPECT_FALSE(write_uff58(target, bad, true));
  EXPECT_FALSE(write_uff58(target, std::span<const UffFunction>(), false));
  EXPECT_EQ(read_bytes(target), before);

  // A directory that does not exist: kIo, nothing created.
  r = write_uff58(dir / "missing" / "x.uff", std::span(&good, 1), false);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  // The target is a directory.
  fs::create_directory(dir / "sub");
  EXPECT_FALSE(write_uff58(dir / "sub", std::span(&good, 1), false));

  // Overwriting works and leaves no temporary file behind.
  const UffFunction other = make_function(5, true, 3, 1);
  ASSERT_TRUE(write_uff58(target, std::span(&other, 1), true));
  EXPECT_NE(read_bytes(target), before);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 2u);  // keep.uff and sub
}

// ------------------------------------------------------------------------------------------------
// Variants written by other software

std::string header_records(int type, long long points, bool even, const char* x0 = "0.00000E+00",
                           const char* dx = "1.00000E+00") {
  std::string s =
      "NONE\nNONE\nNONE\nNONE\nNONE\n"
      "    1         0    0         0 1+Z                1   3 NONE               0   0\n";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%10d%10lld%10d%13s%13s%13s\n", type, points, even ? 1 : 0, x0, dx,
                "0.00000E+00");
  s += buf;
  s += "        17    0    0    0 Time                 s                   \n"
       "        12    0    0    0 Acceleration         m/s2                \n"
       "         0    0    0    0 NONE                 NONE                \n"
       "         0    0    0    0 NONE                 NONE                \n";
  return s;
}

template <class T>
void append_binary(std::string& out, T v, bool big) {
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  U u = std::bit_cast<U>(v);
  if (big != (std::endian::native == std::endian::big)) u = std::byteswap(u);
  char b[sizeof(U)];
  std::memcpy(b, &u, sizeof(U));
  out.append(b, sizeof(U));
}

std::string binary_header(int order, long long bytes, int fp = 2, int lines = 11) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "    58b%6d%6d%12d%12lld%6d%6d%12d%12d\n", order, fp, lines, bytes,
                0, 0, 0, 0);
  return buf;
}

TEST(Uff58, BigEndianSinglePrecisionTimeResponseWithNewlineBeforeTerminator) {
  TempDir dir;
  // Like the MPS file of pyuff issue 61: real single, time abscissa, "\n    -1" after the data.
  std::string file = "    -1\n" + binary_header(2, 6 * 4) +
                     header_records(2, 6, true, "0.00000E+00", "3.12500E-04");
  for (int i = 0; i < 6; ++i) append_binary(file, static_cast<float>(0.5 * i - 1.0), true);
  file += "\n    -1\n";
  write_bytes(dir / "be.uff", file);
  const auto f = read_uff58(dir / "be.uff");
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_EQ(f->size(), 1u);
  const UffFunction& g = f->front();
  EXPECT_TRUE(g.binary);
  EXPECT_EQ(g.function_type, kUffTimeResponse);
  EXPECT_EQ(g.response_entity, "1+Z");
  EXPECT_EQ(g.response_direction, 3);
  ASSERT_EQ(g.size(), 6u);
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(g.values[static_cast<std::size_t>(i)], std::complex<double>(0.5 * i - 1.0, 0.0));
  const auto t = to_time_record(g, "be.uff");
  ASSERT_TRUE(t) << t.error().to_string();
  EXPECT_EQ(t->channels.size(), 1u);
  EXPECT_EQ(t->channels[0].name, "block 1 (resp 1:+3)");
  EXPECT_EQ(t->channels[0].values[2], 0.0);
  EXPECT_DOUBLE_EQ(t->sample_rate_hz, 3200.0);
  EXPECT_DOUBLE_EQ(t->time_s[5], 5 * 3.125e-4);
  EXPECT_TRUE(t->time_from_sample_rate);
  // A time response is not an FRF.
  const auto frf = to_frf_record(g, "be.uff");
  ASSERT_FALSE(frf);
  EXPECT_EQ(frf.error().line, 1u);
}

TEST(Uff58, BinaryWithEightByteUnevenAbscissaAndWrongComplexByteCount) {
  TempDir dir;
  // (a) uneven real double with 8-byte abscissas, byte count consistent with that layout.
  std::string file = "    -1\n" + binary_header(1, 3 * 16) + header_records(4, 3, false);
  for (int i = 0; i < 3; ++i) {
    append_binary(file, 0.1 * (i + 1), false);  // not representable as float: must stay double
    append_binary(file, -2.0 * i, false);
  }
  file += "    -1\n";
  // (b) complex double even, byte count as pyuff writes it (points x 8, half the data).
  file += "    -1\n" + binary_header(1, 4 * 8) + header_records(6, 4, true);
  for (int i = 0; i < 4; ++i) {
    append_binary(file, 1.0 + i, false);
    append_binary(file, -1.0 - i, false);
  }
  file += "    -1\n";
  write_bytes(dir / "pyuff.uff", file);
  const auto f = read_uff58(dir / "pyuff.uff");
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_EQ(f->size(), 2u);
  EXPECT_EQ((*f)[0].abscissa_values, (std::vector<double>{0.1, 0.2, 0.30000000000000004}));
  EXPECT_EQ((*f)[0].values[2], std::complex<double>(-4.0, 0.0));
  ASSERT_EQ((*f)[1].size(), 4u);
  EXPECT_EQ((*f)[1].values[3], std::complex<double>(4.0, -4.0));
  EXPECT_EQ((*f)[1].line, 1u + 2u + 11u + 1u);  // binary data without a line feed in it
}

TEST(Uff58, CrlfBinaryHeaderAndAForeignBinaryDatasetToSkip) {
  TempDir dir;
  // A binary dataset of another number: 2 ASCII lines, then 5 bytes (one a line feed).
  std::string file =
      "    -1\r\n  2414b     1     2           2           5     0     0           0           "
      "0\r\n"
      "first\r\nsecond\r\n" +
      std::string("a\nb\0c", 5) + "    -1\r\n";
  // A 58b block with CRLF header lines: the data start after the LF of record 11.
  std::string header = header_records(5, 2, true);
  std::string crlf;
  for (char c : header) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  std::string id_line = binary_header(1, 16);
  id_line.insert(id_line.size() - 1, "\r");
  file += "    -1\r\n" + id_line + crlf;
  for (float v : {1.5f, -2.5f, 3.25f, 0.0f}) append_binary(file, v, false);
  file += "    -1\r\n";
  write_bytes(dir / "crlf.uff", file);
  const auto f = read_uff58(dir / "crlf.uff");
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_EQ(f->size(), 1u);
  EXPECT_EQ(f->front().line, 7u);  // 2414b: lines 1-4, data on 5-6 (one LF inside), -1 on 6
  EXPECT_EQ(f->front().values, (std::vector<std::complex<double>>{{1.5, -2.5}, {3.25, 0.0}}));
  EXPECT_EQ(f->front().ordinate.units_label, "m/s2");
}

TEST(Uff58, ToleratesLooseAsciiLayoutsAndSkipsOtherDatasets) {
  TempDir dir;
  std::string file =
      // A dataset 151 header to skip.
      "    -1\n   151\nmodel\nNONE\nNONE\n    -1\n"
      // Real double uneven with the abscissa written as E20.12 (pyuff issue 31), D exponents,
      // blank lines, trailing blanks.
      "    -1\n    58\nv2\nrun\n20-07-24T07:23:45Z\nch\nNONE\n"
      "    0         0    0         0 Channel_11         0   0 NONE               0   0\n"
      "         4         2         0  0.00000E+00  0.00000E+00  0.00000E+00\n"
      "        17    0    0    0 Time                 s                   \n"
      "         1    0    0    0 NacXdir.ISOA-21[0.1- m/s2                \n"
      "         0    0    0    0 NONE                 NONE                \n"
      "         0    0    0    0 NONE                 NONE                \n"
      "  0.000000000000E+00  5.460279062390D-02   \n"
      "\n"
      "  1.000000000000E-03 -1.25-100\n"
      "    -1\n"
      // Complex single uneven, the last line padded with zeros (pyuff issue 22), fields touching.
      "    -1\n    58\nDemo\nDemo_file.unv\n16-May-2019 14:00:01\nSINE(X)\nNONE\n"
      "    4         0    0         0 de0              0   2 NONE               0   0\n"
      "         5         3         0  0.00000e+00  0.00000e+00  0.00000e+00\n"
      "        18    0    0    0                      Hz\n"
      "        12    0    0    0                      g\n"
      "         0    0    0    0 NONE                 NONE\n"
      "         0    0    0    0 NONE                 NONE\n"
      "  5.00000e+00  9.93003e-01 -1.08420e-19  5.03501e+00  1.00135e+00-1.00000e+00\n"
      "  1.00000e+02  8.03837e-01  0.00000e+00  0.00000e+00  0.00000e+00  0.00000e+00\n"
      "    -1\n";
  write_bytes(dir / "loose.unv", file);
  const auto f = read_uff58(dir / "loose.unv");
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_EQ(f->size(), 2u);
  const UffFunction& a = (*f)[0];
  EXPECT_EQ(a.line, 7u);
  EXPECT_EQ(a.index, 1u);
  EXPECT_EQ(a.response_entity, "Channel_11");
  EXPECT_EQ(a.ordinate.label, "NacXdir.ISOA-21[0.1-");
  EXPECT_EQ(a.ordinate.units_label, "m/s2");
  EXPECT_EQ(a.abscissa_values, (std::vector<double>{0.0, 1e-3}));
  EXPECT_EQ(a.values[0].real(), 5.460279062390e-02);
  EXPECT_EQ(a.values[1].real(), -1.25e-100);
  const UffFunction& b = (*f)[1];
  EXPECT_EQ(b.line, 24u);
  EXPECT_EQ(b.response_entity, "de0");  // record 6 not in the standard columns
  EXPECT_EQ(b.response_direction, 2);
  EXPECT_EQ(b.abscissa.units_label, "Hz");
  EXPECT_EQ(b.abscissa.label, "");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.abscissa_values, (std::vector<double>{5.0, 5.03501, 100.0}));
  EXPECT_EQ(b.values[1], std::complex<double>(1.00135, -1.0));
  EXPECT_EQ(b.values[2], std::complex<double>(0.803837, 0.0));
  const auto frf = to_frf_record(b, "loose.unv");
  ASSERT_TRUE(frf) << frf.error().to_string();
  EXPECT_EQ(frf->name, "block 2 (resp 0:+2)");
  EXPECT_EQ(frf->frequency_hz, b.abscissa_values);
}

TEST(Uff58, FrfConversionChecksAndUnits) {
  UffFunction f = make_function(5, true, 4, 0);
  f.index = 3;
  f.line = 40;
  f.abscissa.units_label = "rad/s";
  f.abscissa_start = 0.0;
  f.abscissa_increment = 2 * std::numbers::pi;
  auto frf = to_frf_record(f, "x.uff");
  ASSERT_TRUE(frf) << frf.error().to_string();
  EXPECT_NEAR(frf->frequency_hz[3], 3.0, 1e-12);
  EXPECT_EQ(frf->name, "block 3 (ref 7:+2, resp 101:-3)");
  f.abscissa.units_label = "Hz";
  f.values[2] = {std::numeric_limits<double>::infinity(), 0.0};
  frf = to_frf_record(f, "x.uff");
  ASSERT_FALSE(frf);
  EXPECT_EQ(frf.error().line, 40u);
  EXPECT_EQ(frf.error().file, "x.uff");
  EXPECT_NE(frf.error().message.find("point 3"), std::string::npos);
  f = make_function(4, false, 4, 0);
  f.abscissa_values[2] = f.abscissa_values[1];
  EXPECT_FALSE(to_frf_record(f, "x.uff"));
  f = make_function(4, true, 4, 0);
  f.function_type = kUffCoherence;
  EXPECT_FALSE(to_frf_record(f, "x.uff"));
  f = make_function(4, true, 4, 0);
  f.abscissa.spec_data_type = kUffSpecTime;
  EXPECT_FALSE(to_frf_record(f, "x.uff"));
  f = make_function(4, true, 4, 0);
  frf = to_frf_record(f, "x.uff");
  ASSERT_TRUE(frf);
  EXPECT_FALSE(frf->has_phase);  // real ordinate
}

TEST(Uff58, TimeConversionChecks) {
  UffFunction f = make_function(4, true, 8, 0);
  f.function_type = kUffTimeResponse;
  f.abscissa = {kUffSpecTime, 0, 0, 0, "Time", "ms"};
  f.abscissa_start = 10.0;
  f.abscissa_increment = 0.5;
  f.reference_node = 0;
  f.reference_direction = 0;
  auto t = to_time_record(f, "t.uff");
  ASSERT_TRUE(t) << t.error().to_string();
  EXPECT_DOUBLE_EQ(t->sample_rate_hz, 2000.0);
  EXPECT_DOUBLE_EQ(t->time_s[0], 0.01);
  EXPECT_DOUBLE_EQ(t->time_s[7], 0.0135);
  EXPECT_EQ(t->channels[0].values[3], f.values[3].real());
  f.ordinate_data_type = 6;
  EXPECT_FALSE(to_time_record(f, "t.uff"));  // complex
  f.ordinate_data_type = 4;
  f.even_spacing = false;
  f.abscissa_values.assign(8, 0.0);
  EXPECT_FALSE(to_time_record(f, "t.uff"));  // uneven
  f.even_spacing = true;
  f.abscissa_increment = 0.0;
  EXPECT_FALSE(to_time_record(f, "t.uff"));  // no increment
}

// ------------------------------------------------------------------------------------------------
// Malformed inputs: each error names the file and the line.

struct Failure {
  ErrorCode code;
  std::size_t line;
  std::size_t column;
  std::string message;
};

Failure read_failure(const std::string& content) {
  TempDir dir;
  const fs::path path = dir / "bad.uff";
  write_bytes(path, content);
  const auto r = read_uff58(path);
  EXPECT_FALSE(r) << "accepted: " << content.substr(0, 200);
  if (r) return {};
  EXPECT_EQ(r.error().file, path.string());
  return {r.error().code, r.error().line, r.error().column, r.error().message};
}

// A well-formed ASCII block of 3 real-double even points: lines 1-2, 3-13 header, 14 data, 15 end.
std::string good_block(
    const std::string& record7 =
        "         4         3         1  0.00000E+00  1.00000E+00  0.00000E+00",
    const std::string& data = "  1.000000000000E+00  2.000000000000E+00  3.000000000000E+00\n") {
  return "    -1\n    58\nNONE\nNONE\nNONE\nNONE\nNONE\n"
         "    4         0    0         0 NONE               1   1 NONE               2   1\n" +
         record7 + "\n" +
         "        18    0    0    0 NONE                 NONE                \n"
         "        12    0    0    0 NONE                 NONE                \n"
         "        13    0    0    0 NONE                 NONE                \n"
         "         0    0    0    0 NONE                 NONE                \n" +
         data + "    -1\n";
}

TEST(Uff58Errors, GoodBlockIsGood) {
  TempDir dir;
  write_bytes(dir / "good.uff", good_block() + good_block());
  const auto r = read_uff58(dir / "good.uff");
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].line, 16u);
}

TEST(Uff58Errors, TruncatedBlocks) {
  const std::string block = good_block();
  // The file ends inside the header (after record 6 = line 8).
  std::string cut = block.substr(0, block.find("         4         3"));
  Failure f = read_failure(cut);
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 9u);
  EXPECT_NE(f.message.find("truncated"), std::string::npos) << f.message;
  // The block ends with -1 inside its header.
  f = read_failure(cut + "    -1\n");
  EXPECT_EQ(f.line, 9u);
  EXPECT_NE(f.message.find("truncated"), std::string::npos) << f.message;
  // The file ends inside the data.
  cut = block.substr(0, block.find("  3.000000000000E+00"));
  f = read_failure(cut);
  EXPECT_EQ(f.line, 15u);
  EXPECT_NE(f.message.find("truncated"), std::string::npos) << f.message;
  // The file ends right after the opening -1.
  f = read_failure("    -1\n");
  EXPECT_EQ(f.line, 2u);
}

TEST(Uff58Errors, MissingTerminator) {
  const std::string block = good_block();
  const std::string without_end = block.substr(0, block.size() - 7);
  // At the end of the file.
  Failure f = read_failure(without_end);
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 15u);
  EXPECT_NE(f.message.find("'-1' terminator"), std::string::npos) << f.message;
  // Followed by the next dataset: its opening -1 (line 15) is taken as the end.
  f = read_failure(without_end + good_block());
  EXPECT_EQ(f.line, 15u);
  EXPECT_NE(f.message.find("'-1' terminator"), std::string::npos) << f.message;
  // A skipped dataset without its end.
  f = read_failure(block + "    -1\n  2411\n         1         0\n");
  EXPECT_EQ(f.line, 19u);
  EXPECT_NE(f.message.find("dataset 2411"), std::string::npos) << f.message;
}

TEST(Uff58Errors, HeaderRecordsThatDoNotParse) {
  // Record 7 (line 9), field 2.
  Failure f = read_failure(
      good_block("         4       abc         1  0.00000E+00  1.00000E+00  0.00000E+00"));
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 9u);
  EXPECT_EQ(f.column, 11u);
  EXPECT_NE(f.message.find("number of points"), std::string::npos) << f.message;
  // Record 7 field 5, not a number.
  f = read_failure(
      good_block("         4         3         1  0.00000E+00  1.0000xE+00  0.00000E+00"));
  EXPECT_EQ(f.line, 9u);
  EXPECT_EQ(f.column, 44u);
  // Record 6 (line 8), direction.
  std::string block = good_block();
  const std::string r6 =
      "    4         0    0         0 NONE               1   1 NONE               2   1";
  block.replace(block.find(r6), r6.size(),
                "    4         0    0         0 NONE               1   x NONE               2   1");
  f = read_failure(block);
  EXPECT_EQ(f.line, 8u);
  EXPECT_EQ(f.column, 52u);
  EXPECT_NE(f.message.find("response direction"), std::string::npos) << f.message;
  // Record 9 (line 11).
  block = good_block();
  block.replace(block.find("        12    0"), 15, "        12   zz");
  f = read_failure(block);
  EXPECT_EQ(f.line, 11u);
  EXPECT_EQ(f.column, 11u);
  // A dataset number that is not one.
  f = read_failure("    -1\n  58x\n");
  EXPECT_EQ(f.line, 2u);
  // Spacing 2.
  f = read_failure(
      good_block("         4         3         2  0.00000E+00  1.00000E+00  0.00000E+00"));
  EXPECT_EQ(f.line, 9u);
  EXPECT_EQ(f.column, 21u);
}

TEST(Uff58Errors, PointCountThatDoesNotMatchTheData) {
  // Too few values: the error is at the terminator (line 15).
  Failure f = read_failure(
      good_block("         4         4         1  0.00000E+00  1.00000E+00  0.00000E+00"));
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 15u);
  EXPECT_NE(f.message.find("declares 4 points"), std::string::npos) << f.message;
  // Too many: the first value too many (line 15, column 1) - not a zero padding the last line.
  f = read_failure(
      good_block("         4         2         1  0.00000E+00  1.00000E+00  0.00000E+00",
                 "  1.000000000000E+00  2.000000000000E+00\n  3.000000000000E+00\n"));
  EXPECT_EQ(f.line, 15u);
  EXPECT_EQ(f.column, 3u);
  EXPECT_NE(f.message.find("holds more"), std::string::npos) << f.message;
  // A non-zero extra value on the last line.
  f = read_failure(
      good_block("         4         2         1  0.00000E+00  1.00000E+00  0.00000E+00"));
  EXPECT_EQ(f.line, 14u);
  EXPECT_EQ(f.column, 43u);
  // A corrupt huge count does not allocate: it is checked against the file size.
  f = read_failure(
      good_block("         4 999999999         1  0.00000E+00  1.00000E+00  0.00000E+00"));
  EXPECT_EQ(f.line, 9u);
  // Binary: the byte count contradicts record 7 and no terminator fits either.
  std::string file = "    -1\n" + binary_header(1, 40) + header_records(4, 4, true);
  for (int i = 0; i < 5; ++i) append_binary(file, 1.0 * i, false);
  file += "    -1\n";
  f = read_failure(file);
  EXPECT_EQ(f.line, 9u);
  EXPECT_NE(f.message.find("declares 40 bytes"), std::string::npos) << f.message;
  // A non-number in the data.
  f = read_failure(
      good_block("         4         3         1  0.00000E+00  1.00000E+00  0.00000E+00",
                 "  1.000000000000E+00  2.00000000000?E+00  3.000000000000E+00\n"));
  EXPECT_EQ(f.line, 14u);
  EXPECT_EQ(f.column, 23u);
}

TEST(Uff58Errors, UnsupportedOrdinateTypeAndBinaryFormats) {
  Failure f = read_failure(
      good_block("         3         3         1  0.00000E+00  1.00000E+00  0.00000E+00"));
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 9u);
  EXPECT_EQ(f.column, 1u);
  EXPECT_NE(f.message.find("unsupported ordinate data type 3"), std::string::npos) << f.message;
  // IBM floating point.
  std::string file = "    -1\n" + binary_header(2, 8, 3) + header_records(2, 2, true);
  file += std::string(8, '\0') + "    -1\n";
  f = read_failure(file);
  EXPECT_EQ(f.line, 2u);
  EXPECT_NE(f.message.find("floating-point format 3"), std::string::npos) << f.message;
  // Byte order 3.
  f = read_failure("    -1\n" + binary_header(3, 8) + header_records(2, 2, true));
  EXPECT_EQ(f.line, 2u);
  // 12 ASCII lines.
  f = read_failure("    -1\n" + binary_header(1, 8, 2, 12) + header_records(2, 2, true));
  EXPECT_EQ(f.line, 2u);
}

TEST(Uff58Errors, BinaryByteCountPastTheEndOfTheFile) {
  std::string file = "    -1\n" + binary_header(1, 800) + header_records(4, 100, true);
  for (int i = 0; i < 10; ++i) append_binary(file, 1.0 * i, false);
  file += "    -1\n";
  Failure f = read_failure(file);
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 2u);
  EXPECT_NE(f.message.find("past the end"), std::string::npos) << f.message;
  // A huge corrupt count, no allocation.
  f = read_failure("    -1\n" + binary_header(1, 80000000000LL) +
                   header_records(4, 999999999, true) + "    -1\n");
  EXPECT_EQ(f.line, 2u);
  // Right size but no terminator after the data (line count includes LF bytes in the data).
  file = "    -1\n" + binary_header(1, 16) + header_records(4, 2, true);
  append_binary(file, 1.0, false);
  append_binary(file, 2.0, false);
  file += "garbage\n";
  f = read_failure(file);
  EXPECT_EQ(f.line, 14u);
  EXPECT_NE(f.message.find("'-1' terminator"), std::string::npos) << f.message;
}

TEST(Uff58Errors, NoDataset58AndNotAUniversalFile) {
  Failure f = read_failure("    -1\n   151\nmodel\n    -1\n    -1\n   164\n    1 SI\n    -1\n");
  EXPECT_EQ(f.code, ErrorCode::kMalformedInput);
  EXPECT_EQ(f.line, 0u);
  EXPECT_NE(f.message.find("no dataset 58"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("151, 164"), std::string::npos) << f.message;
  f = read_failure("");
  EXPECT_NE(f.message.find("no dataset 58"), std::string::npos) << f.message;
  f = read_failure("freq_Hz,H_re,H_im\n0,1,2\n");
  EXPECT_EQ(f.line, 1u);
  EXPECT_NE(f.message.find("not a universal file"), std::string::npos) << f.message;
  // Stray text between datasets.
  f = read_failure(good_block() + "\n  hello\n" + good_block());
  EXPECT_EQ(f.line, 17u);
  // Missing file, directory.
  TempDir dir;
  auto r = read_uff58(dir / "nope.uff");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
  r = read_uff58(dir.path());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
}

TEST(Uff58Errors, TruncatedOrCorruptedRealFileNeverCrashes) {
  const std::string text = read_bytes(kUffFile);
  const auto whole = parse_uff58(text, "x");
  ASSERT_TRUE(whole);
  std::size_t accepted = 0;
  for (std::size_t cut = 0; cut < text.size(); cut += 1009) {
    const auto r = parse_uff58(std::string_view(text).substr(0, cut), "x");
    if (r) {
      ++accepted;
      EXPECT_LT(r->size(), 3u);
    } else {
      EXPECT_EQ(r.error().code, ErrorCode::kMalformedInput);
    }
  }
  EXPECT_LE(accepted, 3u);  // only cuts that fall between blocks
  std::string corrupt = text;
  std::uint32_t state = 12345;
  for (int k = 0; k < 200; ++k) {
    state = state * 1664525u + 1013904223u;
    corrupt[state % corrupt.size()] = static_cast<char>(state >> 24);
    const auto r = parse_uff58(corrupt, "x");
    if (!r) {
      EXPECT_FALSE(r.error().message.empty());
    }
  }
}

}  // namespace
}  // namespace sdofid
