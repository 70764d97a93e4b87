#include "sdofid/dsp/spectrum.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <complex>
#include <limits>

#include "dsp/fft.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {

using detail::good_fft_size;
using detail::RealFft;

double window_value(SpectrumOptions::Window window, std::size_t i, std::size_t n) noexcept {
  const double u = n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
  switch (window) {
    case SpectrumOptions::Window::kRectangular: return 1.0;
    case SpectrumOptions::Window::kHann: return 0.5 - 0.5 * std::cos(kTwoPi * u);
    case SpectrumOptions::Window::kTrailingHann:
      return u <= 0.5 ? 1.0 : 0.5 + 0.5 * std::cos(kTwoPi * (u - 0.5));
  }
  return 1.0;
}

Spectrum amplitude_spectrum(std::span<const double> x, double fs, const SpectrumOptions& options) {
  Spectrum s;
  const std::size_t n = x.size();
  if (n < 2 || !(fs > 0.0)) return s;
  // Zero-padded anyway, so a power of two: FFTW plans those fastest.
  std::size_t nfft = 1;
  while (nfft < n * std::max<std::size_t>(1, options.zero_pad_factor)) nfft <<= 1;
  RealFft fft(nfft);
  double* in = fft.real();
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  // The window's first sample that tapers: all of them (Hann), those past the middle (trailing
  // Hann: 0.5 + 0.5 cos(2 pi (u - 1/2)) there), or none.
  const std::size_t taper_from = options.window == SpectrumOptions::Window::kHann ? 0
                                 : options.window == SpectrumOptions::Window::kTrailingHann
                                     ? (n - 1) / 2 + 1
                                     : n;
  for (std::size_t i = 0; i < taper_from; ++i) in[i] = x[i] - mean;
  // w_i = 0.5 - 0.5 cos(theta i) in blocks of 64: cos(theta (b + j)) = Re(e^{i theta b}
  // e^{i theta j}), one coarse factor a block and 64 fine ones for all, so a cos call per
  // sample (which would cost more than the FFT) is not needed, and the inner loop vectorises.
  constexpr std::size_t kBlock = 64;
  const double theta = kTwoPi / static_cast<double>(n - 1);
  std::array<double, kBlock> fine_cos{}, fine_sin{}, w{};
  for (std::size_t j = 0; j < kBlock; ++j) {
    fine_cos[j] = std::cos(theta * static_cast<double>(j));
    fine_sin[j] = std::sin(theta * static_cast<double>(j));
  }
  // Four partial sums: one would chain every addition to the one before.
  std::array<double, 4> energy{};
  for (std::size_t b = taper_from - taper_from % kBlock; b < n; b += kBlock) {
    const double c = std::cos(theta * static_cast<double>(b));
    const double sn = std::sin(theta * static_cast<double>(b));
    const std::size_t lo = std::max(b, taper_from) - b, hi = std::min(n - b, kBlock);
    for (std::size_t j = lo; j < hi; ++j) w[j] = 0.5 - 0.5 * (c * fine_cos[j] - sn * fine_sin[j]);
    for (std::size_t j = lo; j < hi; ++j) in[b + j] = (x[b + j] - mean) * w[j];
    for (std::size_t j = lo; j < hi; ++j) energy[j % 4] += w[j] * w[j];
  }
  s.window_energy =
      static_cast<double>(taper_from) + (energy[0] + energy[1]) + (energy[2] + energy[3]);
  std::fill(in + n, in + nfft, 0.0);
  fft.forward();
  const std::size_t bins = nfft / 2 + 1;
  s.frequency_hz.resize(bins);
  s.magnitude.resize(bins);
  const std::complex<double>* X = fft.spectrum();
  for (std::size_t k = 0; k < bins; ++k) {
    s.frequency_hz[k] = fs * static_cast<double>(k) / static_cast<double>(nfft);
    s.magnitude[k] = std::sqrt(std::norm(X[k]));  // no overflow at these scales: not hypot
  }
  return s;
}

std::vector<SpectralPeak> spectral_peaks(const Spectrum& s, double low_hz, double high_hz,
                                         std::size_t max_peaks, double min_ratio) {
  std::vector<SpectralPeak> peaks;
  const std::size_t n = s.magnitude.size();
  if (n < 3) return peaks;
  const double df = s.frequency_hz[1] - s.frequency_hz[0];
  // The bins in [low_hz, high_hz], interior ones only (frequency_hz ascends).
  const auto& f = s.frequency_hz;
  const auto first =
      static_cast<std::size_t>(std::lower_bound(f.begin(), f.end(), low_hz) - f.begin());
  const auto last =
      static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), high_hz) - f.begin());
  const std::size_t k_lo = std::max<std::size_t>(first, 1),
                    k_hi = std::min(last, n - 1);  // [k_lo, k_hi)
  const double* m = s.magnitude.data();
  // The strongest bin in range first, so that only maxima above min_ratio of it are kept
  // (a noisy spectrum has a local maximum every few bins).
  double strongest = 0.0;
  for (std::size_t k = k_lo; k < k_hi; ++k) strongest = std::max(strongest, m[k]);
  const double keep = strongest * min_ratio;
  // The strongest local maxima by bin magnitude first, then only those are interpolated (a
  // noise spectrum has a maximum every few bins: n / 3 logarithms otherwise).
  std::vector<std::size_t> maxima;
  for (std::size_t k = k_lo; k < k_hi; ++k) {
    if (m[k] >= keep && m[k] > m[k - 1] && m[k] >= m[k + 1]) maxima.push_back(k);
  }
  if (maxima.size() > max_peaks) {
    const auto by_bin = [&s](std::size_t i, std::size_t j) {
      return s.magnitude[i] > s.magnitude[j] || (s.magnitude[i] == s.magnitude[j] && i < j);
    };
    std::nth_element(maxima.begin(), maxima.begin() + static_cast<std::ptrdiff_t>(max_peaks),
                     maxima.end(), by_bin);
    maxima.resize(max_peaks);
  }
  peaks.reserve(maxima.size());
  for (const std::size_t k : maxima) {
    // Parabola through the log magnitudes of three bins (exact for a Gaussian main lobe).
    const double a = std::log(std::max(s.magnitude[k - 1], 1e-300));
    const double b = std::log(std::max(s.magnitude[k], 1e-300));
    const double c = std::log(std::max(s.magnitude[k + 1], 1e-300));
    const double den = a - 2.0 * b + c;
    double off = den < 0.0 ? 0.5 * (a - c) / den : 0.0;
    off = std::clamp(off, -0.5, 0.5);
    peaks.push_back({s.frequency_hz[k] + off * df, std::exp(b - 0.25 * (a - c) * off), k});
  }
  std::sort(peaks.begin(), peaks.end(), [](const SpectralPeak& p, const SpectralPeak& q) {
    return p.magnitude > q.magnitude || (p.magnitude == q.magnitude && p.bin < q.bin);
  });
  if (!peaks.empty()) {
    const double floor = peaks.front().magnitude * min_ratio;
    std::erase_if(peaks, [floor](const SpectralPeak& p) { return p.magnitude < floor; });
  }
  return peaks;
}

double peak_prominence(const Spectrum& s, std::size_t bin, std::size_t other) noexcept {
  const std::size_t n = s.magnitude.size();
  if (bin >= n || other >= n) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t lo = std::min(bin, other), hi = std::max(bin, other);
  if (hi - lo < 2) return std::numeric_limits<double>::infinity();
  const auto first = s.magnitude.begin() + static_cast<std::ptrdiff_t>(lo + 1);
  const double dip =
      *std::min_element(first, s.magnitude.begin() + static_cast<std::ptrdiff_t>(hi));
  return dip > 0.0 ? s.magnitude[bin] / dip : std::numeric_limits<double>::infinity();
}

std::vector<double> bandpass(std::span<const double> x, double fs, double low_hz, double high_hz,
                             double edge_fraction) {
  const std::size_t n = x.size();
  std::vector<double> y(x.begin(), x.end());
  if (n < 4 || !(fs > 0.0) || !(high_hz > low_hz)) return y;
  // Pad to twice the length, with the record's mean, so that the filter does not wrap around;
  // up to 2^20 points to a power of two, whose plans other transforms share (planning costs
  // more than the larger transform), beyond that as short as FFTW does well.
  const std::size_t nfft =
      2 * n <= (std::size_t{1} << 20) ? std::bit_ceil(2 * n) : good_fft_size(2 * n);
  RealFft fft(nfft);
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  double* in = fft.real();
  for (std::size_t i = 0; i < n; ++i) in[i] = x[i] - mean;
  std::fill(in + n, in + nfft, 0.0);
  fft.forward();
  std::complex<double>* X = fft.spectrum();
  const double edge = std::max(edge_fraction * (high_hz - low_hz), 0.0);
  const std::size_t bins = nfft / 2 + 1;
  for (std::size_t k = 0; k < bins; ++k) {
    const double f = fs * static_cast<double>(k) / static_cast<double>(nfft);
    double g = 0.0;
    if (f >= low_hz && f <= high_hz) {
      g = 1.0;
    } else if (edge > 0.0 && f < low_hz && f > low_hz - edge) {
      g = 0.5 + 0.5 * std::cos(kTwoPi / 2 * (low_hz - f) / edge);
    } else if (edge > 0.0 && f > high_hz && f < high_hz + edge) {
      g = 0.5 + 0.5 * std::cos(kTwoPi / 2 * (f - high_hz) / edge);
    }
    X[k] *= g / static_cast<double>(nfft);
  }
  fft.backward();
  for (std::size_t i = 0; i < n; ++i) y[i] = in[i];
  return y;
}

}  // namespace sdofid
