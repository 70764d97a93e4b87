// fit_envelope and fit_backbone: Coulomb (linear) against viscous (exponential) envelopes, and
// the backbone of an amplitude-dependent frequency, on peaks made from known laws.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sdofid/estimators/backbone.hpp"

namespace sdofid {
namespace {

struct Peaks {
  std::vector<double> t, a;
};

// Same-sign peaks a cycle apart (f_d), envelope law `env`, Gaussian noise `sigma` on each.
template <class Env>
Peaks make_peaks(double fd, std::size_t m, Env env, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  Peaks p;
  for (std::size_t k = 0; k < m; ++k) {
    const double t = static_cast<double>(k) / fd;
    p.t.push_back(t);
    p.a.push_back(env(t) + n(rng));
  }
  return p;
}

TEST(Envelope, LinearFallIsCoulomb) {
  // Dry friction: the amplitude drops by 0.06 a cycle at 10 Hz (C = 0.6 / s), no viscous part.
  const Peaks p = make_peaks(10.0, 15, [](double t) { return 1.0 - 0.6 * t; }, 0.003, 1);
  const EnvelopeFit e = fit_envelope(p.t, p.a);
  ASSERT_TRUE(e.valid);
  EXPECT_GT(e.f_ratio, 30.0);
  EXPECT_NEAR(e.coulomb_per_s, 0.6, 0.1);
  EXPECT_LT(e.alpha_per_s, 0.2);
}

TEST(Envelope, ExponentialFallIsNotCoulomb) {
  // Viscous: zeta w_n = 0.5 / s over 15 cycles; the F test of C = 0 stays small on 20 seeds.
  int fired = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Peaks p = make_peaks(10.0, 15, [](double t) { return std::exp(-0.5 * t); }, 0.003, seed);
    const EnvelopeFit e = fit_envelope(p.t, p.a);
    ASSERT_TRUE(e.valid);
    fired += e.f_ratio > 30.0 ? 1 : 0;
    EXPECT_NEAR(e.alpha_per_s, 0.5, 0.15) << "seed " << seed;
  }
  EXPECT_EQ(fired, 0);
}

TEST(Backbone, SofteningFrequencyAgainstAmplitude) {
  // Peaks of a softening oscillator: period T(A) = T0 (1 + 0.06 A^2), A = exp(-0.05 t).
  Peaks p;
  double t = 0.0;
  for (int k = 0; k < 60; ++k) {
    const double a = std::exp(-0.05 * t);
    p.t.push_back(t);
    p.a.push_back(a);
    t += 1.0 * (1.0 + 0.06 * a * a);
  }
  const BackboneFit b = fit_backbone(p.t, p.a);
  ASSERT_TRUE(b.valid);
  EXPECT_NEAR(b.frequency0_hz, 1.0, 0.005);
  EXPECT_LT(b.slope_hz, 0.0);
  EXPECT_GT(std::abs(b.slope_hz), 5.0 * b.slope_hz_std);
  EXPECT_GT(b.points.size(), 10u);
}

}  // namespace
}  // namespace sdofid


namespace sdofid {
namespace {

// Upper quantiles of F(1, nu) from the F tables (and F(1, nu) = t(nu)^2): the tail at each is
// 1 - the quantile's level.
TEST(FTest, UpperTailMatchesTheTables) {
  struct Q { std::size_t nu; double f; double tail; };
  for (const Q q : {Q{1, 161.45, 0.05}, Q{2, 98.50, 0.01}, Q{3, 10.13, 0.05}, Q{7, 12.25, 0.01},
                    Q{10, 21.04, 0.001}, Q{14, 11.06, 0.005}, Q{30, 4.17, 0.05},
                    Q{120, 6.85, 0.01}}) {
    EXPECT_NEAR(sdofid::f1_upper_tail(q.f, q.nu), q.tail, 0.02 * q.tail) << "nu " << q.nu;
  }
  EXPECT_DOUBLE_EQ(sdofid::f1_upper_tail(0.0, 5), 1.0);
  EXPECT_TRUE(std::isnan(sdofid::f1_upper_tail(3.0, 0)));
}

// The envelope rule's false alarms (issue 22 item 6): on exponential envelopes (viscous decays)
// over a grid of peak counts, decay rates and noise levels, the Coulomb/suspect test (tail
// probability below 0.5 % with C > 0) fires in at most 1 % of 2400 seeded sets; the rate is
// that of the F test, about 0.25 %, and the bound leaves room for the binomial scatter.
TEST(Envelope, FalseAlarmRateOnExponentialEnvelopesIsBelowOnePercent) {
  int fired = 0, total = 0;
  unsigned seed = 100;
  for (const std::size_t peaks : {8u, 12u, 20u, 40u}) {
    for (const double rate : {0.2, 0.5, 1.0}) {
      for (const double noise : {0.001, 0.01}) {
        for (int k = 0; k < 100; ++k, ++total) {
          const Peaks p = make_peaks(10.0, peaks, [rate](double t) { return std::exp(-rate * t); },
                                     noise, ++seed);
          const EnvelopeFit e = fit_envelope(p.t, p.a);
          fired += e.valid && e.p_value < 0.005 && e.coulomb_per_s > 0.0 ? 1 : 0;
        }
      }
    }
  }
  EXPECT_EQ(total, 2400);
  EXPECT_LE(fired, total / 100) << fired << " of " << total;
  std::printf("envelope false alarms: %d of %d\n", fired, total);
}

}  // namespace
}  // namespace sdofid
