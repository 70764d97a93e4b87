// Power spectral densities of stationary records: the raw periodogram of a whole record (for
// the Whittle likelihood) and Welch's averaged, Hann-windowed cross-spectral matrix (for FDD).
#pragma once

#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace sdofid {

/// A one-sided power spectral density on the lines k * resolution_hz, k = 0 .. size() - 1, in
/// (units of the record)^2 / Hz: integrating it over 0 .. fs/2 gives the variance.
struct PowerSpectrum {
  double resolution_hz = 0.0;
  std::vector<double> psd;
  /// Degrees of freedom of each line's chi^2 distribution: 2 for a raw periodogram, about
  /// 2 K / (1 + 2 c^2) for Welch's average of K segments overlapping with correlation c.
  double dof = 2.0;
  std::size_t samples = 0;  ///< samples transformed (the record, trimmed to a fast FFT length)
  [[nodiscard]] std::size_t size() const noexcept { return psd.size(); }
  [[nodiscard]] double frequency_hz(std::size_t k) const noexcept {
    return static_cast<double>(k) * resolution_hz;
  }
};

/// The largest length of the form 2^a 3^b 5^c that is at most n (n >= 1): the record length a
/// whole-record FFT uses (at most 1 - 1/1.08 of the samples are left off the end).
[[nodiscard]] std::size_t fast_fft_length_at_most(std::size_t n);

/// The whole record's DFT after removing its mean, without a window (so that the lines are
/// asymptotically independent, as the Whittle likelihood assumes): X_k, k = 0 .. n / 2, of the
/// first n = fast_fft_length_at_most(x.size()) samples.
[[nodiscard]] std::vector<std::complex<double>> record_spectrum(std::span<const double> x);

/// The raw periodogram P_k = 2 |X_k|^2 / (fs n) (P_0 and the Nyquist line with factor 1) of
/// record_spectrum(x); each line ~ S(f_k) chi^2_2 / 2 (Brockwell & Davis, Time Series: Theory
/// and Methods, section 10.3).
[[nodiscard]] PowerSpectrum periodogram(std::span<const double> x, double sample_rate_hz);

/// The same from a record_spectrum of n samples.
[[nodiscard]] PowerSpectrum periodogram(std::span<const std::complex<double>> spectrum,
                                        std::size_t n, double sample_rate_hz);

/// Welch's method: segments of segment_length samples, Hann-windowed, overlapping by half.
struct WelchOptions {
  std::size_t segment_length = 1024;
};

/// Welch's cross-spectral matrix of several channels of equal length: G_ij(f_k) =
/// 2 / (fs U K) sum_segments X_i,k conj(X_j,k), U = sum w^2, one n x n Hermitian matrix a line
/// (stored line-major, row-major within a line). The mean of each segment is removed.
/// Memory: the matrix and one segment per channel, not the segments (O(record) in all).
struct CrossSpectralMatrix {
  double resolution_hz = 0.0;
  std::size_t channels = 0;
  std::size_t segments = 0;
  double dof = 2.0;  ///< as PowerSpectrum::dof, for the diagonal
  std::vector<std::complex<double>> values;
  [[nodiscard]] std::size_t lines() const noexcept {
    return channels == 0 ? 0 : values.size() / (channels * channels);
  }
  [[nodiscard]] std::complex<double> at(std::size_t line, std::size_t i, std::size_t j) const {
    return values[(line * channels + i) * channels + j];
  }
};

/// Welch's cross-spectral matrix (above). Every channel must hold at least segment_length
/// samples (the caller checks); segment_length >= 8.
[[nodiscard]] CrossSpectralMatrix cross_spectral_matrix(
    std::span<const std::span<const double>> channels, double sample_rate_hz,
    const WelchOptions& options);

/// Welch's PSD of one channel (the diagonal of cross_spectral_matrix).
[[nodiscard]] PowerSpectrum welch_psd(std::span<const double> x, double sample_rate_hz,
                                      const WelchOptions& options);

}  // namespace sdofid
