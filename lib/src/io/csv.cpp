// CSV loader: dialect detection, a streamed single-pass parser and the
// interpretation of a table as a time record.
//
// Speed: rows are parsed in place straight from the read buffer (no line
// splitting, no std::string per cell): short cells eight bytes at a time, other
// plain decimals by Clinger's fast path, the rest by std::from_chars; anything
// the fast path does not accept falls back to a careful per-line parser that
// also produces the error messages. Memory: the columns, reserved from the
// bytes per row seen so far, plus one 1 MiB read buffer.
#include "sdofid/io/csv.hpp"

#include "io/csv_head.hpp"
#include "io/csv_text.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <system_error>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace sdofid {
namespace {

constexpr std::size_t kBlockBytes = std::size_t{1} << 20;     // read block
constexpr std::size_t kMaxLineBytes = std::size_t{64} << 20;  // longer lines are refused
using namespace detail::csv;


// The usual cell of a measurement file, [-]digits[.digits][e[+-]digits] with a mantissa of at
// most 2^53 and a decimal exponent within +-22, is m / 10^k or m * 10^k of two exactly
// representable doubles: one correctly rounded operation (Clinger's fast path), the same value
// as std::from_chars, several times faster. Returns the end of the number, or nullptr for
// anything else (std::from_chars takes it then).
const char* parse_simple_decimal(const char* p, const char* end, char mark, double& out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const bool negative = p < end && *p == '-';
  if (negative) ++p;
  std::uint64_t m = 0;
  int digits = 0, scale = 0;  // value = m * 10^-scale; at most 15 digits keep m < 2^53
  auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  auto run = [&](bool fraction) {
    const char* first = p;
    for (; p < end; ++p) {
      const unsigned d = static_cast<unsigned char>(*p) - unsigned{'0'};
      if (d > 9) break;
      m = 10 * m + d;
    }
    const auto count = static_cast<int>(p - first);
    digits += count;
    if (fraction) scale += count;
  };
  run(false);
  if (p < end && *p == mark) {
    ++p;
    run(true);
  }
  if (digits == 0 || digits > 15) return nullptr;
  if (p < end && (*p == 'e' || *p == 'E')) {
    const char* q = p + 1;
    bool exp_negative = false;
    if (q < end && (*q == '+' || *q == '-')) exp_negative = *q++ == '-';
    int e = 0, exp_digits = 0;
    for (; q < end && is_digit(*q) && e < 1000; ++q, ++exp_digits) e = 10 * e + (*q - '0');
    if (exp_digits == 0 || (q < end && is_digit(*q))) return nullptr;
    scale += exp_negative ? e : -e;
    p = q;
  }
  if (scale > 22 || scale < -22) return nullptr;
  const auto mv = static_cast<double>(static_cast<std::int64_t>(m));  // m < 2^53: exact
  const double v = scale >= 0 ? mv / kPow10[scale] : mv * kPow10[-scale];
  out = negative ? -v : v;
  return p;
}

// How many of the 8 bytes of `word` (in memory order) are leading ASCII digits, and their
// value. SWAR: a byte is a digit when b - '0' <= 9; a borrow or carry only ever moves to a
// later byte, so the bytes up to the first non-digit are tested exactly.
struct DigitRun {
  int count;
  std::uint64_t value;
};
inline DigitRun digit_run(std::uint64_t word) {
  const std::uint64_t t = word - 0x3030303030303030u;
  const std::uint64_t non_digit = ((t + 0x7676767676767676u) | t) & 0x8080808080808080u;
  const int count = std::countr_zero(non_digit) / 8;  // 64 / 8 when all are digits
  // The digits shifted to the end of the word behind zeros ("00000123"; what follows them
  // is shifted out; two shifts because 8 - count may be 8), then the classic pairwise
  // combination: 8 digits to a number in three multiplications.
  const int half = 4 * (8 - count);
  std::uint64_t v = (t << half) << half;
  v = v * 10 + (v >> 8);
  v = (((v & 0x000000FF000000FFu) * 0x000F424000000064u) +
       (((v >> 16) & 0x000000FF000000FFu) * 0x0000271000000001u)) >>
      32;
  return {count, v};
}

inline std::uint64_t load8(const char* p) {
  std::uint64_t w;
  std::memcpy(&w, p, sizeof w);
  if constexpr (std::endian::native == std::endian::big) w = std::byteswap(w);
  return w;
}

// parse_simple_decimal for the common short cell, [-]digits[mark digits] with at most 7
// digits on either side of the mark, eight bytes at a time (no branch per digit, and none on
// the sign). Reads at most 18 bytes from p: the caller guarantees that many. Returns the end
// of the digits, or nullptr for anything else (parse_simple_decimal takes that); the caller
// checks that a delimiter or the line end follows, which refuses an exponent. Where both
// take a cell they give the same value.
inline const char* parse_short_decimal(const char* p, char mark, double& out) {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8};
  static constexpr std::uint64_t kIntPow10[] = {1,      10,      100,      1000,     10000,
                                                100000, 1000000, 10000000, 100000000};
  const bool negative = *p == '-';
  p += negative;
  // One digit before the mark, as in most normalised data, needs no word of digits.
  const DigitRun whole = p[1] == mark && static_cast<unsigned char>(p[0] - '0') <= 9
                             ? DigitRun{1, static_cast<std::uint64_t>(p[0] - '0')}
                             : digit_run(load8(p));
  if (whole.count == 8) return nullptr;  // perhaps longer: the general path
  p += whole.count;
  DigitRun frac{0, 0};
  if (*p == mark) {
    frac = digit_run(load8(p + 1));
    if (frac.count == 8) return nullptr;
    p += 1 + frac.count;
  }
  if (whole.count + frac.count == 0) return nullptr;
  // At most 14 digits: m < 2^53, exact, and m / 10^k is Clinger's fast path.
  const std::uint64_t m = whole.value * kIntPow10[frac.count] + frac.value;
  const double v = static_cast<double>(static_cast<std::int64_t>(m)) / kPow10[frac.count];
  // The sign by its bit: noise flips it at random, and a mispredicted branch costs more
  // than the rest of the number.
  out = std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) | std::uint64_t{negative} << 63);
  return p;
}

// ---------------------------------------------------------------------------
// Dialect detection


std::optional<Error> check_options(const CsvOptions& options, const std::string& source) {
  const char d = options.delimiter;
  if (d != '\0' && d != ',' && d != ';' && d != '\t' && d != ' ') {
    return Error{
        ErrorCode::kInvalidArgument,
        "unsupported delimiter " + quote(std::string_view(&d, 1)) + " (use ',', ';', tab or ' ')",
        source};
  }
  if (d == ',' && options.decimal_comma.value_or(false)) {
    return Error{ErrorCode::kInvalidArgument, "a decimal comma needs a delimiter other than ','",
                 source};
  }
  return std::nullopt;
}


// A NUL byte in the first block: binary data, refused before any line is looked
// for.
std::optional<Error> check_binary_head(std::string_view head, const std::string& source) {
  const std::size_t nul = head.find('\0');
  if (nul == std::string_view::npos) return std::nullopt;
  const auto line =
      static_cast<std::size_t>(std::count(head.begin(), head.begin() + nul, '\n')) + 1;
  return Error{ErrorCode::kMalformedInput, "binary data, not a text table", source, line, 0};
}

// ---------------------------------------------------------------------------
// The streamed parser

class Parser {
 public:
  // `plan`: what the head of the input says (analyse_head over head_window).
  Parser(std::string source, const CsvOptions& options, std::size_t total_bytes,
         const HeadPlan& plan)
      : options_(options), plan_(plan), total_bytes_(total_bytes) {
    table_.source = std::move(source);
    if (plan_.data_line > 0) adopt_plan();
  }

  // Parses [begin, end): whole lines, except that the last piece of the input
  // (`last`) may end without a line feed.
  std::optional<Error> feed(const char* begin, const char* end, bool last) {
    last_feed_ = last;
    feed_begin_ = begin;
    const char* p = begin;
    while (p < end) {
      if (state_ == State::kData) {
        if (rows_ == row_capacity_) grow(offset(p));
        if (const char* q = fast_rows(p, end); q != p) {
          p = q;
          continue;
        }
      }
      const char* nl =
          static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      const char* stop = nl ? nl : end;
      if (state_ == State::kData && rows_ == row_capacity_) grow(offset(p));
      ++line_;
      if (auto e = slow_line(std::string_view(p, static_cast<std::size_t>(stop - p)))) return e;
      p = nl ? nl + 1 : end;
    }
    bytes_done_ += static_cast<std::size_t>(end - begin);
    return std::nullopt;
  }

  // The line that is being read when the input ends without a line feed after
  // it.
  [[nodiscard]] std::size_t next_line() const { return line_ + 1; }

  Expected<Table> finish() {
    if (state_ != State::kData) {
      if (bytes_done_ == 0)
        return make_error(ErrorCode::kMalformedInput, "file is empty", table_.source);
      return make_error(ErrorCode::kMalformedInput, "no data rows (only blank or comment lines)",
                        table_.source);
    }
    if (rows_ == 0) {
      return make_error(ErrorCode::kMalformedInput, "no data rows after the header", table_.source,
                        header_line_);
    }
    // A reservation that overshot is not given back: its pages were never touched, so they
    // take address space only, while shrink_to_fit would copy every column into fresh memory
    // (a third of the parse time of a long file whose later rows are longer than its first).
    return std::move(table_);
  }

 private:
  // kStart: no plan, waiting for the first content line; kPreamble: lines before the plan's
  // first data row; kData: the rows.
  enum class State { kStart, kPreamble, kData };

  std::size_t offset(const char* p) const {
    return bytes_done_ + static_cast<std::size_t>(p - feed_begin_);
  }

  Error error(std::string message, std::size_t line, std::size_t column = 0) const {
    return Error{ErrorCode::kMalformedInput, std::move(message), table_.source, line, column};
  }

  // The head found the data: the dialect, columns, names and units from it.
  void adopt_plan() {
    table_.delimiter = plan_.dialect.delimiter;
    table_.decimal_comma = plan_.dialect.decimal_comma;
    table_.trailing_delimiter = plan_.trailing_delimiter;
    table_.stated_sample_rate_hz = plan_.sample_rate_hz;
    table_.has_header = plan_.header_line > 0;
    header_line_ = plan_.header_line;
    const std::size_t first = plan_.header_line > 0 ? plan_.header_line : plan_.data_line;
    table_.preamble_lines = first - 1;
    set_columns(plan_.columns);
    for (std::size_t c = 0; c < ncols_; ++c) {
      std::string name = c < plan_.names.size() ? plan_.names[c] : std::string{};
      table_.names[c] = name.empty() ? "column " + std::to_string(c + 1) : std::move(name);
      if (c < plan_.units.size()) table_.units[c] = plan_.units[c];
    }
    state_ = State::kPreamble;
  }

  void set_columns(std::size_t n) {
    ncols_ = n;
    table_.columns.resize(n);
    table_.names.resize(n);
    table_.units.resize(n);
    table_.datetime.assign(n, false);
    datetime_base_.assign(n, std::nullopt);
  }

  // Reserves every column for the rows the whole input will probably hold, from
  // the bytes per row so far (a re-estimate each time it runs out).
  void grow(std::size_t bytes_pos) {
    std::size_t want = rows_ + rows_ / 2 + 4096;
    if (total_bytes_ > 0 && rows_ >= 1024 && bytes_pos > 0) {
      const double rows_per_byte = static_cast<double>(rows_) / static_cast<double>(bytes_pos);
      const auto estimate =
          static_cast<std::size_t>(1.02 * rows_per_byte * static_cast<double>(total_bytes_)) + 1024;
      want = std::max(rows_ + rows_ / 4 + 1024, estimate);  // geometric: no quadratic copying
    }
    for (auto& column : table_.columns) {
      column.reserve(want);
      advise_huge_pages(column);
    }
    row_capacity_ = want;
  }

  // Large columns are filled once, front to back: on Linux ask for transparent
  // huge pages, which turns thousands of first-touch page faults into a few (a
  // third of the parse time with 4 KiB pages).
  static void advise_huge_pages([[maybe_unused]] std::vector<double>& column) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    const auto begin = reinterpret_cast<std::uintptr_t>(column.data());
    const std::uintptr_t end = begin + column.capacity() * sizeof(double);
    const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t last = end & ~(kHuge - 1);
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#endif
  }

  // `count` rows on consecutive lines from `first_line` on.
  void record_rows(std::size_t first_line, std::size_t count = 1) {
    if (rows_ == 0) {
      table_.first_row_line = first_line;
    } else if (first_line != last_row_line_ + 1) {
      table_.line_jumps.emplace_back(rows_, first_line);
    }
    last_row_line_ = first_line + count - 1;
    rows_ += count;
  }

  // One number of a fast row at p (blanks before it skipped by the caller); the end of it, or
  // nullptr when the cell is not for the fast path.
  template <bool kDecimalComma>
  const char* fast_cell(const char* p, const char* end, double& v) const {
    // Far enough from the end of the input for the 8-byte loads: the short-number path.
    if (end - p >= 32) {
      if (const char* q = parse_short_decimal(p, kDecimalComma ? ',' : '.', v)) return q;
    }
    if constexpr (kDecimalComma) {
      return comma_cell(p, end, v);
    } else {
      if (const char* q = parse_simple_decimal(p, end, '.', v)) return q;
      const auto [r, ec] = std::from_chars(p, end, v);
      if (ec != std::errc{} || !std::isfinite(v)) return nullptr;
      return r;
    }
  }

  // A decimal-comma cell that parse_short_decimal did not take: the cell with '.' for ',' in a
  // small buffer.
  const char* comma_cell(const char* p, const char* end, double& v) const {
    char buffer[64];
    std::size_t n = 0;
    const char* q = p;
    for (; q < end && n < sizeof buffer; ++q) {
      const char ch = *q;
      if (ch == table_.delimiter || ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' ||
          ch == '.')
        break;
      buffer[n++] = ch == ',' ? '.' : ch;
    }
    if (n == 0 || n == sizeof buffer || (q < end && *q == '.')) return nullptr;
    if (parse_simple_decimal(p, q, ',', v) != q) {
      const auto [r, ec] = std::from_chars(buffer, buffer + n, v);
      if (ec != std::errc{} || r != buffer + n || !std::isfinite(v)) return nullptr;
    }
    return q;
  }

  // After the last cell of a fast row: a trailing delimiter, blanks, an optional CR, then a LF
  // or the end of the input. The start of the next line, or nullptr.
  template <bool kBlankSeparated>
  const char* fast_row_end(const char* p, const char* end) const {
    if constexpr (kBlankSeparated) {
      while (p < end && is_blank(*p)) ++p;
    } else if (p < end && *p == table_.delimiter) {  // a trailing delimiter
      ++p;
      while (p < end && is_blank(*p)) ++p;
    }
    if (p < end && *p == '\r') ++p;
    if (p == end) return p;
    return *p == '\n' ? p + 1 : nullptr;
  }

  // The common case, straight from the buffer: ncols numbers separated by the
  // delimiter (blanks around them allowed), then an optional CR and a LF (or
  // the end of the input). On anything else, nothing is kept and the slow path
  // takes the line.
  template <bool kBlankSeparated, bool kDecimalComma>
  bool fast_row(const char*& pos, const char* end) {
    const char* p = pos;
    std::size_t c = 0;
    for (; c < ncols_; ++c) {
      while (p < end && (*p == ' ' || (kBlankSeparated && *p == '\t'))) ++p;
      if (p < end && *p == '+') {
        ++p;
        if (p < end && *p == '-') break;
      }
      double v;
      const char* q = fast_cell<kDecimalComma>(p, end, v);
      if (q == nullptr) break;
      p = q;
      if constexpr (kBlankSeparated) {
        if (c + 1 < ncols_ && (p == end || !is_blank(*p))) break;
      } else {
        while (p < end && *p == ' ') ++p;
        if (c + 1 < ncols_) {
          if (p == end || *p != table_.delimiter) break;
          ++p;
        }
      }
      table_.columns[c].push_back(v);
    }
    if (c == ncols_) {
      if (const char* next = fast_row_end<kBlankSeparated>(p, end)) {
        pos = next;
        return true;
      }
    }
    for (std::size_t k = 0; k < c; ++k) table_.columns[k].pop_back();
    return false;
  }

  // The commonest row of all, two short numbers, the delimiter between them and nothing else
  // but the line end; `p` at least 48 bytes from the end of the input. Returns the start of
  // the next line, or nullptr (nothing kept) for any other row.
  template <bool kDecimalComma>
  const char* short_pair(const char* p) {
    constexpr char kMark = kDecimalComma ? ',' : '.';
    double a, b;
    const char* q = parse_short_decimal(p, kMark, a);
    if (q == nullptr || *q != table_.delimiter) return nullptr;
    q = parse_short_decimal(q + 1, kMark, b);
    if (q == nullptr) return nullptr;
    q += *q == '\r';
    if (*q != '\n') return nullptr;
    table_.columns[0].push_back(a);
    table_.columns[1].push_back(b);
    return q + 1;
  }

  // As many rows from p as short_pair and fast_row take and the columns have room for;
  // returns the end of the last one (p when the first is not for the fast path).
  template <bool kBlankSeparated, bool kDecimalComma>
  const char* fast_rows(const char* p, const char* end) {
    if constexpr (!kBlankSeparated) {
      if (ncols_ == 2) {
        std::size_t taken = 0;
        const std::size_t room = row_capacity_ - rows_;
        while (taken < room && end - p >= 48) {
          const char* q = short_pair<kDecimalComma>(p);
          if (q == nullptr) break;
          p = q;
          ++taken;
        }
        if (taken > 0) {
          record_rows(line_ + 1, taken);
          line_ += taken;
        }
      }
    }
    while (p < end && rows_ < row_capacity_ && fast_row<kBlankSeparated, kDecimalComma>(p, end)) {
      record_rows(++line_);
    }
    return p;
  }

  const char* fast_rows(const char* p, const char* end) {
    if (table_.delimiter == ' ') {
      return table_.decimal_comma ? fast_rows<true, true>(p, end) : fast_rows<true, false>(p, end);
    }
    return table_.decimal_comma ? fast_rows<false, true>(p, end) : fast_rows<false, false>(p, end);
  }

  // Any line, with the checks and messages; line_ is its number.
  std::optional<Error> slow_line(std::string_view line) {
    if (line.size() > kMaxLineBytes) {
      return error("line is longer than " + std::to_string(kMaxLineBytes >> 20) + " MiB", line_);
    }
    if (line_ == 1 && line.starts_with(kBom)) line.remove_prefix(kBom.size());
    if (state_ == State::kPreamble && line_ < plan_.data_line) {
      // The preamble, header and units rows (read by the head analysis): any text encoding.
      if (!to_utf8(line)) return error("binary data, not a text table", line_);
      return std::nullopt;
    }
    if (!is_text(line)) return error("binary data, not a text table", line_);
    const std::string_view text = trim(line);
    if (text.empty() || is_comment(text, table_.delimiter)) return std::nullopt;
    if (state_ == State::kStart) return first_line(text);
    if (state_ == State::kPreamble) {
      state_ = State::kData;
      grow(0);
    }
    return data_row(text);
  }

  // The first content line when the head found no data row: the dialect from the head, and a
  // header when any field is not a number.
  std::optional<Error> first_line(std::string_view text) {
    table_.delimiter = plan_.dialect.delimiter;
    table_.decimal_comma = plan_.dialect.decimal_comma;
    bool header = false;
    const std::size_t n = split_fields(text, table_.delimiter, [&](const Field& f) {
      double v;
      header = header || parse_cell(f.text, table_.decimal_comma, v) == Cell::kNotNumber;
    });
    set_columns(n);
    state_ = State::kData;
    if (header) {
      table_.has_header = true;
      header_line_ = line_;
      std::size_t c = 0;
      split_fields(text, table_.delimiter, [&](const Field& f) {
        std::string name = unquote(f);
        table_.names[c] = name.empty() ? "column " + std::to_string(c + 1) : std::move(name);
        ++c;
      });
      return std::nullopt;
    }
    for (std::size_t c = 0; c < n; ++c) table_.names[c] = "column " + std::to_string(c + 1);
    grow(0);
    return data_row(text);
  }

  // A gap (NaN) in column c of the current line.
  void note_gap(std::size_t c) {
    if (table_.gap_cells++ == 0) {
      table_.first_gap_line = line_;
      table_.first_gap_column = c + 1;
    }
  }

  // A date-time cell of column c: seconds from the column's first whole second.
  void take_datetime(std::size_t c, const DateTime& dt, double& v) {
    if (!datetime_base_[c]) datetime_base_[c] = dt.seconds;
    table_.datetime[c] = true;
    v = static_cast<double>(dt.seconds - *datetime_base_[c]) + dt.fraction;
  }

  // One cell of a slow row into column c, or the error that refuses it.
  std::optional<Error> take_cell(const Field& f, std::size_t c) {
    double v = 0.0;
    switch (parse_cell(f.text, table_.decimal_comma, v)) {
      case Cell::kOk:
        break;
      case Cell::kEmpty:
        v = std::numeric_limits<double>::quiet_NaN();
        note_gap(c);
        break;
      case Cell::kNotNumber:
        if (const auto dt = f.quoted ? std::nullopt : parse_datetime(f.text)) {
          take_datetime(c, *dt, v);
          break;
        }
        if (!is_gap_text(f.text)) return error("not a number: " + quote(f.text), line_, c + 1);
        v = std::numeric_limits<double>::quiet_NaN();
        note_gap(c);
        break;
      case Cell::kNonFinite:  // NaN is a gap, an infinity an error
        if (!is_gap_text(f.text)) return error("non-finite value " + quote(f.text), line_, c + 1);
        v = std::numeric_limits<double>::quiet_NaN();
        note_gap(c);
        break;
      case Cell::kOutOfRange:
        return error("number out of the range of a double: " + quote(f.text), line_, c + 1);
    }
    table_.columns[c].push_back(v);
    return std::nullopt;
  }

  std::optional<Error> data_row(std::string_view text) {
    bool trailing_empty = false;
    const std::size_t n = split_fields(text, table_.delimiter, [&](const Field& f) {
      trailing_empty = f.text.empty() && !f.quoted;
    });
    const bool trailing = n == ncols_ + 1 && trailing_empty && table_.delimiter != ' ';
    if (n != ncols_ && !trailing) {
      return error("has " + plural(n, "field") + ", expected " + std::to_string(ncols_), line_);
    }
    std::optional<Error> failure;
    std::size_t c = 0;
    split_fields(text, table_.delimiter, [&](const Field& f) {
      if (failure || c == ncols_) return;
      failure = take_cell(f, c);
      ++c;
    });
    if (failure) {
      for (std::size_t k = 0; k + 1 < c; ++k) table_.columns[k].pop_back();
      return failure;
    }
    record_rows(line_);
    return std::nullopt;
  }

  CsvOptions options_;
  HeadPlan plan_;
  bool last_feed_ = false;
  const char* feed_begin_ = nullptr;
  Table table_;
  State state_ = State::kStart;
  std::size_t ncols_ = 0;
  std::size_t line_ = 0;  // number of the line being parsed (1-based)
  std::size_t header_line_ = 0;
  std::size_t rows_ = 0;
  std::size_t row_capacity_ = 0;  // rows every column has room for
  std::size_t last_row_line_ = 0;
  std::size_t bytes_done_ = 0;   // bytes of the earlier feeds
  std::size_t total_bytes_ = 0;  // size of the whole input, 0 when unknown
  std::vector<std::optional<std::int64_t>> datetime_base_;  // per column
};

std::unexpected<Error> out_of_memory(const std::string& source) {
  return make_error(ErrorCode::kIo, "not enough memory to hold the table", source);
}

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (c > 0) out += ", ";
    out += std::to_string(c + 1) + " " + quote(names[c]);
  }
  return out;
}

std::string list_channels(const TimeRecord& record) {
  std::string out;
  for (std::size_t i = 0; i < record.channels.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(record.channels[i].file_column) + " " + quote(record.channels[i].name);
  }
  return out;
}

// |t_n - (t_0 + n / fs)| * fs, largest over the record, and where it is.
std::pair<double, std::size_t> max_jitter(const std::vector<double>& t, double fs) {
  double worst = 0.0;
  std::size_t at = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double dev = std::abs((t[i] - t[0]) * fs - static_cast<double>(i));
    if (dev > worst) worst = dev, at = i;
  }
  return {worst, at};
}

bool is_uniform_time(const std::vector<double>& t, double max_jitter_samples) {
  if (t.size() < 2) return false;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) return false;
  }
  const double fs = static_cast<double>(t.size() - 1) / (t.back() - t.front());
  return std::isfinite(fs) && max_jitter(t, fs).first <= max_jitter_samples;
}

// Lower case, blanks collapsed, '_' and '-' as blanks, "µ"/"μ" as 'u'.
std::string normalize_header(std::string_view header) {
  std::string s;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const char c = header[i];
    if ((header.substr(i, 2) == "\xC2\xB5") || (header.substr(i, 2) == "\xCE\xBC")) {  // µ, μ
      s += 'u';
      ++i;
    } else {
      s += ascii_lower(c);
    }
  }
  return std::string(trim(s));
}

bool is_time_name(std::string_view name) {
  std::string n;  // '_' and '-' as blanks, runs of blanks as one
  for (char c : name) {
    if (c == '_' || c == '-' || is_blank(c)) {
      if (!n.empty() && n.back() != ' ') n += ' ';
    } else {
      n += c;
    }
  }
  if (!n.empty() && n.back() == ' ') n.pop_back();
  static constexpr std::string_view kNames[] = {
      "t",         "time",        "times",      "zeit",    "temps",        "tiempo",
      "tempo",     "timestamp",   "time stamp", "elapsed", "elapsed time", "relative time",
      "time axis", "sample time", "abs time",   "rel time"};
  return std::find(std::begin(kNames), std::end(kNames), n) != std::end(kNames);
}

// Seconds per unit; `alone` tells whether the unit by itself names a time
// column.
struct TimeUnit {
  std::string_view name;
  double seconds;
  bool alone;
};
constexpr TimeUnit kTimeUnits[] = {
    {"s", 1.0, false},
    {"sec", 1.0, true},
    {"secs", 1.0, true},
    {"second", 1.0, true},
    {"seconds", 1.0, true},
    {"sek", 1.0, false},
    {"ms", 1e-3, true},
    {"msec", 1e-3, true},
    {"msecs", 1e-3, true},
    {"millisecond", 1e-3, true},
    {"milliseconds", 1e-3, true},
    {"us", 1e-6, true},
    {"usec", 1e-6, true},
    {"usecs", 1e-6, true},
    {"microsecond", 1e-6, true},
    {"microseconds", 1e-6, true},
    {"ns", 1e-9, true},
    {"nsec", 1e-9, true},
    {"nanosecond", 1e-9, true},
    {"nanoseconds", 1e-9, true},
    {"min", 60.0, true},
    {"mins", 60.0, true},
    {"minute", 60.0, true},
    {"minutes", 60.0, true},
    {"h", 3600.0, false},
    {"hr", 3600.0, false},
    {"hrs", 3600.0, false},
    {"hour", 3600.0, true},
    {"hours", 3600.0, true},
};

const TimeUnit* find_time_unit(std::string_view unit) {
  unit = trim(unit);
  while (!unit.empty() && unit.back() == '.') unit.remove_suffix(1);  // "sec."
  for (const auto& u : kTimeUnits) {
    if (u.name == unit) return &u;
  }
  return nullptr;
}


// Text in memory (UTF-8 or a single-byte code page), after the options were checked.
Expected<Table> parse_text(std::string_view text, const std::string& name,
                           const CsvOptions& options) {
  if (auto e = check_binary_head(text.substr(0, std::min(text.size(), kBlockBytes)), name)) {
    return std::unexpected(*e);
  }
  const std::string_view window = head_window(text, true);
  Parser parser(name, options, text.size(),
                analyse_head(window, window.size() == text.size(), options));
  if (auto e = parser.feed(text.data(), text.data() + text.size(), true)) {
    return std::unexpected(*e);
  }
  return parser.finish();
}

using FilePtr = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

Expected<FilePtr> open_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    return make_error(ErrorCode::kIo, "cannot open file: " + ec.message(), name);
  }
  if (!std::filesystem::exists(status)) {
    return make_error(ErrorCode::kIo, "cannot open file: no such file", name);
  }
  if (std::filesystem::is_directory(status)) {
    return make_error(ErrorCode::kIo, "cannot read: is a directory, not a file", name);
  }
  FilePtr file(std::fopen(name.c_str(), "rb"), &std::fclose);
  if (!file) {
    return make_error(ErrorCode::kIo, std::string("cannot open file: ") + std::strerror(errno),
                      name);
  }
  return file;
}

// Reads up to `want` bytes (fewer only at the end of the file); false on a read error.
bool read_fully(std::FILE* file, char* to, std::size_t want, std::size_t& got) {
  got = 0;
  errno = 0;
  while (got < want) {
    const std::size_t n = std::fread(to + got, 1, want - got, file);
    if (n == 0) return !std::ferror(file);
    got += n;
  }
  return true;
}

std::unexpected<Error> read_error(const std::string& name) {
  return make_error(ErrorCode::kIo,
                    std::string("cannot read file: ") + (errno ? std::strerror(errno) : "read error"),
                    name);
}

// The rest of a file after its first `have` bytes in `head`, all in memory (UTF-16 input).
Expected<std::string> read_all(std::FILE* file, std::string head, const std::string& name) {
  char chunk[1 << 16];
  std::size_t got = 0;
  do {
    if (!read_fully(file, chunk, sizeof chunk, got)) return read_error(name);
    head.append(chunk, got);
  } while (got == sizeof chunk);
  return head;
}

// Streams an open file through the parser, one block at a time; `total` is its size (0 when
// unknown). The head analysis sees the first block, as parse_csv does for the same bytes.
Expected<Table> read_stream(std::FILE* file, const std::string& name, const CsvOptions& options,
                            std::size_t total) {
  std::size_t capacity = kBlockBytes;  // not zero-filled: every byte used is read first
  auto buffer = std::make_unique_for_overwrite<char[]>(capacity);
  std::size_t filled = 0;
  if (!read_fully(file, buffer.get(), capacity, filled)) return read_error(name);
  if (filled == 0) return make_error(ErrorCode::kMalformedInput, "file is empty", name);
  const std::string_view first(buffer.get(), filled);
  if (decode_utf16(first).is_utf16) {
    auto all = read_all(file, std::string(first), name);
    if (!all) return std::unexpected(std::move(all.error()));
    return parse_csv(*all, name, options);
  }
  if (auto e = check_binary_head(first, name)) return std::unexpected(*e);
  const bool complete = filled < capacity || filled == total;
  const std::string_view window = head_window(first, complete);
  Parser parser(name, options, total, analyse_head(window, complete && window.size() == filled,
                                                   options));
  std::size_t carry = 0;  // bytes of an unfinished line at the front of the buffer
  while (true) {
    std::size_t last = filled;  // just after the last line feed; the carry has none
    while (last > carry && buffer[last - 1] != '\n') --last;
    if (last > carry) {
      if (auto e = parser.feed(buffer.get(), buffer.get() + last, false)) return std::unexpected(*e);
      std::memmove(buffer.get(), buffer.get() + last, filled - last);
      carry = filled - last;
    } else {
      carry = filled;
    }
    if (carry == capacity) {  // a line longer than the buffer: double it
      if (capacity >= kMaxLineBytes) {
        return make_error(ErrorCode::kMalformedInput,
                          "line is longer than " + std::to_string(kMaxLineBytes >> 20) + " MiB",
                          name, parser.next_line());
      }
      auto bigger = std::make_unique_for_overwrite<char[]>(2 * capacity);
      std::memcpy(bigger.get(), buffer.get(), carry);
      buffer = std::move(bigger);
      capacity *= 2;
    }
    std::size_t got = 0;
    if (!read_fully(file, buffer.get() + carry, capacity - carry, got)) return read_error(name);
    if (got == 0) break;  // end of file
    filled = carry + got;
  }
  if (auto e = parser.feed(buffer.get(), buffer.get() + carry, true)) return std::unexpected(*e);
  return parser.finish();
}

std::optional<Error> check_record_options(const TimeRecordOptions& options,
                                          const std::string& source) {
  if (!(options.max_jitter_samples >= 0.0)) {
    return Error{ErrorCode::kInvalidArgument, "max_jitter_samples must be >= 0", source};
  }
  if (options.sample_rate_hz &&
      !(std::isfinite(*options.sample_rate_hz) && *options.sample_rate_hz > 0.0)) {
    return Error{ErrorCode::kInvalidArgument, "the sample rate must be a positive number of Hz",
                 source};
  }
  return std::nullopt;
}

// Consecutive integers (each one more than the one before).
bool counts_up(const std::vector<double>& v) {
  if (v.size() < 2) return false;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] == std::round(v[i])) || (i > 0 && v[i] != v[i - 1] + 1.0)) return false;
  }
  return true;
}

bool is_index_name(std::string_view name) {
  std::string n = normalize_header(name);
  std::replace(n.begin(), n.end(), '_', ' ');
  static constexpr std::string_view kNames[] = {
      "sample",    "samples",      "sample no",    "sample no.",  "sample number", "sample #",
      "sample nr", "sample index", "index",        "idx",         "n",             "no",
      "no.",       "nr",           "nr.",          "#",           "point",         "pt",
      "row",       "record",       "i",            "count",       "counter",       "scan",
      "scan number", "point no", "point number", "line"};
  return std::find(std::begin(kNames), std::end(kNames), n) != std::end(kNames);
}

// Per column: a sample index (consecutive integers) named as one; in a headerless table of 3 or
// more columns, a first column counting up from 0 or 1.
std::vector<bool> index_columns(const Table& table) {
  const std::size_t ncols = table.columns.size();
  std::vector<bool> index(ncols, false);
  for (std::size_t c = 0; c < ncols; ++c) {
    const std::vector<double>& v = table.columns[c];
    if (!counts_up(v)) continue;
    if (table.has_header ? is_index_name(table.names[c])
                         : (c == 0 && ncols >= 3 && (v[0] == 0.0 || v[0] == 1.0)))
      index[c] = true;
  }
  return index;
}

struct TimeColumn {
  std::size_t index;
  double seconds_per_unit;
};

// The time unit a column's unit cell states ("s", "[ms]"), in seconds.
std::optional<double> stated_time_unit(const Table& table, std::size_t c) {
  if (c >= table.units.size() || table.units[c].empty()) return std::nullopt;
  std::string u = normalize_header(table.units[c]);
  if (u.size() >= 2 && (u.front() == '[' || u.front() == '(')) u = u.substr(1, u.size() - 2);
  const TimeUnit* unit = find_time_unit(u);
  return unit ? std::optional<double>(unit->seconds) : std::nullopt;
}

// The time column: by header name (its unit from the name or the units row), by a time unit
// in the units row, a date-time column, or (headerless) a uniform first column.
std::optional<TimeColumn> find_time_column(const Table& table, const std::vector<bool>& index,
                                           double max_jitter_samples) {
  const std::size_t ncols = table.columns.size();
  for (std::size_t c = 0; c < ncols && table.has_header; ++c) {
    if (index[c]) continue;
    if (auto s = time_unit_to_seconds(table.names[c])) {
      const bool datetime = c < table.datetime.size() && table.datetime[c];
      return TimeColumn{c, datetime ? 1.0 : stated_time_unit(table, c).value_or(*s)};
    }
  }
  for (std::size_t c = 0; c < ncols && table.has_header; ++c) {
    if (auto s = stated_time_unit(table, c); s && !index[c]) return TimeColumn{c, *s};
  }
  for (std::size_t c = 0; c < ncols; ++c) {
    if (c < table.datetime.size() && table.datetime[c]) return TimeColumn{c, 1.0};
  }
  if (table.has_header) return std::nullopt;
  for (std::size_t c = 0; c < std::min<std::size_t>(ncols, 2); ++c) {
    if (index[c]) continue;
    if (ncols >= c + 2 && is_uniform_time(table.columns[c], max_jitter_samples)) {
      return TimeColumn{c, 1.0};
    }
    break;
  }
  return std::nullopt;
}

// The time axis from column `tc`: every stamp present, strictly increasing, uniform within
// max_jitter_samples; a date-time column counted from its first stamp.
std::optional<Error> take_time_column(Table& table, const TimeColumn& tc,
                                      const TimeRecordOptions& options, TimeRecord& record) {
  std::vector<double>& t = table.columns[tc.index];
  const std::size_t n = t.size(), column = tc.index + 1;
  const std::string& source = table.source;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(t[i])) {
      return Error{ErrorCode::kMalformedInput, "missing time stamp (an empty or NaN cell)", source,
                   table.line_of_row(i), column};
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      char text[96];
      std::snprintf(text, sizeof text, "time is not strictly increasing: %.10g after %.10g", t[i],
                    t[i - 1]);
      return Error{ErrorCode::kMalformedInput, text, source, table.line_of_row(i), column};
    }
  }
  if (tc.seconds_per_unit != 1.0) {
    for (double& v : t) v *= tc.seconds_per_unit;
  }
  if (tc.index < table.datetime.size() && table.datetime[tc.index]) {
    const double t0 = t[0];
    for (double& v : t) v -= t0;
  }
  const double fs = static_cast<double>(n - 1) / (t.back() - t.front());
  if (!std::isfinite(fs)) {
    return Error{ErrorCode::kMalformedInput, "time span too short for a sample rate", source,
                 table.line_of_row(n - 1), column};
  }
  const auto [jitter, worst] = max_jitter(t, fs);
  if (jitter > options.max_jitter_samples) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "time stamps are not uniform: %.3g samples off the uniform grid of %.10g Hz "
                  "(at most %.3g allowed)",
                  jitter, fs, options.max_jitter_samples);
    return Error{ErrorCode::kMalformedInput, text, source, table.line_of_row(worst), column};
  }
  if (options.sample_rate_hz && std::abs(fs / *options.sample_rate_hz - 1.0) > 0.01) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "the time column gives a sample rate of %.10g Hz, the given one is %.10g Hz "
                  "(they must agree within 1 %%)",
                  fs, *options.sample_rate_hz);
    return Error{ErrorCode::kInvalidArgument, text, source};
  }
  record.time_s = std::move(t);
  record.sample_rate_hz = fs;
  record.max_time_jitter = jitter;
  return std::nullopt;
}
}  // namespace

// ---------------------------------------------------------------------------
// Public API

std::size_t Table::line_of_row(std::size_t row) const noexcept {
  const auto it = std::upper_bound(line_jumps.begin(), line_jumps.end(), row,
                                   [](std::size_t r, const auto& jump) { return r < jump.first; });
  if (it == line_jumps.begin()) return first_row_line + row;
  const auto& jump = *std::prev(it);
  return jump.second + (row - jump.first);
}

Expected<Table> parse_csv(std::string_view text, std::string_view source,
                          const CsvOptions& options) {
  const std::string name(source);
  try {
    if (auto e = check_options(options, name)) return std::unexpected(*e);
    if (const Utf16 u = decode_utf16(text); u.is_utf16) {
      if (!u.text) return make_error(ErrorCode::kMalformedInput, "not valid UTF-16 text", name);
      return parse_text(*u.text, name, options);
    }
    return parse_text(text, name, options);
  } catch (const std::bad_alloc&) {
    return out_of_memory(name);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, e.what(), name);
  }
}

Expected<Table> read_csv(const std::filesystem::path& path, const CsvOptions& options) {
  const std::string name = path.string();
  try {
    if (auto e = check_options(options, name)) return std::unexpected(*e);
    auto file = open_file(path);
    if (!file) return std::unexpected(std::move(file.error()));
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    return read_stream(file->get(), name, options, ec ? 0 : static_cast<std::size_t>(size));
  } catch (const std::bad_alloc&) {
    return out_of_memory(name);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, e.what(), name);
  }
}

std::optional<double> time_unit_to_seconds(std::string_view header) {
  std::string h = normalize_header(header);
  if (h.size() >= 2 && h.front() == '"' && h.back() == '"')
    h = std::string(trim(h.substr(1, h.size() - 2)));
  if (h.empty()) return std::nullopt;
  const std::string_view s = h;

  // The whole header a time name ("time", "Zeit"), or a unit that names time by
  // itself ("ms").
  if (is_time_name(s)) return 1.0;
  if (const TimeUnit* u = find_time_unit(s); u && u->alone) return u->seconds;

  // "name [unit]", "name (unit)", "name / unit", "name_unit", "name unit".
  std::string_view name, unit;
  const char close = s.back();
  if (close == ']' || close == ')') {
    const std::size_t open = s.rfind(close == ']' ? '[' : '(');
    if (open == std::string_view::npos) return std::nullopt;
    name = s.substr(0, open);
    unit = s.substr(open + 1, s.size() - open - 2);
  } else if (const std::size_t at = s.find_last_of("/_ "); at != std::string_view::npos) {
    name = s.substr(0, at);
    unit = s.substr(at + 1);
  } else {
    return std::nullopt;
  }
  name = trim(name);
  while (!name.empty() && (name.back() == ',' || name.back() == '/' || name.back() == '_' ||
                           name.back() == ' ' || name.back() == '-')) {
    name = trim(name.substr(0, name.size() - 1));
  }
  const TimeUnit* u = find_time_unit(unit);
  if (u == nullptr || !is_time_name(name)) return std::nullopt;
  return u->seconds;
}

Expected<std::size_t> find_column(const Table& table, std::string_view name_or_index) {
  const std::string_view spec = trim(name_or_index);
  const std::size_t ncols = table.columns.size();
  const std::string columns = "the columns are " + list_names(table.names);
  if (spec.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "no column given; " + columns, table.source);
  }
  if (all_digits(spec)) {
    std::size_t k = 0;
    const auto [ptr, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), k);
    if (ec == std::errc{} && k >= 1 && k <= ncols) return k - 1;
    return make_error(ErrorCode::kInvalidArgument,
                      "no column " + std::string(spec) + " (the table has " +
                          plural(ncols, "column") + "); " + columns,
                      table.source);
  }
  auto matches = [&](auto&& pred) {
    std::vector<std::size_t> found;
    for (std::size_t c = 0; c < table.names.size(); ++c) {
      if (pred(std::string_view(trim(table.names[c])))) found.push_back(c);
    }
    return found;
  };
  auto found = matches([&](std::string_view n) { return iequals(n, spec); });
  if (found.empty()) {  // the stem of a "<stem>_re", "<stem>_im" pair: the real
                        // part's column
    found = matches([&](std::string_view n) {
      return n.size() == spec.size() + 3 && iequals(n.substr(spec.size()), "_re") &&
             iequals(n.substr(0, spec.size()), spec);
    });
  }
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "no column named " + quote(spec) + "; " + columns, table.source);
  }
  return make_error(ErrorCode::kInvalidArgument,
                    "ambiguous column " + quote(spec) + ": " + plural(found.size(), "column") +
                        " match; " + columns + " (give the column number)",
                    table.source);
}

Expected<TimeRecord> to_time_record(Table table, const TimeRecordOptions& options) {
  const std::string source = table.source;
  try {
    if (auto e = check_record_options(options, source)) return std::unexpected(*e);
    const std::size_t n = table.rows();
    const std::size_t min_rows = std::max<std::size_t>(2, options.min_samples);
    if (n < min_rows) {
      return make_error(ErrorCode::kMalformedInput,
                        "too few rows for a time record: " + std::to_string(n) + " (at least " +
                            std::to_string(min_rows) + " needed)",
                        source);
    }
    const std::vector<bool> index = index_columns(table);
    const std::optional<TimeColumn> time_col =
        find_time_column(table, index, options.max_jitter_samples);
    TimeRecord record;
    record.source = source;
    if (!time_col) {
      const std::optional<double> fs =
          options.sample_rate_hz ? options.sample_rate_hz : table.stated_sample_rate_hz;
      if (!fs) {
        return make_error(ErrorCode::kInvalidArgument,
                          "no time column (the columns are " + list_names(table.names) +
                              "); give the sample rate (--fs)",
                          source);
      }
      record.time_s.resize(n);
      for (std::size_t i = 0; i < n; ++i) record.time_s[i] = static_cast<double>(i) / *fs;
      record.sample_rate_hz = *fs;
      record.time_from_sample_rate = true;
    } else if (auto e = take_time_column(table, *time_col, options, record)) {
      return std::unexpected(*e);
    }
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      if ((time_col && c == time_col->index) || index[c]) continue;
      Channel ch{std::move(table.names[c]), c + 1, std::move(table.columns[c]), {}};
      if (c < table.units.size()) ch.unit = table.units[c];
      record.channels.push_back(std::move(ch));
    }
    if (record.channels.empty()) {
      return make_error(ErrorCode::kMalformedInput, "no data column besides the time column",
                        source);
    }
    return record;
  } catch (const std::bad_alloc&) {
    return out_of_memory(source);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, e.what(), source);
  }
}

Expected<TimeRecord> load_time_record(const std::filesystem::path& path,
                                      const TimeRecordOptions& options) {
  auto table = read_csv(path, options.csv);
  if (!table) return std::unexpected(std::move(table.error()));
  return to_time_record(std::move(*table), options);
}

Expected<std::size_t> select_channel(const TimeRecord& record, std::string_view spec) {
  const std::string_view s = trim(spec);
  if (record.channels.empty()) {
    return make_error(ErrorCode::kMalformedInput, "the record has no data channel", record.source);
  }
  const std::string channels = "the channels are " + list_channels(record);
  if (s.empty()) {
    if (record.channels.size() == 1) return std::size_t{0};
    return make_error(ErrorCode::kInvalidArgument,
                      "ambiguous: " + plural(record.channels.size(), "channel") + " (" +
                          list_channels(record) + "); choose one with --column (name or number)",
                      record.source);
  }
  if (all_digits(s)) {
    std::size_t k = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), k);
    if (ec == std::errc{}) {
      for (std::size_t i = 0; i < record.channels.size(); ++i) {
        if (record.channels[i].file_column == k) return i;
      }
    }
    return make_error(ErrorCode::kInvalidArgument,
                      "column " + std::string(s) + " is not a data channel; " + channels,
                      record.source);
  }
  std::vector<std::size_t> found;
  for (std::size_t i = 0; i < record.channels.size(); ++i) {
    if (iequals(trim(record.channels[i].name), s)) found.push_back(i);
  }
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "no channel named " + quote(s) + "; " + channels,
                      record.source);
  }
  return make_error(ErrorCode::kInvalidArgument,
                    "ambiguous: " + plural(found.size(), "channel") + " named " + quote(s) + "; " +
                        channels + " (give the column number)",
                    record.source);
}

}  // namespace sdofid
