// Hammer pulses and the windows of impact testing (issue 21, item 2).
#include "sdofid/dsp/pulse.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dsp/median.hpp"

namespace sdofid {
namespace {

// A pulse's samples exceed this fraction of its height; outside it and its guard, a quiet
// record stays below it (a hammer's force noise is well under 1 % of the peak).
constexpr double kPulseLevel = 0.1;
// The longest hammer pulse: 5 % of the record, at most 20 ms (hammer tips give 0.1-10 ms).
constexpr double kMaxPulseRecordFraction = 0.05;
constexpr double kMaxPulseSeconds = 0.02;
// Samples of anti-alias filter ringing after a short pulse (the guard beyond the pulse).
constexpr std::size_t kFilterRingSamples = 8;
// A hit holds this fraction of the energy above the noise.
constexpr double kImpactEnergyFraction = 0.8;
// 1.4826 MAD = sigma for Gaussian noise.
constexpr double kMadToSigma = 1.4826;

std::size_t guard_of(const Pulse& p) { return (p.end - p.start) + kFilterRingSamples; }

}  // namespace

std::optional<Pulse> find_pulse(std::span<const double> x, double fs) {
  const std::size_t n = x.size();
  if (n < 16) return std::nullopt;
  Pulse p;
  p.baseline = detail::median(x);
  for (std::size_t i = 1; i < n; ++i) {
    if (std::abs(x[i] - p.baseline) > std::abs(x[p.peak] - p.baseline)) p.peak = i;
  }
  p.height = x[p.peak] - p.baseline;
  if (!(std::abs(p.height) > 0.0) || !std::isfinite(p.height)) return std::nullopt;
  const double level = kPulseLevel * std::abs(p.height);
  const auto inside = [&](std::size_t i) {
    const double d = (x[i] - p.baseline) * (p.height > 0 ? 1.0 : -1.0);
    return d > level;
  };
  p.start = p.peak;
  while (p.start > 0 && inside(p.start - 1)) --p.start;
  p.end = p.peak + 1;
  while (p.end < n && inside(p.end)) ++p.end;
  const double max_width = std::max(
      4.0, std::min(kMaxPulseRecordFraction * static_cast<double>(n), kMaxPulseSeconds * fs));
  if (static_cast<double>(p.end - p.start) > max_width) return std::nullopt;

  std::vector<double> dev(n);
  for (std::size_t i = 0; i < n; ++i) dev[i] = std::abs(x[i] - p.baseline);
  p.noise_std = kMadToSigma * detail::median(dev);
  const std::size_t lo = p.start > 2 ? p.start - 2 : 0;
  const std::size_t hi = std::min(n, p.end + guard_of(p));
  double in = 0.0, total = 0.0, out_max = 0.0;
  const double s2 = p.noise_std * p.noise_std;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = dev[i] * dev[i] - s2;
    total += e;
    if (i >= lo && i < hi) {
      in += e;
    } else {
      out_max = std::max(out_max, dev[i]);
    }
  }
  p.energy_fraction = total > 0.0 ? std::clamp(in / total, 0.0, 1.0) : 0.0;
  p.quiet = out_max <= level;
  return p;
}

bool is_impact_pulse(const Pulse& p) noexcept {
  return p.quiet && p.energy_fraction >= kImpactEnergyFraction;
}

std::vector<double> force_window(std::span<const double> x, const Pulse& p,
                                 const ForceWindowOptions& o) {
  const std::size_t n = x.size();
  std::vector<double> w(n, 0.0);
  const std::size_t post = o.post > 0 ? o.post : guard_of(p);
  const std::size_t lo = p.start > o.pre ? p.start - o.pre : 0;
  const std::size_t hi = std::min(n, p.end + post);
  for (std::size_t i = lo; i < hi; ++i) w[i] = x[i] - p.baseline;
  // Half-cosine tapers outside the kept part.
  for (std::size_t k = 1; k <= o.taper; ++k) {
    const double g =
        0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(o.taper + 1)));
    if (lo >= k) w[lo - k] = g * (x[lo - k] - p.baseline);
    if (hi + k - 1 < n) w[hi + k - 1] = g * (x[hi + k - 1] - p.baseline);
  }
  return w;
}

std::vector<double> exponential_window(std::size_t n, std::size_t origin, double rate_per_s,
                                       double fs) {
  std::vector<double> w(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = (static_cast<double>(k) - static_cast<double>(origin)) / fs;
    w[k] = std::exp(-rate_per_s * t);
  }
  return w;
}

WindowCorrected remove_window_damping(double f, double zeta, double rate) noexcept {
  const double wn = 2.0 * std::numbers::pi * f;
  const double sigma = zeta * wn - rate;
  const double wd = wn * std::sqrt(std::max(0.0, 1.0 - zeta * zeta));
  const double w = std::hypot(sigma, wd);
  return {w / (2.0 * std::numbers::pi), w > 0.0 ? sigma / w : 0.0};
}

}  // namespace sdofid
