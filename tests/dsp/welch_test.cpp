#include "sdofid/dsp/welch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

TEST(Welch, FastLengthIsTheLargestSmoothNumberBelow) {
  EXPECT_EQ(fast_fft_length_at_most(1000), 1000u);
  EXPECT_EQ(fast_fft_length_at_most(1023), 1000u);
  EXPECT_EQ(fast_fft_length_at_most(18327), 18225u);  // 3^6 5^2
  EXPECT_EQ(fast_fft_length_at_most(7), 6u);
}

// Parseval: the periodogram integrates to the variance of the (trimmed, mean-removed) record.
TEST(Welch, PeriodogramIntegratesToTheVariance) {
  AmbientSimulation s;
  s.samples = 12000;
  const TimeRecord rec = simulate_ambient(s);
  const auto& x = rec.channels[0].values;
  const PowerSpectrum p = periodogram(x, s.sample_rate_hz);
  ASSERT_EQ(p.samples, 12000u);
  const double area = std::accumulate(p.psd.begin(), p.psd.end(), 0.0) * p.resolution_hz;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / 12000.0;
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= 12000.0;
  EXPECT_NEAR(area, var, 1e-9 * var);
}

// White noise of variance 1 at fs: a flat one-sided PSD of 2 / fs; Welch's average has
// relative scatter sqrt(2 / dof) per line.
TEST(Welch, WhiteNoiseHasTheFlatLevelAndItsDegreesOfFreedom) {
  AmbientSimulation s;
  s.samples = 1 << 16;
  s.noise_relative = 1e3;  // the noise swamps the oscillator: white
  s.sample_rate_hz = 100.0;
  const TimeRecord rec = simulate_ambient(s);
  std::vector<double> x = rec.channels[0].values;
  double var = 0.0;
  for (double v : x) var += v * v;
  var /= static_cast<double>(x.size());
  const PowerSpectrum p = welch_psd(x, s.sample_rate_hz, {256});
  EXPECT_NEAR(p.dof, 2.0 * 511 / (1.0 + 2.0 * 0.167 * 0.167), 1e-9);
  double mean = 0.0, m2 = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 10; k + 10 < p.size(); ++k) {
    mean += p.psd[k];
    m2 += p.psd[k] * p.psd[k];
    ++n;
  }
  mean /= static_cast<double>(n);
  const double rel_std = std::sqrt(m2 / static_cast<double>(n) - mean * mean) / mean;
  EXPECT_NEAR(mean, 2.0 * var / s.sample_rate_hz, 0.02 * mean);
  EXPECT_NEAR(rel_std, std::sqrt(2.0 / p.dof), 0.15 * std::sqrt(2.0 / p.dof));
}

// Two channels of one mode: the cross-spectral matrix is Hermitian and of rank one at the peak.
TEST(Welch, CrossSpectralMatrixOfOneModeHasRankOneAtThePeak) {
  AmbientSimulation s;
  s.modes = {{10.0, 0.02, {1.0, -0.5}}};
  s.samples = 40000;
  const TimeRecord rec = simulate_ambient(s);
  const std::span<const double> ch[] = {rec.channels[0].values, rec.channels[1].values};
  const CrossSpectralMatrix g = cross_spectral_matrix(ch, s.sample_rate_hz, {1000});
  const auto k = static_cast<std::size_t>(10.0 / g.resolution_hz);
  EXPECT_NEAR(std::abs(g.at(k, 0, 1) - std::conj(g.at(k, 1, 0))), 0.0, 1e-12 * std::abs(g.at(k, 0, 1)));
  const double coherence = std::norm(g.at(k, 0, 1)) / (g.at(k, 0, 0).real() * g.at(k, 1, 1).real());
  EXPECT_GT(coherence, 0.99);
  EXPECT_LT(g.at(k, 0, 1).real(), 0.0);  // the shapes have opposite signs
}

}  // namespace
}  // namespace sdofid
