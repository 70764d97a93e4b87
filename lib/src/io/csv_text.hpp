// Private: the text primitives of the CSV reader (blanks, fields, cells), shared by the
// dialect and head analysis (csv_head.cpp) and the streamed parser (csv.cpp).
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>

namespace sdofid::detail::csv {

constexpr std::string_view kBom = "\xEF\xBB\xBF";

inline bool is_blank(char c) {
  return c == ' ' || c == '\t';
}

inline std::string_view trim(std::string_view s) {
  auto space = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
  };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

inline char ascii_lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (ascii_lower(a[i]) != ascii_lower(b[i])) return false;
  }
  return true;
}

inline bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "abc" in double quotes, shortened when long.
inline std::string quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "\"";
  out += s.substr(0, kMax);
  if (s.size() > kMax) out += "...";
  out += '"';
  return out;
}

inline std::string plural(std::size_t n, std::string_view word) {
  std::string out = std::to_string(n) + " " + std::string(word);
  if (n != 1) out += 's';
  return out;
}

// True for printable UTF-8 text: no NUL or other control character besides tab,
// CR and LF, and no malformed, overlong or surrogate UTF-8 sequence.
inline bool is_text(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const auto* end = p + s.size();
  while (p < end) {
    const unsigned c = *p;
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\r' && c != '\n') || c == 0x7F) return false;
      ++p;
      continue;
    }
    std::size_t len = 0;
    unsigned cp = 0, min = 0;
    if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07, min = 0x10000;
    } else {
      return false;
    }
    if (static_cast<std::size_t>(end - p) < len) return false;
    for (std::size_t i = 1; i < len; ++i) {
      if ((p[i] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[i] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    p += len;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Fields and numbers

struct Field {
  std::string_view text;  // trimmed; inside the quotes when quoted ("" still doubled)
  bool quoted = false;
};

// Splits one line (no terminator) into fields and calls sink(Field) for each.
// delim ' ' means runs of blanks; otherwise fields are trimmed of blanks. A
// field may be double-quoted (the delimiter is then allowed inside). Returns
// the count.
template <class Sink>
inline std::size_t split_fields(std::string_view line, char delim, Sink&& sink) {
  const std::size_t size = line.size();
  std::size_t i = 0, count = 0;
  // Reads a quoted field starting at line[i] == '"'; returns the index after
  // the closing quote.
  auto read_quoted = [&](std::size_t at, Field& f) {
    std::size_t j = at + 1;
    while (true) {
      j = line.find('"', j);
      if (j == std::string_view::npos) {  // unterminated: the rest of the line
        f.text = line.substr(at + 1);
        f.quoted = true;
        return size;
      }
      if (j + 1 < size && line[j + 1] == '"') {
        j += 2;
        continue;
      }
      f.text = line.substr(at + 1, j - at - 1);
      f.quoted = true;
      return j + 1;
    }
  };
  if (delim == ' ') {
    while (true) {
      while (i < size && is_blank(line[i])) ++i;
      if (i == size) break;
      Field f;
      if (line[i] == '"') {
        const std::size_t start = i;
        i = read_quoted(i, f);
        if (i < size && !is_blank(line[i])) {  // text glued to the closing quote: not quoted
          while (i < size && !is_blank(line[i])) ++i;
          f.text = line.substr(start, i - start);
          f.quoted = false;
        }
      } else {
        const std::size_t start = i;
        while (i < size && !is_blank(line[i])) ++i;
        f.text = line.substr(start, i - start);
      }
      sink(f);
      ++count;
    }
    return count;
  }
  while (true) {
    const std::size_t start = i;
    while (i < size && is_blank(line[i])) ++i;
    Field f;
    std::size_t d;
    if (i < size && line[i] == '"') {
      std::size_t after = read_quoted(i, f);
      d = std::min(line.find(delim, after), size);
      if (!trim(line.substr(after, d - after)).empty()) {  // text after the closing quote
        f.text = trim(line.substr(start, d - start));
        f.quoted = false;
      }
    } else {
      d = std::min(line.find(delim, i), size);
      f.text = trim(line.substr(start, d - start));
    }
    sink(f);
    ++count;
    if (d >= size) break;
    i = d + 1;
  }
  return count;
}

inline std::string unquote(const Field& f) {
  std::string out;
  out.reserve(f.text.size());
  for (std::size_t i = 0; i < f.text.size(); ++i) {
    out += f.text[i];
    if (f.quoted && f.text[i] == '"' && i + 1 < f.text.size() && f.text[i + 1] == '"') ++i;
  }
  return std::string(trim(out));
}


enum class Cell { kOk, kEmpty, kNotNumber, kNonFinite, kOutOfRange };

// One cell to a double: std::from_chars over the whole (trimmed) text, an
// optional leading '+', and with decimal_comma a ',' as the decimal mark.
inline Cell parse_cell(std::string_view s, bool decimal_comma, double& out) {
  if (s.empty()) return Cell::kEmpty;
  if (s.front() == '+') {
    s.remove_prefix(1);
    if (s.empty() || s.front() == '+' || s.front() == '-') return Cell::kNotNumber;
  }
  char buffer[128];
  if (decimal_comma) {  // a '.' would be a thousands separator or a mix-up: refused
    if (s.find('.') != std::string_view::npos || s.size() > sizeof buffer) return Cell::kNotNumber;
    std::replace_copy(s.begin(), s.end(), buffer, ',', '.');
    s = std::string_view(buffer, s.size());
  }
  double value = 0.0;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, value);
  if (ptr != end) return Cell::kNotNumber;
  if (ec == std::errc::result_out_of_range) return Cell::kOutOfRange;
  if (ec != std::errc{}) return Cell::kNotNumber;
  if (!std::isfinite(value)) return Cell::kNonFinite;
  out = value;
  return Cell::kOk;
}

struct Dialect {
  char delimiter = ',';
  bool decimal_comma = false;
};

inline std::size_t count_unquoted(std::string_view line, char c) {
  std::size_t n = 0;
  bool in_quotes = false;
  for (char ch : line) {
    if (ch == '"') in_quotes = !in_quotes;
    n += (!in_quotes && ch == c);
  }
  return n;
}

}  // namespace sdofid::detail::csv
