// Tests of the joint FRF fit (joint_frf_fit.hpp, THEORY.md sections 4, 5, 7): exact recovery of
// noise-free FRFs of one pole with different residues, shapes and conventions; two modes; under
// noise the truth within a few standard errors and a joint std below every single FRF's
// (fit_frf) when they agree; the argument checks.
#include "sdofid/fit/joint_frf_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "sdofid/fit/frf_fit.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;

FrfRecord frf(double fn, double zeta, Complex gain, double noise, std::uint64_t seed,
              FrfModel model = FrfModel::kReceptance, double lo = 0.8, double hi = 1.2) {
  FrfSimulation s;
  s.natural_frequency_hz = fn;
  s.damping_ratio = zeta;
  s.gain = gain;
  s.model = model;
  s.min_frequency_hz = lo * fn;
  s.max_frequency_hz = hi * fn;
  s.lines = 201;
  s.noise_std = noise;
  s.seed = seed;
  return simulate_frf(s);
}

JointFrfChannel channel(const FrfRecord& r, double sigma, FrfModel model = FrfModel::kReceptance) {
  JointFrfChannel c;
  c.frequency_hz = r.frequency_hz;
  c.response = r.response;
  c.noise_std.assign(r.size(), sigma);
  c.model = model;
  return c;
}

TEST(JointFrfFit, NoiseFreeFrfsOfOnePoleAreRecoveredWithTheirResidues) {
  const double fn = 52.0, zeta = 0.013;
  const std::vector<Complex> gains = {1.0, Complex(-0.4, 0.1), 2.5e-3};
  const std::vector<FrfModel> models = {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance};
  std::vector<FrfRecord> recs;
  for (std::size_t k = 0; k < 3; ++k) recs.push_back(frf(fn, zeta, gains[k], 0.0, k + 1, models[k]));
  std::vector<JointFrfChannel> ch;
  for (std::size_t k = 0; k < 3; ++k) ch.push_back(channel(recs[k], 1e-6 * std::abs(gains[k]), models[k]));
  JointFrfFitOptions o;
  o.modes = {{fn * 1.01, zeta * 1.3}};
  const auto r = fit_joint_frf(ch, o);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_TRUE(r->converged) << r->termination;
  EXPECT_NEAR(r->modes[0].natural_frequency_hz, fn, 1e-8 * fn);
  EXPECT_NEAR(r->modes[0].damping_ratio, zeta, 1e-7 * zeta);
  ASSERT_EQ(r->channels.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_LT(std::abs(r->channels[k].gain[0] - gains[k]), 1e-7 * std::abs(gains[k]));
  EXPECT_EQ(r->parameters, 2u + 3u * 2u);
}

TEST(JointFrfFit, AConjugatedFrfAndRealGainsAreFitted) {
  const double fn = 8.0, zeta = 0.04;
  FrfRecord a = frf(fn, zeta, 3.0, 0.0, 1), b = frf(fn, zeta, -1.5, 0.0, 2);
  for (Complex& h : b.response) h = std::conj(h);
  std::vector<JointFrfChannel> ch = {channel(a, 1e-6), channel(b, 1e-6)};
  ch[0].real_gain = ch[1].real_gain = true;
  ch[1].conjugate = true;
  JointFrfFitOptions o;
  o.modes = {{fn * 0.99, zeta * 0.8}};
  const auto r = fit_joint_frf(ch, o);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->modes[0].natural_frequency_hz, fn, 1e-8 * fn);
  EXPECT_NEAR(r->modes[0].damping_ratio, zeta, 1e-7 * zeta);
  EXPECT_NEAR(r->channels[1].gain[0].real(), -1.5, 1e-7);
  EXPECT_EQ(r->channels[1].gain[0].imag(), 0.0);
  EXPECT_EQ(r->parameters, 2u + 2u);
}

TEST(JointFrfFit, TwoModesSharedByTwoFrfs) {
  // H_c = G_c1 / D_1 + G_c2 / D_2 over 0.5-3 x f_1: both poles and all four residues.
  const double f1 = 20.0, z1 = 0.02, f2 = 47.0, z2 = 0.01;
  const std::vector<std::pair<Complex, Complex>> g = {{1.0, 0.3}, {-0.5, 0.8}};
  std::vector<FrfRecord> recs;
  for (std::size_t k = 0; k < 2; ++k) {
    FrfRecord r = frf(f1, z1, g[k].first, 0.0, 1, FrfModel::kReceptance, 0.5, 3.0);
    for (std::size_t j = 0; j < r.size(); ++j)
      r.response[j] += g[k].second * frf_shape(FrfModel::kReceptance, r.frequency_hz[j] / f2, z2);
    recs.push_back(std::move(r));
  }
  std::vector<JointFrfChannel> ch = {channel(recs[0], 1e-6), channel(recs[1], 1e-6)};
  JointFrfFitOptions o;
  o.modes = {{f1 * 1.005, z1 * 1.2}, {f2 * 0.995, z2 * 0.8}};
  const auto r = fit_joint_frf(ch, o);
  ASSERT_TRUE(r.has_value());
  ASSERT_EQ(r->modes.size(), 2u);
  EXPECT_NEAR(r->modes[0].natural_frequency_hz, f1, 1e-7 * f1);
  EXPECT_NEAR(r->modes[1].natural_frequency_hz, f2, 1e-7 * f2);
  EXPECT_NEAR(r->modes[0].damping_ratio, z1, 1e-6 * z1);
  EXPECT_NEAR(r->modes[1].damping_ratio, z2, 1e-6 * z2);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_LT(std::abs(r->channels[k].gain[0] - g[k].first), 1e-6);
    EXPECT_LT(std::abs(r->channels[k].gain[1] - g[k].second), 1e-6);
  }
}

TEST(JointFrfFit, UnderNoiseTheTruthIsWithinItsErrorsAndTighterThanAnyOneFrf) {
  // Three FRFs of one pole at 30-40 dB: over 10 seeds the joint estimate is within 4 std of the
  // truth, and its std below the smallest single-FRF std (each FRF adds information).
  const double fn = 100.0, zeta = 0.01;
  const std::vector<Complex> gains = {1.0, -0.7, Complex(0.2, 0.4)};
  const std::vector<double> noise = {0.02, 0.02, 0.01};
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    std::vector<FrfRecord> recs;
    std::vector<JointFrfChannel> ch;
    double best_single_fn = 1e300, best_single_z = 1e300;
    for (std::size_t k = 0; k < 3; ++k) {
      recs.push_back(frf(fn, zeta, gains[k] / (2.0 * zeta) * 0.02, noise[k], 10 * seed + k));
    }
    for (std::size_t k = 0; k < 3; ++k) {
      ch.push_back(channel(recs[k], noise[k] / std::sqrt(2.0)));  // simulate_frf: total variance
      FrfFitOptions fo;
      fo.initial_natural_frequency_hz = fn;
      fo.initial_damping_ratio = zeta;
      const auto one = fit_frf(recs[k].frequency_hz, recs[k].response, {}, fo);
      ASSERT_TRUE(one.has_value());
      best_single_fn = std::min(best_single_fn, one->natural_frequency_hz_std);
      best_single_z = std::min(best_single_z, one->damping_ratio_std);
    }
    JointFrfFitOptions o;
    o.modes = {{fn * 1.002, zeta * 1.1}};
    const auto r = fit_joint_frf(ch, o);
    ASSERT_TRUE(r.has_value());
    ASSERT_TRUE(r->covariance_ok);
    const ModeFit& m = r->modes[0];
    EXPECT_LT(std::abs(m.natural_frequency_hz - fn), 4.0 * m.natural_frequency_hz_std) << seed;
    EXPECT_LT(std::abs(m.damping_ratio - zeta), 4.0 * m.damping_ratio_std) << seed;
    EXPECT_LT(m.natural_frequency_hz_std, best_single_fn) << seed;
    EXPECT_LT(m.damping_ratio_std, best_single_z) << seed;
    EXPECT_NEAR(r->chi2_per_dof, 1.0, 0.3) << seed;  // the noise levels given are the true ones
  }
}

TEST(JointFrfFit, BadArgumentsAreRefused) {
  const FrfRecord a = frf(10.0, 0.02, 1.0, 0.0, 1);
  std::vector<JointFrfChannel> ch = {channel(a, 1e-3)};
  JointFrfFitOptions o;
  EXPECT_EQ(fit_joint_frf(ch, o).error().code, ErrorCode::kInvalidArgument);  // no mode
  o.modes = {{-1.0, 0.02}};
  EXPECT_EQ(fit_joint_frf(ch, o).error().code, ErrorCode::kInvalidArgument);
  o.modes = {{10.0, 0.02}};
  EXPECT_EQ(fit_joint_frf(std::span<const JointFrfChannel>{}, o).error().code, ErrorCode::kInvalidArgument);
  ch[0].noise_std.pop_back();
  EXPECT_EQ(fit_joint_frf(ch, o).error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace sdofid
