#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/io/csv.hpp"
#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// If `header` names a frequency axis, the factor that converts its values to Hz:
/// 1 for "f", "freq", "frequency", "frequency_hz", "freq_Hz", "Frequency (Hz)", "Hz", ...;
/// 1000 for "..._khz", "Frequency [kHz]"; 1 / (2 pi) for "omega", "w", "omega_rad_s",
/// "w [rad/s]", "rad/s", ... (an angular name without a unit is taken as rad/s).
[[nodiscard]] std::optional<double> frequency_unit_to_hz(std::string_view header);

/// True when `table` has a header whose first column names a frequency axis
/// (frequency_unit_to_hz) and at least one more column.
[[nodiscard]] bool looks_like_frf_table(const Table& table);

/// One FRF found in a table, as listed to the user.
struct FrfColumnInfo {
  std::string name;  ///< the stem ("H" for "H_re,H_im" or for an unnamed "real,imag" pair)
  std::string form;  ///< "re/im", "magnitude/phase", "magnitude(dB)/phase", "magnitude", ...
  std::vector<std::size_t> file_columns;        ///< 1-based columns of the file that make it up
  std::optional<std::size_t> coherence_column;  ///< 1-based column of its coherence
};

/// The FRFs of an FRF table, in file order. How headers are read:
/// - real/imaginary pairs: "<stem>_re"/"<stem>_im", "<stem>_real"/"<stem>_imag", "Re(<stem>)"/
///   "Im(<stem>)", "real"/"imag" (stem "H"); a pair is one FRF named by its stem;
/// - magnitude: "<stem>_mag", "magnitude", "amplitude", "abs(<stem>)", "|H|"; in dB when the unit
///   says so ("magnitude_db", "mag [dB]", "<stem>_dB");
/// - phase: "<stem>_phase", "phase", "arg(<stem>)", in degrees ("phase_deg", "phase [deg]") or
///   radians ("phase (rad)"); without a unit, degrees when some |value| exceeds 2 pi + 0.01,
///   otherwise radians;
/// - coherence: "coherence", "coh", "gamma2", "gamma^2" (attached to every FRF without its
///   own) or "<stem>_coh", "<stem>_coherence" (attached to that stem);
/// - further frequency columns (the same axis in other units) are ignored;
/// - any other column is listed as a magnitude-only FRF named by its header, but only when
///   the table holds no recognised FRF column at all.
/// Error (kMalformedInput) when the table is not an FRF table or holds no FRF.
[[nodiscard]] Expected<std::vector<FrfColumnInfo>> list_frf_columns(const Table& table);

/// Interprets an FRF table (see list_frf_columns for the accepted headers): the first column
/// is the frequency (Hz, kHz or rad/s by its header, converted to Hz), and `column_spec`
/// chooses the FRF: its stem (case-insensitive) or its 1-based position among the table's
/// FRFs ("2" = the second FRF of the file, not the second file column); empty = the only FRF.
/// Checks, each an Error naming file, line and column: frequencies finite in Hz after the unit
/// conversion (2e305 kHz is refused), >= 0 and strictly increasing, magnitudes >= 0, and a column spec that selects exactly one FRF (otherwise the
/// error lists the available ones). Coherence values are clamped to [0, 1] (analysers write
/// values slightly above 1 at DC); a value below -0.01 or above 1.5 is an error.
/// Magnitude-only FRFs have has_phase = false and the magnitude in the real part.
[[nodiscard]] Expected<FrfRecord> to_frf_record(const Table& table,
                                                std::string_view column_spec = {});

/// Every FRF of an FRF table, in file order: to_frf_record of each (its 1-based position), with
/// the same checks and errors.
[[nodiscard]] Expected<std::vector<FrfRecord>> to_frf_records(const Table& table);

/// read_csv followed by to_frf_record.
[[nodiscard]] Expected<FrfRecord> load_frf(const std::filesystem::path& path,
                                           std::string_view column_spec = {},
                                           const CsvOptions& csv = {});

}  // namespace sdofid
