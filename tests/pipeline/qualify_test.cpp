// The status rules (qualify), the residual noise model, and records with several hits: known
// truth from seeded simulations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sdofid/estimators/noise_model.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/hits.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

std::vector<double> ar1(std::size_t n, double phi, double sd, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, sd * std::sqrt(1.0 - phi * phi));
  std::vector<double> e(n);
  double prev = 0.0;
  for (double& v : e) prev = v = phi * prev + g(rng);
  return e;
}

TEST(NoiseModel, WhiteNoiseStaysWhite) {
  const ArNoiseModel m = fit_ar_noise(ar1(4000, 0.0, 1.0, 3));
  EXPECT_TRUE(m.coefficients.empty());
  EXPECT_DOUBLE_EQ(ar_spectrum_ratio(m, 10.0, 1000.0), 1.0);
}

TEST(NoiseModel, Ar1CoefficientAndSpectrum) {
  for (const double phi : {0.5, 0.9, 0.95}) {
    const ArNoiseModel m = fit_ar_noise(ar1(20000, phi, 1.0, 7));
    ASSERT_FALSE(m.coefficients.empty()) << phi;
    EXPECT_NEAR(m.coefficients[0], phi, 0.03) << phi;
    // S(w) / var = (1 - phi^2) / |1 - phi e^{-iw}|^2 at w = 2 pi 25 / 500.
    const double w = 2.0 * std::acos(-1.0) * 25.0 / 500.0;
    const double truth = (1 - phi * phi) / (1 - 2 * phi * std::cos(w) + phi * phi);
    EXPECT_NEAR(ar_spectrum_ratio(m, 25.0, 500.0) / truth, 1.0, 0.15) << phi;
  }
}

TEST(Qualify, DampingAtZeroAndZeroStdAreSuspect) {
  Identification id;
  id.kind = "free_decay";
  id.fit.converged = true;
  id.recommended.natural_frequency_hz = 10.0;
  id.recommended.natural_frequency_hz_std = 0.0;
  id.recommended.damping_ratio = 1e-8;
  id.recommended.damping_ratio_std = 6e-13;
  qualify(id);
  EXPECT_EQ(id.status, Status::kSuspect);
  EXPECT_NE(std::find(id.suspicions.begin(), id.suspicions.end(), Suspicion::kDampingAtBound),
            id.suspicions.end());
  EXPECT_NE(std::find(id.suspicions.begin(), id.suspicions.end(), Suspicion::kStdZero),
            id.suspicions.end());
  qualify(id);  // idempotent
  EXPECT_EQ(id.suspicions.size(), 2u);
}

// The linear decay of issue 22 item 6 (f_n 9.5 Hz, zeta 0.03, fs 1000 Hz, 5000 samples, 1 %
// white noise): ok, on several seeds.
TEST(Qualify, PlainLinearDecayIsOk) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    DecaySimulation s;
    s.natural_frequency_hz = 9.5;
    s.damping_ratio = 0.03;
    s.sample_rate_hz = 1000.0;
    s.samples = 5000;
    s.noise_std = 0.01;
    s.seed = seed;
    auto id = identify_free_decay(simulate_free_decay(s), 0);
    ASSERT_TRUE(id) << id.error().message;
    EXPECT_EQ(id->status, Status::kOk) << "seed " << seed;
    EXPECT_EQ(id->damping_model, DampingModel::kViscous);
  }
}

// AR(1) noise with phi 0.9: the time fit's std grows by sqrt(S(f_d) / sigma^2) and the truth
// stays within 3 of them.
TEST(Qualify, ColouredNoiseWidensTheStd) {
  DecaySimulation s;
  s.natural_frequency_hz = 20.0;
  s.damping_ratio = 0.03;
  s.sample_rate_hz = 400.0;
  s.samples = 2000;
  TimeRecord rec = simulate_free_decay(s);
  const std::vector<double> e = ar1(rec.size(), 0.9, 0.03, 11);
  for (std::size_t i = 0; i < rec.size(); ++i) rec.channels[0].values[i] += e[i];
  auto id = identify_free_decay(rec, 0);
  ASSERT_TRUE(id);
  double ratio = 0.0;
  for (const auto& [name, v] : id->recommended.numbers)
    if (name == "noise_spectrum_ratio") ratio = v;
  // (1 - phi^2) / (1 - 2 phi cos w + phi^2) at w = 2 pi 20 / 400: 1.94
  EXPECT_NEAR(ratio, 1.94, 0.3);
  EXPECT_LT(std::abs(id->recommended.damping_ratio - 0.03), 3.0 * id->recommended.damping_ratio_std);
  EXPECT_LT(std::abs(id->recommended.natural_frequency_hz - 20.0),
            3.0 * id->recommended.natural_frequency_hz_std);
}

// Four hits of one oscillator in quiet noise: four hits found, the pooled estimate on the truth.
TEST(Hits, FourHitsArePooled) {
  DecaySimulation s;
  s.natural_frequency_hz = 25.0;
  s.damping_ratio = 0.04;
  s.sample_rate_hz = 500.0;
  s.samples = 1500;
  s.pretrigger_samples = 100;
  TimeRecord rec;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.01);
  for (int h = 0; h < 4; ++h) {
    s.amplitude = 0.5 + 0.15 * h;
    s.seed = static_cast<std::uint64_t>(h + 1);
    const TimeRecord one = simulate_free_decay(s);
    if (rec.channels.empty()) rec.channels.push_back(one.channels[0]), rec.channels[0].values.clear();
    for (double v : one.channels[0].values) rec.channels[0].values.push_back(v + g(rng));
  }
  for (std::size_t i = 0; i < rec.channels[0].values.size(); ++i)
    rec.time_s.push_back(static_cast<double>(i) / s.sample_rate_hz);
  rec.sample_rate_hz = s.sample_rate_hz;
  const auto segs = find_hits(rec.channels[0].values, rec.sample_rate_hz);
  EXPECT_EQ(segs.size(), 4u);
  auto id = identify_decay_record(rec, 0);
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_EQ(id->hits.size(), 4u);
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 25.0, 0.05);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.04, 0.004);
  IdentifyOptions o;
  o.hit = 2;
  auto second = identify_decay_record(rec, 0, o);
  ASSERT_TRUE(second);
  EXPECT_TRUE(second->hits.empty());
  EXPECT_NEAR(second->window_start_s, 3.4, 0.05);  // the second release
}

}  // namespace
}  // namespace sdofid
