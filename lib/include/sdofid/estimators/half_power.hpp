#pragma once

#include <cstddef>
#include <limits>
#include <span>

#include "sdofid/core/error.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {

/// Omega_peak / Omega_n where |H| of `model` is largest (THEORY.md section 5, table):
/// sqrt(1 - 2 zeta^2) for 1/D (receptance, accelerometer), 1 for i Omega / D (mobility),
/// 1 / sqrt(1 - 2 zeta^2) for Omega^2 / D (accelerance, base-relative, eccentric-mass,
/// seismometer), sqrt(sqrt(1 + 8 zeta^2) - 1) / (2 zeta) for transmissibility, and found
/// numerically for the transmitted force. NaN when |H| has no interior maximum
/// (e.g. zeta >= 1/sqrt(2) for 1/D).
[[nodiscard]] double peak_frequency_ratio(FrfModel model, double damping_ratio) noexcept;

/// |H(Omega_peak)| of the dimensionless shape (THEORY.md section 5): 1 / (2 zeta sqrt(1 - zeta^2))
/// for 1/D and Omega^2/D, 1 / (2 zeta) for mobility, numerical otherwise.
[[nodiscard]] double peak_magnitude(FrfModel model, double damping_ratio) noexcept;

/// Omega_2^2 - Omega_1^2 between the half-power points |H| = |H|_peak / sqrt(2)
/// (THEORY.md section 5, table): 4 zeta sqrt(1 - zeta^2) for 1/D, 4 zeta sqrt(1 + zeta^2) for
/// mobility, 4 zeta sqrt(1 - zeta^2) / (1 - 8 zeta^2 (1 - zeta^2)) for Omega^2 / D, and found
/// numerically for transmissibility and transmitted force. NaN when a half-power point does
/// not exist (1/D and Omega^2/D: zeta > 0.3827, where |H|_peak / sqrt(2) < |H(0)| or |H(inf)|).
[[nodiscard]] double half_power_band_squared(FrfModel model, double damping_ratio) noexcept;

/// The same quantity found numerically from frf_shape alone (peak by golden-section search,
/// half-power points by bisection); for checking the closed forms.
[[nodiscard]] double half_power_band_squared_numeric(FrfModel model, double damping_ratio) noexcept;

/// Exact inversion of a measured half-power band: the zeta for which
/// (Omega_2^2 - Omega_1^2) / Omega_peak^2 of `model` equals
/// `ratio` = (f_2^2 - f_1^2) / f_peak^2 (f_n cancels). NaN when no zeta gives it.
[[nodiscard]] double damping_from_half_power_ratio(FrfModel model, double ratio) noexcept;

/// The highest line of |H| in a range of lines, refined between lines.
struct PeakPick {
  std::size_t line = 0;                                            ///< the highest line
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();  ///< interpolated peak
  double magnitude = std::numeric_limits<double>::quiet_NaN();     ///< interpolated |H|_peak
  bool interior = false;  ///< false: the highest line is at an end of the range
};

/// Peak picking over lines [first, last) of (frequency_hz, magnitude). The peak is refined with
/// the three lines around the highest one, in the variable in which the shape of `model` is
/// exactly quadratic: Omega^(2p) / |H|^2 = |D|^2 / |G|^2 is a quadratic in f^2, with p = 0 for
/// 1/D, 1 for i Omega / D and 2 for Omega^2 / D (THEORY.md section 4), so the refined peak of a
/// noise-free FRF is exact for those shapes (nearly so for the transmissibility forms). When
/// that quadratic is not convex or its maximum is not between the outer lines, a parabola
/// through log |H| is used instead. Requires first < last <= size.
[[nodiscard]] PeakPick pick_peak(std::span<const double> frequency_hz,
                                 std::span<const double> magnitude, FrfModel model,
                                 std::size_t first, std::size_t last);

struct HalfPowerOptions {
  /// FRF shape, for the interpolation and the exact inversion.
  FrfModel model = FrfModel::kReceptance;
  /// The band is `resolved` when (f_2 - f_1) spans at least this many line spacings.
  double min_lines = 3.0;
};

/// Half-power (-3 dB) analysis of a peak (THEORY.md section 5, eq. 105).
struct HalfPowerResult {
  PeakPick peak;
  double lower_hz = std::numeric_limits<double>::quiet_NaN();  ///< f_1 (interpolated)
  double upper_hz = std::numeric_limits<double>::quiet_NaN();  ///< f_2 (interpolated)
  /// eq. 105: zeta ~= (f_2 - f_1) / (2 f_n) with f_n ~= f_peak.
  double damping_ratio_approx = std::numeric_limits<double>::quiet_NaN();
  /// Exact inversion for the shape (damping_from_half_power_ratio); NaN when impossible.
  double damping_ratio_exact = std::numeric_limits<double>::quiet_NaN();
  /// f_peak / Omega_peak(zeta_exact): the exact peak relation of the shape.
  double natural_frequency_hz_exact = std::numeric_limits<double>::quiet_NaN();
  std::size_t lines_in_band = 0;  ///< lines with f_1 <= f <= f_2
  double band_lines = 0.0;        ///< (f_2 - f_1) / (mean line spacing near the peak)
  bool resolved = false;          ///< band_lines >= options.min_lines
};

/// Peak picking and half-power points over lines [first, last) (last = npos: to the end).
/// f_1 < f_peak < f_2 are where |H| = |H|_peak / sqrt(2), each found between the two lines
/// that straddle it from the same quadratic in f^2 as pick_peak (three lines around the
/// crossing; linear interpolation of 1/|H|^2 when that fails). Error (kNotIdentifiable) when the
/// peak is at an end of the range, or when |H| does not fall to |H|_peak / sqrt(2) on both
/// sides within the range; kInvalidArgument on bad spans.
[[nodiscard]] Expected<HalfPowerResult> half_power(std::span<const double> frequency_hz,
                                                   std::span<const double> magnitude,
                                                   const HalfPowerOptions& options = {},
                                                   std::size_t first = 0,
                                                   std::size_t last = static_cast<std::size_t>(-1));

}  // namespace sdofid
