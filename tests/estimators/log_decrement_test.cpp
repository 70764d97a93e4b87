#include "sdofid/estimators/log_decrement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

std::vector<Peak> peaks_of(double fd, double zeta, int cycles, double amplitude_exponent = 1.0) {
  // Exact maxima of A e^{-zeta w_n t} cos(w_d t) would sit slightly before t = k / f_d; the
  // decrement only needs their ratio one period apart, which is exp(-zeta w_n T_d) exactly.
  const double wn = kTwoPi * fd / std::sqrt(1 - zeta * zeta);
  std::vector<Peak> p;
  for (int k = 0; k < cycles; ++k) {
    const double t = k / fd;
    p.push_back({static_cast<std::size_t>(k), t, std::pow(std::exp(-zeta * wn * t), amplitude_exponent)});
  }
  return p;
}

TEST(LogDecrement, ExactOnNoiseFreePeaks) {
  for (double z : {1e-4, 0.01, 0.1, 0.3}) {
    const auto peaks = peaks_of(12.0, z, 8);
    auto r = log_decrement(peaks);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_NEAR(r->damping_ratio_n_cycles / z - 1, 0.0, 1e-12);
    EXPECT_NEAR(r->damping_ratio_regression / z - 1, 0.0, 1e-12);
    EXPECT_NEAR(r->delta_n_cycles, log_decrement_from_damping_ratio(z), 1e-12);
    EXPECT_NEAR(r->damped_frequency_hz, 12.0, 1e-9);
    EXPECT_NEAR(r->natural_frequency_hz, 12.0 / std::sqrt(1 - z * z), 1e-9);
    EXPECT_EQ(r->cycles, 7u);
    for (double zk : r->cycle_damping_ratio) EXPECT_NEAR(zk / z, 1.0, 1e-10);
    ASSERT_FALSE(r->table_damping_ratio.empty());
    for (double zk : r->table_damping_ratio) EXPECT_NEAR(zk / z, 1.0, 1e-10);
  }
}

TEST(LogDecrement, AmplitudeDependentDampingShowsInTheTable) {
  // Coulomb-like: the envelope falls linearly, so the decrement grows as the amplitude falls.
  std::vector<Peak> p;
  for (int k = 0; k < 15; ++k) p.push_back({0, k * 0.1, 1.0 - 0.06 * k});
  auto r = log_decrement(p);
  ASSERT_TRUE(r);
  ASSERT_GE(r->table_damping_ratio.size(), 3u);
  EXPECT_LT(r->table_damping_ratio.front(), 0.5 * r->table_damping_ratio.back());
  EXPECT_GT(r->table_amplitude.front(), r->table_amplitude.back());
}

TEST(LogDecrement, RefusesTooFewOrGrowingPeaks) {
  EXPECT_FALSE(log_decrement(peaks_of(5.0, 0.01, 2)));
  std::vector<Peak> growing;
  for (int k = 0; k < 6; ++k) growing.push_back({0, k * 0.2, 1.0 + 0.1 * k});
  auto r = log_decrement(growing);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotIdentifiable);
}

TEST(LogDecrement, StopsAtAMissingCycle) {
  auto p = peaks_of(10.0, 0.01, 10);
  p.erase(p.begin() + 6);  // cycle 6 lost in noise
  auto r = log_decrement(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->peak_value.size(), 6u);
  EXPECT_NEAR(r->damped_frequency_hz, 10.0, 1e-9);
}

}  // namespace
}  // namespace sdofid
