// The structure of a fit's residual noise: an autoregressive model of the residuals, for
// standard errors that hold on coloured noise (THEORY.md section 7: the CRLB's noise is white;
// sensor and amplifier noise is not).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sdofid {

/// AR(p) model of a zero-mean series: e_t = sum_{k=1..p} a_k e_{t-k} + u_t, var(u) = innovation.
/// Its spectral density, normalised so that white noise has S = variance at every frequency:
///     S(w) = innovation_variance / |1 - sum_k a_k exp(-i k w)|^2,   w = 2 pi f / fs.
struct ArNoiseModel {
  std::vector<double> coefficients;  ///< a_1 .. a_p (empty: white)
  double variance = 0.0;             ///< the series' variance (lag-0 autocovariance about 0)
  double innovation_variance = 0.0;  ///< var(u)
  std::size_t samples = 0;           ///< samples the model was fitted to
  /// K = 1 + 2 sum_{k>=1} rho_k^2 from the sample autocorrelations (at most 200 lags): the
  /// factor by which correlation inflates the variance of a sample variance, var(s^2) = 2 K s^4 / n.
  double variance_inflation = 1.0;
};

/// Fits an AR model by Yule-Walker (Levinson-Durbin on the biased autocovariances) with the
/// order 0..max_order that minimises BIC = n ln(innovation variance) + p ln n (BIC rather than
/// AIC: on white noise it keeps p = 0, so white-noise standard errors are unchanged). The series
/// is taken as zero-mean (fit residuals). Fewer than 16 samples: the white model.
[[nodiscard]] ArNoiseModel fit_ar_noise(std::span<const double> series, std::size_t max_order = 10);

/// S(f) / variance of the model at `frequency_hz` (sample rate `sample_rate_hz`): the factor by
/// which the noise power near f exceeds (> 1) or falls short of (< 1) white noise of the same
/// variance. 1 for the white model.
[[nodiscard]] double ar_spectrum_ratio(const ArNoiseModel& model, double frequency_hz,
                                       double sample_rate_hz);

}  // namespace sdofid
