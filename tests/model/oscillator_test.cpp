#include "sdofid/model/oscillator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <tuple>

namespace sdofid {
namespace {

TEST(Oscillator, LogDecrementRoundTrip) {
  for (double z : {1e-4, 0.01, 0.1, 0.5, 0.9}) {
    EXPECT_NEAR(damping_ratio_from_log_decrement(log_decrement_from_damping_ratio(z)), z, 1e-14);
  }
  // THEORY.md section 3: delta / 2pi overestimates zeta by 0.5 % at zeta = 0.1.
  const double delta = log_decrement_from_damping_ratio(0.1);
  EXPECT_NEAR(delta / kTwoPi / 0.1 - 1.0, 0.005, 2e-4);
}

TEST(Oscillator, FreeResponseMatchesClosedForms) {
  const double fn = 3.0, wn = kTwoPi * fn, d0 = 0.7, v0 = -2.0;
  for (double t : {0.0, 0.01, 0.2, 1.3}) {
    // Under-damped, eq. 60.
    const double z = 0.1, wd = wn * std::sqrt(1 - z * z);
    const double under =
        std::exp(-z * wn * t) * (d0 * std::cos(wd * t) + (v0 + z * wn * d0) / wd * std::sin(wd * t));
    EXPECT_NEAR(free_response(t, fn, z, d0, v0), under, 1e-12);
    // Critically damped, eq. 45.
    const double crit = d0 * std::exp(-wn * t) + (v0 + wn * d0) * t * std::exp(-wn * t);
    EXPECT_NEAR(free_response(t, fn, 1.0, d0, v0), crit, 1e-12);
    // Over-damped, eq. 64.
    const double zo = 2.5, wb = wn * std::sqrt(zo * zo - 1);
    const double over = std::exp(-zo * wn * t) *
                        (d0 * std::cosh(wb * t) + (v0 + zo * wn * d0) / wb * std::sinh(wb * t));
    EXPECT_NEAR(free_response(t, fn, zo, d0, v0), over, 1e-12);
  }
}

TEST(Oscillator, BasisDerivativesMatchFiniteDifferences) {
  for (double z : {0.001, 0.3, 0.999999, 1.0, 1.000001, 3.0}) {
    for (double t : {0.0, 0.003, 0.05, 0.4, 2.0}) {
      const double wn = 20.0;
      const FreeBasis b = free_basis(t, wn, z);
      const double hw = 1e-6 * wn, hz = 1e-7;
      const FreeBasis bwp = free_basis(t, wn + hw, z), bwm = free_basis(t, wn - hw, z);
      const FreeBasis bzp = free_basis(t, wn, z + hz), bzm = free_basis(t, wn, z - hz);
      const double scale = 1e-6 + std::abs(b.ec) + std::abs(b.es) * wn;
      EXPECT_NEAR(b.dec_dwn, (bwp.ec - bwm.ec) / (2 * hw), 1e-5 * scale) << z << " " << t;
      EXPECT_NEAR(b.des_dwn, (bwp.es - bwm.es) / (2 * hw), 1e-5 * scale) << z << " " << t;
      EXPECT_NEAR(b.dec_dzeta, (bzp.ec - bzm.ec) / (2 * hz), 1e-5 * scale * wn) << z << " " << t;
      EXPECT_NEAR(b.des_dzeta, (bzp.es - bzm.es) / (2 * hz), 1e-5 * scale * wn) << z << " " << t;
    }
  }
}

TEST(Oscillator, FrfShapesAtResonance) {
  const double z = 0.05;
  // THEORY.md section 4: receptance and X/Z have Re H = 0 and phase -90 deg at Omega = 1.
  EXPECT_NEAR(frf_shape(FrfModel::kReceptance, 1.0, z).real(), 0.0, 1e-15);
  EXPECT_NEAR(std::arg(frf_shape(FrfModel::kReceptance, 1.0, z)), -kTwoPi / 4, 1e-12);
  EXPECT_NEAR(frf_shape(FrfModel::kBaseRelative, 1.0, z).real(), 0.0, 1e-15);
  // Mobility is real and equal to 1 / (2 zeta) there.
  EXPECT_NEAR(frf_shape(FrfModel::kMobility, 1.0, z).imag(), 0.0, 1e-15);
  EXPECT_NEAR(frf_shape(FrfModel::kMobility, 1.0, z).real(), 1.0 / (2 * z), 1e-12);
  // |Tr| < 1 above Omega = sqrt(2), whatever zeta.
  for (double zz : {0.01, 0.3, 1.0}) {
    EXPECT_LT(std::abs(frf_shape(FrfModel::kTransmissibility, 1.5, zz)), 1.0);
  }
  EXPECT_EQ(parse_frf_model("base_relative"), FrfModel::kBaseRelative);
  EXPECT_EQ(parse_frf_model("Transmitted-Force"), FrfModel::kTransmittedForce);
  EXPECT_FALSE(parse_frf_model("bogus").has_value());
}

TEST(Oscillator, NumeratorPowerIsTheLowFrequencySlope) {
  // THEORY.md section 4: every shape tends to (i Omega)^p times a unit gain as Omega -> 0, so
  // |H| / Omega^p -> 1 there, and |H| grows by 10^p per decade.
  for (const auto m :
       {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance, FrfModel::kBaseRelative,
        FrfModel::kTransmissibility, FrfModel::kEccentricMass, FrfModel::kTransmittedForce,
        FrfModel::kSeismometer, FrfModel::kAccelerometer}) {
    SCOPED_TRACE(std::string(to_string(m)));
    const int p = numerator_power(m);
    for (double z : {0.01, 0.5, 2.0}) {
      const double lo = std::abs(frf_shape(m, 1e-5, z)), hi = std::abs(frf_shape(m, 1e-4, z));
      EXPECT_NEAR(lo / std::pow(1e-5, p), 1.0, 1e-6);
      EXPECT_NEAR(std::log10(hi / lo), p, 1e-6);
    }
  }
}

}  // namespace
}  // namespace sdofid

// The standard errors of k and c (delta method, PhysicalParameters) against the scatter of k
// and c over a seeded Monte Carlo of independent normal f_n and zeta: within 3 % (20 000
// draws give the sample std to about 0.5 %; the first-order approximation errs by about
// (s_f / f_n)^2 here).
TEST(PhysicalParameters, StandardErrorsMatchTheScatterOfKAndC) {
  for (const auto& [f, sf, z, sz] : {std::tuple{12.0, 0.05, 0.02, 0.001},
                                     std::tuple{250.0, 2.0, 0.003, 0.0004},
                                     std::tuple{3.0, 0.01, 0.2, 0.02}}) {
    const double m = 1.7;
    const auto p = sdofid::physical_parameters(m, f, z, sf, sz);
    std::mt19937_64 rng(42);
    std::normal_distribution<double> nf(f, sf), nz(z, sz);
    double sk = 0, sk2 = 0, sc = 0, sc2 = 0;
    constexpr int kDraws = 20000;
    for (int i = 0; i < kDraws; ++i) {
      const auto q = sdofid::physical_parameters(m, nf(rng), nz(rng));
      sk += q.stiffness_n_per_m, sk2 += q.stiffness_n_per_m * q.stiffness_n_per_m;
      sc += q.damping_n_s_per_m, sc2 += q.damping_n_s_per_m * q.damping_n_s_per_m;
    }
    const double std_k = std::sqrt(sk2 / kDraws - (sk / kDraws) * (sk / kDraws));
    const double std_c = std::sqrt(sc2 / kDraws - (sc / kDraws) * (sc / kDraws));
    EXPECT_NEAR(p.stiffness_std_n_per_m / std_k, 1.0, 0.03) << f;
    EXPECT_NEAR(p.damping_std_n_s_per_m / std_c, 1.0, 0.03) << f;
  }
  EXPECT_TRUE(std::isnan(sdofid::physical_parameters(1.0, 10.0, 0.01, NAN, 0.001).stiffness_std_n_per_m));
  EXPECT_TRUE(std::isnan(sdofid::physical_parameters(1.0, 10.0, 0.01).damping_std_n_s_per_m));
}
