// Seeded generator of the fuzz harnesses' seed corpora (tests/fuzz/README.md):
//   build/tests/fuzz/sdofid-fuzz-corpus SAMPLE_RECORDS_DIR SHARED_CASES_DIR OUT_DIR
// writes OUT_DIR/<harness>/<name> for every harness of harness.hpp from the sample records,
// the shared test records (when the directory exists) and variants of them in the dialects
// the loaders accept (decimal comma, tab, blanks, CRLF, BOM, comments, units; UFF 58 and 58b,
// single and double precision, even and uneven spacing; LabVIEW .lvm layouts; MAT-files v5 and v7.3). Records are cut to a few hundred
// lines: short inputs make many executions a second. The output is deterministic.
#include <sndfile.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/harness.hpp"
#include "io/lvm_writer.hpp"
#include "io/mat_writer.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/uff.hpp"

namespace fs = std::filesystem;
using sdofid::fuzz::ApiEntry;
using sdofid::fuzz::ApiInput;

namespace {

// Lines kept of a record: enough for the pipeline to find a decay or a peak, short enough for
// a few hundred executions a second of the loaders.
constexpr std::size_t kSeedLines = 200;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string head_lines(const std::string& text, std::size_t lines) {
  std::size_t pos = 0;
  for (std::size_t i = 0; i < lines && pos != std::string::npos; ++i) {
    pos = text.find('\n', pos);
    if (pos != std::string::npos) ++pos;
  }
  return pos == std::string::npos ? text : text.substr(0, pos);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size())
    s.replace(at, from.size(), to);
  return s;
}

class Writer {
 public:
  explicit Writer(fs::path out) : out_(std::move(out)) {}
  void put(const std::string& harness, const std::string& name, const std::string& bytes) {
    fs::create_directories(out_ / harness);
    std::ofstream(out_ / harness / name, std::ios::binary) << bytes;
    ++count_;
  }
  [[nodiscard]] std::size_t count() const { return count_; }

 private:
  fs::path out_;
  std::size_t count_ = 0;
};

// Dialect variants of a comma-separated table with a header.
void csv_variants(Writer& w, const std::string& stem, const std::string& text) {
  w.put("csv", stem + ".csv", text);
  w.put("csv", stem + "_semicolon_decimal_comma.csv",
        replace_all(replace_all(text, ",", ";"), ".", ","));
  w.put("csv", stem + "_tab.csv", replace_all(text, ",", "\t"));
  w.put("csv", stem + "_blanks.csv", replace_all(text, ",", "   "));
  w.put("csv", stem + "_crlf_bom_comments.csv",
        "\xEF\xBB\xBF# exported by a DAQ\r\n# fs: see time column\r\n" +
            replace_all(text, "\n", "\r\n"));
  const std::size_t eol = text.find('\n');
  if (eol != std::string::npos) {
    w.put("csv", stem + "_no_header.csv", text.substr(eol + 1));
    w.put("csv", stem + "_quoted_header.csv",
          "\"" + replace_all(text.substr(0, eol), ",", "\",\"") + "\"" + text.substr(eol));
  }
}

sdofid::Expected<sdofid::Table> table_of(const std::string& text) {
  return sdofid::parse_csv(text, "seed");
}

// UFF seeds: FRFs and a time response written by write_uff58, ASCII and binary.
void uff_seeds(Writer& w, const fs::path& samples, const fs::path& tmp) {
  using sdofid::UffFunction;
  std::vector<std::pair<std::string, std::vector<UffFunction>>> files;
  const auto frf = table_of(head_lines(read_all(samples / "frf_accelerance_reim.csv"), 120));
  const auto decay = table_of(head_lines(read_all(samples / "decay_light.csv"), 300));
  if (frf && frf->columns.size() >= 3) {
    UffFunction f;
    f.function_type = sdofid::kUffFrequencyResponse;
    f.abscissa.spec_data_type = sdofid::kUffSpecFrequency;
    f.abscissa_start = frf->columns[0].front();
    f.abscissa_increment = frf->columns[0][1] - frf->columns[0][0];
    for (std::size_t i = 0; i < frf->rows(); ++i)
      f.values.emplace_back(frf->columns[1][i], frf->columns[2][i]);
    f.response_node = 1, f.response_direction = 3, f.reference_node = 2, f.reference_direction = 3;
    files.push_back({"frf_complex_double", {f}});
    UffFunction single = f;
    single.ordinate_data_type = 5;
    files.push_back({"frf_complex_single", {single}});
    UffFunction uneven = f;
    uneven.even_spacing = false;
    uneven.abscissa_values = frf->columns[0];
    uneven.abscissa_start = uneven.abscissa_increment = 0.0;
    files.push_back({"frf_uneven", {uneven}});
    UffFunction khz = f;
    khz.abscissa.units_label = "kHz";
    khz.abscissa_start /= 1e3, khz.abscissa_increment /= 1e3;
    files.push_back({"frf_khz_two_blocks", {khz, single}});
  }
  if (decay && decay->columns.size() >= 2) {
    UffFunction t;
    t.function_type = sdofid::kUffTimeResponse;
    t.ordinate_data_type = 2;
    t.abscissa.spec_data_type = sdofid::kUffSpecTime;
    t.abscissa_increment = decay->columns[0][1] - decay->columns[0][0];
    for (double v : decay->columns[1]) t.values.emplace_back(v, 0.0);
    files.push_back({"time_real_single", {t}});
    UffFunction ms = t;
    ms.ordinate_data_type = 4;
    ms.abscissa.units_label = "ms";
    ms.abscissa_increment *= 1e3;
    files.push_back({"time_real_double_ms", {ms}});
  }
  for (const auto& [name, functions] : files) {
    for (const bool binary : {false, true}) {
      const fs::path p = tmp / "seed.uff";
      if (sdofid::write_uff58(p, functions, binary)) {
        const std::string bytes = read_all(p);
        const std::string stem = name + (binary ? "_58b" : "_58");
        w.put("uff", stem + ".uff", bytes);
        w.put("file", stem + ".bin", sdofid::fuzz::encode_file_input(1, 0, bytes));
        if (!binary) w.put("plot", stem + ".bin", sdofid::fuzz::encode_file_input(1, 0, bytes));
      }
    }
  }
}

// FRF table seeds: the sample tables and their header variants.
void frf_seeds(Writer& w, const fs::path& samples) {
  const std::string reim = head_lines(read_all(samples / "frf_accelerance_reim.csv"), 120);
  const std::string magph = head_lines(read_all(samples / "frf_receptance.csv"), 120);
  w.put("frf", "reim.csv", reim);
  w.put("frf", "mag_phase_deg.csv", magph);
  const std::size_t eol = magph.find('\n');
  const std::string body = magph.substr(eol);
  w.put("frf", "mag_db_phase.csv", "frequency_hz,H_dB,phase [deg]" + body);
  w.put("frf", "khz_mag_phase.csv", "Frequency [kHz],|H|,arg(H)" + body);
  w.put("frf", "omega_mag.csv", "omega_rad_s,magnitude,phase_deg" + body);
  w.put("frf", "two_frfs_coherence.csv",
        "f,H1_mag,H1_phase,H2_mag,H2_phase,coherence\n0,1,0,2,0,1\n1,1.5,10,2.5,20,0.9\n"
        "2,3,45,3,60,0.95\n3,1.5,80,2,100,1.01\n4,1,90,1.5,170,0.99\n");
  w.put("frf", "magnitude_only.csv",
        "frequency_hz,|H|\n1,1.0\n2,1.2\n3,2.5\n4,9.0\n5,2.5\n6,1.2\n7,0.8\n8,0.5\n");
  w.put("frf", "semicolon_decimal_comma.csv",
        replace_all(replace_all(reim, ",", ";"), ".", ","));
  for (const std::string& name : {std::string("reim.csv"), std::string("mag_phase_deg.csv")}) {
    const std::string& text = name == "reim.csv" ? reim : magph;
    w.put("file", "frf_" + name + ".bin", sdofid::fuzz::encode_file_input(0, 0, text));
    w.put("plot", "frf_" + name + ".bin", sdofid::fuzz::encode_file_input(0, 3, text));
  }
}

std::vector<double> column(const fs::path& file, std::size_t c, std::size_t rows) {
  auto t = table_of(head_lines(read_all(file), rows + 1));
  if (!t || c >= t->columns.size()) return {};
  return t->columns[c];
}

void api_seed(Writer& w, const std::string& name, ApiInput in) {
  w.put("api", name + ".bin", sdofid::fuzz::encode_api_input(in));
}

// In-memory API seeds: each entry with the samples of a sample record.
void api_seeds(Writer& w, const fs::path& samples) {
  const fs::path decay = samples / "decay_light.csv", sweep = samples / "sweep_force_acc.csv";
  const fs::path frf = samples / "frf_accelerance_reim.csv";
  ApiInput in;
  in.sample_rate_hz = 500.0;
  in.arrays = {column(decay, 1, 400)};
  api_seed(w, "decay_rate", in);
  in.options.band = sdofid::Band{5.0, 40.0};
  in.options.mass_kg = 2.0;
  api_seed(w, "decay_rate_band_mass", in);
  in = ApiInput{};
  in.entry = ApiEntry::kDecayStamps;
  in.options.remove_drift = true;
  in.arrays = {column(decay, 0, 400), column(decay, 1, 400)};
  api_seed(w, "decay_stamps_drift", in);
  in = ApiInput{};
  in.entry = ApiEntry::kFrfComplex;
  in.options.model = sdofid::FrfModel::kAccelerance;
  in.arrays = {column(frf, 0, 150), column(frf, 1, 150), column(frf, 2, 150)};
  api_seed(w, "frf_complex_accelerance", in);
  in.entry = ApiEntry::kFrfMagnitude;
  in.coherence = true;
  in.arrays = {column(frf, 0, 150), column(frf, 1, 150),
               std::vector<double>(column(frf, 0, 150).size(), 0.98)};
  api_seed(w, "frf_magnitude_coherence", in);
  in = ApiInput{};
  in.entry = ApiEntry::kSweepRate;
  in.sample_rate_hz = 400.0;
  in.arrays = {column(sweep, 1, 800), column(sweep, 2, 800)};
  api_seed(w, "sweep_rate", in);
  in.entry = ApiEntry::kSweepStamps;
  in.frequency_domain = true;
  in.arrays = {column(sweep, 0, 800), column(sweep, 1, 800), column(sweep, 2, 800)};
  api_seed(w, "sweep_stamps_frequency_domain", in);
}

void time_record_seeds(Writer& w, const fs::path& samples, const fs::path& shared_cases) {
  for (const char* name : {"decay_light", "decay_heavy", "decay_overdamped", "decay_two_channel",
                           "sweep_force_acc"}) {
    const std::string text = head_lines(read_all(samples / (std::string(name) + ".csv")),
                                        kSeedLines);
    csv_variants(w, name, text);
    w.put("file", std::string(name) + ".bin", sdofid::fuzz::encode_file_input(0, 0, text));
    w.put("plot", std::string(name) + ".bin", sdofid::fuzz::encode_file_input(0, 0, text));
  }
  const std::string sweep = head_lines(read_all(samples / "sweep_force_acc.csv"), 800);
  w.put("file", "sweep_frf.bin", sdofid::fuzz::encode_file_input(2, 0, sweep));
  w.put("plot", "sweep_frf.bin", sdofid::fuzz::encode_file_input(2, 0, sweep));
  const std::string decay = head_lines(read_all(samples / "decay_light.csv"), 400);
  std::string values;  // one column, no time: --fs
  for (const double v : column(samples / "decay_light.csv", 1, 400)) values += std::to_string(v) + "\n";
  w.put("file", "one_column_fs.bin", sdofid::fuzz::encode_file_input(4, 0, values));
  w.put("file", "decay_band.bin", sdofid::fuzz::encode_file_input(8, 0, decay));
  if (!fs::is_directory(shared_cases)) return;
  std::vector<fs::path> cases;
  for (const auto& e : fs::directory_iterator(shared_cases))
    if (e.path().extension() == ".csv") cases.push_back(e.path());
  std::sort(cases.begin(), cases.end());
  for (const fs::path& p : cases) {
    const std::string text = head_lines(read_all(p), kSeedLines);
    w.put("csv", "case_" + p.filename().string(), text);
    if (p.filename().string().starts_with("bad_"))
      w.put("file", "case_" + p.stem().string() + ".bin",
            sdofid::fuzz::encode_file_input(0, 0, text));
  }
}

// LabVIEW seeds: the first rows of two sample records in each layout LabVIEW writes (X_Columns
// One/No/Multi, tab or comma, decimal comma, several segments).
void lvm_seeds(Writer& w, const fs::path& samples) {
  using sdofid::test::LvmLayout;
  const std::vector<double> one = column(samples / "decay_light.csv", 1, kSeedLines);
  const std::vector<double> t = column(samples / "sweep_force_acc.csv", 0, kSeedLines);
  const std::vector<double> in = column(samples / "sweep_force_acc.csv", 1, kSeedLines);
  const std::vector<double> out = column(samples / "sweep_force_acc.csv", 2, kSeedLines);
  const std::vector<double> t1 = column(samples / "decay_light.csv", 0, kSeedLines);
  if (one.size() < 2 || t.size() < 2 || in.size() != out.size()) return;
  const double dt1 = t1[1] - t1[0], dt = t[1] - t[0];
  const std::pair<const char*, LvmLayout> layouts[] = {
      {"one_tab", {"One", '\t', '.', 1}}, {"no_x_tab", {"No", '\t', '.', 1}},
      {"multi_comma", {"Multi", ',', '.', 1}}, {"decimal_comma", {"One", '\t', ',', 1}},
      {"three_segments", {"One", '\t', '.', 3}}};
  for (const auto& [name, l] : layouts) {
    w.put("lvm", std::string("decay_") + name + ".lvm",
          sdofid::test::lvm_text({one}, {"Velocity"}, {"mm/s"}, dt1, l));
    w.put("lvm", std::string("sweep_") + name + ".lvm",
          sdofid::test::lvm_text({in, out}, {"Force", "Acceleration"}, {"N", "m/s^2"}, dt, l));
  }
}

// MAT seeds (written with libmatio): a time vector and a signal, a rate and a row vector, a
// struct of them, a two-channel matrix; v5 (compressed) and v7.3 (HDF5).
void mat_seeds(Writer& w, const fs::path& samples, const fs::path& tmp) {
  using namespace sdofid::test;
  const std::vector<double> t = column(samples / "decay_light.csv", 0, kSeedLines);
  const std::vector<double> x = column(samples / "decay_light.csv", 1, kSeedLines);
  if (t.size() < 2 || x.size() != t.size()) return;
  std::vector<double> two(x);
  for (double v : x) two.push_back(-v);
  const std::pair<const char*, std::vector<MatVar>> files[] = {
      {"t_acc", {column_var("t", t), column_var("acc", x)}},
      {"fs_row", {scalar_var("fs", 1.0 / (t[1] - t[0])), row_var("x", x)}},
      {"struct", {struct_var("run", {column_var("time", t), column_var("vel", x)}),
                  MatVar{"note", 0, 0, {}, MAT_C_CHAR, "seed"}}},
      {"matrix_dt", {scalar_var("dt", t[1] - t[0]), MatVar{"Y", x.size(), 2, two}}}};
  for (const auto& [name, vars] : files) {
    for (const mat_ft version : {MAT_FT_MAT5, MAT_FT_MAT73}) {
      const fs::path p = tmp / "seed.mat";
      if (!write_mat(p, vars, version)) continue;
      w.put("mat", std::string(name) + (version == MAT_FT_MAT73 ? "_v73" : "_v5") + ".mat", read_all(p));
    }
  }
}

}  // namespace

// A sound file as libsndfile writes it: a 40 Hz decay (zeta 0.02) of `frames` frames at 8 kHz in
// every channel (the second at half the amplitude), in `format`; empty when it cannot be written.
std::string sound_bytes(const fs::path& tmp, const std::string& name, int format, int channels) {
  constexpr int kRate = 8000;
  constexpr sf_count_t kFrames = 400;
  SF_INFO info{};
  info.samplerate = kRate;
  info.channels = channels;
  info.format = format;
  const fs::path path = tmp / name;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (f == nullptr) return {};
  sf_command(f, SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);  // its time stamp: not deterministic
  std::vector<double> frames(static_cast<std::size_t>(kFrames * channels));
  for (sf_count_t k = 0; k < kFrames; ++k) {
    const double t = static_cast<double>(k) / kRate, w = 2 * std::numbers::pi * 40.0;
    const double x = 0.8 * std::exp(-0.02 * w * t) * std::cos(w * t);
    for (int c = 0; c < channels; ++c) frames[static_cast<std::size_t>(k * channels + c)] = x / (1 + c);
  }
  sf_writef_double(f, frames.data(), kFrames);
  sf_close(f);
  return read_all(path);
}

void sound_seeds(Writer& w, const fs::path& tmp) {
  const struct {
    const char* name;
    int format, channels;
  } kSounds[] = {{"pcm16_mono.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 1},
                 {"float_stereo.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 2},
                 {"pcm_u8_mono.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_U8, 1},
                 {"pcm16_mono.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 1},
                 {"pcm24_stereo.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_24, 2}};
  for (const auto& s : kSounds) {
    const std::string bytes = sound_bytes(tmp, s.name, s.format, s.channels);
    if (!bytes.empty()) w.put("sound", s.name, bytes);
  }
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SAMPLE_RECORDS_DIR SHARED_CASES_DIR OUT_DIR\n", argv[0]);
    return 2;
  }
  const fs::path samples = argv[1], shared_cases = argv[2], out = argv[3];
  if (!fs::is_directory(samples)) {
    std::fprintf(stderr, "%s: not a directory\n", argv[1]);
    return 2;
  }
  Writer w(out);
  const fs::path tmp = fs::temp_directory_path() / ("sdofid-fuzz-corpus-" + std::to_string(getpid()));
  fs::create_directories(tmp);
  time_record_seeds(w, samples, shared_cases);
  frf_seeds(w, samples);
  uff_seeds(w, samples, tmp);
  api_seeds(w, samples);
  lvm_seeds(w, samples);
  mat_seeds(w, samples, tmp);
  sound_seeds(w, tmp);
  fs::remove_all(tmp);
  std::printf("%zu seed files written under %s\n", w.count(), out.string().c_str());
  return 0;
}
