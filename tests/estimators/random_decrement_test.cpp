#include "sdofid/estimators/random_decrement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

// The level-crossing signature of displacement response is R(tau) a / sigma^2: it starts at
// the trigger level and follows exp(-zeta w tau) (cos w_d tau + zeta / sqrt(1 - zeta^2) sin w_d tau),
// half a sample late (the trigger is the first sample past the crossing).
TEST(RandomDecrement, LevelCrossingSignatureIsTheScaledCorrelation) {
  AmbientSimulation s;
  s.modes = {{5.0, 0.05, {1.0}}};
  s.samples = 400000;
  s.noise_relative = 0.0;
  const TimeRecord rec = simulate_ambient(s);
  RandomDecrementOptions o;
  o.signature_samples = 200;
  auto sig = random_decrement(rec.channels[0].values, s.sample_rate_hz, o);
  ASSERT_TRUE(sig);
  EXPECT_GT(sig->triggers, 5000u);
  EXPECT_EQ(sig->block_count, 32u);
  const double w = 2.0 * std::numbers::pi * 5.0, z = 0.05, wd = w * std::sqrt(1.0 - z * z);
  const double a = sig->level;
  EXPECT_NEAR(a, std::sqrt(2.0) * sig->record_std, 1e-12);
  EXPECT_NEAR(sig->values[0], a, 0.05 * a);  // samples just past the crossing
  for (std::size_t j = 10; j < 200; j += 10) {
    const double t = sig->time_s[j] + 0.5 / s.sample_rate_hz;
    const double r = std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
    EXPECT_NEAR(sig->values[j] / a, r, 0.05) << t;
  }
}

TEST(RandomDecrement, BlocksResampleToTheSignature) {
  AmbientSimulation s;
  s.samples = 20000;
  const TimeRecord rec = simulate_ambient(s);
  RandomDecrementOptions o;
  o.signature_samples = 50;
  o.blocks = 8;
  o.trigger = RdTrigger::kZeroUpCrossing;
  auto sig = random_decrement(rec.channels[0].values, s.sample_rate_hz, o);
  ASSERT_TRUE(sig);
  EXPECT_EQ(sig->level, 0.0);
  const std::size_t all[] = {0, 1, 2, 3, 4, 5, 6, 7};
  const auto v = resampled_signature(*sig, all);
  for (std::size_t j = 0; j < v.size(); ++j) EXPECT_DOUBLE_EQ(v[j], sig->values[j]);
  // Zero up-crossing: the signature starts at zero and rises.
  EXPECT_LT(std::abs(sig->values[0]), 0.2 * sig->record_std);
  EXPECT_GT(sig->values[2], sig->values[0]);
}

TEST(RandomDecrement, RefusesTooShortRecords) {
  const std::vector<double> x(10, 1.0);
  RandomDecrementOptions o;
  o.signature_samples = 8;
  EXPECT_FALSE(random_decrement(x, 100.0, o));
  o.signature_samples = 0;
  EXPECT_FALSE(random_decrement(x, 100.0, o));
}

}  // namespace
}  // namespace sdofid
