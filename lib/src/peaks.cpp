#include "sdofid/peaks.hpp"

#include <cmath>

namespace sdofid {
namespace {

// Parabola through (k-1, k, k+1): sub-sample position and height of the extremum.
template <class Y>
Peak refine(std::span<const double> t, const Y& y, std::size_t k) {
  Peak p{k, t[k], y[k]};
  const double a = y[k - 1], b = y[k], c = y[k + 1];
  const double den = a - 2.0 * b + c;
  if (den == 0.0) return p;
  double off = 0.5 * (a - c) / den;
  if (off > 0.5) off = 0.5;
  if (off < -0.5) off = -0.5;
  p.value = b - 0.25 * (a - c) * off;
  p.time_s = t[k] + off * (off > 0 ? t[k + 1] - t[k] : t[k] - t[k - 1]);
  return p;
}

}  // namespace

std::vector<Peak> find_half_cycle_peaks(std::span<const double> time_s, std::span<const double> x,
                                        const PeakOptions& options) {
  std::vector<Peak> peaks;
  const std::size_t n = std::min(time_s.size(), x.size());
  if (n < 3) return peaks;
  // y views x less the baseline line (no copy of a long record).
  struct Shifted {
    std::span<const double> t, x;
    double base, slope;
    double operator[](std::size_t i) const { return x[i] - base - slope * (t[i] - t[0]); }
  } const y{time_s, x, options.baseline, options.baseline_slope_per_s};
  const double h = std::abs(options.hysteresis);

  int sign = 0;          // lobe we are in: +1, -1, or 0 before the first crossing of +-h
  std::size_t best = 0;  // extremum of the current lobe
  auto emit = [&](std::size_t k) {
    // Only interior samples that really are local extrema (a lobe cut by the record's ends is not).
    if (k == 0 || k + 1 >= n) return;
    const bool is_max = y[k] >= y[k - 1] && y[k] >= y[k + 1];
    const bool is_min = y[k] <= y[k - 1] && y[k] <= y[k + 1];
    if ((sign > 0 && is_max) || (sign < 0 && is_min)) peaks.push_back(refine(time_s, y, k));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double v = y[i];
    if (sign >= 0 && v < -h) {
      if (sign > 0) emit(best);
      sign = -1;
      best = i;
    } else if (sign <= 0 && v > h) {
      if (sign < 0) emit(best);
      sign = 1;
      best = i;
    } else if ((sign > 0 && v > y[best]) || (sign < 0 && v < y[best])) {
      best = i;
    }
  }
  // The last lobe counts only if the signal came back towards the baseline after its extremum.
  if (sign != 0 && best + 1 < n && std::abs(y[n - 1]) < 0.5 * std::abs(y[best])) emit(best);
  return peaks;
}

}  // namespace sdofid
