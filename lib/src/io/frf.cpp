// FRF tables: header interpretation and conversion to FrfRecord.
#include "sdofid/io/frf.hpp"

#include "sdofid/io/frf_quantity.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>

namespace sdofid {
namespace {

enum class Role { kNone, kFrequency, kReal, kImag, kMagnitude, kPhase, kCoherence };
enum class Unit { kNone, kHz, kKhz, kRadPerS, kDeg, kRad, kDb, kOther };

struct Header {
  Role role = Role::kNone;
  Unit unit = Unit::kNone;
  std::string stem;  // original spelling, trimmed
};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool is_separator(char c) {
  return c == '_' || c == ' ' || c == '-' || c == '.' || c == '\t';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (std::isspace(static_cast<unsigned char>(s.front())) || s.front() == '"'))
    s.remove_prefix(1);
  while (!s.empty() && (std::isspace(static_cast<unsigned char>(s.back())) || s.back() == '"'))
    s.remove_suffix(1);
  return s;
}

std::string_view trim_separators(std::string_view s) {
  while (!s.empty() && is_separator(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_separator(s.back())) s.remove_suffix(1);
  return s;
}

Unit parse_unit(std::string_view text) {
  std::string u;
  for (char c : lower(text))
    if (!std::isspace(static_cast<unsigned char>(c))) u += c;
  if (u == "hz") return Unit::kHz;
  if (u == "khz") return Unit::kKhz;
  if (u == "rad/s" || u == "rad/sec" || u == "rads" || u == "rad_s" || u == "1/s" || u == "s^-1")
    return Unit::kRadPerS;
  if (u == "deg" || u == "degree" || u == "degrees" || u == "\xc2\xb0") return Unit::kDeg;
  if (u == "rad" || u == "radian" || u == "radians") return Unit::kRad;
  if (u == "db" || u.starts_with("dbre")) return Unit::kDb;  // "dB", "dB re 1 (m/s^2)/N"
  return Unit::kOther;
}

Role role_word(std::string_view lowered) {
  static constexpr std::pair<std::string_view, Role> kWords[] = {
      {"re", Role::kReal},
      {"real", Role::kReal},
      {"im", Role::kImag},
      {"imag", Role::kImag},
      {"imaginary", Role::kImag},
      {"mag", Role::kMagnitude},
      {"magnitude", Role::kMagnitude},
      {"abs", Role::kMagnitude},
      {"amp", Role::kMagnitude},
      {"amplitude", Role::kMagnitude},
      {"modulus", Role::kMagnitude},
      {"phase", Role::kPhase},
      {"phi", Role::kPhase},
      {"ang", Role::kPhase},
      {"angle", Role::kPhase},
      {"arg", Role::kPhase},
      {"coh", Role::kCoherence},
      {"coherence", Role::kCoherence},
      {"gamma2", Role::kCoherence},
      {"gamma^2", Role::kCoherence},
      {"\xce\xb3\xc2\xb2", Role::kCoherence},  // gamma squared in UTF-8
  };
  for (const auto& [word, role] : kWords)
    if (lowered == word) return role;
  return Role::kNone;
}

bool is_frequency_word(std::string_view lowered) {
  return lowered == "f" || lowered == "freq" || lowered == "frequency" ||
         lowered == "frequencies" || lowered == "frequenz" || lowered == "omega" ||
         lowered == "w" || lowered == "\xcf\x89";  // omega in UTF-8
}

bool is_angular_word(std::string_view lowered) {
  return lowered == "omega" || lowered == "w" || lowered == "\xcf\x89";
}

struct Token {
  std::size_t begin = 0, end = 0;  // in the original string
  std::string lowered;
};

// Reads one header name: "<stem>_<role>_<unit>", "<role>_<stem>", "Role(<stem>) [unit]",
// "|H|", "Frequency (Hz)", ...
Header parse_header(std::string_view raw) {
  Header h;
  std::string_view s = trim(raw);
  // A trailing bracketed unit: "[dB]" always, "(Hz)" unless the name is a function form "Re(H)".
  if (!s.empty() && s.back() == ']') {
    if (const auto p = s.rfind('['); p != std::string_view::npos) {
      h.unit = parse_unit(s.substr(p + 1, s.size() - p - 2));
      s = trim(s.substr(0, p));
    }
  }
  // A function form "Re(H)", "abs(H1)", "arg(H)": the role outside, the stem inside.
  auto function_form = [&](std::string_view text) -> bool {
    if (text.empty() || text.back() != ')') return false;
    const auto p = text.rfind('(');
    if (p == std::string_view::npos) return false;
    const Role fn = role_word(lower(trim(text.substr(0, p))));
    if (fn == Role::kNone || fn == Role::kCoherence) return false;
    // "phase (rad)", "mag (dB)": a unit in parentheses, not a stem.
    if (parse_unit(text.substr(p + 1, text.size() - p - 2)) != Unit::kOther) return false;
    h.role = fn;
    h.stem = std::string(trim(text.substr(p + 1, text.size() - p - 2)));
    return true;
  };
  if (function_form(s)) return h;
  if (!s.empty() && s.back() == ')') {
    if (const auto p = s.rfind('('); p != std::string_view::npos) {
      const Unit u = parse_unit(s.substr(p + 1, s.size() - p - 2));
      if (h.unit == Unit::kNone) h.unit = u;
      s = trim(s.substr(0, p));
      if (function_form(s)) return h;
    }
  }
  if (s.size() >= 2 && s.front() == '|' && s.back() == '|') {
    h.role = Role::kMagnitude;
    h.stem = std::string(trim(s.substr(1, s.size() - 2)));
    return h;
  }

  std::vector<Token> tokens;
  for (std::size_t i = 0; i < s.size();) {
    if (is_separator(s[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && !is_separator(s[j])) ++j;
    tokens.push_back({i, j, lower(s.substr(i, j - i))});
    i = j;
  }
  // Trailing unit tokens ("_hz", "_rad_s", "_deg", "_db", ...).
  if (h.unit == Unit::kNone && !tokens.empty()) {
    const std::size_t n = tokens.size();
    if (n >= 2 && tokens[n - 2].lowered == "rad" &&
        (tokens[n - 1].lowered == "s" || tokens[n - 1].lowered == "sec")) {
      h.unit = Unit::kRadPerS;
      tokens.resize(n - 2);
    } else if (const Unit u = parse_unit(tokens.back().lowered); u != Unit::kOther) {
      h.unit = u;
      tokens.pop_back();
    }
  }
  auto stem_of = [&](std::size_t first, std::size_t last) {  // tokens [first, last)
    if (first >= last) return std::string();
    return std::string(s.substr(tokens[first].begin, tokens[last - 1].end - tokens[first].begin));
  };
  if (tokens.empty()) {
    // A bare unit: "Hz", "rad/s" name a frequency, "dB" a magnitude, "deg" a phase.
    if (h.unit == Unit::kHz || h.unit == Unit::kKhz || h.unit == Unit::kRadPerS)
      h.role = Role::kFrequency;
    else if (h.unit == Unit::kDb)
      h.role = Role::kMagnitude;
    else if (h.unit == Unit::kDeg || h.unit == Unit::kRad)
      h.role = Role::kPhase;
    return h;
  }
  if (tokens.size() == 1 && is_frequency_word(tokens[0].lowered)) {
    h.role = Role::kFrequency;
    if (h.unit == Unit::kNone && is_angular_word(tokens[0].lowered)) h.unit = Unit::kRadPerS;
    return h;
  }
  if (const Role r = role_word(tokens.back().lowered); r != Role::kNone) {
    h.role = r;
    h.stem = stem_of(0, tokens.size() - 1);
    return h;
  }
  if (const Role r = role_word(tokens.front().lowered); r != Role::kNone) {
    h.role = r;
    h.stem = stem_of(1, tokens.size());
    return h;
  }
  h.stem = stem_of(0, tokens.size());
  if (h.unit == Unit::kDb) h.role = Role::kMagnitude;
  if (h.unit == Unit::kDeg || h.unit == Unit::kRad) h.role = Role::kPhase;
  return h;
}

// The columns that make up one FRF of a table (0-based table columns).
struct FrfGroup {
  std::string name;  // display name
  std::string key;   // lower-case stem
  std::optional<std::size_t> re, im, mag, phase, coh;
  bool mag_db = false;
  Unit phase_unit = Unit::kNone;
  std::size_t first_column = 0;
  std::vector<std::size_t> columns;
};

std::string key_of(std::string_view stem) {
  return lower(trim_separators(trim(stem)));
}

std::string form_of(const FrfGroup& g) {
  if (g.re || g.im) return "re/im";
  std::string f = g.mag_db ? "magnitude(dB)" : "magnitude";
  if (g.phase) f += "/phase";
  return f;
}

std::string columns_text(const std::vector<std::size_t>& cols) {
  std::string out = cols.size() == 1 ? "column " : "columns ";
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i) out += ",";
    out += std::to_string(cols[i] + 1);
  }
  return out;
}

// The stem an FRF part joins. An unnamed part ("phase [deg]" beside "|H| [(m/s^2)/N]", "imag"
// after "H_real") completes the FRF just before it when that FRF has the other half of the pair
// and not this one; otherwise it is its own (unnamed) FRF.
std::string stem_for_part(const std::vector<FrfGroup>& groups, const Header& h) {
  if (!key_of(h.stem).empty() || groups.empty() || groups.back().key.empty()) return h.stem;
  const FrfGroup& last = groups.back();
  bool completes = false;
  switch (h.role) {
    case Role::kPhase:
      completes = last.mag && !last.phase;
      break;
    case Role::kMagnitude:
      completes = last.phase && !last.mag;
      break;
    case Role::kImag:
      completes = last.re && !last.im;
      break;
    case Role::kReal:
      completes = last.im && !last.re;
      break;
    default:
      break;
  }
  return completes ? last.name : h.stem;
}

struct Grouping {
  std::vector<FrfGroup> groups;
  std::optional<std::size_t> shared_coherence;  // a coherence column without a stem
};

Expected<Grouping> group_columns(const Table& table) {
  if (!table.has_header)
    return make_error(ErrorCode::kMalformedInput,
                      "the table has no header: an FRF table needs named columns, the frequency "
                      "first (e.g. frequency_hz,H_re,H_im)",
                      table.source);
  if (table.columns.size() < 2 || !frequency_unit_to_hz(table.names[0]))
    return make_error(ErrorCode::kMalformedInput,
                      "not an FRF table: the first column '" + table.names[0] +
                          "' does not name a frequency (frequency_hz, freq_Hz, omega_rad_s, ...)",
                      table.source, 0, 1);
  Grouping out;
  std::vector<std::size_t> unknown;
  std::vector<std::pair<std::string, std::size_t>> stem_coherence;  // key, column
  auto group_for = [&](const std::string& stem, std::size_t column) -> FrfGroup& {
    const std::string key = key_of(stem);
    for (auto& g : out.groups)
      if (g.key == key) return g;
    FrfGroup g;
    g.key = key;
    g.name = key.empty() ? "H" : std::string(trim_separators(trim(stem)));
    g.first_column = column;
    out.groups.push_back(std::move(g));
    return out.groups.back();
  };
  auto duplicate = [&](std::size_t c, const FrfGroup& g) {
    return make_error(ErrorCode::kMalformedInput,
                      "column '" + table.names[c] + "' repeats a part of FRF '" + g.name +
                          "' that an earlier column already gives",
                      table.source, 0, c + 1);
  };
  for (std::size_t c = 1; c < table.columns.size(); ++c) {
    const Header h = parse_header(table.names[c]);
    switch (h.role) {
      case Role::kFrequency:
        break;  // the same axis in other units: the first one is used
      case Role::kCoherence:
        if (key_of(h.stem).empty()) {
          if (!out.shared_coherence) out.shared_coherence = c;
        } else {
          stem_coherence.emplace_back(key_of(h.stem), c);
        }
        break;
      case Role::kReal:
      case Role::kImag:
      case Role::kMagnitude:
      case Role::kPhase: {
        FrfGroup& g = group_for(stem_for_part(out.groups, h), c);
        std::optional<std::size_t>* slot = h.role == Role::kReal    ? &g.re
                                           : h.role == Role::kImag  ? &g.im
                                           : h.role == Role::kPhase ? &g.phase
                                                                    : &g.mag;
        if (slot->has_value()) return duplicate(c, g);
        *slot = c;
        if (h.role == Role::kMagnitude) g.mag_db = h.unit == Unit::kDb;
        if (h.role == Role::kPhase) g.phase_unit = h.unit;
        g.columns.push_back(c);
        break;
      }
      case Role::kNone:
        unknown.push_back(c);
        break;
    }
  }
  if (out.groups.empty()) {
    // No recognised FRF column: every other column is a magnitude-only FRF.
    for (std::size_t c : unknown) {
      FrfGroup& g = group_for(table.names[c], c);
      if (g.mag) return duplicate(c, g);
      g.mag = c;
      g.columns.push_back(c);
    }
  }
  for (const auto& [key, c] : stem_coherence) {
    bool attached = false;
    for (auto& g : out.groups) {
      if (g.key == key) {
        g.coh = c;
        attached = true;
      }
    }
    if (!attached && !out.shared_coherence) out.shared_coherence = c;
  }
  for (auto& g : out.groups)
    if (!g.coh) g.coh = out.shared_coherence;
  if (out.groups.empty())
    return make_error(ErrorCode::kMalformedInput,
                      "the FRF table has a frequency column but no FRF column", table.source);
  return out;
}

std::string list_text(const std::vector<FrfGroup>& groups) {
  std::string out;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    if (i) out += "; ";
    out += std::to_string(i + 1) + ": " + groups[i].name + " (" + form_of(groups[i]) + ", " +
           columns_text(groups[i].columns) + ")";
  }
  return out;
}

Expected<std::size_t> select_group(const Table& table, const std::vector<FrfGroup>& groups,
                                   std::string_view spec_raw) {
  const std::string_view spec = trim(spec_raw);
  if (spec.empty()) {
    if (groups.size() == 1) return 0;
    return make_error(ErrorCode::kInvalidArgument,
                      "the table holds " + std::to_string(groups.size()) +
                          " FRFs; choose one by name or number: " + list_text(groups),
                      table.source);
  }
  if (std::all_of(spec.begin(), spec.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const std::size_t k = spec.size() > 6 ? 0 : std::stoul(std::string(spec));
    if (k >= 1 && k <= groups.size()) return k - 1;
  } else {
    const std::string key = key_of(spec);
    for (std::size_t i = 0; i < groups.size(); ++i)
      if (groups[i].key == key) return i;
    for (std::size_t i = 0; i < groups.size(); ++i)  // an unnamed pair answers to "H"
      if (groups[i].key.empty() && key == "h") return i;
    for (std::size_t i = 0; i < groups.size(); ++i)  // or a column header of it ("H1_re")
      for (std::size_t c : groups[i].columns)
        if (key_of(table.names[c]) == key) return i;
  }
  return make_error(
      ErrorCode::kInvalidArgument,
      "no FRF '" + std::string(spec) + "' in the table; available: " + list_text(groups),
      table.source);
}

Error located(const Table& table, std::string message, std::size_t row, std::size_t column) {
  return Error{ErrorCode::kMalformedInput, std::move(message), table.source, table.line_of_row(row),
               column + 1};
}

std::string number_text(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// An empty record with the shape the FRF's column names and units state, if they do
// (frf_quantity.hpp).
FrfRecord record_with_stated_shape(const Table& table, const FrfGroup& g) {
  FrfRecord rec;
  std::vector<std::string> headers;
  for (std::size_t c : g.columns) headers.push_back(table.names[c]);
  if (auto stated = frf_shape_from_headers(headers)) {
    rec.stated_model = stated->model;
    rec.stated_by = ModelSource::kNames;
    rec.stated_evidence = std::move(stated->evidence);
  }
  return rec;
}

}  // namespace

std::optional<double> frequency_unit_to_hz(std::string_view header) {
  const Header h = parse_header(header);
  if (h.role != Role::kFrequency) return std::nullopt;
  switch (h.unit) {
    case Unit::kNone:
    case Unit::kHz:
      return 1.0;
    case Unit::kKhz:
      return 1000.0;
    case Unit::kRadPerS:
      return 1.0 / (2.0 * std::numbers::pi);
    default:
      return std::nullopt;
  }
}

bool looks_like_frf_table(const Table& table) {
  return table.has_header && table.columns.size() >= 2 && !table.names.empty() &&
         frequency_unit_to_hz(table.names[0]).has_value();
}

Expected<std::vector<FrfColumnInfo>> list_frf_columns(const Table& table) {
  auto grouping = group_columns(table);
  if (!grouping) return std::unexpected(grouping.error());
  std::vector<FrfColumnInfo> out;
  for (const auto& g : grouping->groups) {
    FrfColumnInfo info;
    info.name = g.name;
    info.form = form_of(g);
    for (std::size_t c : g.columns) info.file_columns.push_back(c + 1);
    if (g.coh) info.coherence_column = *g.coh + 1;
    out.push_back(std::move(info));
  }
  return out;
}

// The frequency column in Hz (by its header's unit) into `out` (sized to the rows): every value
// finite in Hz, >= 0 and strictly increasing, or the Error at the first that is not.
std::optional<Error> frequency_axis(const Table& table, std::vector<double>& out) {
  const double to_hz = *frequency_unit_to_hz(table.names[0]);
  const auto& fcol = table.columns[0];
  for (std::size_t r = 0; r < out.size(); ++r) {
    const double f = fcol[r] * to_hz;
    if (!std::isfinite(f)) {  // e.g. 2e305 kHz: the cell is finite, the frequency in Hz is not
      return located(table,
                     "frequency " + number_text(fcol[r]) + " (" + table.names[0] +
                         ") is out of range: not a finite number of Hz",
                     r, 0);
    }
    if (f < 0.0) return located(table, "negative frequency " + number_text(fcol[r]), r, 0);
    if (r > 0 && !(f > out[r - 1])) {
      return located(table,
                     "the frequency does not increase: " + number_text(fcol[r]) + " after " +
                         number_text(fcol[r - 1]),
                     r, 0);
    }
    out[r] = f;
  }
  return std::nullopt;
}

// group_columns of a table without gaps: an FRF line has no neighbour in time to stand in for
// a missing one, so an empty or NaN cell is an error.
Expected<Grouping> gap_free_groups(const Table& table) {
  if (table.gap_cells > 0) {
    return make_error(ErrorCode::kMalformedInput, "empty or NaN cell in an FRF table",
                      table.source, table.first_gap_line, table.first_gap_column);
  }
  return group_columns(table);
}

Expected<FrfRecord> to_frf_record(const Table& table, std::string_view column_spec) {
  auto grouping = gap_free_groups(table);
  if (!grouping) return std::unexpected(grouping.error());
  const auto& groups = grouping->groups;
  auto chosen = select_group(table, groups, column_spec);
  if (!chosen) return std::unexpected(chosen.error());
  const FrfGroup& g = groups[*chosen];

  if (g.re.has_value() != g.im.has_value()) {
    const std::size_t c = g.re ? *g.re : *g.im;
    return make_error(ErrorCode::kMalformedInput,
                      "column '" + table.names[c] + "' of FRF '" + g.name + "' has no matching " +
                          (g.re ? "imaginary" : "real") + " part",
                      table.source, 0, c + 1);
  }
  if (!g.re && !g.mag)
    return make_error(ErrorCode::kMalformedInput,
                      "FRF '" + g.name + "' has a phase column but no magnitude", table.source, 0,
                      *g.phase + 1);
  const std::size_t rows = table.rows();
  if (rows == 0)
    return make_error(ErrorCode::kMalformedInput, "the FRF table has no data rows", table.source);

  FrfRecord rec = record_with_stated_shape(table, g);
  rec.source = table.source;
  rec.name = g.name;
  rec.has_phase = g.re.has_value() || g.phase.has_value();
  rec.frequency_hz.resize(rows);
  rec.response.resize(rows);

  if (auto e = frequency_axis(table, rec.frequency_hz)) return std::unexpected(std::move(*e));

  if (g.re) {
    const auto& re = table.columns[*g.re];
    const auto& im = table.columns[*g.im];
    for (std::size_t r = 0; r < rows; ++r) rec.response[r] = {re[r], im[r]};
  } else {
    const auto& mag = table.columns[*g.mag];
    double phase_scale = 1.0;
    if (g.phase) {
      const auto& ph = table.columns[*g.phase];
      Unit unit = g.phase_unit;
      if (unit != Unit::kDeg && unit != Unit::kRad) {
        double largest = 0.0;
        for (double v : ph) largest = std::max(largest, std::abs(v));
        unit = largest > 2.0 * std::numbers::pi + 0.01 ? Unit::kDeg : Unit::kRad;
      }
      if (unit == Unit::kDeg) phase_scale = std::numbers::pi / 180.0;
    }
    for (std::size_t r = 0; r < rows; ++r) {
      double m = mag[r];
      if (g.mag_db) {
        m = std::pow(10.0, m / 20.0);
      } else if (m < 0.0) {
        return std::unexpected(
            located(table, "negative magnitude " + number_text(mag[r]), r, *g.mag));
      }
      if (g.phase) {
        rec.response[r] = std::polar(m, table.columns[*g.phase][r] * phase_scale);
      } else {
        rec.response[r] = {m, 0.0};
      }
      if (!std::isfinite(rec.response[r].real()) || !std::isfinite(rec.response[r].imag()))
        return std::unexpected(
            located(table, "magnitude out of range: " + number_text(mag[r]), r, *g.mag));
    }
  }

  if (g.coh) {
    const auto& coh = table.columns[*g.coh];
    rec.coherence.resize(rows);
    for (std::size_t r = 0; r < rows; ++r) {
      if (coh[r] < -0.01 || coh[r] > 1.5)
        return std::unexpected(
            located(table, "coherence " + number_text(coh[r]) + " is outside [0, 1]", r, *g.coh));
      rec.coherence[r] = std::clamp(coh[r], 0.0, 1.0);
    }
  }
  return rec;
}

Expected<std::vector<FrfRecord>> to_frf_records(const Table& table) {
  auto groups = list_frf_columns(table);
  if (!groups) return std::unexpected(groups.error());
  std::vector<FrfRecord> out;
  for (std::size_t i = 0; i < groups->size(); ++i) {
    auto rec = to_frf_record(table, std::to_string(i + 1));
    if (!rec) return std::unexpected(rec.error());
    out.push_back(std::move(*rec));
  }
  return out;
}

Expected<FrfRecord> load_frf(const std::filesystem::path& path, std::string_view column_spec,
                             const CsvOptions& csv) {
  auto table = read_csv(path, csv);
  if (!table) return std::unexpected(table.error());
  return to_frf_record(*table, column_spec);
}

}  // namespace sdofid
