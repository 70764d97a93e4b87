// The modes of a fitted decay (issue 21, item 6).
#include "pipeline/modes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdofid::detail {

double mode_amplitude(const ModeFit& m) noexcept {
  const double wn = kTwoPi * m.natural_frequency_hz, z = m.damping_ratio;
  if (!(z < 1.0)) return std::abs(m.initial_displacement) + std::abs(m.initial_velocity) / wn;
  const double wd = wn * std::sqrt(1.0 - z * z);
  return std::hypot(m.initial_displacement, (m.initial_velocity + z * wn * m.initial_displacement) / wd);
}

double relative_error(const Estimate& e) noexcept {
  const double r = std::hypot(e.natural_frequency_hz_std / e.natural_frequency_hz,
                              e.damping_ratio_std / e.damping_ratio);
  return std::isfinite(r) ? r : std::numeric_limits<double>::infinity();
}

double sigmas_apart(double a, double sa, double b, double sb) noexcept {
  const double s = std::hypot(sa, sb);
  if (!(std::isfinite(s) && s > 0.0)) return 0.0;
  const double d = std::abs(a - b) / s;
  return std::isnan(d) ? 0.0 : d;
}

double sigmas_apart(const Estimate& a, const Estimate& b) noexcept {
  return std::max(sigmas_apart(a.natural_frequency_hz, a.natural_frequency_hz_std, b.natural_frequency_hz,
                               b.natural_frequency_hz_std),
                  sigmas_apart(a.damping_ratio, a.damping_ratio_std, b.damping_ratio, b.damping_ratio_std));
}

ModeEstimate mode_of(const Estimate& e) {
  ModeEstimate m;
  m.natural_frequency_hz = e.natural_frequency_hz;
  m.natural_frequency_hz_std = e.natural_frequency_hz_std;
  m.damping_ratio = e.damping_ratio;
  m.damping_ratio_std = e.damping_ratio_std;
  return m;
}

Estimate mode_fit_estimate(const ModeFit& m, std::string method) {
  Estimate e;
  e.method = std::move(method);
  e.natural_frequency_hz = m.natural_frequency_hz;
  e.natural_frequency_hz_std = m.natural_frequency_hz_std;
  e.damping_ratio = m.damping_ratio;
  e.damping_ratio_std = m.damping_ratio_std;
  e.damped_frequency_hz = damped_frequency_hz(e.natural_frequency_hz, e.damping_ratio);
  return e;
}

double number_of(const Estimate& e, std::string_view name) noexcept {
  for (const auto& [k, v] : e.numbers) {
    if (k == name) return v;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void sort_by_frequency(std::vector<ModeEstimate>& modes) {
  std::stable_sort(modes.begin(), modes.end(), [](const ModeEstimate& a, const ModeEstimate& b) {
    return a.natural_frequency_hz < b.natural_frequency_hz;
  });
}

bool same_mode_frequency(double a_hz, double b_hz) noexcept {
  constexpr double kSameModeRelative = 0.05;
  return std::abs(a_hz - b_hz) <= kSameModeRelative * std::min(a_hz, b_hz);
}

std::vector<ModeEstimate> decay_fit_modes(const DecayFitResult& fit) {
  std::vector<ModeEstimate> out;
  auto add = [&](const ModeFit& m) {
    ModeEstimate e;
    e.natural_frequency_hz = m.natural_frequency_hz;
    e.natural_frequency_hz_std = m.natural_frequency_hz_std;
    e.damping_ratio = m.damping_ratio;
    e.damping_ratio_std = m.damping_ratio_std;
    e.amplitude = {mode_amplitude(m)};
    out.push_back(std::move(e));
  };
  add(fit.mode);
  for (const auto& m : fit.extra_modes) add(m);
  sort_by_frequency(out);
  return out;
}

}  // namespace sdofid::detail
