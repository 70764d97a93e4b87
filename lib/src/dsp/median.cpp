#include "dsp/median.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace sdofid::detail {

double median(std::span<const double> v) {
  const std::size_t n = v.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t mid = n / 2;
  constexpr std::size_t kSample = 1024;
  if (n >= 8 * kSample) {
    const std::size_t stride = n / kSample;
    std::vector<double> sample;
    sample.reserve(n / stride + 1);
    for (std::size_t i = stride / 2; i < n; i += stride) sample.push_back(v[i]);
    std::sort(sample.begin(), sample.end());
    // The median's rank in the sample has a std of about sqrt(m) / 2: +-2 sqrt(m) is 4 std.
    const std::size_t m = sample.size();
    const auto half = static_cast<std::size_t>(2.0 * std::sqrt(static_cast<double>(m)));
    const double lo = sample[m / 2 - half];
    const double hi = sample[std::min(m - 1, m / 2 + half)];
    const auto inside = std::make_unique_for_overwrite<double[]>(n);
    std::size_t below = 0, count = 0;
    for (const double x : v) {  // branch-free: the comparisons are unpredictable on noise
      below += static_cast<std::size_t>(x < lo);
      inside[count] = x;
      count += static_cast<std::size_t>((x >= lo) & (x <= hi));  // &, not &&: no branch
    }
    if (below <= mid && mid < below + count) {
      double* const k = inside.get() + (mid - below);
      std::nth_element(inside.get(), k, inside.get() + count);
      return *k;
    }
  }
  std::vector<double> all(v.begin(), v.end());
  const auto k = all.begin() + static_cast<std::ptrdiff_t>(mid);
  std::nth_element(all.begin(), k, all.end());
  return *k;
}

}  // namespace sdofid::detail
