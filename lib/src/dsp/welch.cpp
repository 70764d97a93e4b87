// Periodogram and Welch cross-spectral matrix through the private FFT wrapper (dsp/fft.hpp).
#include "sdofid/dsp/welch.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "dsp/fft.hpp"

namespace sdofid {
namespace {

// Correlation of the power of two Hann-windowed segments overlapping by half (Percival &
// Walden, Spectral Analysis for Physical Applications, 1993, table after eq. 292b: 0.167);
// Welch's chi^2 degrees of freedom are 2 K / (1 + 2 c^2) for K such segments.
constexpr double kHannHalfOverlapCorrelation = 0.167;

}  // namespace

std::size_t fast_fft_length_at_most(std::size_t n) {
  if (n <= 1) return n;
  std::size_t best = 1;
  for (std::size_t p2 = 1; p2 <= n; p2 *= 2) {
    for (std::size_t p3 = p2; p3 <= n; p3 *= 3) {
      for (std::size_t p5 = p3; p5 <= n; p5 *= 5) best = std::max(best, p5);
    }
  }
  return best;
}

std::vector<std::complex<double>> record_spectrum(std::span<const double> x) {
  const std::size_t n = fast_fft_length_at_most(x.size());
  if (n < 2) return {};
  const double mean = std::accumulate(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(n), 0.0) /
                      static_cast<double>(n);
  detail::RealFft fft(n);
  double* in = fft.real();
  for (std::size_t i = 0; i < n; ++i) in[i] = x[i] - mean;
  fft.forward();
  return {fft.spectrum(), fft.spectrum() + n / 2 + 1};
}

PowerSpectrum periodogram(std::span<const std::complex<double>> spectrum, std::size_t n,
                          double sample_rate_hz) {
  PowerSpectrum p;
  p.samples = n;
  p.dof = 2.0;
  if (n < 2 || spectrum.empty()) return p;
  p.resolution_hz = sample_rate_hz / static_cast<double>(n);
  p.psd.resize(spectrum.size());
  const double scale = 2.0 / (sample_rate_hz * static_cast<double>(n));
  for (std::size_t k = 0; k < spectrum.size(); ++k) p.psd[k] = scale * std::norm(spectrum[k]);
  p.psd.front() *= 0.5;
  if (n % 2 == 0) p.psd.back() *= 0.5;
  return p;
}

PowerSpectrum periodogram(std::span<const double> x, double sample_rate_hz) {
  const auto s = record_spectrum(x);
  return periodogram(s, fast_fft_length_at_most(x.size()), sample_rate_hz);
}

CrossSpectralMatrix cross_spectral_matrix(std::span<const std::span<const double>> channels,
                                          double sample_rate_hz, const WelchOptions& options) {
  CrossSpectralMatrix g;
  const std::size_t m = channels.size();
  const std::size_t len = options.segment_length;
  if (m == 0 || len < 8) return g;
  std::size_t n = channels[0].size();
  for (const auto& c : channels) n = std::min(n, c.size());
  if (n < len) return g;
  const std::size_t lines = len / 2 + 1, hop = len / 2;
  g.channels = m;
  g.resolution_hz = sample_rate_hz / static_cast<double>(len);
  g.values.assign(lines * m * m, {0.0, 0.0});
  std::vector<double> window(len);
  double energy = 0.0;
  for (std::size_t i = 0; i < len; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                      static_cast<double>(len));
    energy += window[i] * window[i];
  }
  detail::RealFft fft(len);
  std::vector<std::complex<double>> seg(m * lines);
  for (std::size_t start = 0; start + len <= n; start += hop) {
    for (std::size_t c = 0; c < m; ++c) {
      const double* x = channels[c].data() + start;
      const double mean = std::accumulate(x, x + len, 0.0) / static_cast<double>(len);
      double* in = fft.real();
      for (std::size_t i = 0; i < len; ++i) in[i] = (x[i] - mean) * window[i];
      fft.forward();
      std::copy(fft.spectrum(), fft.spectrum() + lines, seg.begin() + static_cast<std::ptrdiff_t>(c * lines));
    }
    for (std::size_t k = 0; k < lines; ++k) {
      std::complex<double>* row = g.values.data() + k * m * m;
      for (std::size_t i = 0; i < m; ++i) {
        const std::complex<double> xi = seg[i * lines + k];
        for (std::size_t j = 0; j < m; ++j) row[i * m + j] += xi * std::conj(seg[j * lines + k]);
      }
    }
    ++g.segments;
  }
  const double scale = 2.0 / (sample_rate_hz * energy * static_cast<double>(g.segments));
  for (auto& v : g.values) v *= scale;
  const double c2 = kHannHalfOverlapCorrelation * kHannHalfOverlapCorrelation;
  g.dof = 2.0 * static_cast<double>(g.segments) / (1.0 + 2.0 * c2);
  return g;
}

PowerSpectrum welch_psd(std::span<const double> x, double sample_rate_hz,
                        const WelchOptions& options) {
  const std::span<const double> one[] = {x};
  const CrossSpectralMatrix g = cross_spectral_matrix(one, sample_rate_hz, options);
  PowerSpectrum p;
  p.resolution_hz = g.resolution_hz;
  p.dof = g.dof;
  p.samples = x.size();
  p.psd.resize(g.lines());
  for (std::size_t k = 0; k < p.psd.size(); ++k) p.psd[k] = g.at(k, 0, 0).real();
  return p;
}

}  // namespace sdofid
