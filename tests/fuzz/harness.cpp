#include "fuzz/harness.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "fuzz/invariants.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/io/lvm.hpp"
#include "sdofid/io/mat.hpp"
#include "sdofid/io/sound.hpp"
#include "sdofid/io/uff.hpp"
#include "sdofid/output/plot.hpp"
#include "sdofid/output/report.hpp"
#include "sdofid/pipeline/api.hpp"
#include "sdofid/pipeline/batch.hpp"
#include "xml_check.hpp"

namespace sdofid::fuzz {
namespace {

std::string_view as_text(Bytes data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

// FRF models by their enum value (oscillator.hpp), for the option bytes.
constexpr int kFrfModels = 9;

// The model option byte: 0 leaves the model unset (the file's shape, else the criterion: the
// default of the CLI and the library), 1 + k is FrfModel k.
std::optional<FrfModel> model_from_byte(std::uint8_t b) {
  const int k = b % (kFrfModels + 1);
  if (k == 0) return std::nullopt;
  return static_cast<FrfModel>(k - 1);
}

std::uint8_t model_to_byte(const std::optional<FrfModel>& model) {
  return model ? static_cast<std::uint8_t>(static_cast<int>(*model) + 1) : 0;
}

// At most this many FRFs of one table are converted per input (each is a copy of the table's
// columns: the cost of an input stays linear in its size).
constexpr std::size_t kMaxFrfsPerInput = 8;

// An error must be documented: a code other than kInternal (a bug) and a message.
void check_error(const Error& e, const std::string& where) {
  require(e.code != ErrorCode::kInternal, where + ": internal error: " + e.to_string());
  require(!e.message.empty(), where + ": an error without a message");
}

void write_file(const std::string& path, std::string_view content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

// Columns equal cell by cell, a gap (NaN) equal to a gap.
bool same_columns(const Table& a, const Table& b) {
  if (a.columns.size() != b.columns.size()) return false;
  for (std::size_t c = 0; c < a.columns.size(); ++c) {
    if (!std::ranges::equal(a.columns[c], b.columns[c], [](double x, double y) {
          return x == y || (std::isnan(x) && std::isnan(y));
        })) {
      return false;
    }
  }
  return true;
}

bool same_table(const Table& a, const Table& b) {
  return a.names == b.names && a.has_header == b.has_header && a.delimiter == b.delimiter &&
         a.decimal_comma == b.decimal_comma && same_columns(a, b) && a.gap_cells == b.gap_cells &&
         a.first_row_line == b.first_row_line && a.line_jumps == b.line_jumps;
}

// parse_csv and read_csv on the same bytes: the same table, or the same error.
void check_csv_differential(std::string_view text, const Expected<Table>& parsed,
                            const std::string& path) {
  write_file(path, text);
  const auto read = read_csv(path);
  if (parsed.has_value() != read.has_value()) {
    require(false, std::string("parse_csv ") + (parsed ? "accepts" : "refuses") +
                       " what read_csv " + (read ? "accepts" : "refuses") + ": " +
                       (parsed ? read.error().to_string() : parsed.error().to_string()));
  } else if (parsed && read) {
    require(same_table(*parsed, *read), "parse_csv and read_csv give different tables (dialect " +
                                            std::string(1, parsed->delimiter) + "/" +
                                            std::string(1, read->delimiter) + ")");
  } else {
    require(parsed.error().code == read.error().code && parsed.error().line == read.error().line,
            "parse_csv and read_csv fail differently: " + parsed.error().to_string() + " | " +
                read.error().to_string());
  }
}

void check_frf_conversion(const Table& table, std::string_view spec) {
  const auto frf = to_frf_record(table, spec);
  if (frf) {
    check_frf_record(*frf);
  } else {
    check_error(frf.error(), "to_frf_record");
  }
}

void check_identify_result(const Expected<Identification>& id, const std::string& where) {
  if (id) {
    check_identification(*id);
  } else {
    check_error(id.error(), where);
  }
}

// A numeric token of an SVG attribute that is not finite ("nan", "inf", "-inf").
bool has_non_finite_number(std::string_view value) {
  for (std::size_t i = 0; i + 3 <= value.size(); ++i) {
    const bool start = i == 0 || !std::isalpha(static_cast<unsigned char>(value[i - 1]));
    const std::string_view w = value.substr(i, 3);
    if (!start || (w != "nan" && w != "inf" && w != "NaN" && w != "Inf")) continue;
    const std::size_t j = i + 3;
    if (j == value.size() || !std::isalpha(static_cast<unsigned char>(value[j])) ||
        value.substr(j).starts_with("inity"))
      return true;
  }
  return false;
}

void check_svg(const std::string& svg) {
  const auto doc = test::parse_xml(svg);
  require(doc.ok, "plot_svg: not well-formed XML: " + doc.error);
  for (const auto& e : doc.elements) {
    for (const auto& [name, value] : e.attributes) {
      if (has_non_finite_number(value)) {
        require(false, "plot_svg: <" + e.name + " " + name + "=\"" + value.substr(0, 60) + "\">");
        return;
      }
    }
  }
}

void check_json(const std::string& text) {
  const auto json = nlohmann::json::parse(text, nullptr, false);
  require(!json.is_discarded(), "to_json: not valid JSON");
  require(json.is_object() && json.contains("natural_frequency_hz"),
          "to_json: no natural_frequency_hz");
}

std::uint8_t byte_at(Bytes data, std::size_t i) { return i < data.size() ? data[i] : 0; }

}  // namespace

std::string temp_path(std::string_view extension) {
  const auto dir = std::filesystem::temp_directory_path();
  // The process id, zero-padded: one file per fuzzing process, and a path of the same length
  // in every run (messages quote it: a seeded run then takes the same paths through the code).
  char pid[16];
  std::snprintf(pid, sizeof pid, "%010ld", static_cast<long>(::getpid()));
  return (dir / ("sdofid-fuzz-" + std::string(pid) + std::string(extension))).string();
}

void csv_one(Bytes data) {
  const std::string path = temp_path(".csv");
  const auto table = parse_csv(as_text(data), path);
  check_csv_differential(as_text(data), table, path);
  if (!table) {
    check_error(table.error(), "parse_csv");
    return;
  }
  check_table(*table);
  if (looks_like_frf_table(*table)) check_frf_conversion(*table, {});
  TimeRecordOptions options;
  if (table->columns.size() == 1) options.sample_rate_hz = 1000.0;
  const auto record = to_time_record(*table, options);
  if (record) {
    check_time_record(*record);
  } else {
    check_error(record.error(), "to_time_record");
  }
}

void frf_one(Bytes data) {
  const auto table = parse_csv(as_text(data), "fuzz.csv");
  if (!table) {
    check_error(table.error(), "parse_csv");
    return;
  }
  check_table(*table);
  const auto list = list_frf_columns(*table);
  if (!list) {
    check_error(list.error(), "list_frf_columns");
    return;
  }
  require(!list->empty(), "list_frf_columns: an empty list without an error");
  check_frf_conversion(*table, {});
  for (std::size_t k = 0; k < std::min(list->size(), kMaxFrfsPerInput); ++k) {
    check_frf_conversion(*table, std::to_string(k + 1));
    check_frf_conversion(*table, (*list)[k].name);
  }
}

void uff_one(Bytes data) {
  (void)looks_like_uff_bytes(as_text(data));
  const auto blocks = parse_uff58(as_text(data), "fuzz.uff");
  if (!blocks) {
    check_error(blocks.error(), "parse_uff58");
    return;
  }
  require(!blocks->empty(), "parse_uff58: no block without an error");
  for (std::size_t i = 0; i < blocks->size(); ++i) {
    const UffFunction& f = (*blocks)[i];
    check_uff_function(f);
    require(f.index == i + 1, "parse_uff58: block index out of order");
    if (const auto frf = to_frf_record(f, "fuzz.uff")) {
      check_frf_record(*frf);
    } else {
      check_error(frf.error(), "to_frf_record(UFF)");
    }
    if (const auto rec = to_time_record(f, "fuzz.uff")) {
      check_time_record(*rec);
    } else {
      check_error(rec.error(), "to_time_record(UFF)");
    }
  }
}

void lvm_one(Bytes data) {
  const auto lvm = parse_lvm(as_text(data), "fuzz.lvm");
  if (!lvm) {
    check_error(lvm.error(), "parse_lvm");
    return;
  }
  check_time_record(lvm->record);
  require(lvm->segments >= 1, "parse_lvm: no segment without an error");
  require(!lvm->describe().empty(), "LvmRecord::describe: empty");
}

void mat_one(Bytes data) {
  const std::string path = temp_path(".mat");
  write_file(path, as_text(data));
  const auto mat = read_mat(path);
  if (!mat) {
    check_error(mat.error(), "read_mat");
    return;
  }
  check_time_record(mat->record);
  require(!mat->describe().empty(), "MatRecord::describe: empty");
}

void api_one(Bytes data) {
  const ApiInput in = decode_api_input(data);
  const auto& a = in.arrays;
  const std::span<const double> coherence =
      in.coherence ? std::span<const double>(a.back()) : std::span<const double>();
  DecayDataOptions decay;
  decay.identify = in.options;
  FrfDataOptions frf;
  frf.identify = in.options;
  SweepDataOptions sweep;
  sweep.identify = in.options;
  sweep.frequency_domain = in.frequency_domain;
  Expected<Identification> id = make_error(ErrorCode::kInternal, "no entry");
  switch (in.entry) {
    case ApiEntry::kDecayRate:
      id = identify_decay_data(a[0], in.sample_rate_hz, decay);
      break;
    case ApiEntry::kDecayStamps:
      id = identify_decay_data(a[0], a[1], decay);
      break;
    case ApiEntry::kFrfComplex: {
      std::vector<std::complex<double>> h(a[1].size());
      for (std::size_t i = 0; i < h.size(); ++i) h[i] = {a[1][i], a[2][i]};
      id = identify_frf_data(a[0], h, coherence, frf);
      break;
    }
    case ApiEntry::kFrfMagnitude:
      id = identify_frf_magnitude_data(a[0], a[1], coherence, frf);
      break;
    case ApiEntry::kSweepRate:
      id = identify_sweep_data(a[0], a[1], in.sample_rate_hz, sweep);
      break;
    case ApiEntry::kSweepStamps:
    case ApiEntry::kCount:
      id = identify_sweep_data(a[0], a[1], a[2], sweep);
      break;
  }
  check_identify_result(id, "in-memory API");
}

void file_one(Bytes data) {
  const FileInput in = decode_file_input(data);
  const std::string path = temp_path(in.uff_extension ? ".uff" : ".csv");
  write_file(path, in.content);
  check_identify_result(identify_file(path, in.options), "identify_file");
}

void plot_one(Bytes data) {
  FileInput in = decode_file_input(data);
  in.options.identify.keep_curves = true;
  const std::string path = temp_path(in.uff_extension ? ".uff" : ".csv");
  write_file(path, in.content);
  const auto id = identify_file(path, in.options);
  check_identify_result(id, "identify_file");
  if (!id) {
    check_json(error_to_json(id.error()).insert(1, "\"natural_frequency_hz\":null,"));
    return;
  }
  check_svg(plot_svg(*id, load_plot_extras(path, in.options, *id)));
  check_svg(plot_svg(*id));  // without extras: only the curves of the identification
  require(!format_report(*id).empty(), "format_report: empty");
  check_json(to_json(*id));
}

void sound_one(Bytes data) {
  const std::string path = temp_path(".wav");
  write_file(path, as_text(data));
  const auto sound = read_sound(path);
  if (!sound) {
    check_error(sound.error(), "read_sound");
    return;
  }
  check_time_record(sound->record);
  require(sound->pcm_bits == 0 || sound->full_scale_counts > 0, "read_sound: PCM without a scale");
  require(!sound->describe().empty(), "read_sound: empty description");
}

std::span<const Harness> harnesses() {
  static constexpr std::array<Harness, 9> kAll{{{"csv", &csv_one},
                                                {"frf", &frf_one},
                                                {"uff", &uff_one},
                                                {"lvm", &lvm_one},
                                                {"mat", &mat_one},
                                                {"api", &api_one},
                                                {"file", &file_one},
                                                {"plot", &plot_one},
                                                {"sound", &sound_one}}};
  return kAll;
}

// --- Input encodings

std::size_t api_array_count(ApiEntry entry, bool coherence) {
  switch (entry) {
    case ApiEntry::kDecayRate: return 1;
    case ApiEntry::kDecayStamps: return 2;
    case ApiEntry::kFrfComplex: return 3 + (coherence ? 1 : 0);
    case ApiEntry::kFrfMagnitude: return 2 + (coherence ? 1 : 0);
    case ApiEntry::kSweepRate: return 2;
    case ApiEntry::kSweepStamps:
    case ApiEntry::kCount: return 3;
  }
  return 1;
}

namespace {

constexpr double kInt16Scale = 1.0 / 32768.0;

struct ByteReader {
  Bytes data;
  std::size_t pos = 0;
  std::uint8_t u8() { return pos < data.size() ? data[pos++] : 0; }
  double f64() {  // little endian
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits |= std::uint64_t{u8()} << (8 * k);
    return std::bit_cast<double>(bits);
  }
  std::int16_t i16() {
    const std::uint16_t lo = u8(), hi = u8();
    return static_cast<std::int16_t>(static_cast<std::uint16_t>(lo | (hi << 8)));
  }
  [[nodiscard]] std::size_t left() const { return data.size() - std::min(pos, data.size()); }
};

bool is_axis(ApiEntry entry, std::size_t k) {
  return k == 0 && entry != ApiEntry::kDecayRate && entry != ApiEntry::kSweepRate;
}

// Int16 samples: an axis is the running sum of steps in (0, 2] / fs (time) or (0, 2] Hz
// (frequency), always increasing; a value is the sample / 32768.
std::vector<double> int16_array(ByteReader& r, std::size_t m, bool axis, double step) {
  std::vector<double> v(m);
  double at = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double x = r.i16();
    if (axis) {
      at += (x + 32769.0) * kInt16Scale * step;
      v[i] = at;
    } else {
      v[i] = x * kInt16Scale;
    }
  }
  return v;
}

void put_f64(std::string& out, double v) {  // little endian, as ByteReader::f64 reads
  const auto bits = std::bit_cast<std::uint64_t>(v);
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<char>((bits >> (8 * k)) & 0xff));
}

}  // namespace

ApiInput decode_api_input(Bytes data) {
  ByteReader r{data};
  ApiInput in;
  in.entry = static_cast<ApiEntry>(r.u8() % static_cast<std::uint8_t>(ApiEntry::kCount));
  const std::uint8_t flags = r.u8();
  in.options.model = model_from_byte(r.u8());
  in.options.max_iterations = 1 + r.u8() % 64;
  in.coherence = (flags & 16) != 0;
  in.frequency_domain = (flags & 32) != 0;
  in.int16_samples = (flags & 64) != 0;
  in.sample_rate_hz = r.f64();
  if (flags & 1) {
    const double low = r.f64();
    in.options.band = Band{low, r.f64()};
  }
  if (flags & 2) in.options.mass_kg = r.f64();
  if (flags & 4) in.options.remove_drift = (flags & 8) != 0;
  const std::size_t arrays = api_array_count(in.entry, in.coherence);
  const std::size_t m = r.left() / (in.int16_samples ? 2 : 8) / arrays;
  const bool frf = in.entry == ApiEntry::kFrfComplex || in.entry == ApiEntry::kFrfMagnitude;
  const double step = frf ? 1.0 : (in.sample_rate_hz > 0.0 ? 1.0 / in.sample_rate_hz : 1e-3);
  for (std::size_t k = 0; k < arrays; ++k) {
    if (in.int16_samples) {
      in.arrays.push_back(int16_array(r, m, is_axis(in.entry, k), step));
    } else {
      std::vector<double> v(m);
      for (double& x : v) x = r.f64();
      in.arrays.push_back(std::move(v));
    }
  }
  return in;
}

std::string encode_api_input(const ApiInput& in) {
  std::string out;
  std::uint8_t flags = 0;
  if (in.options.band) flags |= 1;
  if (in.options.mass_kg) flags |= 2;
  if (in.options.remove_drift) flags |= 4 | (*in.options.remove_drift ? 8 : 0);
  if (in.coherence) flags |= 16;
  if (in.frequency_domain) flags |= 32;
  out.push_back(static_cast<char>(in.entry));
  out.push_back(static_cast<char>(flags));
  out.push_back(static_cast<char>(model_to_byte(in.options.model)));
  out.push_back(static_cast<char>(std::clamp(in.options.max_iterations - 1, 0, 63)));
  put_f64(out, in.sample_rate_hz);
  if (in.options.band) {
    put_f64(out, in.options.band->low_hz);
    put_f64(out, in.options.band->high_hz);
  }
  if (in.options.mass_kg) put_f64(out, *in.options.mass_kg);
  for (const auto& a : in.arrays)
    for (double v : a) put_f64(out, v);
  return out;
}

FileInput decode_file_input(Bytes data) {
  FileInput in;
  const std::uint8_t flags = byte_at(data, 0);
  in.uff_extension = (flags & 1) != 0;
  in.options.frf = (flags & 2) != 0;
  if (flags & 4) in.options.sample_rate_hz = 1000.0;
  in.options.identify.model = model_from_byte(byte_at(data, 1));
  if (flags & 8) {
    const double low = byte_at(data, 2);
    in.options.identify.band = Band{low, low + 1.0 + byte_at(data, 3)};
  }
  if (flags & 16) in.options.column = "2";
  if (data.size() > 4) in.content = std::string(as_text(data.subspan(4)));
  return in;
}

std::string encode_file_input(std::uint8_t flags, std::uint8_t model, std::string_view content) {
  std::string out;
  out.push_back(static_cast<char>(flags));
  out.push_back(static_cast<char>(model));
  out.push_back('\0');
  out.push_back('\0');
  out.append(content);
  return out;
}

}  // namespace sdofid::fuzz
