#include "sdofid/estimators/log_decrement.hpp"

#include <algorithm>
#include <cmath>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

struct Line {
  double intercept = 0.0, slope = 0.0, slope_std = 0.0, residual_rms = 0.0;
};

// Least squares y = a + b k over k = 0..n-1.
Line fit_line(std::span<const double> y) {
  Line l;
  const auto n = static_cast<double>(y.size());
  if (y.size() < 2) return l;
  const double kbar = 0.5 * (n - 1.0);
  double ybar = 0.0;
  for (double v : y) ybar += v;
  ybar /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double dk = static_cast<double>(k) - kbar;
    sxx += dk * dk;
    sxy += dk * (y[k] - ybar);
  }
  l.slope = sxy / sxx;
  l.intercept = ybar - l.slope * kbar;
  double rss = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double r = y[k] - l.intercept - l.slope * static_cast<double>(k);
    rss += r * r;
  }
  l.residual_rms = std::sqrt(rss / n);
  l.slope_std = y.size() > 2 ? std::sqrt(rss / (n - 2.0) / sxx) : 0.0;
  return l;
}

// d zeta / d delta of the exact relation zeta = delta / sqrt(4 pi^2 + delta^2).
double dzeta_ddelta(double delta) {
  const double s = kTwoPi * kTwoPi + delta * delta;
  return kTwoPi * kTwoPi / (s * std::sqrt(s));
}

}  // namespace

Expected<LogDecrementResult> log_decrement(std::span<const Peak> peaks) {
  std::vector<const Peak*> pos, neg;
  for (const Peak& p : peaks) (p.value > 0 ? pos : neg).push_back(&p);
  const auto& use = pos.size() >= neg.size() ? pos : neg;
  if (use.size() < 3) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few cycles for a logarithmic decrement (" + std::to_string(use.size()) +
                          " peaks of one sign, need 3)");
  }
  LogDecrementResult r;
  // Successive peaks must be one cycle apart: stop at the first interval that is not (a cycle
  // lost in noise would otherwise be counted as one).
  std::vector<double> intervals;
  for (std::size_t k = 0; k + 1 < use.size() && k < 8; ++k) {
    intervals.push_back(use[k + 1]->time_s - use[k]->time_s);
  }
  std::nth_element(intervals.begin(), intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2),
                   intervals.end());
  const double period = intervals[intervals.size() / 2];
  for (std::size_t k = 0; k < use.size(); ++k) {
    if (k > 0) {
      const double dt = use[k]->time_s - use[k - 1]->time_s;
      if (dt < 0.7 * period || dt > 1.3 * period) break;
    }
    r.peak_time_s.push_back(use[k]->time_s);
    r.peak_value.push_back(std::abs(use[k]->value));
  }
  if (r.peak_value.size() < 3) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few regular cycles for a logarithmic decrement");
  }
  const std::size_t m = r.peak_value.size();
  std::vector<double> logs(m);
  for (std::size_t k = 0; k < m; ++k) logs[k] = std::log(r.peak_value[k]);

  for (std::size_t k = 0; k + 1 < m; ++k) {
    const double d = logs[k] - logs[k + 1];
    r.cycle_delta.push_back(d);
    r.cycle_damping_ratio.push_back(damping_ratio_from_log_decrement(d));
    r.cycle_amplitude.push_back(std::sqrt(r.peak_value[k] * r.peak_value[k + 1]));
    r.cycle_period_s.push_back(r.peak_time_s[k + 1] - r.peak_time_s[k]);
  }
  r.cycles = m - 1;
  r.delta_n_cycles = (logs.front() - logs.back()) / static_cast<double>(r.cycles);
  r.damping_ratio_n_cycles = damping_ratio_from_log_decrement(r.delta_n_cycles);

  const Line l = fit_line(logs);
  r.delta_regression = -l.slope;
  r.delta_regression_std = l.slope_std;
  r.log_residual_rms = l.residual_rms;
  r.damping_ratio_regression = damping_ratio_from_log_decrement(r.delta_regression);
  r.damping_ratio_regression_std = dzeta_ddelta(r.delta_regression) * r.delta_regression_std;
  if (!(r.delta_regression > 0.0)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the peaks do not decay (log decrement " + std::to_string(r.delta_regression) +
                          "): not a free decay");
  }

  const Line tl = fit_line(r.peak_time_s);
  r.damped_frequency_hz = 1.0 / tl.slope;
  r.damped_frequency_hz_std = tl.slope_std / (tl.slope * tl.slope);
  const double z = r.damping_ratio_regression;
  r.natural_frequency_hz = r.damped_frequency_hz / std::sqrt(1.0 - z * z);

  // zeta against amplitude: up to 5 classes of consecutive peaks, at least 3 peaks each.
  const std::size_t classes = std::min<std::size_t>(5, m / 3);
  for (std::size_t c = 0; c < classes; ++c) {
    const std::size_t lo = c * m / classes, hi = (c + 1) * m / classes;  // [lo, hi)
    const std::span<const double> seg(logs.data() + lo, hi - lo);
    const Line cl = fit_line(seg);
    const double d = -cl.slope;
    double amp = 0.0;
    for (double v : seg) amp += v;
    r.table_amplitude.push_back(std::exp(amp / static_cast<double>(seg.size())));
    r.table_damping_ratio.push_back(damping_ratio_from_log_decrement(d));
    r.table_damping_ratio_std.push_back(dzeta_ddelta(d) * cl.slope_std);
    r.table_period_s.push_back((r.peak_time_s[hi - 1] - r.peak_time_s[lo]) /
                               static_cast<double>(hi - 1 - lo));
  }
  return r;
}

}  // namespace sdofid
