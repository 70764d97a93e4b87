#include "sdofid/peaks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sdofid/oscillator.hpp"

namespace sdofid {
namespace {

TEST(Peaks, SubSamplePeaksOfASineAreExactToInterpolationError) {
  // 40 samples per cycle of an undamped cosine with a phase: maxima at t = (k - phi/2pi) / f.
  const double f = 2.5, fs = 100.0, phi = 0.7;
  std::vector<double> t, x;
  for (int i = 0; i < 400; ++i) {
    t.push_back(i / fs);
    x.push_back(std::cos(kTwoPi * f * t.back() + phi));
  }
  const auto peaks = find_half_cycle_peaks(t, x, {0.0, 0.1});
  ASSERT_GE(peaks.size(), 18u);
  for (const Peak& p : peaks) {
    const double cycles = f * p.time_s + phi / kTwoPi;   // integer at maxima, half-integer at minima
    const double frac = cycles * 2.0 - std::round(cycles * 2.0);
    EXPECT_NEAR(frac, 0.0, 2e-3) << p.time_s;
    EXPECT_NEAR(std::abs(p.value), 1.0, 2e-3);
    EXPECT_EQ(p.value > 0, std::lround(cycles * 2.0) % 2 == 0);
  }
}

TEST(Peaks, HysteresisIgnoresNoiseAroundTheBaseline) {
  // A decaying cosine and then a flat tail with +-0.01 wiggle: no peaks in the tail.
  std::vector<double> t, x;
  for (int i = 0; i < 2000; ++i) {
    t.push_back(i * 1e-3);
    const double s = std::exp(-3.0 * t.back()) * std::cos(kTwoPi * 10 * t.back());
    x.push_back(s + 0.01 * ((i % 2) ? 1 : -1) + 5.0);
  }
  const auto peaks = find_half_cycle_peaks(t, x, {5.0, 0.05});
  ASSERT_FALSE(peaks.empty());
  for (const Peak& p : peaks) EXPECT_GT(std::abs(p.value), 0.05);
  EXPECT_LT(peaks.back().time_s, 1.3);  // e^{-3 t} = 0.05 at t = 1.0
}

TEST(Peaks, SlopedBaselineGivesThePeaksOfTheDetrendedSignal) {
  // The decay of the test above riding on a drift 5 + 0.8 t: measured from that line, the
  // peaks are those of the signal without it.
  std::vector<double> t, x, flat;
  for (int i = 0; i < 2000; ++i) {
    t.push_back(i * 1e-3);
    const double s = std::exp(-3.0 * t.back()) * std::cos(kTwoPi * 10 * t.back());
    flat.push_back(s);
    x.push_back(s + 5.0 + 0.8 * t.back());
  }
  PeakOptions o;
  o.baseline = 5.0;
  o.baseline_slope_per_s = 0.8;
  o.hysteresis = 0.05;
  const auto sloped = find_half_cycle_peaks(t, x, o);
  const auto plain = find_half_cycle_peaks(t, flat, {0.0, 0.05});
  ASSERT_GE(plain.size(), 10u);
  ASSERT_EQ(sloped.size(), plain.size());
  for (std::size_t k = 0; k < plain.size(); ++k) {
    EXPECT_NEAR(sloped[k].time_s, plain[k].time_s, 1e-12);
    EXPECT_NEAR(sloped[k].value, plain[k].value, 1e-12);
  }
  // Without the slope the drift biases every peak.
  o.baseline_slope_per_s = 0.0;
  const auto biased = find_half_cycle_peaks(t, x, o);
  ASSERT_FALSE(biased.empty());
  double worst = biased.size() == plain.size() ? 0.0 : 1.0;
  for (std::size_t k = 0; k < std::min(biased.size(), plain.size()); ++k)
    worst = std::max(worst, std::abs(biased[k].value - plain[k].value));
  EXPECT_GT(worst, 0.1);
}

}  // namespace
}  // namespace sdofid
