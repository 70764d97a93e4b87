// Private: what the first block of a delimited text file says about the rest: the dialect, the
// line where the data start, the header and units rows above them, a trailing delimiter, and
// the metadata of a preamble (a sample rate). parse_csv and read_csv both decide from the same
// bytes (head_window), so they read the same bytes the same way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/csv_text.hpp"
#include "sdofid/io/csv.hpp"

namespace sdofid::detail::csv {

/// Bytes of the input the head analysis looks at.
inline constexpr std::size_t kHeadBytes = std::size_t{1} << 20;

/// The plan for reading a table, from its head.
struct HeadPlan {
  Dialect dialect;
  std::size_t data_line = 0;    ///< 1-based line of the first data row; 0 = none in the head
  std::size_t header_line = 0;  ///< 0: no header row
  std::size_t units_line = 0;   ///< 0: no units row
  std::size_t columns = 0;      ///< data columns (a trailing delimiter's empty field not counted)
  bool trailing_delimiter = false;
  std::vector<std::string> names;  ///< UTF-8, one per column (empty without a header)
  std::vector<std::string> units;  ///< UTF-8, one per column ("" = not stated)
  std::optional<double> sample_rate_hz;  ///< stated once (or consistently) in the preamble
};

/// The part of the input the head analysis sees: the first kHeadBytes bytes cut after their
/// last line feed (all of them when there is none; the whole input when it is no longer).
/// `complete`: `input` is all of the input.
[[nodiscard]] std::string_view head_window(std::string_view input, bool complete);

/// Analyses the window (head_window; `complete` when it is the whole input).
[[nodiscard]] HeadPlan analyse_head(std::string_view window, bool complete,
                                    const CsvOptions& options);

/// A comment line (trimmed): starting with '#' or '%', or with ';' followed by a blank or a
/// letter when ';' is not the delimiter.
[[nodiscard]] bool is_comment(std::string_view line, char delimiter);

/// The line as UTF-8: itself when it is UTF-8 text, else read as Windows-1252 (a superset of
/// the printable Latin-1) through iconv; nullopt when it is neither (binary data).
[[nodiscard]] std::optional<std::string> to_utf8(std::string_view line);

/// A UTF-16 text with its byte-order mark (FF FE or FE FF) as UTF-8 (iconv); nullopt when
/// `bytes` has no such mark; an empty optional string inside when it does not decode.
struct Utf16 {
  bool is_utf16 = false;
  std::optional<std::string> text;  ///< nullopt: not valid UTF-16
};
[[nodiscard]] Utf16 decode_utf16(std::string_view bytes);

/// A calendar date and time of day, "YYYY-MM-DD[T ]hh:mm[:ss[.fff]][Z|+hh:mm|-hh:mm]" (also
/// with '/' in the date, or "DD.MM.YYYY hh:mm:ss"), or a bare time of day "hh:mm:ss[.fff]", in
/// seconds since 1970-01-01 UTC (a bare time: since midnight), the whole seconds apart from
/// the fraction so that a difference keeps microseconds.
struct DateTime {
  std::int64_t seconds = 0;
  double fraction = 0.0;
};
[[nodiscard]] std::optional<DateTime> parse_datetime(std::string_view text);

/// True for a cell that stands for a missing sample: empty, "NaN", "NA", "N/A", "#N/A", "null".
[[nodiscard]] bool is_gap_text(std::string_view text);

/// A unit expression ("s", "m/s^2", "um", "µm", "mV/(m/s²)", "[N]"): SI prefixes on known
/// unit symbols, joined by '/', '*', '^' and exponents.
[[nodiscard]] bool is_unit(std::string_view text);

}  // namespace sdofid::detail::csv
