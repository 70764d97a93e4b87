// The output spectrum of an oscillator driven by white noise, plus a white noise floor, fitted
// to a power spectrum by its Whittle (chi^2) likelihood.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"

namespace sdofid {

/// S(f) = peak_level * 4 zeta^2 r^(2p) / ((1 - r^2)^2 + (2 zeta r)^2) + noise_floor, r = f / f_n:
/// |H(f)|^2 of the oscillator (THEORY.md section 4, receptance; p = 0 displacement, 1 velocity,
/// 2 acceleration) times a white input, scaled so that peak_level is its height above the
/// floor at r = 1.
[[nodiscard]] double output_spectrum(double frequency_hz, double natural_frequency_hz,
                                     double damping_ratio, double peak_level, double noise_floor,
                                     int numerator_power);

/// Options of fit_output_spectrum: start values (all > 0) and the statistics of the lines.
struct PsdFitOptions {
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;
  double peak_level = 0.0;
  double noise_floor = 0.0;
  int numerator_power = 0;  ///< p of output_spectrum: 0, 1 or 2
  /// chi^2 degrees of freedom of each line (2: raw periodogram; Welch: PowerSpectrum::dof).
  double dof = 2.0;
  /// Variance inflation of the standard errors for lines that are not independent (1 for a
  /// raw periodogram; 1 + 2 sum_j rho_j^2 for windowed lines whose powers correlate by rho_j).
  double line_correlation_factor = 1.0;
  /// Smallest noise floor, relative to peak_level (keeps ln(noise_floor) finite).
  double min_relative_floor = 1e-9;
  int max_iterations = 100;
};

/// Result of fit_output_spectrum, in the spirit of ceres::Solver::Summary.
struct PsdFitResult {
  double natural_frequency_hz = 0.0;
  double natural_frequency_hz_std = 0.0;
  double damping_ratio = 0.0;
  double damping_ratio_std = 0.0;
  double correlation_fn_zeta = 0.0;
  double peak_level = 0.0;
  double noise_floor = 0.0;
  /// The floor is unresolved (at its lower bound, or its Fisher information under 1): held
  /// fixed for the standard errors.
  bool floor_at_bound = false;
  int numerator_power = 0;
  /// Minus twice the log likelihood up to a constant: sum dof (P/S - 1 - ln(P/S)) (the
  /// deviance), the criterion the fit minimises; about the number of lines at the optimum.
  double deviance = 0.0;
  bool converged = false;
  bool covariance_ok = false;
  std::string termination;
  int iterations = 0;
  std::size_t lines = 0;
};

/// Whittle fit: each line P_k ~ S(f_k) chi^2_nu / nu (nu = dof) independently, so minus the
/// log likelihood is (nu / 2) sum [ln S_k + P_k / S_k] (Whittle 1953; Brockwell & Davis,
/// section 10.8). Ceres Levenberg-Marquardt minimises the sum of the squared deviance
/// residuals sign(P - S) sqrt(nu (u - 1 - ln u)), u = P / S, which is exactly that, over
/// ln f_n, ln zeta, ln peak_level, ln noise_floor. Standard errors from the inverse Fisher
/// information I = (nu / 2) sum grad ln S_k grad ln S_k^T (through detail::compute_covariance),
/// times line_correlation_factor. Lines with P <= 0 or non-finite are skipped.
[[nodiscard]] Expected<PsdFitResult> fit_output_spectrum(std::span<const double> frequency_hz,
                                                         std::span<const double> psd,
                                                         const PsdFitOptions& options);

/// fit_output_spectrum for each measured quantity (numerator_power 0, 1, 2: displacement,
/// velocity, acceleration) from the same start; the fit of least deviance (options'
/// numerator_power is ignored). An error only when every one fails (the last one's).
[[nodiscard]] Expected<PsdFitResult> fit_output_spectrum_any_quantity(
    std::span<const double> frequency_hz, std::span<const double> psd, PsdFitOptions options);

}  // namespace sdofid
