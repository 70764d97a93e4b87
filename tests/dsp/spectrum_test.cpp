// Spectra, spectral peaks and the FFT band-pass, against closed-form values; and the FFT plans
// they share (one per length and direction, cached for the process, executed from several
// threads at once).
#include "sdofid/dsp/spectrum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "../lib/src/dsp/fft.hpp"  // the private transform under every spectrum

namespace sdofid {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> sines(std::size_t n, double fs,
                          std::initializer_list<std::pair<double, double>> parts) {
  std::vector<double> x(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [f, a] : parts)
      x[i] += a * std::sin(2.0 * kPi * f * static_cast<double>(i) / fs);
  }
  return x;
}

// A sine on a bin, rectangular window, no padding: |X_k| = A n / 2, every other line ~0.
TEST(Spectrum, BinCentredSineHasMagnitudeANOver2) {
  const std::size_t n = 4096;
  const double fs = 1000.0;
  const double f = 100.0 * fs / static_cast<double>(n);
  const auto x = sines(n, fs, {{f, 0.75}});
  SpectrumOptions o;
  o.window = SpectrumOptions::Window::kRectangular;
  o.zero_pad_factor = 1;
  const Spectrum s = amplitude_spectrum(x, fs, o);
  ASSERT_EQ(s.magnitude.size(), n / 2 + 1);
  EXPECT_NEAR(s.frequency_hz[100], f, 1e-12);
  EXPECT_NEAR(s.magnitude[100], 0.75 * n / 2.0, 1e-9 * n);
  EXPECT_NEAR(s.window_energy, static_cast<double>(n), 1e-9);
  for (std::size_t k = 0; k < s.magnitude.size(); ++k) {
    if (k != 100) {
      EXPECT_LT(s.magnitude[k], 1e-8 * n) << k;
    }
  }
}

// White noise of std sigma: E|X_k|^2 = sigma^2 sum w_i^2 on every line, padded or not.
TEST(Spectrum, WhiteNoisePowerIsSigmaSquaredTimesWindowEnergy) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<double> x(1 << 14);
  for (double& v : x) v = noise(rng);
  for (const auto window :
       {SpectrumOptions::Window::kHann, SpectrumOptions::Window::kTrailingHann}) {
    for (const std::size_t pad : {1u, 4u}) {
      SpectrumOptions o;
      o.window = window;
      o.zero_pad_factor = pad;
      const Spectrum s = amplitude_spectrum(x, 100.0, o);
      double power = 0.0;
      for (std::size_t k = 8; k + 8 < s.magnitude.size(); ++k)
        power += s.magnitude[k] * s.magnitude[k];
      power /= static_cast<double>(s.magnitude.size() - 16);
      // 8192 independent lines: the mean is within 5 % (about 4.5 of its std).
      EXPECT_NEAR(power / (0.25 * s.window_energy), 1.0, 0.05) << pad;
    }
  }
}

// The spectrum a decay pipeline sees of a record whose decay (zeta = 0.02 at 50 Hz, 40 dB)
// ends early in 2^16 samples at 10 kHz: its skirt carries a noise bump every few lines, and
// only a second resonance stands out of it.
TEST(Spectrum, ProminenceTellsASecondModeFromASkirtBump) {
  const double fs = 1e4, w1 = 2 * kPi * 50.0, zeta = 0.02;
  const std::size_t n = std::size_t{1} << 16;
  for (const bool second : {false, true}) {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / fs;
      x[i] = std::exp(-zeta * w1 * t) * std::cos(w1 * t) + noise(rng);
      if (second) x[i] += 0.1 * std::exp(-0.01 * 2 * kPi * 66.0 * t) * std::cos(2 * kPi * 66.0 * t);
    }
    SpectrumOptions o;
    o.window = SpectrumOptions::Window::kTrailingHann;
    o.zero_pad_factor = 1;
    const Spectrum s = amplitude_spectrum(x, fs, o);
    const auto peaks = spectral_peaks(s, 1.0, fs / 2, 60, 0.0);
    ASSERT_FALSE(peaks.empty());
    ASSERT_NEAR(peaks.front().frequency_hz, 50.0, 0.5);
    // Maxima 62-70 Hz above 3 % of the main peak: without the second mode all on the skirt
    // (still about 8 % of the peak 12 Hz away); with it, its own peak among them.
    std::size_t skirt = 0, mode = 0;
    for (const auto& p : peaks) {
      if (p.frequency_hz < 62.0 || p.frequency_hz > 70.0) continue;
      if (p.magnitude < 0.03 * peaks.front().magnitude) continue;
      const double r = peak_prominence(s, p.bin, peaks.front().bin);
      if (!second) {
        EXPECT_LT(r, 1.5) << p.frequency_hz;
        ++skirt;
      } else if (std::abs(p.frequency_hz - 66.0) < 0.2) {
        EXPECT_GT(r, 2.0) << p.frequency_hz;
        ++mode;
      }
    }
    EXPECT_EQ(mode, second ? 1u : 0u);
    if (!second) {
      EXPECT_GE(skirt, 3u);  // the case the rule is for
    }
  }
  // Neighbouring lines have nothing between them; a bin out of range has no prominence.
  Spectrum s;
  s.frequency_hz = {0.0, 1.0, 2.0};
  s.magnitude = {1.0, 0.5, 2.0};
  EXPECT_DOUBLE_EQ(peak_prominence(s, 2, 0), 4.0);
  EXPECT_EQ(peak_prominence(s, 1, 2), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(peak_prominence(s, 3, 0)));
}

TEST(Spectrum, WindowValues) {
  using W = SpectrumOptions::Window;
  EXPECT_DOUBLE_EQ(window_value(W::kRectangular, 3, 10), 1.0);
  EXPECT_NEAR(window_value(W::kHann, 0, 11), 0.0, 1e-15);
  EXPECT_NEAR(window_value(W::kHann, 5, 11), 1.0, 1e-15);
  EXPECT_NEAR(window_value(W::kHann, 10, 11), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(window_value(W::kTrailingHann, 2, 11), 1.0);  // flat first half
  EXPECT_NEAR(window_value(W::kTrailingHann, 10, 11), 0.0, 1e-15);
  EXPECT_NEAR(window_value(W::kTrailingHann, 8, 11), 0.5 + 0.5 * std::cos(2 * kPi * 0.3), 1e-15);
}

// The spectrum is |DFT| of the mean-free signal times window_value, on the padded grid (the
// window is computed in blocks of 64 there, checked here against window_value at every length,
// at block edges and at the trailing window's middle).
TEST(Spectrum, IsTheDftOfTheWindowedSignal) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (const std::size_t n : {2u, 3u, 7u, 64u, 65u, 1000u, 70001u}) {
    std::vector<double> x(n);
    for (double& v : x) v = 3.0 + noise(rng);
    for (const auto window : {SpectrumOptions::Window::kRectangular, SpectrumOptions::Window::kHann,
                              SpectrumOptions::Window::kTrailingHann}) {
      SpectrumOptions o;
      o.window = window;
      o.zero_pad_factor = 2;
      const Spectrum s = amplitude_spectrum(x, 50.0, o);
      const std::size_t nfft = 2 * (s.magnitude.size() - 1);
      ASSERT_GE(nfft, 2 * n);
      double mean = 0.0;
      for (double v : x) mean += v;
      mean /= static_cast<double>(n);
      std::vector<double> xw(n);
      double energy = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double w = window_value(window, i, n);
        xw[i] = (x[i] - mean) * w;
        energy += w * w;
      }
      EXPECT_NEAR(s.window_energy, energy, 1e-12 * static_cast<double>(n)) << n;
      double scale = 0.0;
      for (double v : xw) scale += std::abs(v);
      for (const std::size_t k : {std::size_t{0}, std::size_t{1}, nfft / 7, nfft / 3, nfft / 2}) {
        std::complex<long double> sum = 0.0L;
        for (std::size_t i = 0; i < n; ++i) {
          const long double a = -2.0L * std::numbers::pi_v<long double> *
                                static_cast<long double>((k * i) % nfft) /
                                static_cast<long double>(nfft);
          sum +=
              static_cast<long double>(xw[i]) * std::complex<long double>(std::cos(a), std::sin(a));
        }
        EXPECT_NEAR(s.magnitude[k], static_cast<double>(std::abs(sum)), 1e-12 * scale)
            << n << " " << k;
        EXPECT_DOUBLE_EQ(s.frequency_hz[k],
                         50.0 * static_cast<double>(k) / static_cast<double>(nfft));
      }
    }
  }
}

// Of a noise spectrum's thousands of local maxima, max_peaks = 5 keeps the five with the
// largest bins (interpolated then, and ordered by the interpolated magnitude).
TEST(SpectralPeaks, KeepsTheStrongestBins) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(1 << 13);
  for (double& v : x) v = noise(rng);
  const Spectrum s = amplitude_spectrum(x, 1000.0);
  std::vector<std::size_t> maxima;
  for (std::size_t k = 1; k + 1 < s.magnitude.size(); ++k) {
    const double f = s.frequency_hz[k];
    if (f >= 20.0 && f <= 400.0 && s.magnitude[k] > s.magnitude[k - 1] &&
        s.magnitude[k] >= s.magnitude[k + 1])
      maxima.push_back(k);
  }
  ASSERT_GT(maxima.size(), 1000u);
  std::sort(maxima.begin(), maxima.end(),
            [&s](std::size_t i, std::size_t j) { return s.magnitude[i] > s.magnitude[j]; });
  const auto peaks = spectral_peaks(s, 20.0, 400.0, 5, 0.0);
  ASSERT_EQ(peaks.size(), 5u);
  std::vector<std::size_t> bins;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    bins.push_back(peaks[i].bin);
    EXPECT_GE(peaks[i].magnitude, s.magnitude[peaks[i].bin]);  // the parabola's top
    if (i > 0) {
      EXPECT_LE(peaks[i].magnitude, peaks[i - 1].magnitude);
    }
    EXPECT_LE(std::abs(peaks[i].frequency_hz - s.frequency_hz[peaks[i].bin]),
              0.5 * (s.frequency_hz[1] - s.frequency_hz[0]));
  }
  std::sort(bins.begin(), bins.end());
  std::vector<std::size_t> want(maxima.begin(), maxima.begin() + 5);
  std::sort(want.begin(), want.end());
  EXPECT_EQ(bins, want);
}

// Two sines off the bins: both found, the stronger first, each within a hundredth of an
// unpadded bin, with its amplitude to within 2 % (Hann: peak = A sum(w) / 2).
TEST(SpectralPeaks, TwoSinesOffTheBins) {
  const std::size_t n = 8192;
  const double fs = 1000.0, bin = fs / n;
  const auto x = sines(n, fs, {{123.4567, 1.0}, {210.7071, 0.3}});
  const Spectrum s = amplitude_spectrum(x, fs);  // Hann, padded 4 times
  const auto peaks = spectral_peaks(s, 10.0, 400.0, 8, 0.05);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0].frequency_hz, 123.4567, 0.01 * bin);
  EXPECT_NEAR(peaks[1].frequency_hz, 210.7071, 0.01 * bin);
  double sum_w = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum_w += window_value(SpectrumOptions::Window::kHann, i, n);
  EXPECT_NEAR(peaks[0].magnitude / (sum_w / 2.0), 1.0, 0.02);
  EXPECT_NEAR(peaks[1].magnitude / (0.3 * sum_w / 2.0), 1.0, 0.02);
  // Limits: the band and the count.
  const auto upper = spectral_peaks(s, 150.0, 400.0, 8, 0.05);
  ASSERT_FALSE(upper.empty());
  EXPECT_EQ(upper.front().bin, peaks[1].bin);
  EXPECT_EQ(spectral_peaks(s, 10.0, 400.0, 1, 0.05).size(), 1u);
}

// Away from the ends, the band-pass keeps the in-band sine and removes the other.
void expect_bandpass_separates(std::size_t n) {
  const double fs = 1000.0;
  const auto x = sines(n, fs, {{50.0, 1.0}, {200.0, 0.5}});
  const auto y = bandpass(x, fs, 150.0, 250.0, 0.2);
  ASSERT_EQ(y.size(), n);
  const auto want = sines(n, fs, {{200.0, 0.5}});
  double worst = 0.0;
  for (std::size_t i = n / 8; i < n - n / 8; ++i) worst = std::max(worst, std::abs(y[i] - want[i]));
  EXPECT_LT(worst, 0.01) << n;
}

TEST(Bandpass, KeepsTheBandAndRemovesTheRest) {
  for (const std::size_t n : {500u, 1000u, 4321u, 20000u}) expect_bandpass_separates(n);
}

// Many lengths, 2^12 to 2^20 points forward and back, more than the plan cache holds (2^21
// points in all), each right; then the first length again, after its plans were evicted.
// The DFT summed directly in long double, X_k = sum_i x_i exp(-2 pi i k i / n), k = 0 .. n / 2.
std::vector<std::complex<long double>> direct_dft(const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<std::complex<long double>> root(n), X(n / 2 + 1);
  for (std::size_t j = 0; j < n; ++j) {
    root[j] = std::polar(1.0L, -2.0L * std::numbers::pi_v<long double> *
                                   static_cast<long double>(j) / static_cast<long double>(n));
  }
  for (std::size_t k = 0; k <= n / 2; ++k) {
    for (std::size_t i = 0; i < n; ++i) X[k] += static_cast<long double>(x[i]) * root[(k * i) % n];
  }
  return X;
}

// Even lengths go through a complex FFT of half the length and a split, odd ones through
// FFTW's real transform: both must be the DFT, to rounding, at every length.
TEST(RealFft, ForwardIsTheDftAndBackwardItsUnnormalisedInverse) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (std::size_t n : {1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 30, 64, 97, 100, 250, 1000, 1024, 4096}) {
    SCOPED_TRACE(n);
    std::vector<double> x(n);
    for (double& v : x) v = g(rng);
    detail::RealFft fft(n);
    std::copy(x.begin(), x.end(), fft.real());
    fft.forward();
    const auto X = direct_dft(x);
    const double tol = 1e-13 * std::sqrt(static_cast<double>(n)) * 4.0;
    for (std::size_t k = 0; k <= n / 2; ++k) {
      EXPECT_NEAR(fft.spectrum()[k].real(), static_cast<double>(X[k].real()), tol) << k;
      EXPECT_NEAR(fft.spectrum()[k].imag(), static_cast<double>(X[k].imag()), tol) << k;
    }
    // The input is kept; backward() returns n times it.
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(fft.real()[i], x[i]);
    fft.backward();
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(fft.real()[i], static_cast<double>(n) * x[i], tol * static_cast<double>(n));
    }
  }
}

// backward() of a spectrum that is not of a real signal's form reads, as FFTW's c2r does, only
// the real parts of the lines at 0 and (even n) n / 2.
TEST(RealFft, BackwardIgnoresTheImaginaryPartsOfTheEndLines) {
  for (std::size_t n : {8, 9, 64, 65}) {
    SCOPED_TRACE(n);
    detail::RealFft fft(n);
    std::complex<double>* X = fft.spectrum();
    std::vector<std::complex<double>> lines(n / 2 + 1);
    for (std::size_t k = 0; k < lines.size(); ++k) {
      lines[k] = {std::cos(0.7 * static_cast<double>(k)), std::sin(1.3 * static_cast<double>(k))};
    }
    std::copy(lines.begin(), lines.end(), X);
    fft.backward();
    for (std::size_t i = 0; i < n; ++i) {
      // x_i = sum over all n lines, the upper half the conjugates of the lower.
      long double sum = lines[0].real();
      for (std::size_t k = 1; k < n - k; ++k) {
        const long double phase = 2.0L * std::numbers::pi_v<long double> *
                                  static_cast<long double>((k * i) % n) /
                                  static_cast<long double>(n);
        sum += 2.0L * (static_cast<long double>(lines[k].real()) * std::cos(phase) -
                       static_cast<long double>(lines[k].imag()) * std::sin(phase));
      }
      if (n % 2 == 0) sum += lines[n / 2].real() * (i % 2 == 0 ? 1.0L : -1.0L);
      EXPECT_NEAR(fft.real()[i], static_cast<double>(sum), 1e-12 * static_cast<double>(n)) << i;
    }
  }
}

TEST(FftPlans, ManyLengthsStayRightAfterEviction) {
  for (int k = 10; k <= 19; ++k)
    expect_bandpass_separates(static_cast<std::size_t>(1.5 * (1 << k)));
  const auto x = sines(std::size_t{1} << 19, 1000.0, {{123.4567, 1.0}});
  SpectrumOptions o;
  o.zero_pad_factor = 2;
  const auto peaks = spectral_peaks(amplitude_spectrum(x, 1000.0, o), 10.0, 400.0, 1);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_NEAR(peaks[0].frequency_hz, 123.4567, 1e-4);
  expect_bandpass_separates(1536);
}

// Threads transforming at once with the same plans get what one thread gets, bit for bit.
TEST(FftPlans, ThreadsShareThePlans) {
  const auto x = sines(10000, 1000.0, {{50.0, 1.0}, {200.0, 0.5}});
  const Spectrum want = amplitude_spectrum(x, 1000.0);
  const std::vector<double> want_band = bandpass(x, 1000.0, 150.0, 250.0);
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < mismatches.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int r = 0; r < 10; ++r) {
        mismatches[t] += amplitude_spectrum(x, 1000.0).magnitude != want.magnitude;
        mismatches[t] += bandpass(x, 1000.0, 150.0, 250.0) != want_band;
      }
    });
  }
  for (auto& th : threads) th.join();
  for (std::size_t t = 0; t < mismatches.size(); ++t) EXPECT_EQ(mismatches[t], 0) << t;
}

}  // namespace
}  // namespace sdofid
