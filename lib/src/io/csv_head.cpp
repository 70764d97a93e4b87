// The head of a delimited text file: dialect, data start, header, units row, trailing
// delimiter, preamble metadata; and the text decoding (iconv) and cell kinds they need.
#include "io/csv_head.hpp"

#include <iconv.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <map>

namespace sdofid::detail::csv {
namespace {

constexpr std::size_t kDetectLines = 32;  // data-like lines looked at to detect the dialect
// Lines the head analysis reads at most: a preamble of a few dozen lines and the dialect's 32
// (a convention; the window's 1 MiB bounds it too).
constexpr std::size_t kHeadLines = 512;

// One line of the window: its 1-based number and its trimmed text.
struct Line {
  std::size_t number;
  std::string_view text;
};

// ---------------------------------------------------------------------------
// iconv

// Converts with iconv from `from` to UTF-8; nullopt on an invalid or incomplete sequence.
std::optional<std::string> iconv_to_utf8(std::string_view in, const char* from) {
  iconv_t cd = iconv_open("UTF-8", from);
  if (cd == reinterpret_cast<iconv_t>(-1)) return std::nullopt;
  std::string out(in.size() * 3 + 16, '\0');
  char* src = const_cast<char*>(in.data());
  std::size_t src_left = in.size();
  char* dst = out.data();
  std::size_t dst_left = out.size();
  const std::size_t r = iconv(cd, &src, &src_left, &dst, &dst_left);
  iconv_close(cd);
  if (r == static_cast<std::size_t>(-1) || src_left != 0) return std::nullopt;
  out.resize(out.size() - dst_left);
  return out;
}

// ---------------------------------------------------------------------------
// Lines

// The lines of the window with their numbers (a BOM on line 1 and a CR at the end removed),
// at most kHeadLines; with `complete` false the last line is left out when the window does
// not end in a line feed (it may be cut).
std::vector<Line> window_lines(std::string_view w, bool complete) {
  std::vector<Line> lines;
  if (w.starts_with(kBom)) w.remove_prefix(kBom.size());
  std::size_t pos = 0, number = 0;
  while (pos < w.size() && lines.size() < kHeadLines) {
    const std::size_t nl = w.find('\n', pos);
    if (nl == std::string_view::npos && !complete && number > 0) break;
    const std::size_t stop = nl == std::string_view::npos ? w.size() : nl;
    lines.push_back({++number, trim(w.substr(pos, stop - pos))});
    pos = stop + 1;
  }
  return lines;
}

bool starts_like_number(std::string_view s) {
  if (!s.empty() && s.front() == '"') s.remove_prefix(1);
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) s.remove_prefix(1);
  return !s.empty() && ((s.front() >= '0' && s.front() <= '9') || s.front() == '.');
}

// ---------------------------------------------------------------------------
// Dialect (from the lines that look like data)

char consistent_delimiter(const std::vector<std::string_view>& lines) {
  constexpr char kCandidates[] = {'\t', ';', ','};  // by priority: ';' and tab are no decimal mark
  for (char c : kCandidates) {  // the same count > 0 on every line
    const std::size_t n0 = count_unquoted(lines[0], c);
    if (n0 > 0 && std::all_of(lines.begin(), lines.end(),
                              [&](std::string_view l) { return count_unquoted(l, c) == n0; })) {
      return c;
    }
  }
  auto blank_fields = [](std::string_view l) { return split_fields(l, ' ', [](const Field&) {}); };
  const std::size_t n0 = blank_fields(lines[0]);
  if (n0 > 1 && std::all_of(lines.begin(), lines.end(),
                            [&](std::string_view l) { return blank_fields(l) == n0; })) {
    return ' ';
  }
  return '\0';
}

char likeliest_delimiter(const std::vector<std::string_view>& lines) {
  constexpr char kCandidates[] = {'\t', ';', ','};
  std::size_t best = 0;
  char chosen = '\0';
  for (char c : kCandidates) {  // a ragged sample: the candidate found on most lines
    const auto n = static_cast<std::size_t>(std::count_if(
        lines.begin(), lines.end(), [&](std::string_view l) { return count_unquoted(l, c) > 0; }));
    if (n > best) best = n, chosen = c;
  }
  if (chosen != '\0') return chosen;
  const bool blanks = std::any_of(lines.begin(), lines.end(), [](std::string_view l) {
    return split_fields(l, ' ', [](const Field&) {}) > 1;
  });
  return blanks ? ' ' : ',';
}

// A decimal comma when some cell is a number only with one and no cell is a number with a
// decimal point (both: refused later as not a number).
bool detect_decimal_comma(const std::vector<std::string_view>& lines, char delimiter) {
  bool comma = false, point = false;
  for (std::string_view line : lines) {
    split_fields(line, delimiter, [&](const Field& f) {
      double v;
      if (f.text.find(',') != std::string_view::npos) {
        comma = comma || parse_cell(f.text, true, v) == Cell::kOk;
      } else if (f.text.find('.') != std::string_view::npos) {
        point = point || parse_cell(f.text, false, v) == Cell::kOk;
      }
    });
  }
  return comma && !point;
}

// The delimiter and decimal mark from up to kDetectLines content lines: those that start like
// a number when there are any (a preamble and a header then do not sway the choice).
Dialect detect_dialect(const std::vector<Line>& all, const CsvOptions& options) {
  std::vector<std::string_view> lines, data_like;
  for (const Line& l : all) {
    if (l.text.empty() || !is_text(l.text)) continue;
    if (l.text.front() == '#' || l.text.front() == '%') continue;
    if (lines.size() < kDetectLines) lines.push_back(l.text);
    if (starts_like_number(l.text) && data_like.size() < kDetectLines) data_like.push_back(l.text);
  }
  if (!data_like.empty()) lines = std::move(data_like);
  Dialect d;
  if (options.delimiter != '\0') {
    d.delimiter = options.delimiter;
  } else if (!lines.empty()) {
    d.delimiter = consistent_delimiter(lines);
    if (d.delimiter == '\0') d.delimiter = likeliest_delimiter(lines);
  }
  if (d.delimiter == ',') {
    d.decimal_comma = false;
  } else if (options.decimal_comma) {
    d.decimal_comma = *options.decimal_comma;
  } else {
    d.decimal_comma = detect_decimal_comma(lines, d.delimiter);
  }
  return d;
}

// ---------------------------------------------------------------------------
// Rows

struct RowShape {
  std::size_t fields = 0;
  bool numeric = false;     // every cell a number, a gap or a date-time, and not all gaps
  bool last_empty = false;  // the last field is empty
  bool number_like = false;  // every field a gap or starting like a number (a bad row, not a header)
};

RowShape row_shape(std::string_view text, const Dialect& d) {
  RowShape s;
  bool all_data = true, any_value = false, all_like = true;
  std::string_view last;
  s.fields = split_fields(text, d.delimiter, [&](const Field& f) {
    double v;
    last = f.text;
    const Cell c = parse_cell(f.text, d.decimal_comma, v);
    if (c == Cell::kOk) {
      any_value = true;
    } else if (!f.quoted && parse_datetime(f.text)) {
      any_value = true;
    } else if (!is_gap_text(f.text)) {
      all_data = false;
      all_like = all_like && !f.quoted && starts_like_number(f.text);
    }
  });
  s.numeric = all_data && any_value;
  s.number_like = all_like && any_value;
  s.last_empty = trim(last).empty();
  return s;
}

// The field count of most numeric lines (ties: the earliest).
std::size_t data_width(const std::vector<Line>& lines, const std::vector<RowShape>& shapes) {
  std::map<std::size_t, std::pair<std::size_t, std::size_t>> counts;  // fields -> (n, first)
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!shapes[i].numeric) continue;
    auto [it, fresh] = counts.try_emplace(shapes[i].fields, 0, i);
    ++it->second.first;
  }
  std::size_t best = 0, best_n = 0, best_first = 0;
  for (const auto& [fields, nf] : counts) {
    if (nf.first > best_n || (nf.first == best_n && nf.second < best_first)) {
      best = fields, best_n = nf.first, best_first = nf.second;
    }
  }
  return best;
}

std::vector<std::string> header_fields(std::string_view text, char delimiter) {
  std::vector<std::string> out;
  split_fields(text, delimiter, [&](const Field& f) {
    std::string name = unquote(f);
    out.push_back(to_utf8(name).value_or(name));
  });
  return out;
}

bool is_units_row(std::string_view text, char delimiter) {
  bool any = false, all = true;
  split_fields(text, delimiter, [&](const Field& f) {
    const std::string u = to_utf8(unquote(f)).value_or("");
    if (u.empty() || u == "-") return;
    if (is_unit(u)) {
      any = true;
    } else {
      all = false;
    }
  });
  return any && all;
}

// "name [unit]" or "name (unit)": the unit when it is one.
std::string unit_in_name(std::string_view name) {
  name = trim(name);
  if (name.size() < 3 || (name.back() != ']' && name.back() != ')')) return {};
  const std::size_t open = name.rfind(name.back() == ']' ? '[' : '(');
  if (open == std::string_view::npos || open == 0) return {};
  const std::string_view unit = trim(name.substr(open + 1, name.size() - open - 2));
  return is_unit(unit) ? std::string(unit) : std::string{};
}

// ---------------------------------------------------------------------------
// Preamble metadata

struct KeyValue {
  std::string key;  // lower case, '_' as ' '
  std::string_view value;
};

std::optional<KeyValue> key_value(std::string_view line) {
  while (!line.empty() && (line.front() == '#' || line.front() == '%' || line.front() == ';')) {
    line.remove_prefix(1);
  }
  line = trim(line);
  std::size_t at = line.find_first_of(":=");
  if (at == std::string_view::npos) at = line.find_first_of(",;\t");
  if (at == std::string_view::npos || at == 0) return std::nullopt;
  KeyValue kv;
  for (char c : trim(line.substr(0, at))) kv.key += c == '_' ? ' ' : ascii_lower(c);
  kv.value = trim(line.substr(at + 1));
  while (!kv.value.empty() && (kv.value.front() == ',' || kv.value.front() == ';')) {
    kv.value = trim(kv.value.substr(1));
  }
  return kv;
}

// A number at the start of `value` and the unit text after it (lower case, blanks removed).
std::optional<std::pair<double, std::string>> number_and_unit(std::string_view value) {
  double v = 0.0;
  const char* end = value.data() + value.size();
  const auto [ptr, ec] = std::from_chars(value.data(), end, v);
  if (ec != std::errc{} || !std::isfinite(v) || !(v > 0.0)) return std::nullopt;
  std::string unit;
  for (const char* p = ptr; p < end; ++p) {
    if (!is_blank(*p)) unit += ascii_lower(*p);
  }
  return std::pair{v, unit};
}

bool key_has(const std::string& key, std::initializer_list<std::string_view> words) {
  return std::any_of(words.begin(), words.end(),
                     [&](std::string_view w) { return key.find(w) != std::string::npos; });
}

// The sample rate a "key: value" line states, in Hz.
std::optional<double> stated_rate(const KeyValue& kv) {
  const auto nu = number_and_unit(kv.value);
  if (!nu) return std::nullopt;
  const auto& [v, unit] = *nu;
  const bool rate_key = key_has(kv.key, {"sample rate", "sampling rate", "sample frequency",
                                         "sampling frequency", "samplerate", "scan rate"}) ||
                        kv.key == "fs" || kv.key == "sr" || kv.key == "rate";
  if (rate_key) {
    if (unit.empty() || unit == "hz" || unit == "s/s" || unit == "sps" || unit == "sa/s" ||
        unit == "samples/s" || unit == "1/s")
      return v;
    if (unit == "khz" || unit == "ks/s") return v * 1e3;
    return std::nullopt;
  }
  const bool interval_key = key_has(kv.key, {"sample interval", "sampling interval",
                                             "sample period", "sampling period", "time step",
                                             "delta t", "time increment"}) ||
                            kv.key == "dt";
  if (!interval_key) return std::nullopt;
  static constexpr std::pair<std::string_view, double> kUnits[] = {
      {"", 1.0}, {"s", 1.0}, {"sec", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"\xc2\xb5s", 1e-6}};
  for (const auto& [name, scale] : kUnits) {
    if (unit == name) return 1.0 / (v * scale);
  }
  return std::nullopt;
}

// The sample rate the lines before the table state: when they state one, or several that
// agree to 1e-9, and it is finite.
std::optional<double> preamble_rate(const std::vector<Line>& lines, std::size_t stop_line) {
  constexpr double kAgree = 1e-9;  // the same number written twice
  std::optional<double> rate;
  for (const Line& l : lines) {
    if (l.number >= stop_line) break;
    const std::string text = to_utf8(l.text).value_or(std::string{});
    const auto kv = key_value(text);
    if (!kv) continue;
    const auto r = stated_rate(*kv);
    if (!r || !std::isfinite(*r)) continue;
    if (rate && std::abs(*r / *rate - 1.0) > kAgree) return std::nullopt;  // ambiguous
    rate = *r;
  }
  return rate;
}

// ---------------------------------------------------------------------------
// Header and units above the data

// The content lines before index `d` of `lines`, nearest first (at most two).
std::vector<std::size_t> lines_above(const std::vector<Line>& lines, std::size_t d, char delim) {
  std::vector<std::size_t> out;
  for (std::size_t i = d; i-- > 0 && out.size() < 2;) {
    if (lines[i].text.empty() || is_comment(lines[i].text, delim)) continue;
    out.push_back(i);
  }
  return out;
}

// Whether a row of `fields` fields (last one empty or not) names the `columns` data columns.
bool names_columns(const RowShape& row, std::size_t columns, bool trailing) {
  if (row.fields == columns) return true;
  return row.fields == columns + 1 && (row.last_empty || trailing);
}

void take_header(HeadPlan& plan, const std::vector<Line>& lines, std::size_t d) {
  const char delim = plan.dialect.delimiter;
  const auto above = lines_above(lines, d, delim);
  if (above.empty()) return;
  const RowShape p1 = row_shape(lines[above[0]].text, plan.dialect);
  if (!names_columns(p1, plan.columns, plan.trailing_delimiter)) return;
  std::size_t header = above[0];
  if (above.size() == 2 && is_units_row(lines[above[0]].text, delim) &&
      lines[above[1]].number + 1 == lines[above[0]].number &&
      names_columns(row_shape(lines[above[1]].text, plan.dialect), plan.columns,
                    plan.trailing_delimiter)) {
    header = above[1];
    plan.units_line = lines[above[0]].number;
    plan.units = header_fields(lines[above[0]].text, delim);
    plan.units.resize(plan.columns);
  }
  plan.header_line = lines[header].number;
  plan.names = header_fields(lines[header].text, delim);
  plan.names.resize(plan.columns);
  if (plan.units.empty()) {
    for (const std::string& n : plan.names) plan.units.push_back(unit_in_name(n));
  }
}

}  // namespace

// ---------------------------------------------------------------------------

bool is_comment(std::string_view line, char delimiter) {
  if (line.empty()) return false;
  if (line.front() == '#' || line.front() == '%') return true;
  if (line.front() != ';' || delimiter == ';') return false;
  if (line.size() == 1) return true;
  const auto c = static_cast<unsigned char>(line[1]);
  return is_blank(line[1]) || std::isalpha(c) || c >= 0x80;
}

std::optional<std::string> to_utf8(std::string_view line) {
  if (is_text(line)) return std::string(line);
  auto s = iconv_to_utf8(line, "CP1252");
  if (!s || !is_text(*s)) return std::nullopt;
  return s;
}

Utf16 decode_utf16(std::string_view bytes) {
  Utf16 out;
  if (bytes.size() < 2) return out;
  const auto b0 = static_cast<unsigned char>(bytes[0]), b1 = static_cast<unsigned char>(bytes[1]);
  const char* from = nullptr;
  if (b0 == 0xFF && b1 == 0xFE) from = "UTF-16LE";
  if (b0 == 0xFE && b1 == 0xFF) from = "UTF-16BE";
  if (from == nullptr) return out;
  out.is_utf16 = true;
  out.text = iconv_to_utf8(bytes.substr(2), from);
  return out;
}

bool is_gap_text(std::string_view t) {
  t = trim(t);
  if (t.empty()) return true;
  static constexpr std::string_view kGaps[] = {"nan", "-nan", "+nan", "na", "n/a", "#n/a", "null"};
  return std::any_of(std::begin(kGaps), std::end(kGaps),
                     [&](std::string_view g) { return iequals(t, g); });
}

std::string_view head_window(std::string_view input, bool complete) {
  if (complete && input.size() <= kHeadBytes) return input;
  const std::string_view block = input.substr(0, std::min(input.size(), kHeadBytes));
  const std::size_t nl = block.rfind('\n');
  return nl == std::string_view::npos ? block : block.substr(0, nl + 1);
}

HeadPlan analyse_head(std::string_view window, bool complete, const CsvOptions& options) {
  const std::vector<Line> lines = window_lines(window, complete);
  HeadPlan plan;
  plan.dialect = detect_dialect(lines, options);
  std::vector<RowShape> shapes(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Line& l = lines[i];
    if (l.text.empty() || is_comment(l.text, plan.dialect.delimiter) || !is_text(l.text)) continue;
    shapes[i] = row_shape(l.text, plan.dialect);
  }
  const std::size_t width = data_width(lines, shapes);
  std::size_t d = 0;
  while (d < lines.size() && !(shapes[d].fields == width && (shapes[d].numeric || shapes[d].number_like))) ++d;
  if (d == lines.size()) return plan;  // no data row in the head: the parser decides per line
  plan.data_line = lines[d].number;
  plan.trailing_delimiter =
      plan.dialect.delimiter != ' ' && width >= 2 &&
      std::all_of(shapes.begin() + static_cast<std::ptrdiff_t>(d), shapes.end(),
                  [&](const RowShape& s) { return !s.numeric || s.fields != width || s.last_empty; });
  plan.columns = plan.trailing_delimiter ? width - 1 : width;
  take_header(plan, lines, d);
  plan.sample_rate_hz = preamble_rate(lines, plan.header_line ? plan.header_line : plan.data_line);
  return plan;
}

// ---------------------------------------------------------------------------
// Date-times

namespace {

// Reads exactly `n` digits at s[pos]; advances pos.
std::optional<int> digits(std::string_view s, std::size_t& pos, std::size_t n) {
  if (pos + n > s.size()) return std::nullopt;
  int v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[pos + i];
    if (c < '0' || c > '9') return std::nullopt;
    v = 10 * v + (c - '0');
  }
  pos += n;
  return v;
}

bool expect(std::string_view s, std::size_t& pos, std::string_view chars) {
  if (pos >= s.size() || chars.find(s[pos]) == std::string_view::npos) return false;
  ++pos;
  return true;
}

// "hh:mm[:ss[.fff]]" at pos: seconds of the day and the fraction.
std::optional<DateTime> time_of_day(std::string_view s, std::size_t& pos) {
  const auto h = digits(s, pos, 2);
  if (!h || !expect(s, pos, ":")) return std::nullopt;
  const auto m = digits(s, pos, 2);
  if (!m) return std::nullopt;
  int sec = 0;
  double frac = 0.0;
  if (pos < s.size() && s[pos] == ':') {
    ++pos;
    const auto ss = digits(s, pos, 2);
    if (!ss) return std::nullopt;
    sec = *ss;
    if (pos < s.size() && (s[pos] == '.' || s[pos] == ',')) {
      const std::size_t start = pos + 1;
      std::size_t end = start;
      while (end < s.size() && s[end] >= '0' && s[end] <= '9') ++end;
      if (end == start) return std::nullopt;
      double scale = 0.1;
      for (std::size_t i = start; i < end; ++i, scale /= 10) frac += (s[i] - '0') * scale;
      pos = end;
    }
  }
  if (*h > 23 || *m > 59 || sec > 60) return std::nullopt;
  return DateTime{std::int64_t{*h} * 3600 + *m * 60 + sec, frac};
}

// "Z", "+hh:mm", "-hhmm" or nothing: the offset east of UTC in seconds.
std::optional<int> zone_offset(std::string_view s, std::size_t& pos) {
  if (pos == s.size()) return 0;
  if (s[pos] == 'Z' || s[pos] == 'z') return ++pos, 0;
  if (s[pos] != '+' && s[pos] != '-') return std::nullopt;
  const int sign = s[pos++] == '-' ? -1 : 1;
  const auto h = digits(s, pos, 2);
  if (!h) return std::nullopt;
  if (pos < s.size() && s[pos] == ':') ++pos;
  const auto m = digits(s, pos, 2);
  if (!m) return std::nullopt;
  return sign * (*h * 3600 + *m * 60);
}

// "YYYY-MM-DD", "YYYY/MM/DD" or "DD.MM.YYYY": days since 1970-01-01.
std::optional<std::int64_t> date_days(std::string_view s, std::size_t& pos) {
  std::optional<int> y, m, d;
  if (s.size() >= 10 && s[2] == '.' && s[5] == '.') {
    d = digits(s, pos, 2), ++pos, m = digits(s, pos, 2), ++pos, y = digits(s, pos, 4);
  } else {
    y = digits(s, pos, 4);
    if (!y || !expect(s, pos, "-/")) return std::nullopt;
    const char sep = s[pos - 1];
    m = digits(s, pos, 2);
    if (!m || pos >= s.size() || s[pos++] != sep) return std::nullopt;
    d = digits(s, pos, 2);
  }
  if (!y || !m || !d) return std::nullopt;
  const std::chrono::year_month_day ymd{std::chrono::year{*y},
                                        std::chrono::month{static_cast<unsigned>(*m)},
                                        std::chrono::day{static_cast<unsigned>(*d)}};
  if (!ymd.ok()) return std::nullopt;
  return std::chrono::sys_days{ymd}.time_since_epoch().count();
}

}  // namespace

std::optional<DateTime> parse_datetime(std::string_view text) {
  const std::string_view s = trim(text);
  std::size_t pos = 0;
  if (s.size() >= 8 && s[2] == ':') {  // a bare time of day
    auto t = time_of_day(s, pos);
    if (!t || pos != s.size()) return std::nullopt;
    return t;
  }
  const auto days = date_days(s, pos);
  if (!days || !expect(s, pos, "T ")) return std::nullopt;
  auto t = time_of_day(s, pos);
  if (!t) return std::nullopt;
  const auto zone = zone_offset(s, pos);
  if (!zone || pos != s.size()) return std::nullopt;
  t->seconds += *days * 86400 - *zone;
  return t;
}

// ---------------------------------------------------------------------------
// Units

namespace {

// Unit symbols (after an optional SI prefix) and whole words that are units.
constexpr std::string_view kUnitSymbols[] = {
    "s",   "m",   "g",   "N",   "V",    "Hz",  "rad", "Pa",  "A",     "W",    "K",   "bar",
    "lbf", "lb",  "in",  "ft",  "mil",  "ips", "rpm", "deg", "dB",    "ohm",  "C",   "gn",
    "sec", "min", "h",   "Ohm", "inch", "psi", "G",   "cnt", "counts", "rev", "\xc2\xb0"};
constexpr std::string_view kPrefixes[] = {"p", "n", "u", "\xc2\xb5", "\xce\xbc", "m", "c", "k", "M",
                                          "G"};

bool is_unit_word(std::string_view w) {
  auto known = [](std::string_view x) {
    return std::find(std::begin(kUnitSymbols), std::end(kUnitSymbols), x) != std::end(kUnitSymbols);
  };
  if (known(w) || w == "%") return true;
  for (std::string_view p : kPrefixes) {
    if (w.size() > p.size() && w.starts_with(p) && known(w.substr(p.size()))) return true;
  }
  return false;
}

bool is_unit_separator(char c) {
  return c == '/' || c == '*' || c == '^' || c == '(' || c == ')' || c == '.' || c == '-' ||
         c == ' ' || (c >= '0' && c <= '9');
}

}  // namespace

bool is_unit(std::string_view text) {
  std::string_view s = trim(text);
  if (s.size() >= 2 && ((s.front() == '[' && s.back() == ']') ||
                        (s.front() == '(' && s.back() == ')'))) {
    s = trim(s.substr(1, s.size() - 2));
  }
  if (s.empty() || s.size() > 24) return false;
  bool any = false;
  std::size_t i = 0;
  while (i < s.size()) {
    if (is_unit_separator(s[i])) {
      ++i;
      continue;
    }
    if (s.substr(i, 2) == "\xc2\xb2" || s.substr(i, 2) == "\xc2\xb3" ||
        s.substr(i, 2) == "\xc2\xb7") {  // ², ³, ·
      i += 2;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && !is_unit_separator(s[j]) && s.substr(j, 2) != "\xc2\xb2" &&
           s.substr(j, 2) != "\xc2\xb3" && s.substr(j, 2) != "\xc2\xb7")
      ++j;
    if (!is_unit_word(s.substr(i, j - i))) return false;
    any = true;
    i = j;
  }
  return any;
}

}  // namespace sdofid::detail::csv
