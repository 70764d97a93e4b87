// The private exact median (lib/src/dsp/median.hpp) against a full sort: noise, ties, sorted and
// periodic data (whose evenly spaced sample misses the median: the fallback), at sizes around
// the sampled path's threshold.
#include "../lib/src/dsp/median.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace sdofid {
namespace {

double sorted_median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(Median, EqualsTheMiddleOfTheSortedValues) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::exponential_distribution<double> expo(1.0);
  std::uniform_int_distribution<int> small(0, 4);
  for (const std::size_t n : {1u, 2u, 3u, 10u, 8191u, 8192u, 8193u, 65537u, 300001u}) {
    std::vector<std::vector<double>> cases(5, std::vector<double>(n));
    for (std::size_t i = 0; i < n; ++i) {
      cases[0][i] = normal(rng);
      cases[1][i] = expo(rng) * expo(rng);                      // heavy tail, like |X|^2
      cases[2][i] = small(rng);                                 // ties everywhere
      cases[3][i] = static_cast<double>(i);                     // sorted
      const std::size_t stride = std::max<std::size_t>(1, n / 1024);  // the sample's spacing
      cases[4][i] = i % stride == stride / 2 ? 1e6 + i : 1.0 * i;  // the sample sees only 1e6s
    }
    for (std::size_t c = 0; c < cases.size(); ++c) {
      EXPECT_EQ(detail::median(cases[c]), sorted_median(cases[c])) << n << " case " << c;
    }
  }
  EXPECT_TRUE(std::isnan(detail::median(std::vector<double>{})));
}

}  // namespace
}  // namespace sdofid
