// Universal File Format (UFF / UNV) dataset 58, "Function at Nodal DOF", ASCII and binary (58b).
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// Function types of dataset 58 record 6 field 1 (a selection; any integer is kept as read).
inline constexpr int kUffGeneral = 0;            ///< general or unknown
inline constexpr int kUffTimeResponse = 1;       ///< time response
inline constexpr int kUffAutoSpectrum = 2;       ///< auto spectrum
inline constexpr int kUffCrossSpectrum = 3;      ///< cross spectrum
inline constexpr int kUffFrequencyResponse = 4;  ///< frequency response function
inline constexpr int kUffTransmissibility = 5;   ///< transmissibility
inline constexpr int kUffCoherence = 6;          ///< coherence

/// Specific data types of dataset 58 records 8-11 field 1 (a selection).
inline constexpr int kUffSpecUnknown = 0;
inline constexpr int kUffSpecGeneral = 1;
inline constexpr int kUffSpecDisplacement = 8;
inline constexpr int kUffSpecVelocity = 11;
inline constexpr int kUffSpecAcceleration = 12;
inline constexpr int kUffSpecExcitationForce = 13;
inline constexpr int kUffSpecTime = 17;
inline constexpr int kUffSpecFrequency = 18;

/// One axis description: dataset 58 record 8 (abscissa), 9 (ordinate or ordinate numerator),
/// 10 (ordinate denominator) or 11 (z axis), Format(I10,3I5,2(1X,20A1)).
struct UffAxis {
  int spec_data_type = kUffSpecUnknown;  ///< field 1: 0 unknown, 12 acceleration, 18 frequency, ...
  int length_exponent = 0;               ///< field 2: length units exponent
  int force_exponent = 0;                ///< field 3: force units exponent
  int temperature_exponent = 0;          ///< field 4: temperature units exponent
  std::string label = "NONE";            ///< field 5: axis label (at most 20 characters)
  std::string units_label = "NONE";      ///< field 6: axis units label (at most 20 characters)
};

/// One dataset-58 (or 58b) block: a function of one abscissa at one response/reference DOF.
///
/// Ordinate data types (record 7 field 1): 2 real single, 4 real double, 5 complex single,
/// 6 complex double precision. Every ordinate is kept as std::complex<double> (imaginary part 0
/// for the real types). With even spacing the abscissa is abscissa_start + i abscissa_increment
/// and abscissa_values is empty; with uneven spacing abscissa_values holds one value per point
/// (the format stores it in single precision, E13.5 or a 4-byte float).
struct UffFunction {
  std::array<std::string, 5> id_lines{"NONE", "NONE", "NONE", "NONE", "NONE"};  ///< records 1-5

  // Record 6, Format(2(I5,I10),2(1X,10A1,I10,I4)): DOF identification.
  int function_type = kUffFrequencyResponse;  ///< field 1: 1 time response, 4 FRF, ...
  int function_id = 0;                        ///< field 2: function identification number
  int version_number = 0;                     ///< field 3: version or sequence number
  int load_case = 0;                          ///< field 4: load case (0 single-point excitation)
  std::string response_entity = "NONE";       ///< field 5 (at most 10 characters)
  int response_node = 0;                      ///< field 6
  int response_direction = 0;  ///< field 7: 0 scalar, +-1..3 X/Y/Z translation, +-4..6 rotation
  std::string reference_entity = "NONE";  ///< field 8 (at most 10 characters)
  int reference_node = 0;                 ///< field 9
  int reference_direction = 0;            ///< field 10 (as field 7)

  // Record 7, Format(3I10,3E13.5): data form.
  int ordinate_data_type = 6;       ///< field 1: 2, 4, 5 or 6 (see above)
  bool even_spacing = true;         ///< field 3: 1 even, 0 uneven
  double abscissa_start = 0.0;      ///< field 4: abscissa minimum (0 for uneven spacing)
  double abscissa_increment = 0.0;  ///< field 5: abscissa increment (0 for uneven spacing)
  double z_axis_value = 0.0;        ///< field 6

  UffAxis abscissa;     ///< record 8
  UffAxis ordinate;     ///< record 9 (ordinate or ordinate numerator)
  UffAxis denominator;  ///< record 10 (ordinate denominator)
  UffAxis z_axis;       ///< record 11

  std::vector<double> abscissa_values;       ///< record 12 abscissas, uneven spacing only
  std::vector<std::complex<double>> values;  ///< record 12 ordinates, one per point

  // Where it came from (set by read_uff58, ignored by write_uff58).
  std::size_t line = 0;   ///< 1-based line of the block's opening "    -1" in the file
  std::size_t index = 0;  ///< 1-based position among the dataset-58 blocks of the file
  bool binary = false;    ///< read from a binary 58b block

  /// Ordinate data type 5 or 6.
  [[nodiscard]] bool is_complex() const noexcept {
    return ordinate_data_type == 5 || ordinate_data_type == 6;
  }
  /// Ordinate data type 4 or 6.
  [[nodiscard]] bool is_double_precision() const noexcept {
    return ordinate_data_type == 4 || ordinate_data_type == 6;
  }
  /// Number of points (record 7 field 2).
  [[nodiscard]] std::size_t size() const noexcept { return values.size(); }
  /// The abscissa of every point: start + i increment for even spacing, else abscissa_values.
  [[nodiscard]] std::vector<double> abscissa_axis() const;
};

/// Reads every dataset-58 and 58b block of a universal file, in file order; other datasets are
/// skipped (binary ones by their byte count). CRLF or LF line ends, space-padded or trimmed
/// records, a UTF-8 byte-order mark, blank lines between datasets, Fortran 'D' exponents and
/// exponents without 'E' ("1.5-100") are accepted. Record-12 values may be separated by blanks or
/// touch each other in their fixed-width columns (6E13.5, 4E20.12, 2(E13.5,E20.12), E13.5,2E20.12);
/// zeros that only pad the last data line are ignored.
///
/// Binary 58b: the "58b" line gives byte order (1 little, 2 big endian), floating-point format
/// (only 2, IEEE 754, is supported), the number of ASCII header lines (must be 11) and the
/// binary byte count. The data follow the 11th header record's line end; the closing "    -1"
/// may follow them directly (the standard) or after a line end. Uneven abscissas are read as
/// 4-byte floats (the standard) or, when the byte count says so, as 8-byte doubles. When the
/// byte count disagrees with record 7 but the data of record 7's size end exactly at a "-1"
/// line, the byte count is taken as wrong (some writers count complex points once).
///
/// Errors (kIo: cannot read; kMalformedInput: bad content) give the file and the 1-based line
/// (every LF byte counts, also inside binary data) and, where it applies, the column: a truncated
/// block, a missing -1 terminator, a header record that does not parse, a point count that does
/// not match the data, an unsupported ordinate type or binary format, a binary byte count past
/// the end of the file, or no dataset 58 in the file. Counts are checked against the file size
/// before anything is allocated.
[[nodiscard]] Expected<std::vector<UffFunction>> read_uff58(const std::filesystem::path& path);

/// Same as read_uff58 for a file already in memory; `source` names it in errors.
[[nodiscard]] Expected<std::vector<UffFunction>> parse_uff58(std::string_view content,
                                                             std::string_view source);

/// The FRF of a frequency-domain block: function type 4 (FRF), 5 (transmissibility) or 0
/// (general), abscissa spec type 18 (frequency), 0 or 1. Frequencies are in Hz (an abscissa
/// units label "kHz" or "rad/s" is converted), strictly increasing; every value finite.
/// has_phase is false for real ordinates. The name is "block <index> (ref <node>:<dir>, resp
/// <node>:<dir>)", e.g. "block 2 (ref 2:+1, resp 1:+1)"; the ref part is left out when the
/// reference node and direction are both 0. Errors are kMalformedInput and give the block's
/// line in `source`.
[[nodiscard]] Expected<FrfRecord> to_frf_record(const UffFunction& function, std::string source);

/// The time record of a time-response block: function type 1 (or 0 with abscissa spec type 17),
/// real ordinate, even spacing with a positive increment (seconds; an abscissa units label "ms"
/// or "us" is converted) whose reciprocal, the sample rate, is finite (an increment of 1e-310 s
/// is refused, naming record 7 field 5), every value finite. One channel named as in to_frf_record
/// ("block 1 (resp 3:+2)" without a reference DOF); t = start + n dt, sample rate 1 / dt,
/// time_from_sample_rate true, no jitter.
[[nodiscard]] Expected<TimeRecord> to_time_record(const UffFunction& function, std::string source);

/// True when the file starts like a universal file: its first non-blank line is "-1" and the
/// next one a dataset number (e.g. "    58", "    58b ...", "   151"). Reads at most 4 KiB;
/// false when the file cannot be read.
[[nodiscard]] bool looks_like_uff(const std::filesystem::path& path) noexcept;

/// The same test on the first bytes of a file (any length; only the first two lines matter).
[[nodiscard]] bool looks_like_uff_bytes(std::string_view head) noexcept;

/// Writes the functions as dataset-58 blocks (binary = false) or 58b blocks (binary = true:
/// little endian, IEEE 754, 11 ASCII lines, the exact byte count, uneven abscissas as 4-byte
/// floats, the closing "    -1" directly after the data), LF line ends.
///
/// ASCII values use the standard field widths (6E13.5 single, 4E20.12 double, 2(E13.5,E20.12),
/// E13.5,2E20.12) with as many digits as fit beside one leading blank: 14 (double) or 7 (single)
/// significant digits for positive values, one fewer for negative ones. Record 7's abscissa
/// start and increment are E13.5 fields: 7 significant digits.
///
/// Empty id lines, entity names and labels are written as "NONE". Errors are kInvalidArgument
/// (an ordinate type other than 2/4/5/6, no points, uneven spacing without one abscissa per
/// point, a non-zero imaginary part in a real type, a non-finite value, a single-precision value
/// beyond float range, text longer than its field or with a line break, an integer too wide
/// for its field, nothing to write) or kIo. The file is written to a temporary file beside the
/// target and renamed over it, so the target is never left partially written.
[[nodiscard]] Expected<void> write_uff58(const std::filesystem::path& path,
                                         std::span<const UffFunction> functions, bool binary);

}  // namespace sdofid
