#include "sdofid/dsp/peaks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

constexpr double kPi = kTwoPi / 2.0;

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

// A decaying cosine, 200 samples a cycle, whose true extrema are where x' = 0: at
// w_d t + phi = k pi - atan(zeta / sqrt(1 - zeta^2)), of height exp(-zeta w_n t) |cos(.)|.
struct Ringing {
  double fn = 5.0, zeta = 0.01, fs = 1000.0, phi = 0.3;
  std::vector<double> t, x;
  explicit Ringing(std::size_t n, double noise = 0.0, unsigned seed = 1) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> e(0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      t.push_back(static_cast<double>(i) / fs);
      x.push_back(envelope(t.back()) * std::cos(wd() * t.back() + phi) + noise * e(rng));
    }
  }
  double wn() const { return kTwoPi * fn; }
  double wd() const { return wn() * std::sqrt(1.0 - zeta * zeta); }
  double envelope(double time) const { return std::exp(-zeta * wn() * time); }
  // The true extremum nearest to `time`: its time and height.
  std::pair<double, double> extremum_near(double time) const {
    const double lag = std::atan(zeta / std::sqrt(1.0 - zeta * zeta));
    const double k = std::round((wd() * time + phi + lag) / kPi);
    const double te = (k * kPi - lag - phi) / wd();
    return {te, envelope(te) * std::cos(wd() * te + phi)};
  }
};

// Without noise the crest fit changes each height by the same small part (2.7e-4 at most), so
// the ratios of successive peaks, which the log decrement takes, stay exact.
TEST(Peaks, CrestFitKeepsPeakRatiosOfANoiseFreeDecay) {
  const Ringing r(4000);
  PeakOptions o;
  o.hysteresis = 0.01;
  o.crest_fit = true;
  const auto peaks = find_half_cycle_peaks(r.t, r.x, o);
  ASSERT_GE(peaks.size(), 30u);
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    const auto [te, xe] = r.extremum_near(peaks[k].time_s);
    // The envelope tilts the crest: the vertex lags the extremum by 1.6e-5 s (8e-5 of a
    // period) at this zeta, in every cycle alike.
    EXPECT_NEAR(peaks[k].time_s, te, 2e-5) << k;
    EXPECT_NEAR(peaks[k].value / xe, 1.0, 3e-4) << k;
    if (k >= 2) {
      const auto [t0, x0] = r.extremum_near(peaks[k - 2].time_s);
      EXPECT_NEAR((peaks[k].value / peaks[k - 2].value) / (xe / x0), 1.0, 1e-6) << k;
      EXPECT_NEAR(peaks[k].time_s - peaks[k - 2].time_s, te - t0, 1e-7) << k;
    }
  }
}

// With noise at 40 dB the three samples round a crest (200 a cycle) hardly curve: the crest fit
// locates the extrema two to three times better, in time and in height.
TEST(Peaks, CrestFitBeatsThreePointsInNoise) {
  double se3_t = 0.0, sew_t = 0.0, se3_x = 0.0, sew_x = 0.0;
  std::size_t count = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Ringing r(2000, 0.01, seed);
    PeakOptions o;
    o.hysteresis = 0.03;
    const auto three = find_half_cycle_peaks(r.t, r.x, o);
    o.crest_fit = true;
    const auto wide = find_half_cycle_peaks(r.t, r.x, o);
    ASSERT_EQ(three.size(), wide.size());
    for (std::size_t k = 0; k < wide.size(); ++k) {
      const auto [te, xe] = r.extremum_near(wide[k].time_s);
      se3_t += std::pow(three[k].time_s - te, 2), sew_t += std::pow(wide[k].time_s - te, 2);
      se3_x += std::pow(three[k].value - xe, 2), sew_x += std::pow(wide[k].value - xe, 2);
      ++count;
    }
  }
  ASSERT_GE(count, 300u);
  // Measured 0.49 and 0.36 (760 peaks: the ratios' sampling error is about 5 %).
  EXPECT_LT(std::sqrt(sew_t / se3_t), 0.6);
  EXPECT_LT(std::sqrt(sew_x / se3_x), 0.5);
}

}  // namespace
}  // namespace sdofid
