// The fuzz harnesses of sdofid (tests/fuzz/README.md): one function per entry point that feeds
// it arbitrary bytes and checks what a successful result promises (invariants.hpp). The same
// functions run as libFuzzer targets (fuzz_main.cpp, -DSDOFID_FUZZ=ON) and, in the normal test
// suite, over the committed corpus and reproducers (fuzz_regressions_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/pipeline/identify.hpp"

namespace sdofid::fuzz {

using Bytes = std::span<const std::uint8_t>;

/// parse_csv on the bytes; then to_time_record and (for an FRF header) to_frf_record on the
/// table; and read_csv on the same bytes in a file, which must give the same table or the same
/// error (the two paths must not choose different dialects).
void csv_one(Bytes data);
/// parse_csv, list_frf_columns and to_frf_record for every FRF the table lists.
void frf_one(Bytes data);
/// parse_uff58 on the bytes; then to_frf_record / to_time_record on every block.
void uff_one(Bytes data);
/// The in-memory API (identify_decay_data, identify_frf_data, identify_frf_magnitude_data,
/// identify_sweep_data) on samples and options decoded from the bytes (decode_api_input).
void api_one(Bytes data);
/// identify_file on the bytes written to a temporary file (decode_file_input).
void file_one(Bytes data);
/// parse_lvm on the bytes (LabVIEW measurement text); a record it returns must be valid.
void lvm_one(Bytes data);
/// read_mat on the bytes written to a temporary .mat file (libmatio, then the selection); a
/// record it returns must be valid.
void mat_one(Bytes data);
/// identify_file with curves kept, then what the CLI draws and writes from the result:
/// load_plot_extras, plot_svg, format_report, to_json (decode_file_input).
void plot_one(Bytes data);

/// read_sound on the bytes written to a temporary .wav file (libsndfile finds the container from
/// the header: WAV, AIFF, FLAC, Ogg, ... all reach it), then the record's invariants and its
/// describe() text.
void sound_one(Bytes data);

/// A harness by name, as the fuzz targets and the regression directories are named.
struct Harness {
  std::string_view name;  ///< "csv", "frf", "uff", "lvm", "mat", "api", "file", "plot", "sound"
  void (*run)(Bytes);
};
[[nodiscard]] std::span<const Harness> harnesses();

// --- Input encodings of the harnesses whose input is not a file as it stands.

/// Which in-memory entry point an api input calls.
enum class ApiEntry : std::uint8_t {
  kDecayRate,        ///< identify_decay_data(samples, fs)
  kDecayStamps,      ///< identify_decay_data(time, samples)
  kFrfComplex,       ///< identify_frf_data(f, re + i im, coherence?)
  kFrfMagnitude,     ///< identify_frf_magnitude_data(f, |H|, coherence?)
  kSweepRate,        ///< identify_sweep_data(input, output, fs)
  kSweepStamps,      ///< identify_sweep_data(time, input, output)
  kCount,
};

/// An api input: byte 0 the entry (mod kCount), byte 1 flags (1 band, 2 mass, 4 drift given,
/// 8 drift on, 16 coherence, 32 frequency-domain sweep, 64 samples as int16), byte 2 the
/// FRF model (mod 10: 0 unset, 1 + k FrfModel k), byte 3 the iteration limit (1 + byte mod
/// 64); then little-endian doubles:
/// fs, band low, band high (with flag 1), mass (with flag 2); then the samples (doubles, or
/// int16 scaled by fs / 32768 with flag 64), split evenly among the arrays of the entry.
struct ApiInput {
  ApiEntry entry = ApiEntry::kDecayRate;
  IdentifyOptions options;
  bool coherence = false;
  bool frequency_domain = false;
  bool int16_samples = false;
  double sample_rate_hz = 0.0;
  std::vector<std::vector<double>> arrays;  ///< the entry's arrays, in argument order
};
[[nodiscard]] ApiInput decode_api_input(Bytes data);
[[nodiscard]] std::string encode_api_input(const ApiInput& input);
/// The number of arrays an entry takes (time/frequency axis included; coherence excluded).
[[nodiscard]] std::size_t api_array_count(ApiEntry entry, bool coherence);

/// A file input: byte 0 flags (1: name the file .uff, 2: --frf, 4: --fs 1000, 8: --band from
/// byte 2 and 3 as percent of fs/2, 16: --column 2), byte 1 the FRF model (mod 10: 0 unset,
/// 1 + k FrfModel k); bytes 2-3 the band; the rest is the file.
struct FileInput {
  bool uff_extension = false;
  FileOptions options;
  std::string content;
};
[[nodiscard]] FileInput decode_file_input(Bytes data);
[[nodiscard]] std::string encode_file_input(std::uint8_t flags, std::uint8_t model,
                                            std::string_view content);

/// A unique temporary file path for this process (the harness writes its input there).
[[nodiscard]] std::string temp_path(std::string_view extension);

}  // namespace sdofid::fuzz
