// Tests of the Ceres FRF fit (frf_fit.hpp): exact recovery of noise-free FRFs of every model,
// residual terms, the conjugate convention, magnitude-only fits, and efficiency against the
// Cramer-Rao bound (crlb.hpp, THEORY.md section 7) over f_n, zeta, spacing, SNR and model.
#include "sdofid/fit/frf_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sdofid/model/crlb.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;

constexpr FrfModel kAllModels[] = {
    FrfModel::kReceptance,       FrfModel::kMobility,         FrfModel::kAccelerance,
    FrfModel::kBaseRelative,     FrfModel::kTransmissibility, FrfModel::kEccentricMass,
    FrfModel::kTransmittedForce, FrfModel::kSeismometer,      FrfModel::kAccelerometer,
};

struct Frf {
  std::vector<double> f;
  std::vector<Complex> h;
};

// gain * shape on `lines` lines spaced so that `per_band` lie in 2 zeta f_n, centred on f_n
// and spanning about +- `half_bands` half-power bandwidths (at most down to 0.05 f_n).
Frf make_frf(FrfModel model, double fn, double zeta, Complex gain, double per_band,
             double half_bands) {
  Frf out;
  const double df = 2.0 * zeta * fn / per_band;
  const double lo = std::max(0.05 * fn, fn - half_bands * 2.0 * zeta * fn);
  const double hi = fn + half_bands * 2.0 * zeta * fn;
  const double offset = 0.37 * df;  // no line exactly on f_n
  for (double f = lo + offset; f <= hi; f += df) {
    out.f.push_back(f);
    out.h.push_back(gain * frf_shape(model, f / fn, zeta));
  }
  return out;
}

FrfFitOptions start(FrfModel model, double fn, double zeta) {
  FrfFitOptions o;
  o.model = model;
  o.initial_natural_frequency_hz = fn;
  o.initial_damping_ratio = zeta;
  return o;
}

TEST(FrfFit, NoiseFreeEveryModelIsRecoveredExactly) {
  const Complex gain(2.0, -1.0);
  for (FrfModel m : kAllModels) {
    for (double z : {1e-4, 0.01, 0.1, 0.5}) {
      const double fn = 77.7;
      const Frf d = make_frf(m, fn, z, gain, 6.0, z < 0.1 ? 10.0 : 3.0);
      // Start 2 % off in f_n (many bandwidths when zeta is small) and 50 % off in zeta.
      auto r = fit_frf(d.f, d.h, {}, start(m, fn * (1.0 + std::min(0.02, 3 * z)), 1.5 * z));
      ASSERT_TRUE(r.has_value()) << r.error().message;
      EXPECT_NEAR(r->natural_frequency_hz, fn, 1e-6 * fn) << to_string(m) << " " << z;
      EXPECT_NEAR(r->damping_ratio, z, 1e-6 * z) << to_string(m) << " " << z;
      EXPECT_NEAR(std::abs(r->gain - gain), 0.0, 1e-6 * std::abs(gain)) << to_string(m);
      EXPECT_TRUE(r->converged) << to_string(m) << " " << z << " " << r->termination;
      EXPECT_GT(r->r_squared, 1.0 - 1e-12);
      EXPECT_LT(r->nrmse, 1e-6);
      EXPECT_EQ(r->residuals, 2 * d.f.size());
      EXPECT_EQ(r->parameters, 4u);
      // The fitted curve reproduces the data.
      const auto model = evaluate_frf_fit(*r, d.f);
      for (std::size_t j = 0; j < d.f.size(); ++j)
        ASSERT_NEAR(std::abs(model[j] - d.h[j]), 0.0, 1e-6 * std::abs(d.h[j]) + 1e-12);
    }
  }
}

TEST(FrfFit, MagnitudeOnly) {
  for (FrfModel m : {FrfModel::kReceptance, FrfModel::kAccelerance, FrfModel::kTransmissibility}) {
    const double fn = 12.0, z = 0.03;
    Frf d = make_frf(m, fn, z, Complex(0.0, 5.0), 8.0, 8.0);
    for (Complex& h : d.h) h = Complex(std::abs(h), 0.0);  // FrfRecord convention
    FrfFitOptions o = start(m, fn * 1.01, z * 0.7);
    o.magnitude_only = true;
    auto r = fit_frf(d.f, d.h, {}, o);
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR(r->natural_frequency_hz, fn, 1e-6 * fn) << to_string(m);
    EXPECT_NEAR(r->damping_ratio, z, 1e-6 * z) << to_string(m);
    EXPECT_NEAR(r->gain.real(), 5.0, 1e-6);
    EXPECT_EQ(r->residuals, d.f.size());
    EXPECT_EQ(r->parameters, 3u);
  }
}

// ../shared/fuzz_findings/frf_subnormal_magnitude_segv.csv: magnitudes down to subnormals make
// the magnitude-only cost's Jacobian NaN, Ceres stops the solve, and ceres::Covariance::Compute
// (Ceres 2.1, DENSE_SVD) crashed inside Eigen's SVD when it was still called (Release
// segfault). Now no covariance is computed after such a solve: no standard error is claimed.
TEST(FrfFit, SubnormalMagnitudesGiveNoCovarianceInsteadOfACrash) {
  const std::vector<double> f = {1.1522119983069332e-48, 6.787564532726175e+110,
                                 1.357512906545235e+111, 2.0362693598178525e+111,
                                 2.71502581309047e+111,  3.393782266363087e+111,
                                 4.072538719635705e+111};
  const std::vector<Complex> h = {0.0, 2.1959750671262587e-52, 4.5341139716478383e-305,
                                  1.54307e-319, 0.0, 0.0, 1.204811103797039e-267};
  for (FrfModel m : {FrfModel::kBaseRelative, FrfModel::kAccelerance, FrfModel::kEccentricMass,
                     FrfModel::kTransmittedForce, FrfModel::kSeismometer}) {
    FrfFitOptions o = start(m, 6.787564532726175e+110, 0.1);
    o.magnitude_only = true;
    auto r = fit_frf(f, h, {}, o);
    if (!r) continue;  // a refusal is as good as no covariance
    EXPECT_FALSE(r->covariance_ok) << to_string(m);
    EXPECT_FALSE(r->converged) << to_string(m);
  }
}

TEST(FrfFit, ConjugateConvention) {
  const double fn = 40.0, z = 0.02;
  Frf d = make_frf(FrfModel::kReceptance, fn, z, 1.0, 5.0, 8.0);
  for (Complex& h : d.h) h = std::conj(h);  // H(-w): the phase rises through resonance
  FrfFitOptions o = start(FrfModel::kReceptance, fn * 1.005, z * 1.3);
  auto plain = fit_frf(d.f, d.h, {}, o);
  o.conjugate = true;
  auto conj = fit_frf(d.f, d.h, {}, o);
  ASSERT_TRUE(plain.has_value() && conj.has_value());
  EXPECT_NEAR(conj->natural_frequency_hz, fn, 1e-7 * fn);
  EXPECT_NEAR(conj->damping_ratio, z, 1e-6 * z);
  EXPECT_LT(conj->weighted_cost, 1e-6 * plain->weighted_cost);
  const auto model = evaluate_frf_fit(*conj, d.f);
  for (std::size_t j = 0; j < d.f.size(); ++j) ASSERT_NEAR(std::abs(model[j] - d.h[j]), 0.0, 1e-6);
}

TEST(FrfFit, ResidualTermsForOutOfBandModes) {
  // Receptance of the mode plus a stiffness-like upper residual and a mass-like lower one.
  const double fn = 100.0, z = 0.02;
  const Complex gain(1.0, 0.1), upper(0.8, 0.05), lower(-0.3, 0.0);
  Frf d = make_frf(FrfModel::kReceptance, fn, z, gain, 5.0, 6.0);
  for (std::size_t j = 0; j < d.f.size(); ++j) {
    const double x = d.f[j] / fn;
    d.h[j] += upper + lower / (x * x);
  }
  FrfFitOptions o = start(FrfModel::kReceptance, fn, z * 1.2);  // f_ref = start = f_n here
  auto without = fit_frf(d.f, d.h, {}, o);
  o.upper_residual = o.lower_residual = true;
  auto with = fit_frf(d.f, d.h, {}, o);
  ASSERT_TRUE(without.has_value() && with.has_value());
  EXPECT_NEAR(with->natural_frequency_hz, fn, 1e-7 * fn);
  EXPECT_NEAR(with->damping_ratio, z, 1e-6 * z);
  EXPECT_NEAR(std::abs(with->upper_residual - upper), 0.0, 1e-6);
  EXPECT_NEAR(std::abs(with->lower_residual - lower), 0.0, 1e-6);
  EXPECT_EQ(with->parameters, 8u);
  EXPECT_LT(with->nrmse, 1e-7);
  // Without them the fit is poor and zeta biased (the point of the terms).
  EXPECT_GT(without->nrmse, 1e-2);
  EXPECT_GT(std::abs(without->damping_ratio / z - 1.0), 1e-4);
}

TEST(FrfFit, CoherenceNoiseStd) {
  const std::vector<Complex> h{{3.0, 4.0}, {0.0, 0.0}, {1.0, 0.0}, {6.0, 8.0}};
  const std::vector<double> coh{0.5, 0.9, 1.0, 0.01};
  const auto s = coherence_noise_std(h, coh);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_NEAR(s[0], 5.0 * std::sqrt(0.5 / 0.5), 1e-12);          // |H| sqrt((1 - g2) / g2)
  EXPECT_NEAR(s[1], 0.02 * 10.0 * std::sqrt(0.1 / 0.9), 1e-12);  // |H| floored at 2 % of max
  EXPECT_NEAR(s[2], 1.0 * std::sqrt(0.02 / 0.98), 1e-12);        // gamma^2 clamped to 0.98
  EXPECT_NEAR(s[3], 10.0 * std::sqrt(0.95 / 0.05), 1e-12);       // ... and to 0.05
  // No coherence: unit weights.
  EXPECT_EQ(coherence_noise_std(h, {}), std::vector<double>(4, 1.0));
}

TEST(FrfFit, BadArguments) {
  const Frf d = make_frf(FrfModel::kReceptance, 10.0, 0.05, 1.0, 5.0, 5.0);
  const std::vector<double> short_f(d.f.begin(), d.f.end() - 1);
  EXPECT_EQ(fit_frf(short_f, d.h, {}, start(FrfModel::kReceptance, 10, 0.05)).error().code,
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(fit_frf(d.f, d.h, {}, start(FrfModel::kReceptance, 0.0, 0.05)).error().code,
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(fit_frf(d.f, d.h, {}, start(FrfModel::kReceptance, 10.0, -1.0)).error().code,
            ErrorCode::kInvalidArgument);
  const std::vector<double> two_f{9.0, 11.0};
  const std::vector<Complex> two_h{1.0, 1.0};
  EXPECT_EQ(fit_frf(two_f, two_h, {}, start(FrfModel::kReceptance, 10.0, 0.05)).error().code,
            ErrorCode::kInvalidArgument);
  const std::vector<Complex> zeros(d.f.size(), 0.0);
  EXPECT_FALSE(fit_frf(d.f, zeros, {}, start(FrfModel::kReceptance, 10.0, 0.05)).has_value());
}

TEST(FrfFit, NoiseOnlyDataStaysInsideTheParameterSpace) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  std::vector<double> f;
  std::vector<Complex> h;
  for (int j = 0; j < 60; ++j) {
    f.push_back(5.0 + 0.1 * j);
    h.emplace_back(n01(rng), n01(rng));
  }
  auto r = fit_frf(f, h, {}, start(FrfModel::kReceptance, 8.0, 0.05));
  ASSERT_TRUE(r.has_value());
  EXPECT_GT(r->natural_frequency_hz, 0.0);
  EXPECT_GT(r->damping_ratio, 0.0);
  EXPECT_LE(r->damping_ratio, 3.0);
  EXPECT_TRUE(std::isfinite(r->natural_frequency_hz) && std::isfinite(r->damping_ratio));
}

// Property test: over models, zeta 1e-4..0.5, line spacing and SNR, the fit is efficient:
// RMSE within 1.5 x the CRLB (complex gain unknown) for f_n and zeta, and its reported standard
// errors average within 20 % of the bound. M = 40 realisations per configuration, so R has a
// sampling error of about 1/sqrt(80) = 0.11 (THEORY.md section 7).
TEST(FrfFit, EfficientAgainstTheCramerRaoBound) {
  struct Config {
    FrfModel model;
    double zeta, per_band, snr_db;
  };
  const Config configs[] = {
      {FrfModel::kReceptance, 1e-4, 2.0, 40.0},       {FrfModel::kReceptance, 0.05, 10.0, 30.0},
      {FrfModel::kMobility, 0.003, 4.0, 30.0},        {FrfModel::kMobility, 0.5, 8.0, 50.0},
      {FrfModel::kAccelerance, 0.02, 3.0, 35.0},      {FrfModel::kAccelerance, 0.3, 12.0, 40.0},
      {FrfModel::kBaseRelative, 1e-3, 6.0, 30.0},     {FrfModel::kTransmissibility, 0.1, 5.0, 35.0},
      {FrfModel::kTransmissibility, 0.5, 10.0, 45.0}, {FrfModel::kEccentricMass, 0.01, 2.5, 40.0},
      {FrfModel::kTransmittedForce, 0.05, 6.0, 35.0}, {FrfModel::kSeismometer, 0.2, 8.0, 40.0},
      {FrfModel::kAccelerometer, 0.5, 6.0, 40.0},
  };
  constexpr int kRealisations = 40;
  std::mt19937_64 rng(20240601);
  std::normal_distribution<double> n01;
  const double natural_frequencies[] = {0.7, 12.0, 250.0, 3300.0};
  int index = 0;
  for (const Config& c : configs) {
    const double fn = natural_frequencies[index++ % 4];
    const Complex gain = std::polar(3.0, 0.4);
    const Frf clean = make_frf(c.model, fn, c.zeta, gain, c.per_band, c.zeta < 0.2 ? 8.0 : 2.5);
    double peak = 0.0;
    for (const Complex& h : clean.h) peak = std::max(peak, std::abs(h));
    const double sigma = peak * std::pow(10.0, -c.snr_db / 20.0);  // per component

    FrfCrlbInput in;
    in.natural_frequency_hz = fn;
    in.damping_ratio = c.zeta;
    in.model = c.model;
    in.gain = gain;
    in.frequencies_hz = clean.f;
    in.noise_std = sigma;
    in.noise_is = FrfNoise::kComponent;
    in.gain_treatment = FrfGain::kUnknownComplex;
    const CrlbResult bound = crlb_frf(in);
    ASSERT_TRUE(bound.valid) << bound.note;

    double se_fn = 0.0, se_z = 0.0, std_fn = 0.0, std_z = 0.0;
    for (int k = 0; k < kRealisations; ++k) {
      Frf d = clean;
      for (Complex& h : d.h) h += Complex(sigma * n01(rng), sigma * n01(rng));
      // Started like identify_frf would be: near the half-power estimate.
      auto r = fit_frf(d.f, d.h, {}, start(c.model, fn * (1.0 + 0.2 * c.zeta), c.zeta * 1.2));
      ASSERT_TRUE(r.has_value());
      se_fn += std::pow(r->natural_frequency_hz - fn, 2);
      se_z += std::pow(r->damping_ratio - c.zeta, 2);
      std_fn += r->natural_frequency_hz_std;
      std_z += r->damping_ratio_std;
    }
    const double r_fn = std::sqrt(se_fn / kRealisations) / bound.std_fn_hz;
    const double r_z = std::sqrt(se_z / kRealisations) / bound.std_zeta;
    std::printf(
        "%-18s f_n %-6g zeta %-6g lines/band %-4g SNR %g dB: RMSE/CRLB f_n %.2f zeta %.2f\n",
        std::string(to_string(c.model)).c_str(), fn, c.zeta, c.per_band, c.snr_db, r_fn, r_z);
    EXPECT_LT(r_fn, 1.5) << to_string(c.model) << " zeta " << c.zeta;
    EXPECT_LT(r_z, 1.5) << to_string(c.model) << " zeta " << c.zeta;
    EXPECT_GT(r_fn, 0.6) << to_string(c.model) << " zeta " << c.zeta;
    EXPECT_GT(r_z, 0.6) << to_string(c.model) << " zeta " << c.zeta;
    EXPECT_NEAR(std_fn / kRealisations / bound.std_fn_hz, 1.0, 0.2) << to_string(c.model);
    EXPECT_NEAR(std_z / kRealisations / bound.std_zeta, 1.0, 0.2) << to_string(c.model);
  }
}

// With per-line noise levels, weighting by them keeps the fit efficient (weighted bound).
TEST(FrfFit, WeightedFitAgainstTheWeightedBound) {
  const double fn = 50.0, z = 0.02;
  const Frf clean = make_frf(FrfModel::kReceptance, fn, z, 1.0, 5.0, 8.0);
  std::vector<double> sigma(clean.f.size());
  for (std::size_t j = 0; j < sigma.size(); ++j)
    sigma[j] = 0.05 * (1.0 + 4.0 * (j % 3 == 0));  // every third line 5 x noisier
  FrfCrlbInput in;
  in.natural_frequency_hz = fn;
  in.damping_ratio = z;
  in.gain = 1.0;
  in.frequencies_hz = clean.f;
  in.noise_std_per_line = sigma;
  in.gain_treatment = FrfGain::kUnknownComplex;
  const CrlbResult bound = crlb_frf(in);
  ASSERT_TRUE(bound.valid);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  double se_weighted = 0.0, se_plain = 0.0;
  constexpr int kRealisations = 60;
  for (int k = 0; k < kRealisations; ++k) {
    Frf d = clean;
    for (std::size_t j = 0; j < d.h.size(); ++j)
      d.h[j] += Complex(sigma[j] * n01(rng), sigma[j] * n01(rng));
    auto w = fit_frf(d.f, d.h, sigma, start(FrfModel::kReceptance, fn, z * 1.1));
    auto p = fit_frf(d.f, d.h, {}, start(FrfModel::kReceptance, fn, z * 1.1));
    ASSERT_TRUE(w.has_value() && p.has_value());
    se_weighted += std::pow(w->damping_ratio - z, 2);
    se_plain += std::pow(p->damping_ratio - z, 2);
  }
  const double r_weighted = std::sqrt(se_weighted / kRealisations) / bound.std_zeta;
  EXPECT_LT(r_weighted, 1.4);
  EXPECT_LT(se_weighted, se_plain);  // the weights help
}

// Multiplicative noise H (1 + eps), E|eps|^2 = p^2 (issue 22 item 2): the unweighted fit's
// Breusch-Pagan test fires, and the reweighted refit's errors scatter as its std says: over 100
// seeded records the z-scores (estimate - truth) / std have std within 0.8-1.25 and +- 2 std
// covers the truth in at least 90 % (95.4 % expected; 90 % is 2.5 binomial std below it at
// n = 100), for f_n and zeta, over shapes, damping and p. The refit is also no less accurate
// than the unweighted fit (RMSE at most 1.05 x: the likelihood's estimate is the efficient one).
struct ZScores {
  std::vector<double> fn, zeta;
  double se_fn = 0, se_z = 0, se_fn_plain = 0, se_z_plain = 0;
  int fired = 0;
};

double std_of(const std::vector<double>& v) {
  double m = 0, s = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double within_two(const std::vector<double>& v) {
  double k = 0;
  for (double x : v) k += std::abs(x) <= 2.0 ? 1 : 0;
  return k / static_cast<double>(v.size());
}

ZScores multiplicative_z(FrfModel model, double fn, double zeta, double p, std::uint64_t seed) {
  constexpr int kRecords = 100;
  ZScores z;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, p / std::sqrt(2.0));
  // 200 lines over 0.1-2 f_n (bench/coverage.cpp's table).
  Frf clean;
  for (int j = 0; j < 200; ++j) {
    const double f = fn * (0.1 + 1.9 * j / 199.0);
    clean.f.push_back(f);
    clean.h.push_back(std::polar(2.0, 0.3) * frf_shape(model, f / fn, zeta));
  }
  for (int k = 0; k < kRecords; ++k) {
    Frf d = clean;
    for (Complex& h : d.h) h *= Complex(1.0 + n(rng), n(rng));
    const FrfFitOptions o = start(model, fn * (1.0 + 0.3 * zeta), zeta * 1.2);
    auto plain = fit_frf(d.f, d.h, {}, o);
    EXPECT_TRUE(plain.has_value());
    if (!plain) continue;
    z.se_fn_plain += std::pow(plain->natural_frequency_hz - fn, 2);
    z.se_z_plain += std::pow(plain->damping_ratio - zeta, 2);
    const FrfFitResult* used = &*plain;
    Expected<FrfFitResult> refit = std::unexpected(Error{});
    if (plain->heteroscedastic) {
      refit = refit_for_growing_noise(d.f, d.h, *plain, o);
      EXPECT_TRUE(refit.has_value()) << refit.error().message;
      if (refit) {
        used = &*refit;
        ++z.fired;
      }
    }
    z.fn.push_back((used->natural_frequency_hz - fn) / used->natural_frequency_hz_std);
    z.zeta.push_back((used->damping_ratio - zeta) / used->damping_ratio_std);
    z.se_fn += std::pow(used->natural_frequency_hz - fn, 2);
    z.se_z += std::pow(used->damping_ratio - zeta, 2);
  }
  return z;
}

TEST(FrfFit, ReweightedRefitUnderMultiplicativeNoiseIsHonest) {
  struct Config {
    FrfModel model;
    double fn, zeta, p;
  };
  const Config configs[] = {{FrfModel::kReceptance, 10.0, 0.005, 0.02},
                            {FrfModel::kReceptance, 10.0, 0.02, 0.05},
                            {FrfModel::kMobility, 250.0, 0.01, 0.05},
                            {FrfModel::kAccelerance, 3.0, 0.05, 0.03}};
  std::uint64_t seed = 77;
  for (const Config& c : configs) {
    const ZScores z = multiplicative_z(c.model, c.fn, c.zeta, c.p, seed++);
    const std::string what = std::string(to_string(c.model)) + " zeta " + std::to_string(c.zeta) +
                             " p " + std::to_string(c.p);
    std::printf("%s: refitted %d/100, z std f_n %.2f zeta %.2f, +-2 std %.2f %.2f, RMSE "
                "refit/plain f_n %.2f zeta %.2f\n",
                what.c_str(), z.fired, std_of(z.fn), std_of(z.zeta), within_two(z.fn),
                within_two(z.zeta), std::sqrt(z.se_fn / z.se_fn_plain),
                std::sqrt(z.se_z / z.se_z_plain));
    EXPECT_GE(z.fired, 95) << what;  // refitted and kept
    ASSERT_EQ(z.fn.size(), 100u) << what;
    EXPECT_GT(std_of(z.fn), 0.8) << what;
    EXPECT_LT(std_of(z.fn), 1.25) << what;
    EXPECT_GT(std_of(z.zeta), 0.8) << what;
    EXPECT_LT(std_of(z.zeta), 1.25) << what;
    EXPECT_GE(within_two(z.fn), 0.90) << what;
    EXPECT_GE(within_two(z.zeta), 0.90) << what;
    EXPECT_LT(z.se_fn, 1.05 * 1.05 * z.se_fn_plain) << what;
    EXPECT_LT(z.se_z, 1.05 * 1.05 * z.se_z_plain) << what;
  }
}

// White additive noise: the refit is not kept (its likelihood ratio against constant noise stays
// below 10) on at least 98 of 100 records, so nothing changes.
TEST(FrfFit, WhiteNoiseKeepsTheUnweightedFit) {
  const double fn = 10.0, zeta = 0.005;  // one line in the half-power band
  Frf clean;
  for (int j = 0; j < 200; ++j) {
    const double f = fn * (0.1 + 1.9 * j / 199.0);
    clean.f.push_back(f);
    clean.h.push_back(frf_shape(FrfModel::kReceptance, f / fn, zeta));
  }
  std::mt19937_64 rng(4242);
  std::normal_distribution<double> n(0.0, 2e-3 * 100.0);  // 0.2 % of the peak |H| = 100
  int fired = 0;
  for (int k = 0; k < 100; ++k) {
    Frf d = clean;
    for (Complex& h : d.h) h += Complex(n(rng), n(rng));
    const FrfFitOptions o = start(FrfModel::kReceptance, fn, zeta * 1.1);
    auto plain = fit_frf(d.f, d.h, {}, o);
    ASSERT_TRUE(plain.has_value());
    EXPECT_FALSE(plain->noise_model.has_value());
    if (!plain->heteroscedastic) continue;
    // Asked for by the sandwich's ratio (one line or two in the half-power band): the
    // likelihood keeps constant noise.
    fired += refit_for_growing_noise(d.f, d.h, *plain, o).has_value() ? 1 : 0;
  }
  EXPECT_LE(fired, 2);
}

}  // namespace
}  // namespace sdofid
