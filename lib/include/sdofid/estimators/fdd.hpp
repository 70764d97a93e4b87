// Frequency domain decomposition (Brincker, Zhang & Andersen, "Modal identification of
// output-only systems using frequency domain decomposition", Smart Mater. Struct. 10 (2001)
// 441-445): the singular values of the cross-spectral matrix of several responses; near a mode
// the first is that mode's auto spectrum (an SDOF bell) and its singular vector the mode shape.
// THEORY.md has no FDD section: the equations and their sources are cited here.
#pragma once

#include <complex>
#include <cstddef>
#include <string>
#include <vector>

#include "sdofid/dsp/welch.hpp"

namespace sdofid {

/// One peak of the first singular value and its SDOF bell (EFDD, Brincker, Ventura & Andersen,
/// "Damping estimation by frequency domain decomposition", IMAC XIX, 2001: the lines around the
/// peak whose first singular vector keeps a MAC of at least mac_threshold with the peak's).
struct FddPeak {
  std::size_t line = 0;
  double frequency_hz = 0.0;
  std::vector<std::complex<double>> shape;  ///< unit first singular vector at the peak
  std::size_t bell_first = 0, bell_last = 0;  ///< the bell's lines (inclusive)
};

/// Options of frequency_domain_decomposition (documented defaults; each says where it is from).
struct FddOptions {
  /// A peak is the largest line within +- neighbourhood_lines (4: a quarter of the half-power
  /// band of the segment length identify_ambient chooses, 16 lines) ...
  std::size_t neighbourhood_lines = 4;
  /// ... that rises min_peak_over_median times above the median first singular value of the
  /// searched lines (10 dB above the typical line: the median is the floor between modes) ...
  double min_peak_over_median = 10.0;
  /// ... that lies outside the bell of every stronger peak (noise makes several local maxima on
  /// one bell's flat top: a Welch line of dof 60 scatters by 18 %, the bell falls by 20 % at
  /// a quarter half-power band from its top) and is the largest line of its own bell (a noise
  /// spike on a stronger mode's skirt keeps that mode's shape, so its bell runs up to it).
  std::size_t first_line = 1;
  std::size_t last_line = 0;  ///< 0: the last line
  /// EFDD bell: the neighbouring lines whose first singular vector has a MAC of at least 0.8
  /// with the peak's (a convention of EFDD practice: the mode shape of the next mode or of the
  /// noise takes over where it drops below; the seeded tests of identify_ambient check that the
  /// bell holds the half-power band) ...
  double mac_threshold = 0.8;
  /// ... and whose first singular value is at least this fraction of the peak's (0.01: about
  /// +- 10 half-power half-widths of an SDOF bell, 1 / (1 + 10^2); enough of the floor to
  /// resolve it: a seeded Monte Carlo of the EFDD fit, 40 records of 300 correlation times,
  /// measured a zeta bias of -10 % with 0.05, -5 % with 0.02, -3.6 % with 0.01).
  double bell_floor_fraction = 0.01;
  std::size_t max_peaks = 6;  ///< at most this many peaks, the strongest
};

/// The decomposition and its peaks, strongest first.
struct FddResult {
  std::vector<double> frequency_hz;
  std::vector<double> first_singular_value;
  std::vector<FddPeak> peaks;
};

/// |a^H b|^2 / (|a|^2 |b|^2): the modal assurance criterion of two shapes (0 when either is 0).
[[nodiscard]] double modal_assurance(const std::vector<std::complex<double>>& a,
                                     const std::vector<std::complex<double>>& b);

/// FDD of a cross-spectral matrix G(f_k) (Hermitian, positive semi-definite): per line
/// G = U S U^H (Brincker et al. 2001, eq. 5; for a Hermitian G the singular values are its
/// eigenvalues), the first singular value s_1(f_k) and vector u_1(f_k); the peaks of s_1 and
/// their EFDD bells (FddOptions).
[[nodiscard]] FddResult frequency_domain_decomposition(const CrossSpectralMatrix& g,
                                                       const FddOptions& options = {});

/// The Welch segment length for FDD of `samples` samples at fs whose narrowest half-power band
/// is 2 zeta f_n = narrowest_band_hz: long enough that the band spans kFddLinesInHalfPowerBand
/// (16) lines (the Hann kernel, of rms width 1 / sqrt(3) line, then widens the bell by under
/// 1 %), at most 1 / kFddMinSegments (8) of the record (15 segments overlapping by half: dof
/// about 29), a fast FFT length (fast_fft_length_at_most), at least 64. Longer segments cost
/// no information (the Whittle information of a band is about its lines x dof / 2, fixed by the
/// record's length) and shrink the resolution bias; fewer than 8 segments leave the first
/// singular value's Wishart bias at the bell's edges uncorrected.
[[nodiscard]] std::size_t fdd_segment_length(std::size_t samples, double sample_rate_hz,
                                             double narrowest_band_hz);

/// Options of efdd_modes.
struct EfddOptions {
  /// A bell of fewer lines is a harmonic line (Hann leakage above 5 % spans 3-5 lines) or a
  /// mode the segments do not resolve: not fitted (4 parameters).
  std::size_t min_bell_lines = 9;
  /// Hann-windowed lines overlap: the powers of neighbouring lines correlate by 0.44 and 0.03
  /// (the window's spectrum -1/4, 1/2, -1/4 gives complex correlations -2/3 and 1/6), so lines
  /// counted as independent carry 1 + 2 (0.44 + 0.03) = 1.94 times too much information.
  double line_correlation_factor = 1.94;
  /// The standard errors times this. The seeded Monte Carlo of tests/estimators/fdd_test.cpp
  /// (EfddStandardErrorsMatchTheScatter: two modes, three channels, 60 records each at 300 and
  /// 1000 correlation times, the quantity's power known) measured the rms of (estimate - truth)
  /// / std at 0.95-1.16 for f_n and 1.01-1.12 for zeta, 88-100 % inside 2 std: 1, no widening.
  double std_widening = 1.0;
  int max_iterations = 100;
  /// The measured quantity's numerator power of output_spectrum (0 displacement, 1 velocity, 2
  /// acceleration), known from the channels' own fits; -1: the bell's best. Chosen on the bell
  /// alone its uncertainty is missing from the f_n std (the seeded Monte Carlo: rms of
  /// (f_n - truth) / std 1.6-2.0 against 1.0-1.3 with the power known).
  int numerator_power = -1;
};

/// One EFDD mode: the SDOF bell of an FDD peak fitted.
struct EfddMode {
  bool fitted = false;
  std::string note;  ///< why not fitted
  double natural_frequency_hz = 0.0;
  double natural_frequency_hz_std = 0.0;
  double damping_ratio = 0.0;
  double damping_ratio_std = 0.0;
  /// The mode's rms in each channel: |u_i| sqrt(peak_level pi zeta f_n) (the bell's variance
  /// above its floor, the integral of output_spectrum for a light damping).
  std::vector<double> channel_rms;
  std::size_t bell_lines = 0;
  double half_power_lines = 0.0;  ///< 2 zeta f_n / resolution of the fitted mode
  /// The bell stands alone: the lines just outside it are below 1/3 of its peak on both sides
  /// (a sharp line when not fitted: harmonic, not noise on a skirt).
  bool isolated = false;
};

/// EFDD (Brincker, Ventura & Andersen 2001) of each FDD peak: the oscillator's output spectrum
/// plus a floor (fit/psd_fit.hpp: output_spectrum, any measured quantity) fitted to the first
/// singular value over the peak's bell by its Whittle likelihood with Welch's dof (the bell
/// is that mode's auto spectrum, Brincker et al. 2001 section 3). This replaces the classic
/// EFDD's inverse FFT of the bell and its log decrement, so that the standard errors follow
/// from the likelihood (inverse Fisher information x line_correlation_factor x std_widening^2).
/// One entry per peak of `fdd`, in its order.
[[nodiscard]] std::vector<EfddMode> efdd_modes(const FddResult& fdd, double resolution_hz,
                                               double dof, const EfddOptions& options = {});

}  // namespace sdofid
