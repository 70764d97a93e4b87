// Cramer-Rao lower bounds on the natural frequency and damping ratio (THEORY.md section 7).
#pragma once

#include <complex>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {

/// Lower bounds on the standard deviation of any unbiased estimator of f_n and zeta.
///
/// Every function here reports bad input and a singular Fisher information through `valid == false`
/// (with `note` saying why); none throws. With bad input every number is NaN. When the Fisher
/// information is numerically singular (condition > 1e12, as crlb.py warns) the numbers are still
/// filled in but `valid` is false: the parameters are not jointly identifiable and the bound is
/// meaningless.
struct CrlbResult {
  double std_fn_hz = std::numeric_limits<double>::quiet_NaN();     ///< bound on std(f_n), Hz
  double std_zeta = std::numeric_limits<double>::quiet_NaN();      ///< bound on std(zeta)
  double rel_fn = std::numeric_limits<double>::quiet_NaN();        ///< std_fn_hz / f_n
  double rel_zeta = std::numeric_limits<double>::quiet_NaN();      ///< std_zeta / zeta (inf at 0)
  double corr_fn_zeta = std::numeric_limits<double>::quiet_NaN();  ///< correlation in J^-1
  /// s_max / s_min of the whitened Jacobian after scaling every column to unit norm. It depends on
  /// how the nuisance parameters are written (decays: the amplitudes a, b of x = a EC + b ES;
  /// crlb.py uses A, phi below zeta = 1), the bounds do not.
  double condition = std::numeric_limits<double>::quiet_NaN();
  std::size_t parameters = 0;  ///< unknowns in the Fisher information (f_n, zeta, nuisances)
  bool valid = false;
  std::string note;  ///< why the result is invalid; empty when valid
};

/// A free decay sampled at t_k = start_time_s + k / sample_rate_hz, k = 0..samples-1, with white
/// Gaussian noise of std noise_std (THEORY.md sections 2 and 7; crlb.py crlb_decay):
///
///     zeta < 1 : x_k = A exp(-zeta w_n t_k) cos(w_d t_k + phi) + offset + e_k
///     zeta >= 1: x_k = the free response with x(0) = A cos(phi), x'(0) = -A w_n sin(phi)
///                + offset + e_k (phi = 0: released from rest at x = A); both exponentials
///                must be excited for f_n and zeta to be identifiable.
///
/// SNR convention: SNR_dB = 20 log10(A / sigma). The offset value does not matter.
struct DecayCrlbInput {
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;  ///< >= 0; any regime
  double amplitude = 1.0;      ///< A (same unit as noise_std)
  double phase_rad = 0.0;      ///< phi
  double sample_rate_hz = 0.0;
  std::size_t samples = 0;     ///< 3 <= N <= 10 million
  double noise_std = 0.0;      ///< sigma > 0
  bool offset_unknown = true;  ///< a constant offset is a nuisance parameter
  bool drift_unknown = false;  ///< also a linear drift d t (not in crlb.py)
  double start_time_s = 0.0;   ///< t0, time of the first sample relative to the release
};

/// CRLB of a free decay: J = G^T G / sigma^2 with G the Jacobian of the noiseless record with
/// respect to f_n, zeta, the two amplitudes of x = a EC + b ES (sdofid::free_basis; equivalent to
/// A, phi: the bound does not depend on how the nuisance parameters are written) and the offset
/// (and drift) when unknown. Covariance J^-1 from an SVD of the column-equilibrated whitened
/// Jacobian (THEORY.md section 7).
[[nodiscard]] CrlbResult crlb_free_decay(const DecayCrlbInput& input);

/// How the scale of a measured FRF enters the bound (see FrfCrlbInput).
enum class FrfGain {
  /// crlb.py's default: kKnown for the dimensionless base-relative and transmissibility shapes,
  /// kUnknownReal for every other model (its stiffness, mass ratio or sensitivity).
  kDefault,
  /// The physical constant is known (crlb.py gain_unknown=False): H = g (f_n / f_n0)^p shape,
  /// i.e. the gain g at the true f_n0 moves with f_n as w_n^p, where p = 1 for mobility
  /// (i w / k / D), p = 2 for accelerance (-w^2 / k / D) and transmitted force
  /// (mu m r w^2 Tr), p = -2 for the accelerometer ((kappa / w_n^2) / D), p = 0 otherwise.
  kKnown,
  /// One unknown real scale (crlb.py's k, or its gain for the dimensionless shapes).
  kUnknownReal,
  /// An unknown complex gain, magnitude and phase (2 real nuisance parameters): the scale that
  /// sdofid's FRF fit estimates. Its bound is never below the kUnknownReal one.
  kUnknownComplex,
};

/// How noise_std of an FRF is meant: the noise E_j on each line is circular complex Gaussian.
enum class FrfNoise {
  kComponent,  ///< sigma = std(Re E) = std(Im E) (crlb.py sigma_is="component")
  kTotal,      ///< sigma^2 = E|E|^2, each part sigma / sqrt(2) (crlb.py sigma_is="total")
};

/// A measured FRF Y_j = H(f_j) + E_j with H(f) = gain * frf_shape(model, f / f_n, zeta) (THEORY.md
/// section 4). crlb.py's dimensional forms map as: receptance gain = 1/k, mobility gain = w_n / k,
/// accelerance gain = w_n^2 / k (H = -w^2 / (k D)).
struct FrfCrlbInput {
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;  ///< >= 0
  FrfModel model = FrfModel::kReceptance;
  std::complex<double> gain = 1.0;         ///< must be non-zero
  std::vector<double> frequencies_hz;      ///< the lines used (any order; at most 10 million)
  double noise_std = 0.0;                  ///< one sigma for every line ...
  std::vector<double> noise_std_per_line;  ///< ... or, when non-empty, one per line
  FrfNoise noise_is = FrfNoise::kComponent;
  FrfGain gain_treatment = FrfGain::kDefault;
};

/// CRLB of an FRF: J = sum_j Re(dH_j^* dH_j^T) / s_j^2 (real and imaginary parts stacked, s_j the
/// per-component noise std) over f_n, zeta and the gain's nuisance parameters; covariance by SVD of
/// the column-equilibrated whitened Jacobian (THEORY.md section 7; crlb.py crlb_frf).
[[nodiscard]] CrlbResult crlb_frf(const FrfCrlbInput& input);

/// Closed-form decay bound for orientation (crlb.py decay_asymptotic; THEORY.md section 7): light
/// damping, offset known, sums replaced by integrals. With I_k = int_0^T t^k exp(-2 alpha t) dt,
/// T = N / fs and V = 2 sigma^2 / (fs A^2 (I2 - I1^2 / I0)):
///
///     std(f_n) ~= sqrt(V) / 2pi,   std(zeta) ~= sqrt(V) sqrt(1 - zeta^2) / w_n,
///
/// and for T -> infinity std(zeta)/zeta ~= 4 sqrt(zeta w_n / fs) / (A / sigma). Only std_*, rel_*
/// and valid are set.
[[nodiscard]] CrlbResult decay_crlb_asymptotic(double natural_frequency_hz, double damping_ratio,
                                               double amplitude, double sample_rate_hz,
                                               std::size_t samples, double noise_std);

/// Closed-form FRF bound for orientation (crlb.py frf_asymptotic; THEORY.md section 7): light
/// damping, uniform spacing df over many half-power bandwidths, gain unknown, per-component noise
/// std sigma, snr_peak = |H|_peak / sigma, n_hp = 2 zeta f_n / df:
///
///     std(zeta)/zeta ~= sqrt(8/pi) / (sqrt(n_hp) snr_peak)
///     std(f_n)/(zeta f_n) ~= sqrt(4/pi) / (sqrt(n_hp) snr_peak)
///
/// Only std_*, rel_* and valid are set.
[[nodiscard]] CrlbResult frf_crlb_asymptotic(double natural_frequency_hz, double damping_ratio,
                                             double line_spacing_hz, double snr_peak);

}  // namespace sdofid
