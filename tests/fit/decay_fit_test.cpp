#include "sdofid/fit/decay_fit.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

struct Rec {
  std::vector<double> t, x;
};

Rec decay(double fn, double zeta, double fs, std::size_t n, double d0, double v0, double offset,
          double drift = 0.0) {
  Rec r;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.25 + static_cast<double>(i) / fs;  // the record need not start at 0
    r.t.push_back(t);
    r.x.push_back(offset + drift * (t - 0.25) + free_response(t - 0.25, fn, zeta, d0, v0));
  }
  return r;
}

// Noise-free records over every regime are recovered to 1e-6 relative from a start 3-10 % off.
TEST(DecayFit, NoiseFreeRecoveryAllRegimes) {
  struct Case {
    double fn, zeta, fs;
    std::size_t n;
  };
  for (const Case c : {Case{5.0, 0.001, 200, 4000}, Case{120.0, 0.02, 4000, 3000},
                       Case{0.07, 0.07, 10, 1200}, Case{2.0, 0.35, 100, 600},
                       Case{3.0, 1.0, 300, 900}, Case{5.0, 1.8, 500, 1500},
                       Case{15000.0, 0.01, 200000, 4000}}) {
    const Rec r = decay(c.fn, c.zeta, c.fs, c.n, 1.0, 0.0, 0.3);
    DecayFitOptions o;
    o.initial = {c.fn * 1.03, c.zeta * (c.zeta >= 1 ? 1.1 : 0.9)};
    auto f = fit_free_decay(r.t, r.x, o);
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_TRUE(f->converged) << c.fn << " " << c.zeta << ": " << f->termination;
    EXPECT_NEAR(f->mode.natural_frequency_hz / c.fn - 1, 0.0, 1e-6) << c.fn << " " << c.zeta;
    EXPECT_NEAR(f->mode.damping_ratio / c.zeta - 1, 0.0, 1e-6) << c.fn << " " << c.zeta;
    EXPECT_NEAR(f->offset, 0.3, 1e-6);
    EXPECT_GT(f->r_squared, 1 - 1e-10);
  }
}

TEST(DecayFit, DriftAndASecondModeAreNuisanceParameters) {
  Rec r = decay(4.2, 0.02, 200, 4000, 1.0, 0.0, -0.2, 0.05);
  for (std::size_t i = 0; i < r.t.size(); ++i) r.x[i] += free_response(r.t[i] - 0.25, 27.0, 0.01, 0.3, 0.0);
  DecayFitOptions o;
  o.initial = {4.25, 0.015};
  o.extra_modes = {{27.1, 0.02}};
  o.fit_drift = true;
  auto f = fit_free_decay(r.t, r.x, o);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->mode.natural_frequency_hz, 4.2, 1e-6 * 4.2);
  EXPECT_NEAR(f->mode.damping_ratio, 0.02, 1e-6 * 0.02);
  EXPECT_NEAR(f->drift_per_s, 0.05, 1e-6);
  ASSERT_EQ(f->extra_modes.size(), 1u);
  EXPECT_NEAR(f->extra_modes[0].natural_frequency_hz, 27.0, 1e-5);
  const auto y = evaluate_free_decay(*f, r.t);
  for (std::size_t i = 0; i < y.size(); i += 97) EXPECT_NEAR(y[i], r.x[i], 1e-7);
}

// With white noise the reported standard errors describe the scatter: over 200 seeds the
// normalised errors have a std near 1 (a 95 % band for 200 draws is about 0.9-1.1).
TEST(DecayFit, StandardErrorsMatchTheScatter) {
  const double fn = 10.0, zeta = 0.02, fs = 250.0, sigma = 0.05;
  const Rec clean = decay(fn, zeta, fs, 1500, 1.0, 0.0, 0.0);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, sigma);
  double sf = 0.0, sz = 0.0;
  const int runs = 200;
  for (int k = 0; k < runs; ++k) {
    Rec r = clean;
    for (double& v : r.x) v += noise(rng);
    DecayFitOptions o;
    o.initial = {fn * 1.01, zeta * 1.1};
    auto f = fit_free_decay(r.t, r.x, o);
    ASSERT_TRUE(f);
    ASSERT_TRUE(f->covariance_ok);
    const double ef = (f->mode.natural_frequency_hz - fn) / f->mode.natural_frequency_hz_std;
    const double ez = (f->mode.damping_ratio - zeta) / f->mode.damping_ratio_std;
    sf += ef * ef;
    sz += ez * ez;
    EXPECT_NEAR(f->residual_rms / sigma, 1.0, 0.1);
  }
  EXPECT_NEAR(std::sqrt(sf / runs), 1.0, 0.15);
  EXPECT_NEAR(std::sqrt(sz / runs), 1.0, 0.15);
}

// The model on a uniform grid (one complex product a sample, re-anchored every block, exact
// functions where w_d tau < 1) against the closed form sample by sample, in every regime and
// over many blocks, the first one included.
TEST(DecayFit, EvaluatedModelMatchesTheClosedForm) {
  for (const double zeta : {1e-4, 0.01, 0.2, 0.9, 0.97, 1.0, 1.5}) {
    for (const double fs_per_fn : {4.0, 20.0, 1000.0}) {
      const double fn = 3.0, fs = fs_per_fn * fn;
      DecayFitResult f;
      f.start_time_s = 0.5;
      f.mode.natural_frequency_hz = fn;
      f.mode.damping_ratio = zeta;
      f.mode.initial_displacement = 0.7;
      f.mode.initial_velocity = -4.0;
      f.offset = 0.1;
      f.drift_per_s = -0.02;
      std::vector<double> t(3000);
      for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.5 + static_cast<double>(i) / fs;
      const std::vector<double> y = evaluate_free_decay(f, t);
      ASSERT_EQ(y.size(), t.size());
      for (std::size_t i = 0; i < t.size(); ++i) {
        const double tau = t[i] - 0.5;
        const double exact = 0.1 - 0.02 * tau + free_response(tau, fn, zeta, 0.7, -4.0);
        ASSERT_NEAR(y[i], exact, 1e-11)
            << "zeta " << zeta << ", fs/fn " << fs_per_fn << ", sample " << i;
      }
    }
  }
}

// The variable-projection profile equals the residual of a direct least-squares fit of offset,
// drift and the two amplitudes (basis from the closed form), also off the optimum.
TEST(DecayFit, ProfileRssIsTheLinearLeastSquaresResidual) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Rec r = decay(6.0, 0.03, 300.0, 2500, 1.0, 2.0, 0.3, 0.01);
  std::vector<double> x = r.x;
  for (double& v : x) v += noise(rng);
  for (const double fn : {5.9, 6.0, 6.3}) {
    for (const double zeta : {0.01, 0.03, 0.5, 1.2}) {
      const double wn = 2.0 * M_PI * fn;
      // Normal equations of the four basis columns, in long double, by Gauss-Jordan elimination.
      constexpr int kCols = 4;
      std::vector<std::array<long double, kCols>> rows(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double tau = r.t[i] - r.t[0];
        rows[i] = {free_response(tau, fn, zeta, 1.0, -zeta * wn),  // e^{-alpha t} cos-like
                   free_response(tau, fn, zeta, 0.0, 1.0),         // e^{-alpha t} sin-like
                   1.0L, tau};
      }
      long double m[kCols][kCols + 1] = {};
      for (std::size_t i = 0; i < x.size(); ++i) {
        for (int j = 0; j < kCols; ++j) {
          for (int k = 0; k < kCols; ++k) m[j][k] += rows[i][j] * rows[i][k];
          m[j][kCols] += rows[i][j] * x[i];
        }
      }
      for (int j = 0; j < kCols; ++j) {
        int piv = j;
        for (int k = j + 1; k < kCols; ++k) {
          if (std::abs(m[k][j]) > std::abs(m[piv][j])) piv = k;
        }
        std::swap(m[j], m[piv]);
        for (int k = 0; k < kCols; ++k) {
          if (k == j) continue;
          const long double q = m[k][j] / m[j][j];
          for (int c = j; c <= kCols; ++c) m[k][c] -= q * m[j][c];
        }
      }
      long double direct = 0.0L;
      for (std::size_t i = 0; i < x.size(); ++i) {
        long double model = 0.0L;
        for (int j = 0; j < kCols; ++j) model += rows[i][j] * m[j][kCols] / m[j][j];
        direct += (model - x[i]) * (model - x[i]);
      }
      const double profile = profile_rss(r.t, x, fn, zeta, true);
      EXPECT_NEAR(profile, static_cast<double>(direct), 1e-9 * static_cast<double>(direct))
          << "f_n " << fn << ", zeta " << zeta;
    }
  }
}

// Gauss-Newton steps alone, from near the optimum, reach the optimum Ceres finds (to a
// hundredth of a standard error) in a few steps, with the same standard errors.
TEST(DecayFit, GaussNewtonOnlyFromNearTheOptimumAgreesWithCeres) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  Rec r = decay(12.0, 0.01, 400.0, 3000, 1.0, 0.0, 0.1, 0.02);
  for (double& v : r.x) v += noise(rng);
  DecayFitOptions o;
  o.initial = {12.05, 0.012};
  o.fit_drift = true;
  const auto full = fit_free_decay(r.t, r.x, o);
  ASSERT_TRUE(full && full->converged);
  DecayFitOptions g = o;
  g.gauss_newton_only = true;
  const double fn_std = full->mode.natural_frequency_hz_std, z_std = full->mode.damping_ratio_std;
  g.initial = {full->mode.natural_frequency_hz + 2.0 * fn_std,
               full->mode.damping_ratio - 2.0 * z_std};
  const auto gn = fit_free_decay(r.t, r.x, g);
  ASSERT_TRUE(gn);
  EXPECT_TRUE(gn->converged) << gn->termination;
  EXPECT_LE(gn->iterations, 3);
  EXPECT_NEAR(gn->mode.natural_frequency_hz, full->mode.natural_frequency_hz, 0.01 * fn_std);
  EXPECT_NEAR(gn->mode.damping_ratio, full->mode.damping_ratio, 0.01 * z_std);
  EXPECT_NEAR(gn->mode.natural_frequency_hz_std, fn_std, 0.01 * fn_std);
  EXPECT_NEAR(gn->mode.damping_ratio_std, z_std, 0.01 * z_std);
  EXPECT_NEAR(gn->drift_per_s, full->drift_per_s, 1e-3 * std::abs(full->drift_per_s));
}

TEST(DecayFit, RefusesBadInput) {
  const Rec r = decay(5, 0.01, 100, 5, 1, 0, 0);
  DecayFitOptions o;
  o.initial = {5, 0.01};
  EXPECT_FALSE(fit_free_decay(r.t, r.x, o));
  const Rec ok = decay(5, 0.01, 100, 500, 1, 0, 0);
  o.initial = {-1, 0.01};
  auto f = fit_free_decay(ok.t, ok.x, o);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace sdofid
