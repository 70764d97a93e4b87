// Many records at once: a thread pool over identify_file, the one-line-per-record table, the
// summary CSV, JSON Lines, the HTML report, and output files written whole or not at all.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/output/plot.hpp"

namespace sdofid {

/// One record of a batch and what became of it.
struct BatchItem {
  std::filesystem::path path;  ///< as given
  Expected<Identification> result = make_error(ErrorCode::kInternal, "not identified");
  std::string svg;         ///< its plot (plot_svg), when plots were asked for
  double elapsed_s = 0.0;  ///< wall time of identify_file (and the plot)
};

/// What identify_batch tells its progress callback after each record.
struct BatchProgress {
  std::size_t done = 0;             ///< records finished so far, this one included
  std::size_t total = 0;            ///< records in the batch
  std::size_t index = 0;            ///< position of the finished record in `paths`
  std::size_t failed = 0;           ///< records that failed so far
  const BatchItem* item = nullptr;  ///< the finished record (valid until identify_batch returns)
};

/// Called from a worker thread once per finished record; calls are serialised (never two at
/// once). It must not throw (an exception from it is swallowed).
using BatchCallback = std::function<void(const BatchProgress&)>;

/// Identifies every record of `paths` with identify_file(path, options) on `threads` worker
/// threads (0: one per core, std::thread::hardware_concurrency; never more than records) and
/// returns one item per path, in the order of `paths`. A record that fails carries its Error
/// (with the file named) and the others go on; nothing throws. With `plot`, each record is also
/// drawn by plot_svg (with curves kept during the run and the plot extras of
/// load_plot_extras) and the curves are dropped afterwards unless options.identify.keep_curves
/// was set, so that a batch of long records does not hold them all in memory.
[[nodiscard]] std::vector<BatchItem> identify_batch(std::span<const std::filesystem::path> paths,
                                                    const FileOptions& options,
                                                    unsigned threads = 0,
                                                    const BatchCallback& progress = {},
                                                    const std::optional<PlotOptions>& plot = {});

/// The data a plot can use besides Identification (see PlotExtras), read again from the
/// record `path` the way identify_file read it: for a free decay the whole response channel;
/// for an FRF table or UFF FRF block the whole FRF and its coherence; for a sweep the FRF
/// estimate_frf gives over the excited band, with its coherence. Empty where the data cannot
/// be had (this is for plots only: it never fails).
[[nodiscard]] PlotExtras load_plot_extras(const std::filesystem::path& path,
                                          const FileOptions& options, const Identification& id);

/// The records of directory `dir`: its regular files named *.csv, *.uff or *.unv (any case),
/// not recursing, sorted by name. Errors (kIo): not a readable directory, or no record in it.
[[nodiscard]] Expected<std::vector<std::filesystem::path>> list_records(
    const std::filesystem::path& dir);

/// The exit code of a batch: 0 when every record was identified, otherwise the largest of
/// exit_code_for(error.code) among the failed records and 6 (ExitCode::kSuspect) for a record
/// identified with Status::kSuspect (README "Exit codes").
[[nodiscard]] int batch_exit_code(std::span<const BatchItem> items);

/// The heading of the batch table, its columns as wide as format_batch_line's.
[[nodiscard]] std::string format_batch_header(std::size_t file_width);

/// One line of the batch table (no newline): file, kind, f_n +- std [Hz], zeta +- std, R^2,
/// and "ok" (with the number of warnings) or "error (exit N): file:line:column: message".
[[nodiscard]] std::string format_batch_line(const BatchItem& item, std::size_t file_width);

/// One JSON object on one line: to_json of the identification, or error_to_json of the error.
[[nodiscard]] std::string batch_json_line(const BatchItem& item);

/// The summary table as CSV with a header: file, kind, natural_frequency_hz,
/// natural_frequency_hz_std, damping_ratio, damping_ratio_std, method, r_squared, status
/// ("ok" or "error"), error (Error::to_string, empty when ok); numbers with 10 significant
/// digits, empty when unknown; fields quoted as RFC 4180 when they need it.
[[nodiscard]] std::string summary_csv(std::span<const BatchItem> items);

/// A self-contained HTML page (no external resources): the table of records, then per
/// record its readable report (format_report) and its inline SVG plot, or its error.
[[nodiscard]] std::string html_report(std::span<const BatchItem> items, std::string_view title);

/// Writes `content` to `path` completely or not at all: into a temporary file in the same
/// directory (".NAME.tmp-XXXXXX"), flushed with fsync, then renamed over `path`. On any
/// failure the temporary file is removed, a file already at `path` is left as it was, and an
/// Error (kIo) names `path` and the reason.
[[nodiscard]] Expected<void> write_file_atomic(const std::filesystem::path& path,
                                               std::string_view content);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporary file of a
/// write_file_atomic in progress and then end the process as the signal would have.
void remove_partial_output_on_signal();

/// True when `a` and `b` name the same file (std::filesystem::equivalent when both exist,
/// otherwise equal after weakly_canonical).
[[nodiscard]] bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace sdofid
