// Swept-sine input/output records: FRF estimation (H1/H2, coherence) and the
// time-domain fit of the oscillator driven by the measured input.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// Which ratio of spectra estimates H (THEORY.md section 4 gives the shapes it is fitted with).
///
///     H1 = S_xy / S_xx   (unbiased by output noise; biased low by input noise)
///     H2 = S_yy / S_yx   (unbiased by input noise; biased high by output noise)
///
/// with S_xy = sum conj(X) Y over segments (Welch) or neighbouring lines (whole record).
enum class FrfEstimator {
  kH1,
  kH2,
  /// H1 unless the noise floors say H2 is less biased at the resonance: the floors N_x, N_y
  /// are the median input and output power outside the excited band, and H2 is chosen
  /// when N_y / S_yy < N_x / S_xx at the line of the largest |H1|. Without lines outside
  /// the excited band, H1. (For the default whole-record ratio without smoothing H1 = H2.)
  kAuto,
};

/// Data window applied to each transformed block.
enum class SpectralWindow {
  kRectangular,  ///< no window: exact for a whole record whose response is contained in it
  kHann,         ///< w_n = sin^2(pi n / L): the usual choice for Welch segments
};

/// How estimate_frf turns an input/output pair into an FRF.
///
/// The default, one transform of the whole record with no window, suits a single sweep:
/// when the input is tapered to zero at both ends and the response has died out by the
/// end, the linear convolution y = h * x lies entirely inside the record, so the DFT
/// satisfies Y_k = H(f_k) X_k exactly at every line -- no leakage and no window needed
/// (a window would break the identity, since windowing does not commute with the
/// convolution). Its resolution 1 / T is the finest the record allows. Welch segments
/// average noise but each holds only part of the sweep, leak the transient of every
/// segment shorter than a few decay times 1 / (zeta w_n), and resolve no finer than
/// fs / L; use them for random or repeated excitation.
struct FrfEstimateOptions {
  FrfEstimator estimator = FrfEstimator::kAuto;
  /// 0: one transform of the whole record (default). Otherwise the Welch segment length
  /// in samples (at least 16, at most the record length).
  std::size_t segment_length = 0;
  /// Default: rectangular for the whole record, Hann for Welch segments.
  std::optional<SpectralWindow> window;
  /// Welch segment overlap as a fraction of the segment, in [0, 0.95].
  double overlap = 0.5;
  /// Whole record: the auto and cross spectra of H1/H2 are averaged over this many
  /// neighbouring lines (odd; 1 = none, so H1 = H2 = Y / X).
  std::size_t smoothing_lines = 1;
  /// Whole record (one block): the coherence at a line comes from the 2m+1 = coherence_lines
  /// lines around it (odd, >= 3): H is fitted there as locally linear in frequency,
  /// Y_j = (a + b j) X_j by weighted least squares, and
  /// gamma^2 = 1 - n/(n - 2) sum |Y_j - H_j X_j|^2 / sum |Y_j|^2, i.e. S / (S + N) for
  /// output noise N. (With one block |S_xy|^2 / (S_xx S_yy) would be 1, or, with line
  /// averaging, spuriously low near a sharp resonance where H changes across the lines.)
  /// Welch: the usual |S_xy|^2 / (S_xx S_yy) over the segments.
  std::size_t coherence_lines = 7;
  /// The excited band: lines where the input's power spectrum (smoothed over ~0.5 % of
  /// the lines) is within this many dB of its maximum; the FRF is reported there only.
  double excited_band_db = 20.0;
};

/// An FRF estimated from input/output time series.
struct FrfEstimate {
  FrfRecord frf;                               ///< lines inside the excited band, with coherence
  /// The input's power spectrum S_xx on the lines of `frf` (arbitrary scale), smoothed as for
  /// the excited band. Output noise of density N_y puts a variance N_y / S_xx on each line of
  /// H: |H|^2 S_xx (the output power) says where H stands out of its noise.
  std::vector<double> input_power;
  Band excited_band;                           ///< [lowest, highest] excited line, Hz
  FrfEstimator estimator = FrfEstimator::kH1;  ///< the one used (never kAuto)
  SpectralWindow window = SpectralWindow::kRectangular;
  std::size_t segment_length = 0;  ///< samples per transform (the record length when whole)
  std::size_t segments = 1;        ///< blocks averaged
  double overlap = 0.0;
  double frequency_resolution_hz = 0.0;  ///< fs / segment_length
  double input_noise_ratio = kNaN;       ///< N_x / S_xx at the resonance line (NaN: unknown)
  double output_noise_ratio = kNaN;      ///< N_y / S_yy at the resonance line (NaN: unknown)
  std::string description;               ///< one line: estimator, window, blocks, resolution, band
};

/// Estimates H(f) from an input x and an output y sampled at fs with FFTW3 (means removed
/// first), and restricts it to the band the input excited. Errors (kInvalidArgument):
/// lengths differ, fewer than 16 samples, bad options; (kNotIdentifiable): x or y constant.
[[nodiscard]] Expected<FrfEstimate> estimate_frf(std::span<const double> input,
                                                 std::span<const double> output,
                                                 double sample_rate_hz,
                                                 const FrfEstimateOptions& options = {});

[[nodiscard]] std::string_view to_string(FrfEstimator estimator) noexcept;
[[nodiscard]] std::string_view to_string(SpectralWindow window) noexcept;

/// How the model takes the measured input between samples.
enum class InputInterpolation {
  /// Linear between samples (first-order hold): exact for an input that is piecewise linear.
  kLinear,
  /// A smooth (band-limited) input, as a measured force or base motion is: linear between
  /// the samples after the 5-tap pre-filter [1/90, -23/180, 37/30, -23/180, 1/90], whose
  /// response 1 + x^2/3 + x^4/15 + O(x^6) (x = pi f h) undoes the first-order hold's
  /// attenuation sinc^2(f h) = 1 - x^2/3 + 2 x^4/45 - ..., so that the model's input matches
  /// the smooth input to O((f h)^6) instead of O((f h)^2). (At 28 samples per cycle of f_n
  /// this cuts the model error in zeta from ~1e-4 to ~1e-7.) The feedthrough term d u uses
  /// the samples themselves.
  kSmooth,
};

/// The oscillator as a state-space model driven by the measured input u (THEORY.md
/// sections 1 and 4): with s = i w and D(s) = s^2 + 2 zeta w_n s + w_n^2, each FRF shape
/// g H(Omega) is g (b2 s^2 + b1 s + b0) / D(s):
///
///     receptance, accelerometer  1/D              -> w_n^2 / D(s)
///     mobility                   i Omega / D      -> w_n s / D(s)
///     accelerance                -Omega^2 / D     -> s^2 / D(s)
///     base-relative, eccentric-mass, seismometer
///                                Omega^2 / D      -> -s^2 / D(s)
///     transmissibility           (1 + i 2 zeta Omega) / D -> (w_n^2 + 2 zeta w_n s) / D(s)
///
/// realised as q'' + 2 zeta w_n q' + w_n^2 q = u, y = g (c0 q + c1 q' + d u) + offset with
/// d = b2, c1 = b1 - 2 zeta w_n b2, c0 = b0 - w_n^2 b2. Transmitted-force
/// (Omega^2 (1 + i 2 zeta Omega) / D) is improper and has no such realisation.
///
/// The input is taken piecewise linear between samples (first-order hold; of the
/// pre-filtered samples with InputInterpolation::kSmooth), which the discretisation
/// integrates exactly: with the augmented matrix
/// M = [[A, B, 0], [0, 0, 1], [0, 0, 0]] and exp(M h) = [[Phi, F1, F2], ...],
///
///     z[k+1] = Phi z[k] + F1 u[k] + F2 (u[k+1] - u[k]) / h.
struct SweepModel {
  FrfModel model = FrfModel::kReceptance;
  double natural_frequency_hz = 1.0;
  double damping_ratio = 0.05;
  double gain = 1.0;
  double offset = 0.0;
  std::array<double, 2> initial_state{0.0, 0.0};  ///< q(0), q'(0)
  InputInterpolation input = InputInterpolation::kSmooth;
};

/// True when `model` has a time-domain realisation (every shape but transmitted-force).
[[nodiscard]] bool has_time_domain_model(FrfModel model) noexcept;

/// The model's output at every sample of `input` (exact FOH discretisation above).
/// Errors (kInvalidArgument): improper model, fs <= 0, f_n <= 0, zeta < 0.
[[nodiscard]] Expected<std::vector<double>> sweep_model_response(std::span<const double> input,
                                                                 double sample_rate_hz,
                                                                 const SweepModel& model);

/// Options of fit_sweep (the time-domain fit).
struct SweepFitOptions {
  FrfModel model = FrfModel::kReceptance;
  /// Start of w_n and zeta (e.g. the FRF route's estimate); gain, offset and initial
  /// state are started by linear least squares at that w_n, zeta. Must be set (> 0).
  double initial_natural_frequency_hz = 0.0;
  double initial_damping_ratio = 0.0;
  InputInterpolation input = InputInterpolation::kSmooth;
  bool fit_offset = true;         ///< else offset = 0
  bool fit_initial_state = true;  ///< else the oscillator starts at rest
  int max_iterations = 100;       ///< Levenberg-Marquardt iteration limit
  bool keep_fitted = false;       ///< keep the model output at every sample
};

/// Result of fit_sweep.
struct SweepFitResult {
  SweepModel fitted;
  double natural_frequency_hz_std = kNaN;  ///< standard errors: sqrt(diag(s^2 (J^T J)^-1)),
  double damping_ratio_std = kNaN;         ///< s^2 = RSS / (N - p), from ceres::Covariance
  double gain_std = kNaN;
  double offset_std = kNaN;
  double correlation_fn_zeta = kNaN;
  bool covariance_ok = false;
  FitQuality quality;
  std::vector<double> model_output;  ///< with keep_fitted
};

/// Least-squares fit of w_n, zeta, gain g (and offset, initial state) of the SweepModel
/// to the measured output y driven by the measured input u: minimises
/// sum_k (y_model[k] - y[k])^2 with Ceres (Levenberg-Marquardt, analytic Jacobian: the
/// sensitivities dz/dw_n, dz/dzeta run through the same recursion, the derivatives of
/// exp(M h) coming from the block matrix exp([[M, dM], [0, M]] h)). Needs no FRF, so a
/// fast sweep's leakage does not bias it. Errors: kInvalidArgument for bad arguments,
/// kNotIdentifiable when the start gives no usable gain. Non-convergence is reported in
/// quality, not as an error.
[[nodiscard]] Expected<SweepFitResult> fit_sweep(std::span<const double> input,
                                                 std::span<const double> output,
                                                 double sample_rate_hz,
                                                 const SweepFitOptions& options);

}  // namespace sdofid
