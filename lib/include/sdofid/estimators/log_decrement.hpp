#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/dsp/peaks.hpp"

namespace sdofid {

/// Logarithmic decrement from successive peaks of one sign (THEORY.md section 3, eqs. 66-70).
struct LogDecrementResult {
  std::vector<double> peak_time_s;   ///< the peaks used (maxima, or |minima|)
  std::vector<double> peak_value;    ///< their height above the baseline (> 0)

  /// Per cycle k: delta_k = ln(x_k / x_{k+1}), zeta_k by the exact formula, and the
  /// amplitude sqrt(x_k x_{k+1}) it belongs to: zeta against amplitude.
  std::vector<double> cycle_delta;
  std::vector<double> cycle_damping_ratio;
  std::vector<double> cycle_amplitude;
  std::vector<double> cycle_period_s;

  /// Over n cycles: delta = (1/n) ln(x_1 / x_{1+n}) with n = all cycles.
  std::size_t cycles = 0;
  double delta_n_cycles = 0.0;
  double damping_ratio_n_cycles = 0.0;

  /// Least-squares line ln(x_k) = c - delta k: slope, its standard error, and the spread
  /// (rms deviation of ln x_k from the line).
  double delta_regression = 0.0;
  double delta_regression_std = 0.0;
  double damping_ratio_regression = 0.0;
  double damping_ratio_regression_std = 0.0;
  double log_residual_rms = 0.0;

  /// Damped frequency from the regression of peak time on cycle number.
  double damped_frequency_hz = 0.0;
  double damped_frequency_hz_std = 0.0;
  /// Natural frequency f_d / sqrt(1 - zeta^2) with the regression zeta (THEORY.md eq. 47).
  double natural_frequency_hz = 0.0;

  /// zeta against amplitude in up to 5 amplitude classes of equal cycle count (THEORY.md
  /// section 3: a delta that changes with amplitude means non-viscous damping).
  std::vector<double> table_amplitude;
  std::vector<double> table_damping_ratio;
  std::vector<double> table_damping_ratio_std;
  std::vector<double> table_period_s;
};

/// Log decrement from the positive peaks of `peaks` (at least 3), or from the negative ones
/// when they are more. Error (kNotIdentifiable) when too few peaks decay.
[[nodiscard]] Expected<LogDecrementResult> log_decrement(std::span<const Peak> peaks);

}  // namespace sdofid
