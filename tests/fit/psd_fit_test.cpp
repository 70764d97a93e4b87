#include "sdofid/fit/psd_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "sdofid/dsp/welch.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

TEST(PsdFit, ModelPeaksAtItsLevelAboveTheFloor) {
  EXPECT_NEAR(output_spectrum(10.0, 10.0, 0.05, 3.0, 0.5, 0), 3.5, 1e-12);
  EXPECT_NEAR(output_spectrum(10.0, 10.0, 0.05, 3.0, 0.5, 2), 3.5, 1e-12);
  // Far below resonance: displacement flat at peak * 4 zeta^2.
  EXPECT_NEAR(output_spectrum(1e-3, 10.0, 0.05, 3.0, 0.0, 0), 3.0 * 0.01, 1e-6);
}

// Exact chi^2_2 / 2 lines on the model: the fit recovers f_n and zeta, and over 200 sets the
// scatter of its estimates matches its reported std (the Fisher information is right).
TEST(PsdFit, ReportedStdMatchesTheScatterOnExactWhittleData) {
  const double fn = 20.0, zeta = 0.03, df = 0.05;
  std::vector<double> f;
  for (double v = 10.0; v < 30.0; v += df) f.push_back(v);
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> expo(1.0);
  std::vector<double> fe, ze, fs_, zs;
  for (int r = 0; r < 200; ++r) {
    std::vector<double> p(f.size());
    for (std::size_t k = 0; k < f.size(); ++k) p[k] = output_spectrum(f[k], fn, zeta, 1.0, 0.01, 1) * expo(rng);
    PsdFitOptions o;
    o.natural_frequency_hz = 19.5;
    o.damping_ratio = 0.05;
    o.peak_level = 0.5;
    o.noise_floor = 0.05;
    o.numerator_power = 1;
    auto fit = fit_output_spectrum(f, p, o);
    ASSERT_TRUE(fit);
    ASSERT_TRUE(fit->covariance_ok);
    fe.push_back(fit->natural_frequency_hz - fn);
    ze.push_back(fit->damping_ratio - zeta);
    fs_.push_back(fit->natural_frequency_hz_std);
    zs.push_back(fit->damping_ratio_std);
  }
  auto rms = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double e : v) s += e * e;
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double e : v) s += e;
    return s / static_cast<double>(v.size());
  };
  // The RMSE over 200 sets is within +-15 % of the mean reported std (its sampling error is 5 %).
  EXPECT_NEAR(rms(ze) / mean(zs), 1.0, 0.15);
  EXPECT_NEAR(rms(fe) / mean(fs_), 1.0, 0.15);
  EXPECT_LT(std::abs(mean(ze)), 3.0 * rms(ze) / std::sqrt(200.0) + 0.02 * zeta);
}

// A simulated ambient record's periodogram: the truth within 3 reported std.
TEST(PsdFit, FitsTheSimulatedResponseSpectrum) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    AmbientSimulation s;
    s.modes = {{12.0, 0.04, {1.0}}};
    s.samples = 60000;
    s.seed = seed;
    const TimeRecord rec = simulate_ambient(s);
    const PowerSpectrum p = periodogram(rec.channels[0].values, s.sample_rate_hz);
    std::vector<double> f, v;
    for (std::size_t k = 1; k < p.size(); ++k) {
      if (p.frequency_hz(k) > 4.0 && p.frequency_hz(k) < 20.0) {
        f.push_back(p.frequency_hz(k));
        v.push_back(p.psd[k]);
      }
    }
    PsdFitOptions o;
    o.natural_frequency_hz = 11.0;
    o.damping_ratio = 0.08;
    o.peak_level = 1.0;
    o.noise_floor = 1e-4;
    auto fit = fit_output_spectrum(f, v, o);
    ASSERT_TRUE(fit);
    EXPECT_LT(std::abs(fit->damping_ratio - 0.04), 3.0 * fit->damping_ratio_std) << seed;
    EXPECT_LT(std::abs(fit->natural_frequency_hz - 12.0), 3.0 * fit->natural_frequency_hz_std) << seed;
    // alpha = zeta w_n T = 0.04 * 2 pi * 12 * 300 = 905: std(zeta) / zeta ~ 1 / sqrt(905).
    EXPECT_NEAR(fit->damping_ratio_std / fit->damping_ratio, 1.0 / std::sqrt(905.0), 0.012);
  }
}

TEST(PsdFit, RefusesBadStartValues) {
  const std::vector<double> f{1, 2, 3}, p{1, 2, 3};
  PsdFitOptions o;
  EXPECT_FALSE(fit_output_spectrum(f, p, o));
}

}  // namespace
}  // namespace sdofid
