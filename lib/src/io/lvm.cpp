// parse_lvm: NI LabVIEW measurement text files (issue 23, item 2), behind the TimeRecord type.
// The layout (Writer_Version 2): a file header block and, per data segment, a segment header
// block, each ended by ***End_of_Header***; then the column names and the data rows.
#include "sdofid/io/lvm.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "io/file_kind.hpp"
#include "output/format.hpp"

namespace sdofid {
namespace {

constexpr std::string_view kEndOfHeader = "***End_of_Header***";
// Delta_X of the channels agree to 1e-9 relative (LabVIEW writes them from one timing source).
constexpr double kSameIntervalRelative = 1e-9;

// Lines of the text, numbered from 1, without their line break.
struct LineReader {
  std::string_view text;
  std::size_t pos = 0, line = 0;
  bool next(std::string_view& out) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    out = text.substr(pos, end - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = end + 1;
    ++line;
    return true;
  }
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == sep) {
      out.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

enum class XColumns { kNo, kOne, kMulti };

struct FileHeader {
  char separator = '\t';
  char decimal = '.';
  XColumns x = XColumns::kOne;
};

struct Segment {
  std::size_t channels = 0;
  std::vector<double> delta_x, x0;
  std::vector<std::string> units, names;
};

// The key of a header line: up to the first tab or comma (the separator is not known yet in
// the file header), and the value after it.
std::pair<std::string_view, std::string_view> key_value(std::string_view line) {
  const std::size_t p = line.find_first_of("\t,");
  if (p == std::string_view::npos) return {trim(line), {}};
  std::string_view rest = line.substr(p + 1);
  const std::size_t q = rest.find(line[p]);  // the same separator ("Decimal_Separator\t,")
  return {trim(line.substr(0, p)), trim(q == std::string_view::npos ? rest : rest.substr(0, q))};
}

void apply_file_key(FileHeader& h, std::string_view key, std::string_view value) {
  if (key == "Separator") h.separator = value == "Comma" ? ',' : '\t';
  if (key == "Decimal_Separator" && !value.empty()) h.decimal = value.front();
  if (key == "X_Columns") {
    h.x = value == "No" ? XColumns::kNo : value == "Multi" ? XColumns::kMulti : XColumns::kOne;
  }
}

Expected<FileHeader> file_header(LineReader& r, const std::string& source) {
  std::string_view line;
  if (!r.next(line) || !trim(line).starts_with("LabVIEW Measurement")) {
    return make_error(ErrorCode::kMalformedInput,
                      "not a LabVIEW measurement file (no 'LabVIEW Measurement' first line)",
                      source, 1);
  }
  FileHeader h;
  while (r.next(line)) {
    const auto [key, value] = key_value(line);
    if (key == kEndOfHeader) return h;
    apply_file_key(h, key, value);
  }
  return make_error(ErrorCode::kMalformedInput,
                    "the file header has no ***End_of_Header*** line", source, r.line);
}

// A number with the file's decimal separator; an empty or NaN cell is a gap (NaN).
std::optional<double> number(std::string_view cell, char decimal) {
  if (cell.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::string s(cell);
  if (decimal != '.') {
    for (char& c : s) c = c == decimal ? '.' : c;
  }
  double v = 0.0;
  const char* b = s.data() + (s.front() == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || std::isinf(v)) return std::nullopt;
  return v;
}

std::vector<double> numbers(const std::vector<std::string_view>& fields, char decimal) {
  std::vector<double> out;
  for (std::size_t i = 1; i < fields.size(); ++i) {
    if (fields[i].empty()) continue;
    if (auto v = number(fields[i], decimal); v && std::isfinite(*v)) out.push_back(*v);
  }
  return out;
}

void apply_segment_key(Segment& s, const std::vector<std::string_view>& f, char decimal) {
  const std::string_view key = f.front();
  if (key == "Channels" && f.size() > 1) s.channels = static_cast<std::size_t>(number(f[1], '.').value_or(0));
  if (key == "Delta_X") s.delta_x = numbers(f, decimal);
  if (key == "X0") s.x0 = numbers(f, decimal);
  if (key == "Y_Unit_Label") {
    for (std::size_t i = 1; i < f.size(); ++i) s.units.emplace_back(f[i]);
  }
}

// The sample interval all channels share.
Expected<double> interval(const Segment& s, const std::string& source, std::size_t line) {
  if (s.delta_x.empty() || !(s.delta_x.front() > 0.0)) {
    return make_error(ErrorCode::kMalformedInput,
                      "the segment header states no positive Delta_X (the sample interval)",
                      source, line);
  }
  const double dx = s.delta_x.front();
  for (double d : s.delta_x) {
    if (std::abs(d - dx) > kSameIntervalRelative * dx) {
      return make_error(ErrorCode::kMalformedInput,
                        "the channels have different Delta_X (" + detail::significant(dx, 9) +
                            " and " + detail::significant(d, 9) + " s)",
                        source, line);
    }
  }
  return dx;
}

// The segment header up to its end, then the column-name line.
Expected<Segment> segment_header(LineReader& r, const FileHeader& h, const std::string& source) {
  Segment s;
  std::string_view line;
  bool ended = false;
  while (!ended && r.next(line)) {
    const auto f = split(line, h.separator);
    if (f.front() == kEndOfHeader) {
      ended = true;
    } else if (!f.front().empty()) {
      apply_segment_key(s, f, h.decimal);
    }
  }
  if (!ended) {
    return make_error(ErrorCode::kMalformedInput,
                      "the segment header has no ***End_of_Header*** line", source, r.line);
  }
  while (r.next(line) && trim(line).empty()) {
  }
  for (std::string_view n : split(line, h.separator)) s.names.emplace_back(n);
  if (s.channels == 0) s.channels = s.delta_x.size();
  if (s.channels == 0) {
    return make_error(ErrorCode::kMalformedInput, "the segment header states no channels",
                      source, r.line);
  }
  return s;
}

// The file column of channel c (0-based) under the X_Columns layout.
std::size_t y_column(XColumns x, std::size_t c) {
  return x == XColumns::kNo ? c : x == XColumns::kOne ? c + 1 : 2 * c + 1;
}

// One data row into the channels; false (and `err`) on a short row or a bad cell.
bool read_row(const std::vector<std::string_view>& f, const FileHeader& h, TimeRecord& rec,
              std::size_t line, Error& err) {
  for (std::size_t c = 0; c < rec.channels.size(); ++c) {
    const std::size_t col = y_column(h.x, c);
    if (col >= f.size()) {
      err = Error{ErrorCode::kMalformedInput,
                  std::to_string(f.size()) + " field(s), the header's channels need " +
                      std::to_string(y_column(h.x, rec.channels.size() - 1) + 1),
                  rec.source, line, 0};
      return false;
    }
    const auto v = number(f[col], h.decimal);
    if (!v) {
      err = Error{ErrorCode::kMalformedInput, "not a number: \"" + std::string(f[col]) + "\"",
                  rec.source, line, col + 1};
      return false;
    }
    rec.channels[c].values.push_back(*v);
  }
  return true;
}

// The channels of the segment, named from the column-name line, with their units.
TimeRecord empty_record(const Segment& s, const FileHeader& h, const std::string& source) {
  TimeRecord rec;
  rec.source = source;
  rec.channels.resize(s.channels);
  for (std::size_t c = 0; c < s.channels; ++c) {
    const std::size_t col = y_column(h.x, c);
    Channel& ch = rec.channels[c];
    ch.name = col < s.names.size() && !s.names[col].empty() ? s.names[col] : "ch" + std::to_string(c + 1);
    ch.file_column = col + 1;
    if (c < s.units.size()) ch.unit = s.units[c];
  }
  return rec;
}

// Data rows up to the end or the next segment header (a row that does not start with a
// number, with an ***End_of_Header*** after it); returns how many segments follow.
Expected<std::size_t> data_rows(LineReader& r, const FileHeader& h, TimeRecord& rec) {
  std::string_view line;
  Error err;
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split(line, h.separator);
    if (!f.front().empty() && !number(f.front(), h.decimal)) {
      const std::size_t at = r.line;
      std::size_t more = 0;
      while (r.next(line)) more += split(line, h.separator).front() == kEndOfHeader ? 1 : 0;
      if (more > 0) return more;
      return make_error(ErrorCode::kMalformedInput,
                        "not a number: \"" + std::string(f.front()) + "\"", rec.source, at, 1);
    }
    if (!read_row(f, h, rec, r.line, err)) return std::unexpected(err);
  }
  return 0;
}

}  // namespace

std::string LvmRecord::describe() const {
  std::string s = "read as LabVIEW measurement: " + std::to_string(record.channels.size()) +
                  " channel(s) (";
  for (std::size_t c = 0; c < record.channels.size(); ++c) {
    const Channel& ch = record.channels[c];
    s += (c ? ", " : "") + ch.name + (ch.unit.empty() ? "" : " [" + ch.unit + "]");
  }
  s += "), Delta_X " + detail::significant(1.0 / record.sample_rate_hz, 6) + " s";
  if (segments > 1) {
    s += "; the file has " + std::to_string(segments) + " segments: only the first is analysed";
  }
  return s;
}

bool is_lvm_file(const std::filesystem::path& p) { return detail::lower_extension(p) == ".lvm"; }

Expected<LvmRecord> parse_lvm(std::string_view text, const std::string& source) {
  LineReader r{text};
  auto h = file_header(r, source);
  if (!h) return std::unexpected(h.error());
  auto seg = segment_header(r, *h, source);
  if (!seg) return std::unexpected(seg.error());
  auto dx = interval(*seg, source, r.line);
  if (!dx) return std::unexpected(dx.error());
  LvmRecord out;
  out.record = empty_record(*seg, *h, source);
  auto more = data_rows(r, *h, out.record);
  if (!more) return std::unexpected(more.error());
  out.segments = 1 + *more;
  TimeRecord& rec = out.record;
  const std::size_t n = rec.channels.front().values.size();
  if (n < 2) {
    return make_error(ErrorCode::kMalformedInput,
                      "too few data rows: " + std::to_string(n), source, r.line);
  }
  const double x0 = seg->x0.empty() ? 0.0 : seg->x0.front();
  rec.time_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) rec.time_s[i] = x0 + static_cast<double>(i) * *dx;
  rec.sample_rate_hz = 1.0 / *dx;
  rec.time_from_sample_rate = true;
  return out;
}

Expected<LvmRecord> read_lvm(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, "cannot be opened for reading", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_lvm(ss.str(), path.string());
}

}  // namespace sdofid
