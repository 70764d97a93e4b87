#pragma once

#include <complex>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {

/// Options of the nonlinear FRF fit.
struct FrfFitOptions {
  /// FRF shape (THEORY.md section 4).
  FrfModel model = FrfModel::kReceptance;
  /// Start values (e.g. the half-power estimate); both must be > 0.
  double initial_natural_frequency_hz = 0.0;
  double initial_damping_ratio = 0.0;
  /// Fit |G| |shape| to |H| (for tables without phase). The response then holds |H| in its real
  /// part (FrfRecord convention) and the residual terms are not used.
  bool magnitude_only = false;
  /// Out-of-band modes as complex residual terms in the units of the model (p = 0 for 1/D and
  /// transmissibility, 1 for mobility, 2 for the Omega^2 shapes; x = f / f_ref with f_ref the
  /// initial f_n): an upper residual U x^p (modes above the band: a stiffness-like constant in
  /// receptance) and a lower residual L x^(p-2) (modes below: mass-like, 1/f^2 in receptance).
  bool upper_residual = false;
  bool lower_residual = false;
  /// Constrain G to be real (phase 0 or 180 deg), as the physical gain of the right model is
  /// (1/k, w_n/k, ... of THEORY.md section 4). A phase-free gain decorrelates f_n from the gain
  /// phase and so lowers std(f_n); identify_frf uses it when the complex gain's phase is
  /// consistent with 0 or 180 deg. Ignored for magnitude-only fits.
  bool real_gain = false;
  /// Fit conj(H): for data written in the opposite sign convention (phase rising through the
  /// resonance, H(-w)). The fitted model is then conj(G shape).
  bool conjugate = false;
  /// Before Levenberg-Marquardt, search a grid of (f_n, zeta) around the start (f_n +- 3
  /// half-power bandwidths or +- 3 lines, zeta from start / 30 to start x 10) with the gain and
  /// residual terms solved linearly at each point (variable projection), and start from the best.
  bool initial_search = true;
  /// Levenberg-Marquardt iteration limit.
  int max_iterations = 100;
};

/// The noise of an FRF whose noise grows with the signal, as refit_for_growing_noise estimates
/// it from the residuals: E|e_j|^2 = additive_variance + relative_variance |H_model_j|^2 per
/// line (both components together, in the data's units squared). Multiplicative noise
/// H (1 + eps), E|eps|^2 = p^2, has relative_variance p^2; additive_variance is a floor.
struct FrfNoiseModel {
  double additive_variance = 0.0;
  double relative_variance = 0.0;
  /// 2 ln LR of this noise model against constant noise at the two fits' optima (> 10 where
  /// refit_for_growing_noise keeps the refit).
  double likelihood_ratio = 0.0;
  /// additive_variance + relative_variance * model_norm (model_norm = |H_model|^2).
  [[nodiscard]] double variance(double model_norm) const;
};

/// Result of fit_frf, in the spirit of ceres::Solver::Summary.
struct FrfFitResult {
  FrfModel model = FrfModel::kReceptance;
  double natural_frequency_hz = std::numeric_limits<double>::quiet_NaN();
  double natural_frequency_hz_std = std::numeric_limits<double>::quiet_NaN();
  double damping_ratio = std::numeric_limits<double>::quiet_NaN();
  double damping_ratio_std = std::numeric_limits<double>::quiet_NaN();
  double correlation_fn_zeta = std::numeric_limits<double>::quiet_NaN();
  std::complex<double> gain;  ///< G (real and >= 0 for magnitude-only fits)
  double gain_abs_std = std::numeric_limits<double>::quiet_NaN();        ///< standard error of |G|
  double gain_phase_std_rad = std::numeric_limits<double>::quiet_NaN();  ///< of arg G (0: fixed)
  std::complex<double> upper_residual;                                   ///< U (0 unless fitted)
  std::complex<double> lower_residual;                                   ///< L (0 unless fitted)
  double reference_frequency_hz = 0.0;  ///< f_ref of the residual terms
  bool magnitude_only = false;
  bool real_gain = false;
  bool conjugate = false;
  bool converged = false;
  bool covariance_ok = false;  ///< false: standard errors could not be computed (NaN)
  /// The residuals grow with |H| (a Breusch-Pagan test): the standard errors of f_n and zeta are
  /// then the larger of s^2 (J^T J)^-1's and the heteroscedasticity-consistent sandwich's.
  bool heteroscedastic = false;
  /// The Breusch-Pagan test alone fired (chi^2(1) > 10.83, level 0.1 %): the squared residuals
  /// grow with |H|^2. Not set by the sandwich's ratio to the classical std (which, with one or
  /// two lines in the half-power band, exceeds 2 on white noise too): what refit_for_growing_noise
  /// is for.
  bool noise_grows_with_magnitude = false;
  /// Set by refit_for_growing_noise: the variance function whose 1 / sigma_j weighted the fit.
  std::optional<FrfNoiseModel> noise_model;
  std::string termination;     ///< solver message
  int iterations = 0;
  std::size_t residuals = 0;  ///< 2 per line (1 per line for magnitude-only fits)
  std::size_t parameters = 0;
  /// Unweighted quality: R^2 = 1 - SS_res / SS_tot over the complex data (or |H|), NRMSE =
  /// sqrt(SS_res / SS_tot), residual_rms = sqrt(SS_res / (residuals - parameters)), the noise
  /// std per real component.
  double r_squared = std::numeric_limits<double>::quiet_NaN();
  double nrmse = std::numeric_limits<double>::quiet_NaN();
  double residual_rms = std::numeric_limits<double>::quiet_NaN();
  double weighted_cost = std::numeric_limits<double>::quiet_NaN();  ///< 1/2 sum (r_j / sigma_j)^2
};

/// Relative noise std per line from the coherence gamma^2 of an H1 estimate (Bendat & Piersol):
/// var(H1_j) ~= (1 - gamma_j^2) / gamma_j^2 |H_j|^2 / (2 n_avg) per real component, so
/// sigma_j = |H_j| sqrt((1 - gamma_j^2) / gamma_j^2) up to the constant 1 / sqrt(2 n_avg), which
/// the residual-variance scaling of the standard errors absorbs. gamma^2 is clamped to
/// [0.05, 0.98] (a perfect coherence would give an infinite weight), and |H_j| is replaced by
/// max(|H_j|, 0.02 max|H|) so that a noisy near-zero line cannot take an infinite weight.
[[nodiscard]] std::vector<double> coherence_noise_std(
    std::span<const std::complex<double>> response, std::span<const double> coherence);

/// Ceres Levenberg-Marquardt fit of an FRF (THEORY.md sections 4-5):
///
///     H(f) = G shape(f / f_n; zeta) + U x^p + L x^(p-2),   G, U, L complex,
///
/// residuals (Re, Im) of (model - data) / sigma_j per line, or (|G| |shape| - |H|) / sigma_j
/// without phase. Parameters ln f_n and ln zeta (so f_n, zeta > 0 by construction; zeta is also
/// bounded by 3 and f_n by [f_min / 2, 2 f_max]), the gain and residual terms linear nuisances
/// started by linear least squares. `noise_std` gives sigma_j (empty: all equal; only ratios
/// matter, see coherence_noise_std). Standard errors from ceres::Covariance scaled by the
/// residual variance, f_n std = f_n std(ln f_n) (delta method), likewise zeta.
/// Errors: kInvalidArgument for mismatched spans, non-positive start values or fewer
/// residuals than parameters + 1.
[[nodiscard]] Expected<FrfFitResult> fit_frf(std::span<const double> frequency_hz,
                                             std::span<const std::complex<double>> response,
                                             std::span<const double> noise_std,
                                             const FrfFitOptions& options);

/// The fit again where its noise grows with |H| (FrfFitResult::noise_grows_with_magnitude: multiplicative
/// noise, issue 22 item 2): iteratively reweighted least squares (Carroll & Ruppert 1988,
/// "Transformation and Weighting in Regression", sections 2.1 and 3.2), two passes, each
///   1. sigma_j^2 = b |H_model_j|^2 + a from the previous fit (`first` in the first pass):
///      b = mean |e_j|^2 / |H_model_j|^2 over the lines (its maximum-likelihood value), a the
///      floor 1e-6 b max |H_model|^2 (sigma within 60 dB);
///   2. fit_frf with noise_std sigma_j, started at the previous solution, no start search.
/// With weights 1 / sigma_j the estimate is the (Gaussian) maximum-likelihood one, efficient, and
/// s^2 (J^T J)^-1 holds (the lines at the resonance no longer carry both the information and the
/// most noise). `options` are the first fit's (model, conjugate, residual terms, real gain).
/// weighted_cost is on the scale of sigma's geometric mean 1, so that BIC compares it with an
/// unweighted fit's; noise_model holds a, b and 2 ln LR = m ln(first cost / weighted cost), the
/// Gaussian likelihood ratio of the two noise models. Errors: kNotIdentifiable when the
/// residuals are under 1 ppm of |H| (rounding, not noise), no weighted fit converged with a
/// covariance, or 2 ln LR <= 10 (Kass & Raftery 1995's "very strong"
/// evidence not reached: `first`, unweighted, stays).
[[nodiscard]] Expected<FrfFitResult> refit_for_growing_noise(
    std::span<const double> frequency_hz, std::span<const std::complex<double>> response,
    const FrfFitResult& first, const FrfFitOptions& options);

/// The fitted model at `frequency_hz` (complex; |model| in the real part for magnitude-only fits).
[[nodiscard]] std::vector<std::complex<double>> evaluate_frf_fit(
    const FrfFitResult& fit, std::span<const double> frequency_hz);

}  // namespace sdofid
