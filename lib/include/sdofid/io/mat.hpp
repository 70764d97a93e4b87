// MATLAB MAT-files (v4, v5, v7.3) as time records, read by libmatio.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// One real numeric 2-D array of a MAT-file, as the selection sees it.
struct MatArray {
  std::string name;            ///< "acc", or "run1.acc" for the field acc of the 1x1 struct run1
  std::size_t rows = 0, cols = 0;
  std::vector<double> values;  ///< rows * cols values, column-major (MATLAB's order)
};

/// How read_mat picks the record's variables.
struct MatOptions {
  /// The variable to read (`--variable`): a numeric array (its columns, or rows, are the
  /// channels; the time vector or rate of its struct or of the top level beside it), a 1x1
  /// struct (its fields are searched), or "struct.field". Empty: chosen by name and shape.
  std::string variable;
  /// `--fs`: used only when the file states neither a time vector nor a sample rate.
  std::optional<double> sample_rate_hz;
};

/// A MAT-file read as a time record, with what was taken from it and what was left out.
struct MatRecord {
  TimeRecord record;
  std::string version;               ///< "MAT-file v5", "MAT-file v7.3 (HDF5)", "MAT-file v4"
  std::string time_from;             ///< "time vector 't'", "sample rate 'fs'", "--fs", ...
  bool rate_stated = false;          ///< the file states the time or the rate (not --fs)
  std::vector<std::string> signals;  ///< the variables read as channels, e.g. "acc (3000x1)"
  std::vector<std::string> left_out; ///< variables not used, each with why: "name (char)"
  /// One sentence for the report: the version, the channels, where time came from, what was
  /// left out.
  [[nodiscard]] std::string describe() const;
};

/// True when `p` names a MAT-file: a .mat extension (any case).
[[nodiscard]] bool is_mat_file(const std::filesystem::path& p);

/// Chooses the record among the arrays of a file (the part of read_mat after libmatio):
/// - groups: the top-level arrays, and the fields of each 1x1 struct ("run1.acc");
/// - in a group, the time vector is a vector whose name is a time axis (time_unit_to_seconds:
///   t, time, time_s, time_ms, ...); the rate a scalar named fs, Fs, sample_rate, srate, ...
///   (Hz) or an interval dt, Ts, delta_t, sample_interval, ... (s); the signals are the other
///   non-scalar arrays: a vector is one channel named as its variable, an N x k matrix (N > k)
///   k channels "x(:,1)", ... (a k x N one its rows "x(1,:)"); with no time vector and no
///   rate, a matrix's first column that strictly increases and is uniform is its time;
/// - the signals kept are those as long as the time vector (without one: as the first signal
///   with a usual name, x, y, acc, vel, disp, force, data, signal, ..., else the first); the
///   others are left out and listed;
/// - the group: `options.variable`'s, else the top level when it holds a signal, else the
///   only struct that holds one (several: an error asking for --variable).
/// Errors name the file and the variable: kInvalidArgument for a --variable that names no
/// array or struct (the variables listed), a time vector or rate as the signal, several
/// structs to choose from, no rate at all ("give the sample rate (--fs)"); kMalformedInput for
/// no numeric signal, a time vector that does not increase or is not uniform (its element),
/// a time vector and a rate that disagree by more than 1 %, fewer than 8 samples.
[[nodiscard]] Expected<MatRecord> select_mat_record(const std::vector<MatArray>& arrays,
                                                    std::vector<std::string> left_out,
                                                    const MatOptions& options,
                                                    const std::string& source);

/// Reads a MAT-file with libmatio (v4, v5 compressed or not, v7.3 through HDF5): every real
/// numeric 2-D array (double, single, integer classes, as doubles) at the top level and in
/// 1x1 structs, then select_mat_record. Char, cell, logical, sparse, complex, N-D and struct
/// arrays are left out and listed. libmatio's messages never reach stderr (the last one is
/// kept for the error). Errors: kIo when the file cannot be opened for reading;
/// kMalformedInput when libmatio cannot read it as a MAT-file (a v7.3 file when this matio has
/// no HDF5 says so), a variable that cannot be read, more than 2^28 values.
[[nodiscard]] Expected<MatRecord> read_mat(const std::filesystem::path& path,
                                           const MatOptions& options = {});

}  // namespace sdofid
