// Universal File Format dataset 58 / 58b reader and writer.
//
// Layout of a dataset-58 block (SDRC universal dataset 58, "Function at Nodal DOF"):
//     "    -1"                      start of the block
//     "    58" | "    58b ..."      dataset number (58b: binary, see below)
//     records 1-5                   ID lines (80A1)
//     record 6                      DOF identification, Format(2(I5,I10),2(1X,10A1,I10,I4))
//     record 7                      data form, Format(3I10,3E13.5)
//     records 8-11                  abscissa / ordinate / denominator / z-axis characteristics,
//                                   Format(I10,3I5,2(1X,20A1))
//     record 12                     data (ASCII: fixed-width E fields; 58b: binary bytes)
//     "    -1"                      end of the block
// 58b identifier line: Format(I6,1A1,I6,I6,I12,I12,I6,I6,I12,I12) = 58, 'b', byte order
// (1 little, 2 big endian), floating-point format (1 DEC VMS, 2 IEEE 754, 3 IBM 370), number
// of ASCII lines that follow (11), number of binary bytes after them, 4 unused fields.
#include "sdofid/io/uff.hpp"

#include "sdofid/io/frf_quantity.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <limits>
#include <new>
#include <numbers>
#include <optional>
#include <system_error>

#if __has_include(<unistd.h>)
#include <unistd.h>
#define SDOFID_UFF_HAVE_UNISTD 1
#endif

namespace sdofid {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kHeaderRecords = 11;  // records 1-11 precede the data

// ---------------------------------------------------------------------------------------------
// Text helpers

bool is_space(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || c == '\0' || c == '\x1a';
}

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool is_blank(std::string_view s) noexcept {
  return trim(s).empty();
}
bool is_minus_one(std::string_view s) noexcept {
  return trim(s) == "-1";
}

// The `width` characters of `line` from 1-based column `column` (clipped to the line).
std::string_view columns(std::string_view line, std::size_t column, std::size_t width) noexcept {
  const std::size_t begin = column - 1;
  if (begin >= line.size()) return {};
  return line.substr(begin, width);
}

struct Token {
  std::string_view text;
  std::size_t column = 0;  // 1-based
};

void tokenize(std::string_view line, std::vector<Token>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > begin) out.push_back({line.substr(begin, i - begin), begin + 1});
  }
}

std::optional<long long> parse_integer(std::string_view s) noexcept {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

// A Fortran real: E or D exponent, or an exponent without its letter ("1.5-100").
std::optional<double> parse_real(std::string_view s) noexcept {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.size() > 60) return std::nullopt;
  char buf[64];
  std::size_t n = 0;
  bool has_exponent_letter = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == 'D' || c == 'd' || c == 'Q' || c == 'q') c = 'E';
    if (c == 'E' || c == 'e') has_exponent_letter = true;
    if (!has_exponent_letter && i > 0 && (c == '+' || c == '-') &&
        (std::isdigit(static_cast<unsigned char>(s[i - 1])) || s[i - 1] == '.')) {
      buf[n++] = 'E';
      has_exponent_letter = true;
    }
    buf[n++] = c;
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(buf, buf + n, value);
  if (ec != std::errc() || ptr != buf + n) return std::nullopt;
  return value;
}

// "58", "58b ...", "151": the dataset number at the start of a dataset's identifier line and
// what follows it; nullopt when the line does not start with one.
struct DatasetId {
  long long number = 0;
  bool binary = false;
  std::string_view rest;   // after the number and its 'b'
  std::size_t column = 0;  // 1-based column of the number
};

std::optional<DatasetId> dataset_id(std::string_view line) noexcept {
  const std::string_view t = trim(line);
  std::size_t digits = 0;
  while (digits < t.size() && std::isdigit(static_cast<unsigned char>(t[digits]))) ++digits;
  if (digits == 0 || digits > 9) return std::nullopt;
  DatasetId id;
  id.column = static_cast<std::size_t>(t.data() - line.data()) + 1;
  std::from_chars(t.data(), t.data() + digits, id.number);
  id.rest = t.substr(digits);
  if (!id.rest.empty() && (id.rest.front() == 'b' || id.rest.front() == 'B')) {
    id.binary = true;
    id.rest.remove_prefix(1);
  }
  if (!id.rest.empty() && !is_space(id.rest.front())) return std::nullopt;
  return id;
}

std::string quoted(std::string_view s) {
  s = trim(s);
  std::string out = "'";
  for (char c : s.substr(0, 40)) out += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
  if (s.size() > 40) out += "...";
  out += "'";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Reading

struct Line {
  std::string_view text;  // without its line end
  std::size_t number = 0;
};

// Walks the file line by line or byte by byte, counting LF bytes for line numbers.
class Cursor {
 public:
  explicit Cursor(std::string_view data) : data_(data) {}

  [[nodiscard]] bool at_end() const noexcept { return pos_ >= data_.size(); }
  [[nodiscard]] std::size_t pos() const noexcept { return pos_; }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }  // of the next byte
  [[nodiscard]] std::size_t remaining() const noexcept { return data_.size() - pos_; }
  [[nodiscard]] std::string_view data() const noexcept { return data_; }

  std::optional<Line> next_line() noexcept {
    if (at_end()) return std::nullopt;
    const std::size_t eol = data_.find('\n', pos_);
    const std::size_t end = eol == std::string_view::npos ? data_.size() : eol;
    std::string_view text = data_.substr(pos_, end - pos_);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    Line line{text, line_};
    pos_ = eol == std::string_view::npos ? data_.size() : eol + 1;
    ++line_;
    return line;
  }

  void advance(std::size_t bytes) noexcept {
    bytes = std::min(bytes, remaining());
    line_ += static_cast<std::size_t>(
        std::count(data_.begin() + static_cast<std::ptrdiff_t>(pos_),
                   data_.begin() + static_cast<std::ptrdiff_t>(pos_ + bytes), '\n'));
    pos_ += bytes;
  }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

// Byte offset just past the "-1" line that closes binary data ending at `pos`, if that line is
// there: directly (the standard) or after line ends/blanks (some writers add a newline).
std::optional<std::size_t> terminator_after(std::string_view data, std::size_t pos) noexcept {
  std::size_t p = pos;
  while (p < data.size() &&
         (data[p] == '\r' || data[p] == '\n' || data[p] == ' ' || data[p] == '\t'))
    ++p;
  if (data.substr(p, 2) != "-1") return std::nullopt;
  p += 2;
  while (p < data.size() && (data[p] == ' ' || data[p] == '\t' || data[p] == '\r')) ++p;
  if (p == data.size()) return p;
  if (data[p] != '\n') return std::nullopt;
  return p + 1;
}

struct BinaryHeader {
  long long byte_order = 0, fp_format = 0, ascii_lines = 0, bytes = 0;
};

constexpr const char* kRecord7Names[] = {"ordinate data type", "number of points",
                                         "abscissa spacing",   "abscissa minimum",
                                         "abscissa increment", "z-axis value"};

class Reader {
 public:
  Reader(std::string_view content, std::string_view source) : cur_(content), source_(source) {}

  Expected<std::vector<UffFunction>> run();

 private:
  std::unexpected<Error> fail(std::string message, std::size_t line, std::size_t column = 0,
                              ErrorCode code = ErrorCode::kMalformedInput) const {
    return make_error(code, std::move(message), std::string(source_), line, column);
  }

  Expected<BinaryHeader> parse_binary_header(const Line& id, std::string_view rest);
  Expected<void> skip_dataset(const Line& start, long long number, bool binary,
                              std::string_view rest, const Line& id);
  Expected<void> skip_binary_tail(const Line& start, const std::string& what, std::size_t bytes,
                                  const Line& id);
  Expected<UffFunction> read_block58(const Line& start, const Line& id, bool binary,
                                     std::string_view rest);
  Expected<void> parse_record6(const Line& l, UffFunction& f);
  Expected<long long> parse_record7(const Line& l, UffFunction& f);
  Expected<void> parse_axis(const Line& l, int record, UffAxis& axis);
  Expected<void> read_ascii_data(const Line& start, const Line& record7, long long points,
                                 UffFunction& f);
  Expected<void> read_binary_data(const Line& start, const Line& id, const Line& record7,
                                  const BinaryHeader& bh, long long points, UffFunction& f);

  Cursor cur_;
  std::string_view source_;
  std::vector<Token> tokens_;
  std::size_t last_end_line_ = 0;    // line of the "-1" that closed the previous dataset
  std::size_t last_start_line_ = 0;  // its opening line
};

Expected<std::vector<UffFunction>> Reader::run() {
  std::vector<UffFunction> functions;
  std::vector<long long> other_numbers;
  if (cur_.data().substr(0, 3) == "\xEF\xBB\xBF") cur_.advance(3);
  while (auto line = cur_.next_line()) {
    if (is_blank(line->text)) continue;
    if (!is_minus_one(line->text)) {
      if (last_end_line_ == 0) {
        return fail("not a universal file: expected '    -1' to open a dataset, found " +
                        quoted(line->text),
                    line->number);
      }
      if (dataset_id(line->text)) {
        return fail("missing '-1' terminator: the dataset that starts at line " +
                        std::to_string(last_start_line_) +
                        " has no end of its own (the '-1' at line " +
                        std::to_string(last_end_line_) + " opens the dataset " +
                        quoted(line->text) + " of line " + std::to_string(line->number) + ")",
                    last_end_line_);
      }
      return fail("expected '    -1' to open a dataset after the one ending at line " +
                      std::to_string(last_end_line_) + ", found " + quoted(line->text),
                  line->number);
    }
    const Line start = *line;
    const auto id = cur_.next_line();
    if (!id) {
      return fail(
          "truncated block: the file ends after the '-1' of line " + std::to_string(start.number),
          cur_.line());
    }
    // Dataset number, optionally followed by 'b' (binary) and the binary header fields.
    const auto ds = dataset_id(id->text);
    if (!ds) {
      return fail("expected a dataset number after the '-1' of line " +
                      std::to_string(start.number) + ", found " + quoted(id->text),
                  id->number, 1);
    }
    const long long number = ds->number;
    const bool binary = ds->binary;
    const std::string_view rest = ds->rest;
    if (number == 58) {
      auto f = read_block58(start, *id, binary, rest);
      if (!f) return std::unexpected(std::move(f.error()));
      f->index = functions.size() + 1;
      functions.push_back(std::move(*f));
    } else {
      if (auto skipped = skip_dataset(start, number, binary, rest, *id); !skipped) {
        return std::unexpected(std::move(skipped.error()));
      }
      if (std::find(other_numbers.begin(), other_numbers.end(), number) == other_numbers.end()) {
        other_numbers.push_back(number);
      }
    }
    last_start_line_ = start.number;
  }
  if (functions.empty()) {
    std::string message = "no dataset 58 in the file";
    if (other_numbers.empty()) {
      message += last_end_line_ == 0 ? " (it holds no dataset at all)" : "";
    } else {
      message += " (it holds dataset";
      message += other_numbers.size() > 1 ? "s " : " ";
      for (std::size_t i = 0; i < other_numbers.size(); ++i) {
        message += (i ? ", " : "") + std::to_string(other_numbers[i]);
      }
      message += ")";
    }
    return fail(std::move(message), 0);
  }
  return functions;
}

Expected<BinaryHeader> Reader::parse_binary_header(const Line& id, std::string_view rest) {
  tokenize(rest, tokens_);
  static constexpr const char* kNames[] = {"byte ordering method", "floating-point format",
                                           "number of ASCII lines", "number of binary bytes"};
  long long values[4] = {};
  const std::size_t offset = static_cast<std::size_t>(rest.data() - id.text.data());
  for (std::size_t i = 0; i < 4; ++i) {
    if (i >= tokens_.size()) {
      return fail(std::string("binary header line lacks field ") + std::to_string(i + 3) + " (" +
                      kNames[i] + ")",
                  id.number, id.text.size() + 1);
    }
    const auto v = parse_integer(tokens_[i].text);
    if (!v || *v < 0) {
      return fail(std::string("binary header field ") + std::to_string(i + 3) + " (" + kNames[i] +
                      "): " + quoted(tokens_[i].text) + " is not a non-negative integer",
                  id.number, offset + tokens_[i].column);
    }
    values[i] = *v;
  }
  BinaryHeader bh{values[0], values[1], values[2], values[3]};
  const auto col = [&](std::size_t i) { return offset + tokens_[i].column; };
  if (bh.byte_order != 1 && bh.byte_order != 2) {
    return fail("unsupported binary byte ordering method " + std::to_string(bh.byte_order) +
                    " (1 little endian or 2 big endian are supported)",
                id.number, col(0));
  }
  if (bh.fp_format != 2) {
    const char* name = bh.fp_format == 1 ? "DEC VMS" : bh.fp_format == 3 ? "IBM 5/370" : "unknown";
    return fail("unsupported binary floating-point format " + std::to_string(bh.fp_format) + " (" +
                    name + "); only 2 (IEEE 754) is supported",
                id.number, col(1));
  }
  return bh;
}

Expected<void> Reader::skip_binary_tail(const Line& start, const std::string& what,
                                        std::size_t bytes, const Line& id) {
  if (bytes > cur_.remaining()) {
    return fail("binary data of " + what + " (line " + std::to_string(start.number) +
                    ") runs past the end of the file: the header declares " +
                    std::to_string(bytes) + " bytes, " + std::to_string(cur_.remaining()) +
                    " remain",
                id.number);
  }
  const std::size_t data_end = cur_.pos() + bytes;
  const auto after = terminator_after(cur_.data(), data_end);
  cur_.advance(bytes);
  if (!after) {
    return fail("missing '-1' terminator after the " + std::to_string(bytes) +
                    " bytes of binary data of " + what + " that starts at line " +
                    std::to_string(start.number),
                cur_.line());
  }
  cur_.advance(*after - data_end);
  last_end_line_ = cur_.line() - 1;
  return {};
}

Expected<void> Reader::skip_dataset(const Line& start, long long number, bool binary,
                                    std::string_view rest, const Line& id) {
  const std::string what = "dataset " + std::to_string(number) + (binary ? "b" : "");
  if (binary) {
    auto bh = parse_binary_header(id, rest);
    if (!bh) return std::unexpected(std::move(bh.error()));
    for (long long i = 0; i < bh->ascii_lines; ++i) {
      if (!cur_.next_line()) {
        return fail("truncated block: the file ends in the ASCII header of " + what +
                        " that starts at line " + std::to_string(start.number),
                    cur_.line());
      }
    }
    return skip_binary_tail(start, what, static_cast<std::size_t>(bh->bytes), id);
  }
  while (auto line = cur_.next_line()) {
    if (is_minus_one(line->text)) {
      last_end_line_ = line->number;
      return {};
    }
  }
  return fail("missing '-1' terminator: " + what + " that starts at line " +
                  std::to_string(start.number) + " runs to the end of the file",
              cur_.line());
}

Expected<UffFunction> Reader::read_block58(const Line& start, const Line& id, bool binary,
                                           std::string_view rest) {
  UffFunction f;
  f.line = start.number;
  f.binary = binary;
  BinaryHeader bh;
  if (binary) {
    auto parsed = parse_binary_header(id, rest);
    if (!parsed) return std::unexpected(std::move(parsed.error()));
    bh = *parsed;
    if (bh.ascii_lines != static_cast<long long>(kHeaderRecords)) {
      return fail("unsupported 58b header: " + std::to_string(bh.ascii_lines) +
                      " ASCII header lines declared, dataset 58 has 11",
                  id.number);
    }
  }
  Line records[kHeaderRecords];
  for (std::size_t k = 0; k < kHeaderRecords; ++k) {
    const auto l = cur_.next_line();
    if (!l) {
      return fail(
          "truncated block: the file ends in the header of the dataset 58 block that "
          "starts at line " +
              std::to_string(start.number) + " (record " + std::to_string(k + 1) +
              " of 11 is missing)",
          cur_.line());
    }
    if (is_minus_one(l->text)) {
      return fail("truncated block: the '-1' at line " + std::to_string(l->number) +
                      " ends the dataset 58 block that starts at line " +
                      std::to_string(start.number) + " after " + std::to_string(k) +
                      " of its 11 header records",
                  l->number);
    }
    records[k] = *l;
  }
  for (std::size_t k = 0; k < 5; ++k) f.id_lines[k] = std::string(trim(records[k].text));
  if (auto r = parse_record6(records[5], f); !r) return std::unexpected(std::move(r.error()));
  const auto points = parse_record7(records[6], f);
  if (!points) return std::unexpected(std::move(points.error()));
  UffAxis* axes[4] = {&f.abscissa, &f.ordinate, &f.denominator, &f.z_axis};
  for (int k = 0; k < 4; ++k) {
    if (auto r = parse_axis(records[7 + k], 8 + k, *axes[k]); !r) {
      return std::unexpected(std::move(r.error()));
    }
  }
  const auto data = binary ? read_binary_data(start, id, records[6], bh, *points, f)
                           : read_ascii_data(start, records[6], *points, f);
  if (!data) return std::unexpected(std::move(data.error()));
  return f;
}

Expected<void> Reader::parse_record6(const Line& l, UffFunction& f) {
  struct Field {
    std::size_t column, width;
    const char* name;
    int* target;  // null: text field
    std::string* text;
  };
  const Field fields[] = {
      {1, 5, "function type", &f.function_type, nullptr},
      {6, 10, "function identification number", &f.function_id, nullptr},
      {16, 5, "version number", &f.version_number, nullptr},
      {21, 10, "load case", &f.load_case, nullptr},
      {31, 11, "response entity name", nullptr, &f.response_entity},
      {42, 10, "response node", &f.response_node, nullptr},
      {52, 4, "response direction", &f.response_direction, nullptr},
      {56, 11, "reference entity name", nullptr, &f.reference_entity},
      {67, 10, "reference node", &f.reference_node, nullptr},
      {77, 4, "reference direction", &f.reference_direction, nullptr},
  };
  // Fixed columns first (the standard; entity names may hold blanks), blank-separated second.
  std::optional<Error> fixed_error;
  for (const Field& fd : fields) {
    const std::string_view s = columns(l.text, fd.column, fd.width);
    if (fd.text) {
      *fd.text = std::string(trim(s));
      continue;
    }
    const auto v = parse_integer(s);
    const bool blank_ok = is_blank(s) && fd.target != &f.function_type;
    if ((!v && !blank_ok) ||
        (v && (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()))) {
      fixed_error =
          fail(std::string("record 6 (DOF identification) field ") +
                   std::to_string(&fd - fields + 1) + " (" + fd.name +
                   "): " + (is_blank(s) ? std::string("blank") : quoted(s)) + " is not an integer",
               l.number, fd.column)
              .error();
      break;
    }
    *fd.target = v ? static_cast<int>(*v) : 0;
  }
  if (!fixed_error) return {};
  tokenize(l.text, tokens_);
  if (tokens_.size() == 10) {
    bool ok = true;
    std::size_t i = 0;
    for (const Field& fd : fields) {
      const Token& tk = tokens_[i++];
      if (fd.text) {
        *fd.text = std::string(tk.text);
        continue;
      }
      const auto v = parse_integer(tk.text);
      if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
        ok = false;
        break;
      }
      *fd.target = static_cast<int>(*v);
    }
    if (ok) return {};
  }
  return std::unexpected(std::move(*fixed_error));
}

Expected<long long> Reader::parse_record7(const Line& l, UffFunction& f) {
  static constexpr std::size_t kColumns[] = {1, 11, 21, 31, 44, 57};
  static constexpr std::size_t kWidths[] = {10, 10, 10, 13, 13, 13};
  long long ints[3] = {};
  double reals[3] = {};
  const auto parse_fields = [&](auto field_text, auto field_column) -> std::optional<Error> {
    for (std::size_t i = 0; i < 6; ++i) {
      const std::string_view s = field_text(i);
      bool ok;
      if (i < 3) {
        const auto v = parse_integer(s);
        ok = v.has_value();
        if (v) ints[i] = *v;
      } else {
        const auto v = parse_real(s);
        ok = v.has_value() || is_blank(s);
        reals[i - 3] = v.value_or(0.0);
      }
      if (!ok) {
        return fail(std::string("record 7 (data form) field ") + std::to_string(i + 1) + " (" +
                        kRecord7Names[i] +
                        "): " + (is_blank(s) ? std::string("blank") : quoted(s)) + " is not " +
                        (i < 3 ? "an integer" : "a number"),
                    l.number, field_column(i))
            .error();
      }
    }
    return std::nullopt;
  };
  auto error = parse_fields([&](std::size_t i) { return columns(l.text, kColumns[i], kWidths[i]); },
                            [&](std::size_t i) { return kColumns[i]; });
  if (error) {
    tokenize(l.text, tokens_);
    if (tokens_.size() >= 3 && tokens_.size() <= 6) {
      const auto loose = parse_fields(
          [&](std::size_t i) { return i < tokens_.size() ? tokens_[i].text : std::string_view{}; },
          [&](std::size_t i) { return i < tokens_.size() ? tokens_[i].column : 0; });
      if (!loose) error.reset();
    }
  }
  if (error) return std::unexpected(std::move(*error));
  if (ints[0] != 2 && ints[0] != 4 && ints[0] != 5 && ints[0] != 6) {
    return fail("unsupported ordinate data type " + std::to_string(ints[0]) +
                    " in record 7 field 1 (supported: 2 real single, 4 real double, 5 complex "
                    "single, 6 complex double)",
                l.number, 1);
  }
  if (ints[1] < 1) {
    return fail("record 7 field 2 (number of points) is " + std::to_string(ints[1]) +
                    "; at least one point is needed",
                l.number, 11);
  }
  if (ints[2] != 0 && ints[2] != 1) {
    return fail("record 7 field 3 (abscissa spacing) is " + std::to_string(ints[2]) +
                    " (0 uneven or 1 even)",
                l.number, 21);
  }
  f.ordinate_data_type = static_cast<int>(ints[0]);
  f.even_spacing = ints[2] == 1;
  f.abscissa_start = reals[0];
  f.abscissa_increment = reals[1];
  f.z_axis_value = reals[2];
  return ints[1];
}

Expected<void> Reader::parse_axis(const Line& l, int record, UffAxis& axis) {
  static constexpr const char* kRecordNames[] = {"abscissa", "ordinate", "ordinate denominator",
                                                 "z-axis"};
  static constexpr const char* kNames[] = {"specific data type", "length units exponent",
                                           "force units exponent", "temperature units exponent"};
  static constexpr std::size_t kColumns[] = {1, 11, 16, 21};
  static constexpr std::size_t kWidths[] = {10, 5, 5, 5};
  int* targets[] = {&axis.spec_data_type, &axis.length_exponent, &axis.force_exponent,
                    &axis.temperature_exponent};
  std::optional<Error> fixed_error;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string_view s = columns(l.text, kColumns[i], kWidths[i]);
    const auto v = parse_integer(s);
    if ((!v && !is_blank(s)) ||
        (v && (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()))) {
      fixed_error = fail("record " + std::to_string(record) + " (" + kRecordNames[record - 8] +
                             " data characteristics) field " + std::to_string(i + 1) + " (" +
                             kNames[i] + "): " + quoted(s) + " is not an integer",
                         l.number, kColumns[i])
                        .error();
      break;
    }
    *targets[i] = v ? static_cast<int>(*v) : 0;
  }
  if (!fixed_error) {
    axis.label = std::string(trim(columns(l.text, 26, 21)));
    axis.units_label = std::string(trim(columns(l.text, 47, 21)));
    return {};
  }
  tokenize(l.text, tokens_);
  if (tokens_.size() >= 4 && tokens_.size() <= 6) {
    bool ok = true;
    for (std::size_t i = 0; i < 4 && ok; ++i) {
      const auto v = parse_integer(tokens_[i].text);
      ok = v && *v >= std::numeric_limits<int>::min() && *v <= std::numeric_limits<int>::max();
      if (ok) *targets[i] = static_cast<int>(*v);
    }
    if (ok) {
      axis.label = tokens_.size() > 4 ? std::string(tokens_[4].text) : std::string();
      axis.units_label = tokens_.size() > 5 ? std::string(tokens_[5].text) : std::string();
      return {};
    }
  }
  return std::unexpected(std::move(*fixed_error));
}

// Values per point and the fixed field widths of one point (abscissa first when uneven).
struct PointLayout {
  std::size_t per_point = 1;
  std::size_t widths[3] = {0, 0, 0};
};

PointLayout point_layout(int type, bool even) {
  const bool complex = type == 5 || type == 6;
  const std::size_t w = (type == 4 || type == 6) ? 20 : 13;
  PointLayout p;
  std::size_t n = 0;
  if (!even) p.widths[n++] = 13;
  p.widths[n++] = w;
  if (complex) p.widths[n++] = w;
  p.per_point = n;
  return p;
}

void store_values(std::vector<double>& raw, const PointLayout& layout, bool even, bool complex,
                  UffFunction& f) {
  const std::size_t n = raw.size() / layout.per_point;
  f.values.resize(n);
  if (!even) f.abscissa_values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = raw.data() + i * layout.per_point;
    if (!even) f.abscissa_values[i] = *p++;
    f.values[i] = complex ? std::complex<double>(p[0], p[1]) : std::complex<double>(p[0], 0.0);
  }
}

Expected<void> Reader::read_ascii_data(const Line& start, const Line& record7, long long points,
                                       UffFunction& f) {
  const PointLayout layout = point_layout(f.ordinate_data_type, f.even_spacing);
  // Every ASCII value takes at least two bytes (a digit and a separator).
  if (static_cast<unsigned long long>(points) > cur_.remaining() / 2 + 1) {
    return fail("record 7 declares " + std::to_string(points) + " points but only " +
                    std::to_string(cur_.remaining()) + " bytes of data follow the header",
                record7.number, 11);
  }
  const std::size_t expected = static_cast<std::size_t>(points) * layout.per_point;
  std::vector<double> raw;
  raw.reserve(std::min(expected, cur_.remaining() / 2 + 1));
  std::size_t last_line = 0;  // line of the last expected value (zero padding may follow it)
  std::vector<double> line_values;
  std::vector<std::size_t> line_columns;
  const std::string need =
      std::to_string(points) + " points (" + std::to_string(expected) + " values)";
  while (true) {
    const auto l = cur_.next_line();
    if (!l) {
      if (raw.size() < expected) {
        return fail("truncated block: the file ends after " + std::to_string(raw.size()) +
                        " of the " + std::to_string(expected) +
                        " values of the dataset 58 block that starts at line " +
                        std::to_string(start.number),
                    cur_.line());
      }
      return fail("missing '-1' terminator: the dataset 58 block that starts at line " +
                      std::to_string(start.number) + " runs to the end of the file",
                  cur_.line());
    }
    if (is_blank(l->text)) continue;
    if (is_minus_one(l->text)) {
      if (raw.size() < expected) {
        return fail("record 7 (line " + std::to_string(record7.number) + ") declares " + need +
                        " but the dataset 58 block that starts at line " +
                        std::to_string(start.number) + " ends here after " +
                        std::to_string(raw.size()) + " values",
                    l->number);
      }
      last_end_line_ = l->number;
      break;
    }
    // Blank-separated tokens; fixed-width fields when fields touch each other.
    line_values.clear();
    line_columns.clear();
    tokenize(l->text, tokens_);
    std::optional<Token> bad;
    for (const Token& tk : tokens_) {
      const auto v = parse_real(tk.text);
      if (!v) {
        bad = tk;
        break;
      }
      line_values.push_back(*v);
      line_columns.push_back(tk.column);
    }
    if (bad) {
      line_values.clear();
      line_columns.clear();
      std::size_t column = 1, k = 0;
      bool ok = true;
      while (column <= l->text.size()) {
        const std::size_t w = layout.widths[k];
        const std::string_view s = columns(l->text, column, w);
        if (!is_blank(s)) {
          const auto v = parse_real(s);
          if (!v) {
            ok = false;
            break;
          }
          line_values.push_back(*v);
          line_columns.push_back(column);
        }
        column += w;
        k = (k + 1) % layout.per_point;
      }
      if (!ok) {
        return fail(quoted(bad->text) +
                        " is not a number (record 12 data of the dataset 58 "
                        "block that starts at line " +
                        std::to_string(start.number) + ")",
                    l->number, bad->column);
      }
    }
    for (std::size_t i = 0; i < line_values.size(); ++i) {
      if (raw.size() < expected) {
        raw.push_back(line_values[i]);
        if (raw.size() == expected) last_line = l->number;
      } else if (!(line_values[i] == 0.0 && l->number == last_line)) {
        return fail("record 7 (line " + std::to_string(record7.number) + ") declares " + need +
                        " but the dataset 58 block that starts at line " +
                        std::to_string(start.number) + " holds more",
                    l->number, line_columns[i]);
      }
    }
  }
  store_values(raw, layout, f.even_spacing, f.is_complex(), f);
  return {};
}

template <class T>
T load(const char* p, bool big_endian) noexcept {
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  U u;
  std::memcpy(&u, p, sizeof(U));
  if (big_endian != (std::endian::native == std::endian::big)) u = std::byteswap(u);
  return std::bit_cast<T>(u);
}

Expected<void> Reader::read_binary_data(const Line& start, const Line& id, const Line& record7,
                                        const BinaryHeader& bh, long long points, UffFunction& f) {
  const std::size_t begin = cur_.pos();
  const std::size_t remaining = cur_.remaining();
  if (static_cast<unsigned long long>(bh.bytes) > remaining) {
    return fail("binary data runs past the end of the file: the 58b header declares " +
                    std::to_string(bh.bytes) + " bytes, " + std::to_string(remaining) +
                    " remain after the header of the block that starts at line " +
                    std::to_string(start.number),
                id.number);
  }
  if (static_cast<unsigned long long>(points) > remaining / 4) {
    return fail("record 7 declares " + std::to_string(points) + " points but only " +
                    std::to_string(remaining) + " bytes follow the header",
                record7.number, 11);
  }
  const bool complex = f.is_complex();
  const std::size_t value_bytes = f.is_double_precision() ? 8 : 4;
  const std::size_t n = static_cast<std::size_t>(points);
  const std::size_t ordinate_bytes = (complex ? 2 : 1) * value_bytes;
  // Uneven abscissa: 4-byte float per the standard, or the ordinate precision (some writers).
  const std::size_t abscissa_sizes[2] = {f.even_spacing ? 0u : 4u,
                                         f.even_spacing ? 0u : value_bytes};
  std::size_t abscissa_bytes = abscissa_sizes[0];
  bool found = false;
  for (std::size_t a : abscissa_sizes) {
    if (static_cast<unsigned long long>(bh.bytes) == n * (a + ordinate_bytes)) {
      abscissa_bytes = a;
      found = true;
      break;
    }
  }
  if (!found) {
    for (std::size_t a : abscissa_sizes) {
      const std::size_t size = n * (a + ordinate_bytes);
      if (size <= remaining && terminator_after(cur_.data(), begin + size)) {
        abscissa_bytes = a;
        found = true;
        break;
      }
    }
  }
  const std::size_t size = n * (abscissa_bytes + ordinate_bytes);
  if (!found) {
    return fail("the 58b header (line " + std::to_string(id.number) + ") declares " +
                    std::to_string(bh.bytes) + " bytes of data but record 7 declares " +
                    std::to_string(points) + " points of ordinate type " +
                    std::to_string(f.ordinate_data_type) + ", which take " + std::to_string(size) +
                    " bytes",
                record7.number, 11);
  }
  const bool big = bh.byte_order == 2;
  const char* p = cur_.data().data() + begin;
  f.values.resize(n);
  if (!f.even_spacing) f.abscissa_values.resize(n);
  const auto read_value = [&](std::size_t bytes) -> double {
    const double v = bytes == 8 ? load<double>(p, big) : static_cast<double>(load<float>(p, big));
    p += bytes;
    return v;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.even_spacing) f.abscissa_values[i] = read_value(abscissa_bytes);
    const double re = read_value(value_bytes);
    const double im = complex ? read_value(value_bytes) : 0.0;
    f.values[i] = {re, im};
  }
  return skip_binary_tail(start, "the dataset 58b block", size, id);
}

// ---------------------------------------------------------------------------------------------
// Conversions

std::string dof(int node, int direction) {
  return std::to_string(node) + ":" + (direction > 0 ? "+" : "") + std::to_string(direction);
}

std::string describe(const UffFunction& f) {
  std::string s = f.index > 0 ? "block " + std::to_string(f.index) + " (" : "function (";
  if (f.reference_node != 0 || f.reference_direction != 0) {
    s += "ref " + dof(f.reference_node, f.reference_direction) + ", ";
  }
  s += "resp " + dof(f.response_node, f.response_direction) + ")";
  return s;
}

std::string function_type_name(int type) {
  static constexpr const char* kNames[] = {"general function",
                                           "time response",
                                           "auto spectrum",
                                           "cross spectrum",
                                           "frequency response function",
                                           "transmissibility",
                                           "coherence",
                                           "auto correlation",
                                           "cross correlation",
                                           "power spectral density",
                                           "energy spectral density",
                                           "probability density function",
                                           "spectrum",
                                           "cumulative frequency distribution",
                                           "peaks valley",
                                           "stress/cycles",
                                           "strain/cycles",
                                           "orbit",
                                           "mode indicator function",
                                           "force pattern",
                                           "partial power",
                                           "partial coherence",
                                           "eigenvalue",
                                           "eigenvector",
                                           "shock response spectrum",
                                           "finite impulse response filter",
                                           "multiple coherence",
                                           "order function"};
  if (type >= 0 && type < static_cast<int>(std::size(kNames))) return kNames[type];
  return "function of type " + std::to_string(type);
}

std::string lower(std::string_view s) {
  std::string out(trim(s));
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::unexpected<Error> conversion_error(const UffFunction& f, const std::string& source,
                                        std::string message) {
  return make_error(ErrorCode::kMalformedInput, describe(f) + ": " + std::move(message), source,
                    f.line);
}

// Checks the abscissa (strictly increasing) and the values (finite) shared by both conversions.
Expected<std::vector<double>> checked_axis(const UffFunction& f, const std::string& source,
                                           double scale) {
  const std::size_t n = f.values.size();
  if (n == 0) return conversion_error(f, source, "no data points");
  if (!f.even_spacing && f.abscissa_values.size() != n) {
    return conversion_error(f, source,
                            "uneven spacing with " + std::to_string(f.abscissa_values.size()) +
                                " abscissa values for " + std::to_string(n) + " points");
  }
  if (f.even_spacing && n > 1 &&
      !(std::isfinite(f.abscissa_increment) && f.abscissa_increment > 0.0)) {
    return conversion_error(f, source,
                            "even abscissa spacing needs a positive increment, record 7 gives " +
                                std::to_string(f.abscissa_increment));
  }
  std::vector<double> x = f.abscissa_axis();
  for (std::size_t i = 0; i < n; ++i) {
    x[i] *= scale;
    if (!std::isfinite(x[i])) {
      return conversion_error(f, source,
                              "abscissa of point " + std::to_string(i + 1) + " is not finite");
    }
    if (i > 0 && !(x[i] > x[i - 1])) {
      return conversion_error(
          f, source, "abscissa is not strictly increasing at point " + std::to_string(i + 1));
    }
    if (!std::isfinite(f.values[i].real()) || !std::isfinite(f.values[i].imag())) {
      return conversion_error(f, source,
                              "value of point " + std::to_string(i + 1) + " is not finite");
    }
  }
  return x;
}

// ---------------------------------------------------------------------------------------------
// Writing

std::unexpected<Error> invalid(std::size_t index, std::string message) {
  return make_error(ErrorCode::kInvalidArgument,
                    "function " + std::to_string(index + 1) + ": " + std::move(message));
}

bool fits(long long value, std::size_t width) {
  // Leave at least one blank in front so that blank-separated readers work too.
  return std::to_string(value).size() < width;
}

void put_int(std::string& out, long long value, std::size_t width) {
  const std::string s = std::to_string(value);
  out.append(width > s.size() ? width - s.size() : 0, ' ');
  out += s;
}

void put_text(std::string& out, std::string_view text, std::size_t width) {
  out += text;
  out.append(width > text.size() ? width - text.size() : 0, ' ');
}

// Scientific notation right-justified in `width` columns, with as many digits as fit beside
// one leading blank.
void put_real(std::string& out, double value, std::size_t width) {
  char buf[64];
  for (int decimals = static_cast<int>(width) - 7; decimals >= 0; --decimals) {
    const auto r =
        std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific, decimals);
    const std::size_t len = static_cast<std::size_t>(r.ptr - buf);
    if (r.ec == std::errc() && len + 1 <= width) {
      for (char* c = buf; c != r.ptr; ++c) {
        if (*c == 'e') *c = 'E';
      }
      out.append(width - len, ' ');
      out.append(buf, len);
      return;
    }
  }
  out.append(width - 1, ' ');
  out += '0';  // unreachable for finite values and widths >= 13
}

template <class T>
void put_binary(std::string& out, T value) {
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  U u = std::bit_cast<U>(value);
  if constexpr (std::endian::native == std::endian::big) u = std::byteswap(u);
  char bytes[sizeof(U)];
  std::memcpy(bytes, &u, sizeof(U));
  out.append(bytes, sizeof(U));
}

Expected<void> check_text(std::size_t index, std::string_view text, std::size_t width,
                          const char* what) {
  if (text.size() > width) {
    return invalid(index, std::string(what) + " " + quoted(text) + " is longer than " +
                              std::to_string(width) + " characters");
  }
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      return invalid(index, std::string(what) + " contains a line break");
    }
  }
  return {};
}

Expected<void> validate(std::size_t index, const UffFunction& f) {
  const int type = f.ordinate_data_type;
  if (type != 2 && type != 4 && type != 5 && type != 6) {
    return invalid(index,
                   "unsupported ordinate data type " + std::to_string(type) + " (2, 4, 5 or 6)");
  }
  const std::size_t n = f.values.size();
  if (n == 0) return invalid(index, "no data points");
  if (!f.even_spacing && f.abscissa_values.size() != n) {
    return invalid(index, "uneven spacing needs one abscissa value per point (" +
                              std::to_string(f.abscissa_values.size()) + " for " +
                              std::to_string(n) + " points)");
  }
  for (std::size_t k = 0; k < 5; ++k) {
    if (auto r = check_text(index, f.id_lines[k], 80, "id line"); !r) return r;
  }
  if (auto r = check_text(index, f.response_entity, 10, "response entity name"); !r) return r;
  if (auto r = check_text(index, f.reference_entity, 10, "reference entity name"); !r) return r;
  for (const UffAxis* a : {&f.abscissa, &f.ordinate, &f.denominator, &f.z_axis}) {
    if (auto r = check_text(index, a->label, 20, "axis label"); !r) return r;
    if (auto r = check_text(index, a->units_label, 20, "axis units label"); !r) return r;
    if (!fits(a->spec_data_type, 10) || !fits(a->length_exponent, 5) ||
        !fits(a->force_exponent, 5) || !fits(a->temperature_exponent, 5)) {
      return invalid(index, "an axis integer is too wide for its field");
    }
  }
  if (!fits(f.function_type, 5) || !fits(f.function_id, 10) || !fits(f.version_number, 5) ||
      !fits(f.load_case, 10) || !fits(f.response_node, 10) || !fits(f.response_direction, 4) ||
      !fits(f.reference_node, 10) || !fits(f.reference_direction, 4) ||
      !fits(static_cast<long long>(n), 10)) {
    return invalid(index, "a record 6 or 7 integer is too wide for its field");
  }
  if (!std::isfinite(f.abscissa_start) || !std::isfinite(f.abscissa_increment) ||
      !std::isfinite(f.z_axis_value)) {
    return invalid(index, "abscissa start, increment and z-axis value must be finite");
  }
  const bool single = type == 2 || type == 5;
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < n; ++i) {
    const std::complex<double> v = f.values[i];
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) {
      return invalid(index, "value " + std::to_string(i + 1) + " is not finite");
    }
    if (!f.is_complex() && v.imag() != 0.0) {
      return invalid(index, "value " + std::to_string(i + 1) +
                                " has a non-zero imaginary part but ordinate type " +
                                std::to_string(type) + " is real");
    }
    if (single && (std::abs(v.real()) > kFloatMax || std::abs(v.imag()) > kFloatMax)) {
      return invalid(index, "value " + std::to_string(i + 1) + " is beyond single precision");
    }
    if (!f.even_spacing) {
      const double x = f.abscissa_values[i];
      if (!std::isfinite(x) || std::abs(x) > kFloatMax) {
        return invalid(index, "abscissa value " + std::to_string(i + 1) +
                                  " is not finite in single precision");
      }
    }
  }
  return {};
}

std::string_view or_none(std::string_view s) {
  return trim(s).empty() ? "NONE" : s;
}

void write_axis(std::string& out, const UffAxis& a) {
  put_int(out, a.spec_data_type, 10);
  put_int(out, a.length_exponent, 5);
  put_int(out, a.force_exponent, 5);
  put_int(out, a.temperature_exponent, 5);
  out += ' ';
  put_text(out, or_none(a.label), 20);
  out += ' ';
  put_text(out, or_none(a.units_label), 20);
  out += '\n';
}

void write_block(std::string& out, const UffFunction& f, bool binary) {
  const std::size_t n = f.values.size();
  const bool complex = f.is_complex();
  const bool dbl = f.is_double_precision();
  const std::size_t value_bytes = dbl ? 8 : 4;
  const std::size_t bytes = n * ((complex ? 2 : 1) * value_bytes + (f.even_spacing ? 0 : 4));
  out += "    -1\n";
  if (binary) {
    out += "    58b";
    put_int(out, 1, 6);  // little endian
    put_int(out, 2, 6);  // IEEE 754
    put_int(out, 11, 12);
    put_int(out, static_cast<long long>(bytes), 12);
    put_int(out, 0, 6);
    put_int(out, 0, 6);
    put_int(out, 0, 12);
    put_int(out, 0, 12);
    out += '\n';
  } else {
    out += "    58\n";
  }
  for (const std::string& id : f.id_lines) {
    put_text(out, or_none(id), 80);
    out += '\n';
  }
  put_int(out, f.function_type, 5);
  put_int(out, f.function_id, 10);
  put_int(out, f.version_number, 5);
  put_int(out, f.load_case, 10);
  out += ' ';
  put_text(out, or_none(f.response_entity), 10);
  put_int(out, f.response_node, 10);
  put_int(out, f.response_direction, 4);
  out += ' ';
  put_text(out, or_none(f.reference_entity), 10);
  put_int(out, f.reference_node, 10);
  put_int(out, f.reference_direction, 4);
  out += '\n';
  put_int(out, f.ordinate_data_type, 10);
  put_int(out, static_cast<long long>(n), 10);
  put_int(out, f.even_spacing ? 1 : 0, 10);
  put_real(out, f.even_spacing ? f.abscissa_start : 0.0, 13);
  put_real(out, f.even_spacing ? f.abscissa_increment : 0.0, 13);
  put_real(out, f.z_axis_value, 13);
  out += '\n';
  write_axis(out, f.abscissa);
  write_axis(out, f.ordinate);
  write_axis(out, f.denominator);
  write_axis(out, f.z_axis);

  const auto single = [](double v) { return static_cast<double>(static_cast<float>(v)); };
  if (binary) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!f.even_spacing) put_binary(out, static_cast<float>(f.abscissa_values[i]));
      const double parts[2] = {f.values[i].real(), f.values[i].imag()};
      for (std::size_t c = 0; c < (complex ? 2u : 1u); ++c) {
        if (dbl) {
          put_binary(out, parts[c]);
        } else {
          put_binary(out, static_cast<float>(parts[c]));
        }
      }
    }
    out += "    -1\n";  // directly after the data, as the 58b definition asks
    return;
  }
  // Points per line: 6E13.5 (single), 4E20.12 (double even), 2(E13.5,E20.12), E13.5,2E20.12.
  const PointLayout layout = point_layout(f.ordinate_data_type, f.even_spacing);
  const std::size_t per_line = !dbl             ? 6 / layout.per_point
                               : f.even_spacing ? (complex ? 2 : 4)
                                                : (complex ? 1 : 2);
  std::size_t on_line = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t k = 0;
    if (!f.even_spacing) put_real(out, single(f.abscissa_values[i]), layout.widths[k++]);
    const double re = dbl ? f.values[i].real() : single(f.values[i].real());
    put_real(out, re, layout.widths[k++]);
    if (complex) {
      const double im = dbl ? f.values[i].imag() : single(f.values[i].imag());
      put_real(out, im, layout.widths[k++]);
    }
    if (++on_line == per_line || i + 1 == n) {
      out += '\n';
      on_line = 0;
    }
  }
  out += "    -1\n";
}

std::string io_message(const std::string& what, const fs::path& path, int err) {
  return what + " " + path.string() + ": " + std::strerror(err);
}

// Writes `bytes` to a new temporary file beside `target` and renames it over the target.
Expected<void> write_atomically(const fs::path& target, std::string_view bytes) {
  const std::string file = target.string();
  std::error_code ec;
  if (fs::is_directory(target, ec)) {
    return make_error(ErrorCode::kIo, "cannot write: the target is a directory", file);
  }
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  static std::atomic<unsigned long> counter{0};
#ifdef SDOFID_UFF_HAVE_UNISTD
  const long pid = static_cast<long>(::getpid());
#else
  const long pid = 0;
#endif
  for (int attempt = 0; attempt < 64; ++attempt) {
    const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
    const fs::path tmp =
        dir / ("." + target.filename().string() + ".tmp-" + std::to_string(pid) + "-" +
               std::to_string(counter.fetch_add(1)) + "-" + std::to_string(ticks % 1000000));
    errno = 0;
    std::FILE* out = std::fopen(tmp.c_str(), "wbx");
    if (!out) {
      if (errno == EEXIST) continue;
      return make_error(ErrorCode::kIo, io_message("cannot create a temporary file in", dir, errno),
                        file);
    }
    bool ok = std::fwrite(bytes.data(), 1, bytes.size(), out) == bytes.size();
    ok = std::fflush(out) == 0 && ok;
    int err = errno;
#ifdef SDOFID_UFF_HAVE_UNISTD
    ok = ok && ::fsync(::fileno(out)) == 0;
    if (!ok && err == 0) err = errno;
#endif
    ok = std::fclose(out) == 0 && ok;
    if (!ok && err == 0) err = errno;
    if (ok) {
      fs::rename(tmp, target, ec);
      if (!ec) return {};
      err = ec.value();
    }
    fs::remove(tmp, ec);
    return make_error(ErrorCode::kIo, io_message("cannot write", target, err ? err : EIO), file);
  }
  return make_error(ErrorCode::kIo, "cannot create a unique temporary file in " + dir.string(),
                    file);
}

}  // namespace

// -------------------------------------------------------------------------------------------------
// Public API

std::vector<double> UffFunction::abscissa_axis() const {
  if (!even_spacing) return abscissa_values;
  std::vector<double> x(values.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = abscissa_start + static_cast<double>(i) * abscissa_increment;
  }
  return x;
}

Expected<std::vector<UffFunction>> parse_uff58(std::string_view content, std::string_view source) {
  try {
    return Reader(content, source).run();
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kIo, "out of memory while reading the file", std::string(source));
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, std::string("unexpected failure: ") + e.what(),
                      std::string(source));
  }
}

Expected<std::vector<UffFunction>> read_uff58(const std::filesystem::path& path) {
  const std::string file = path.string();
  try {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      return make_error(ErrorCode::kIo, "cannot read: it is a directory", file);
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return make_error(ErrorCode::kIo, "cannot open the file", file);
    std::string content;
    const auto size = fs::file_size(path, ec);
    if (!ec) content.reserve(static_cast<std::size_t>(size));
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
      content.append(buf, static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) return make_error(ErrorCode::kIo, "read error", file);
    if (content.empty()) {
      return make_error(ErrorCode::kMalformedInput, "no dataset 58 in the file (it is empty)",
                        file);
    }
    return parse_uff58(content, file);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kIo, "out of memory while reading the file", file);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kIo, std::string("cannot read the file: ") + e.what(), file);
  }
}

Expected<FrfRecord> to_frf_record(const UffFunction& function, std::string source) {
  const UffFunction& f = function;
  if (f.function_type != kUffFrequencyResponse && f.function_type != kUffTransmissibility &&
      f.function_type != kUffGeneral) {
    return conversion_error(f, source,
                            "is a " + function_type_name(f.function_type) + " (function type " +
                                std::to_string(f.function_type) +
                                "), not a frequency response function");
  }
  const int spec = f.abscissa.spec_data_type;
  if (spec != kUffSpecFrequency && spec != kUffSpecUnknown && spec != kUffSpecGeneral) {
    return conversion_error(
        f, source, "abscissa is not frequency (specific data type " + std::to_string(spec) + ")");
  }
  const std::string units = lower(f.abscissa.units_label);
  const double scale = units == "khz"     ? 1e3
                       : units == "rad/s" ? 1.0 / (2.0 * std::numbers::pi)
                                          : 1.0;
  auto x = checked_axis(f, source, scale);
  if (!x) return std::unexpected(std::move(x.error()));
  FrfRecord r;
  r.source = std::move(source);
  r.name = describe(f);
  r.frequency_hz = std::move(*x);
  r.response = f.values;
  r.has_phase = f.is_complex();
  if (auto stated = frf_shape_from_uff(f)) {
    r.stated_model = stated->model;
    r.stated_by = ModelSource::kHeader;
    r.stated_evidence = std::move(stated->evidence);
  }
  return r;
}

Expected<TimeRecord> to_time_record(const UffFunction& function, std::string source) {
  const UffFunction& f = function;
  const int spec = f.abscissa.spec_data_type;
  const bool time_type = f.function_type == kUffTimeResponse ||
                         (f.function_type == kUffGeneral && spec == kUffSpecTime);
  if (!time_type) {
    return conversion_error(f, source,
                            "is a " + function_type_name(f.function_type) + " (function type " +
                                std::to_string(f.function_type) + "), not a time response");
  }
  if (spec != kUffSpecTime && spec != kUffSpecUnknown && spec != kUffSpecGeneral) {
    return conversion_error(
        f, source, "abscissa is not time (specific data type " + std::to_string(spec) + ")");
  }
  if (f.is_complex()) {
    return conversion_error(f, source,
                            "a time response must be real, ordinate data type " +
                                std::to_string(f.ordinate_data_type) + " is complex");
  }
  if (!f.even_spacing) {
    return conversion_error(f, source, "a time response needs even abscissa spacing");
  }
  if (f.values.size() < 2) return conversion_error(f, source, "fewer than two samples");
  const std::string units = lower(f.abscissa.units_label);
  const double scale = units == "ms" ? 1e-3 : units == "us" ? 1e-6 : 1.0;
  auto t = checked_axis(f, source, scale);
  if (!t) return std::unexpected(std::move(t.error()));
  // A sample interval whose reciprocal overflows (1e-310 s: a subnormal) holds no sample rate.
  const double dt = f.abscissa_increment * scale;
  if (!std::isnormal(dt) || !std::isfinite(1.0 / dt)) {
    char text[64];
    std::snprintf(text, sizeof text, "%.6g (%.6g s)", f.abscissa_increment, dt);
    return conversion_error(
        f, source,
        std::string("record 7 field 5: the abscissa increment ") + text +
            " is too small for a sample rate (1 / increment is not a finite number)");
  }
  TimeRecord r;
  r.source = std::move(source);
  r.time_s = std::move(*t);
  r.sample_rate_hz = 1.0 / dt;
  r.time_from_sample_rate = true;
  r.max_time_jitter = 0.0;
  Channel c;
  c.name = describe(f);
  c.values.reserve(f.values.size());
  for (const auto& v : f.values) c.values.push_back(v.real());
  r.channels.push_back(std::move(c));
  return r;
}

bool looks_like_uff_bytes(std::string_view head) noexcept {
  if (head.substr(0, 3) == "\xEF\xBB\xBF") head.remove_prefix(3);
  Cursor cur(head);
  std::optional<Line> first;
  while ((first = cur.next_line()) && is_blank(first->text)) {
  }
  if (!first || !is_minus_one(first->text)) return false;
  const auto id = cur.next_line();
  return id && dataset_id(id->text).has_value();
}

bool looks_like_uff(const std::filesystem::path& path) noexcept {
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    char buf[4096];
    in.read(buf, sizeof buf);
    return looks_like_uff_bytes(std::string_view(buf, static_cast<std::size_t>(in.gcount())));
  } catch (...) {
    return false;
  }
}

Expected<void> write_uff58(const std::filesystem::path& path,
                           std::span<const UffFunction> functions, bool binary) {
  if (functions.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "no functions to write", path.string());
  }
  try {
    std::size_t estimate = 0;
    for (std::size_t i = 0; i < functions.size(); ++i) {
      auto valid = validate(i, functions[i]);
      if (!valid) {
        valid.error().file = path.string();
        return valid;
      }
      estimate += 1200 + functions[i].values.size() * 64;
    }
    std::string out;
    out.reserve(estimate);
    for (const UffFunction& f : functions) write_block(out, f, binary);
    return write_atomically(path, out);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kIo, "out of memory while writing", path.string());
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kIo, std::string("cannot write: ") + e.what(), path.string());
  }
}

}  // namespace sdofid
