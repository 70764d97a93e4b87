#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// How to read a delimited text table. Every field defaults to auto-detection.
struct CsvOptions {
  /// Field delimiter: ',', ';', '\t' or ' ' (any run of blanks). '\0' = detect from the data.
  char delimiter = '\0';
  /// Decimal comma ("1,5"): detected (only possible when the delimiter is not ',').
  std::optional<bool> decimal_comma;
};

/// A numeric table read from a delimited text file.
///
/// Accepted dialects: comma, semicolon, tab or blank separated; decimal comma
/// with ';' or tab; '#', '%' and ';' comment lines anywhere; blank lines; CRLF or LF;
/// UTF-8 with or without a byte-order mark, UTF-16 with one, Windows-1252/Latin-1 names
/// ("µm"); a preamble of metadata lines before the table (a stated sample rate is kept); an
/// optional header row (quoted names allowed) and a units row under it; a trailing delimiter
/// on every row; date-time cells ("2026-03-04T10:19:57.010Z", kept as seconds from the first
/// whole second of their column). A cell is a finite number, a date-time, or a gap (empty,
/// "NaN", "NA", "N/A", "#N/A", "null": stored as NaN, counted in gap_cells).
struct Table {
  std::string source;              ///< file name used in messages
  std::vector<std::string> names;  ///< header names, or "column 1", ... without a header
  bool has_header = false;
  char delimiter = ',';
  bool decimal_comma = false;
  std::vector<std::vector<double>> columns;  ///< columns[c][row]; NaN = a gap
  std::vector<std::string> units;  ///< per column, from a units row or "name [unit]"; "" = none
  std::vector<bool> datetime;      ///< per column: its cells were date-times (seconds)
  std::optional<double> stated_sample_rate_hz;  ///< stated in the preamble, when unambiguous
  std::size_t preamble_lines = 0;  ///< lines before the header (or the data) that were skipped
  bool trailing_delimiter = false;
  std::size_t gap_cells = 0;       ///< empty or NaN cells
  std::size_t first_gap_line = 0;  ///< 1-based line and column of the first gap (0: none)
  std::size_t first_gap_column = 0;

  [[nodiscard]] std::size_t rows() const noexcept {
    return columns.empty() ? 0 : columns.front().size();
  }
  /// 1-based line in the file of data row `row` (comment and blank lines accounted for).
  [[nodiscard]] std::size_t line_of_row(std::size_t row) const noexcept;

  /// Line bookkeeping without a vector per row: the first data row's line, and
  /// (row, line) for every row that does not directly follow the previous one.
  std::size_t first_row_line = 0;
  std::vector<std::pair<std::size_t, std::size_t>> line_jumps;
};

/// Parses text already in memory. `source` names it in errors.
[[nodiscard]] Expected<Table> parse_csv(std::string_view text, std::string_view source,
                                        const CsvOptions& options = {});

/// Reads and parses a file (streamed: memory is the columns, not the file).
[[nodiscard]] Expected<Table> read_csv(const std::filesystem::path& path,
                                       const CsvOptions& options = {});

/// If `header` names a time axis ("t", "time", "time_s", "Time (s)", "Time [ms]", "time_ms",
/// "us", "Zeit [s]", ...), the factor that converts its values to seconds.
[[nodiscard]] std::optional<double> time_unit_to_seconds(std::string_view header);

/// Finds a column by name (case-insensitive, exact after trimming; for "H_re"/"H_im" pairs
/// the stem "H") or by 1-based index ("2"). Error lists the columns when nothing matches.
[[nodiscard]] Expected<std::size_t> find_column(const Table& table, std::string_view name_or_index);

/// How to turn a table into a TimeRecord.
struct TimeRecordOptions {
  /// Sample rate for files without a time column. When the file has a time column
  /// and this is set too, they must agree within 1 %.
  std::optional<double> sample_rate_hz;
  /// Largest accepted deviation of a time stamp from the uniform grid, in samples.
  double max_jitter_samples = 0.25;
  /// Fewest rows accepted. A free decay has five unknowns (d0, v0, w_n, zeta and an
  /// offset, THEORY.md section 2), so a shorter record cannot be identified; at least 2
  /// rows are always required for a sample rate.
  std::size_t min_samples = 8;
  CsvOptions csv;
};

/// Interprets a table as a time record: finds the time column (by header, see
/// time_unit_to_seconds; by a time unit in the units row; a date-time column; or the first
/// column when it is strictly increasing and nearly uniform in a headerless file), leaves out
/// sample-index columns ("Sample", "Index", "No." with consecutive integers), takes the
/// sample rate stated in a preamble when there is no time column and no sample_rate_hz,
/// checks that time strictly increases and
/// is uniform within max_jitter_samples, and keeps every other column as a channel (with its
/// unit; gaps stay NaN: see bridge_gaps in sdofid/io/gaps.hpp).
/// fs = (N - 1) / (t_last - t_0); max_time_jitter = max |(t_n - t_0) fs - n| in samples.
/// Errors: no time column and no sample_rate_hz (kInvalidArgument, "... give the sample
/// rate (--fs)"); fewer than min_samples rows, time not strictly increasing or jitter
/// above max_jitter_samples (kMalformedInput, with the line and column of the stamp).
[[nodiscard]] Expected<TimeRecord> to_time_record(Table table,
                                                  const TimeRecordOptions& options = {});

/// read_csv followed by to_time_record.
[[nodiscard]] Expected<TimeRecord> load_time_record(const std::filesystem::path& path,
                                                    const TimeRecordOptions& options = {});

/// Picks the response channel: by name or 1-based file column when `spec` is
/// non-empty, otherwise the only channel; with several channels and no spec, an
/// error that lists them.
[[nodiscard]] Expected<std::size_t> select_channel(const TimeRecord& record, std::string_view spec);

}  // namespace sdofid
