// Tests of peak picking and the half-power bandwidth (THEORY.md section 5, eq. 105, Table 1).
#include "sdofid/estimators/half_power.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

namespace sdofid {
namespace {

constexpr FrfModel kAllModels[] = {
    FrfModel::kReceptance,       FrfModel::kMobility,         FrfModel::kAccelerance,
    FrfModel::kBaseRelative,     FrfModel::kTransmissibility, FrfModel::kEccentricMass,
    FrfModel::kTransmittedForce, FrfModel::kSeismometer,      FrfModel::kAccelerometer,
};

struct Lines {
  std::vector<double> f, mag;
};

// |gain shape(f / fn)| on f = start, start + df, ... < stop.
Lines make_lines(FrfModel model, double fn, double zeta, double start, double stop, double df,
                 double gain = 3.7) {
  Lines l;
  for (int i = 0;; ++i) {
    const double f = start + df * i;
    if (f >= stop) break;
    l.f.push_back(f);
    l.mag.push_back(gain * std::abs(frf_shape(model, f / fn, zeta)));
  }
  return l;
}

// The largest |shape| by a dense scan and golden-section refinement, independent of the code.
double brute_force_peak(FrfModel model, double zeta) {
  double best = 0.0, best_w = 0.0;
  for (double w = 0.05; w < 5.0; w += 1e-4) {
    const double m = std::abs(frf_shape(model, w, zeta));
    if (m > best) {
      best = m;
      best_w = w;
    }
  }
  double a = best_w - 1e-4, b = best_w + 1e-4;
  for (int i = 0; i < 200; ++i) {
    const double c = a + (b - a) * 0.382, d = a + (b - a) * 0.618;
    if (std::abs(frf_shape(model, c, zeta)) > std::abs(frf_shape(model, d, zeta))) {
      b = d;
    } else {
      a = c;
    }
  }
  return 0.5 * (a + b);
}

TEST(HalfPower, PeakRatioMatchesTheTableAndABruteForceSearch) {
  for (FrfModel m : kAllModels) {
    for (double z : {0.01, 0.05, 0.1, 0.2, 0.3}) {
      if (m == FrfModel::kTransmittedForce && z > 0.2) continue;  // no interior peak beyond
      EXPECT_NEAR(peak_frequency_ratio(m, z), brute_force_peak(m, z), 1e-7)
          << to_string(m) << " " << z;
      EXPECT_NEAR(peak_magnitude(m, z), std::abs(frf_shape(m, brute_force_peak(m, z), z)),
                  1e-9 * peak_magnitude(m, z))
          << to_string(m) << " " << z;
    }
  }
  // The table's forms (THEORY.md section 5).
  const double z = 0.15;
  EXPECT_DOUBLE_EQ(peak_frequency_ratio(FrfModel::kReceptance, z), std::sqrt(1 - 2 * z * z));
  EXPECT_DOUBLE_EQ(peak_frequency_ratio(FrfModel::kMobility, z), 1.0);
  EXPECT_DOUBLE_EQ(peak_frequency_ratio(FrfModel::kAccelerance, z), 1 / std::sqrt(1 - 2 * z * z));
  EXPECT_NEAR(peak_frequency_ratio(FrfModel::kTransmissibility, z),
              std::sqrt(std::sqrt(1 + 8 * z * z) - 1) / (2 * z), 1e-15);
  EXPECT_DOUBLE_EQ(peak_magnitude(FrfModel::kReceptance, z), 1 / (2 * z * std::sqrt(1 - z * z)));
  EXPECT_DOUBLE_EQ(peak_magnitude(FrfModel::kMobility, z), 1 / (2 * z));
  // 1/D has no interior peak for zeta >= 1/sqrt(2).
  EXPECT_TRUE(std::isnan(peak_frequency_ratio(FrfModel::kReceptance, 0.75)));
}

TEST(HalfPower, ClosedFormBandsMatchTheNumericalOnes) {
  for (FrfModel m : kAllModels) {
    for (double z : {1e-4, 1e-3, 0.01, 0.1, 0.2, 0.3, 0.38}) {
      const double closed = half_power_band_squared(m, z);
      const double numeric = half_power_band_squared_numeric(m, z);
      if (std::isnan(numeric)) {
        EXPECT_TRUE(std::isnan(closed)) << to_string(m) << " " << z;
        continue;
      }
      EXPECT_NEAR(closed, numeric, 1e-9 * numeric) << to_string(m) << " " << z;
    }
  }
  // Table 1: Omega_2^2 - Omega_1^2 per shape.
  const double z = 0.1;
  EXPECT_NEAR(half_power_band_squared(FrfModel::kReceptance, z), 4 * z * std::sqrt(1 - z * z),
              1e-15);
  EXPECT_NEAR(half_power_band_squared(FrfModel::kMobility, z), 4 * z * std::sqrt(1 + z * z), 1e-15);
  EXPECT_NEAR(half_power_band_squared(FrfModel::kBaseRelative, z),
              4 * z * std::sqrt(1 - z * z) / (1 - 8 * z * z * (1 - z * z)), 1e-15);
  // No lower half-power point of 1/D above zeta = 0.3827; the transmitted force has none at 0.3.
  EXPECT_TRUE(std::isnan(half_power_band_squared(FrfModel::kReceptance, 0.39)));
  EXPECT_TRUE(std::isnan(half_power_band_squared(FrfModel::kTransmittedForce, 0.3)));
}

TEST(HalfPower, ExactInversionRoundTrips) {
  for (FrfModel m : kAllModels) {
    for (double z : {1e-4, 1e-3, 0.01, 0.1, 0.2, 0.3, 0.5}) {
      const double band = half_power_band_squared(m, z);
      if (std::isnan(band)) continue;
      const double w = peak_frequency_ratio(m, z);
      EXPECT_NEAR(damping_from_half_power_ratio(m, band / (w * w)), z, 1e-8 * z)
          << to_string(m) << " " << z;
    }
  }
  EXPECT_TRUE(std::isnan(damping_from_half_power_ratio(FrfModel::kReceptance, -1.0)));
  EXPECT_TRUE(std::isnan(damping_from_half_power_ratio(FrfModel::kReceptance, 100.0)));
}

// THEORY.md section 5: error of eq. 105 computed with the true f_n.
TEST(HalfPower, Equation105ErrorsAsTabulated) {
  struct Row {
    FrfModel model;
    double zeta, error;
  };
  const Row rows[] = {
      {FrfModel::kReceptance, 0.1, 0.010},       {FrfModel::kReceptance, 0.2, 0.047},
      {FrfModel::kMobility, 0.1, 0.0},           {FrfModel::kMobility, 0.2, 0.0},
      {FrfModel::kTransmissibility, 0.1, 0.010}, {FrfModel::kTransmissibility, 0.2, 0.034},
      {FrfModel::kBaseRelative, 0.1, 0.053},     {FrfModel::kAccelerance, 0.2, 0.26},
  };
  for (const Row& r : rows) {
    const double fn = 40.0;
    const Lines l = make_lines(r.model, fn, r.zeta, 1.0, 200.0, 0.01);
    auto hp = half_power(l.f, l.mag, {r.model, 3.0});
    ASSERT_TRUE(hp.has_value()) << to_string(r.model) << " " << hp.error().message;
    const double approx_true_fn = (hp->upper_hz - hp->lower_hz) / (2 * fn);
    EXPECT_NEAR(approx_true_fn / r.zeta - 1.0, r.error, r.error > 0.1 ? 0.006 : 0.0006)
        << to_string(r.model) << " " << r.zeta;
    // The exact inversion removes the error, also in f_n.
    EXPECT_NEAR(hp->damping_ratio_exact, r.zeta, 2e-6 * r.zeta) << to_string(r.model);
    EXPECT_NEAR(hp->natural_frequency_hz_exact, fn, 2e-6 * fn) << to_string(r.model);
  }
}

TEST(HalfPower, NoiseFreeDenseLinesEveryModel) {
  for (FrfModel m : kAllModels) {
    for (double z : {1e-4, 0.003, 0.05, 0.2}) {
      if (m == FrfModel::kTransmittedForce && z > 0.2) continue;
      const double fn = 123.4;
      const double df = 2 * z * fn / 25.3;  // ~25 lines in the half-power band
      const double half = std::min(0.8, 30 * z) * fn;
      const Lines l = make_lines(m, fn, z, fn - half, fn + 1.5 * half, df);
      auto hp = half_power(l.f, l.mag, {m, 3.0});
      ASSERT_TRUE(hp.has_value()) << to_string(m) << " " << z << ": " << hp.error().message;
      // Shapes Omega^p / D are interpolated exactly; the transmissibility forms nearly.
      const bool exact_shape = m != FrfModel::kTransmissibility && m != FrfModel::kTransmittedForce;
      const double tol = exact_shape ? 1e-7 : 3e-4;
      EXPECT_NEAR(hp->damping_ratio_exact, z, tol * z) << to_string(m) << " " << z;
      EXPECT_NEAR(hp->natural_frequency_hz_exact, fn, tol * z * fn) << to_string(m) << " " << z;
      EXPECT_NEAR(hp->peak.frequency_hz, fn * peak_frequency_ratio(m, z), tol * z * fn)
          << to_string(m);
      EXPECT_NEAR(hp->peak.magnitude, 3.7 * peak_magnitude(m, z), tol * hp->peak.magnitude)
          << to_string(m);
      EXPECT_TRUE(hp->resolved);
      EXPECT_NEAR(hp->band_lines, 25.3 * (hp->upper_hz - hp->lower_hz) / (2 * z * fn), 0.05);
      EXPECT_NEAR(static_cast<double>(hp->lines_in_band), hp->band_lines, 1.0);
      EXPECT_LT(hp->lower_hz, hp->peak.frequency_hz);
      EXPECT_GT(hp->upper_hz, hp->peak.frequency_hz);
    }
  }
}

TEST(HalfPower, PeakInterpolationIsExactForOmegaPowerShapesEvenWhenSparse) {
  // 1.3 lines per half-power band, arbitrary offset of the grid.
  for (FrfModel m : {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance}) {
    const double fn = 31.4, z = 0.012, df = 2 * z * fn / 1.3;
    const Lines l = make_lines(m, fn, z, 20.123, 45.0, df);
    const PeakPick p = pick_peak(l.f, l.mag, m, 0, l.f.size());
    ASSERT_TRUE(p.interior);
    EXPECT_NEAR(p.frequency_hz, fn * peak_frequency_ratio(m, z), 1e-9 * fn) << to_string(m);
    EXPECT_NEAR(p.magnitude, 3.7 * peak_magnitude(m, z), 1e-8 * p.magnitude) << to_string(m);
    auto hp = half_power(l.f, l.mag, {m, 3.0});
    ASSERT_TRUE(hp.has_value());
    EXPECT_FALSE(hp->resolved);
    EXPECT_NEAR(hp->band_lines, 1.3, 0.01);
    EXPECT_LT(hp->lower_hz, hp->peak.frequency_hz);
    EXPECT_GT(hp->upper_hz, hp->peak.frequency_hz);
    EXPECT_NEAR(hp->damping_ratio_exact, z, 1e-6 * z) << to_string(m);
  }
}

TEST(HalfPower, UnresolvedPeakStillBracketsThePeak) {
  // A peak far narrower than the lines: both neighbours are below half power.
  const double fn = 51.5, z = 5e-4;
  const Lines l = make_lines(FrfModel::kAccelerance, fn, z, 40.0, 70.0, 1.0);
  auto hp = half_power(l.f, l.mag, {FrfModel::kAccelerance, 3.0});
  ASSERT_TRUE(hp.has_value()) << hp.error().message;
  EXPECT_FALSE(hp->resolved);
  EXPECT_LT(hp->band_lines, 0.2);
  EXPECT_LT(hp->lower_hz, hp->peak.frequency_hz);
  EXPECT_GT(hp->upper_hz, hp->peak.frequency_hz);
  EXPECT_NEAR(hp->peak.frequency_hz, fn * peak_frequency_ratio(FrfModel::kAccelerance, z),
              1e-9 * fn);
  // Even so, the exact model-aware interpolation recovers the band of a noise-free FRF.
  EXPECT_NEAR(hp->damping_ratio_exact, z, 1e-4 * z);
}

TEST(HalfPower, NoisyPeakBiasIsSmall) {
  // A smooth sanity check with deterministic pseudo-noise of 1 % on |H|.
  const double fn = 10.0, z = 0.02;
  Lines l = make_lines(FrfModel::kReceptance, fn, z, 5.0, 15.0, 0.02);
  for (std::size_t i = 0; i < l.mag.size(); ++i) l.mag[i] *= 1.0 + 0.01 * std::sin(7.3 * i);
  auto hp = half_power(l.f, l.mag, {FrfModel::kReceptance, 3.0});
  ASSERT_TRUE(hp.has_value());
  EXPECT_NEAR(hp->damping_ratio_exact, z, 0.03 * z);
  EXPECT_NEAR(hp->natural_frequency_hz_exact, fn, 0.003 * fn);
}

TEST(HalfPower, Refusals) {
  // Monotone: the highest line is at an end.
  Lines l = make_lines(FrfModel::kReceptance, 100.0, 0.01, 1.0, 50.0, 0.5);
  auto hp = half_power(l.f, l.mag, {});
  ASSERT_FALSE(hp.has_value());
  EXPECT_EQ(hp.error().code, ErrorCode::kNotIdentifiable);
  // A peak whose band is cut by the range: no upper half-power point.
  l = make_lines(FrfModel::kReceptance, 10.0, 0.05, 5.0, 10.3, 0.05);
  hp = half_power(l.f, l.mag, {});
  ASSERT_FALSE(hp.has_value());
  EXPECT_NE(hp.error().message.find("above"), std::string::npos);
  // Too few lines.
  const std::vector<double> f{1, 2}, m{1, 2};
  EXPECT_FALSE(half_power(f, m, {}).has_value());
  // Mismatched spans.
  const std::vector<double> m3{1, 2, 3};
  EXPECT_EQ(half_power(f, m3, {}).error().code, ErrorCode::kInvalidArgument);
  // A sub-range [first, last) is honoured.
  l = make_lines(FrfModel::kReceptance, 10.0, 0.01, 5.0, 15.0, 0.01);
  hp = half_power(l.f, l.mag, {}, 0, 400);  // up to 9 Hz: the peak is outside
  EXPECT_FALSE(hp.has_value());
}

}  // namespace
}  // namespace sdofid
