#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sdofid {

/// One-sided amplitude spectrum of a real signal.
struct Spectrum {
  std::vector<double> frequency_hz;
  std::vector<double> magnitude;  ///< |X(f)| of the windowed, zero-padded signal
  double window_energy = 0.0;     ///< sum of w_i^2: white noise of std s gives E|X|^2 = s^2 sum w^2
};

struct SpectrumOptions {
  /// Zero-pad to at least this many times the signal length (finer peak location).
  std::size_t zero_pad_factor = 4;
  /// The window applied before the transform.
  enum class Window {
    kRectangular,
    kHann,          ///< symmetric Hann: for stationary signals
    kTrailingHann,  ///< flat, then a half-Hann taper over the last half: for decays, whose
                    ///< information sits at the start and which a Hann window would suppress
  };
  Window window = Window::kHann;
};

/// The window's value at sample i of n.
[[nodiscard]] double window_value(SpectrumOptions::Window window, std::size_t i, std::size_t n) noexcept;

/// |FFT| of x sampled at fs (FFTW3), mean removed, windowed, zero-padded. Thread-safe.
[[nodiscard]] Spectrum amplitude_spectrum(std::span<const double> x, double sample_rate_hz,
                                          const SpectrumOptions& options = {});

/// A local maximum of a spectrum, located by parabolic interpolation of log magnitude.
struct SpectralPeak {
  double frequency_hz = 0.0;
  double magnitude = 0.0;
  std::size_t bin = 0;
};

/// Local maxima of `s` within [low_hz, high_hz]: the `max_peaks` strongest by bin magnitude,
/// each located by interpolation, strongest (interpolated magnitude) first, each at least
/// `min_ratio` times the strongest.
[[nodiscard]] std::vector<SpectralPeak> spectral_peaks(const Spectrum& s, double low_hz,
                                                       double high_hz, std::size_t max_peaks = 8,
                                                       double min_ratio = 0.01);

/// How far line `bin` of `s` rises above the lowest line strictly between it and line
/// `other`: magnitude[bin] / min(magnitude[k], k between the two). Two maxima of separate
/// resonances have a dip between them; a noise bump on the skirt of a stronger peak (its
/// leakage, falling monotonically away from it) has a ratio near 1. Infinite when no line lies
/// between, or the lowest is zero; NaN when a bin is out of range.
[[nodiscard]] double peak_prominence(const Spectrum& s, std::size_t bin,
                                     std::size_t other) noexcept;

/// Zero-phase band-pass by FFT: keeps [low_hz, high_hz] with raised-cosine edges of
/// `edge_fraction` of the band width; the signal is padded to avoid circular wrap.
[[nodiscard]] std::vector<double> bandpass(std::span<const double> x, double sample_rate_hz,
                                           double low_hz, double high_hz,
                                           double edge_fraction = 0.1);

}  // namespace sdofid
