// A seeded hammer test for the tests and benchmarks: a half-sine force pulse of duration tau
// after a pre-trigger, the SDOF response to it (THEORY.md section 1, m x'' + c x' + k x = f),
// with offsets and white noise on both channels.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sdofid/core/record.hpp"

namespace sdofid::testing {

enum class Measured { kDisplacement, kVelocity, kAcceleration };

struct ImpactTest {
  double fn = 50.0, zeta = 0.02, fs = 2048.0;
  std::size_t n = 4096;
  double hit_s = 0.1, pulse_s = 0.001, peak_n = 100.0, mass_kg = 1.0;
  Measured measured = Measured::kAcceleration;
  double force_noise = 0.05, force_offset = 0.3;
  double response_noise = 0.0;  ///< absolute std; 0: none
  double response_offset = 0.0;
  std::uint64_t seed = 1;
  std::string force_name = "force_N", response_name = "accel_ms2";
};

/// The displacement and velocity at t >= 0 after the pulse start, for unit mass: the Duhamel
/// integral over the pulse by the midpoint rule on 2000 steps, then the free response.
inline void impact_state(const ImpactTest& s, double t, double& x, double& v, double& f) {
  const double wn = 2.0 * std::numbers::pi * s.fn, sg = s.zeta * wn;
  const double wd = wn * std::sqrt(1.0 - s.zeta * s.zeta);
  const auto force = [&](double u) {
    return (u >= 0.0 && u <= s.pulse_s) ? s.peak_n * std::sin(std::numbers::pi * u / s.pulse_s) : 0.0;
  };
  f = force(t);
  const double upto = std::min(t, s.pulse_s);
  constexpr int kSteps = 2000;
  x = v = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double u = (k + 0.5) * upto / kSteps;
    const double d = t - u, fu = force(u) / s.mass_kg * upto / kSteps;
    const double e = std::exp(-sg * d);
    x += fu * e * std::sin(wd * d) / wd;
    v += fu * e * (std::cos(wd * d) - sg / wd * std::sin(wd * d));
  }
}

inline TimeRecord simulate_impact(const ImpactTest& s) {
  TimeRecord r;
  r.sample_rate_hz = s.fs;
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Channel fc{s.force_name, 2, {}, ""}, rc{s.response_name, 3, {}, ""};
  const double wn = 2.0 * std::numbers::pi * s.fn, sg = s.zeta * wn;
  const double wd = wn * std::sqrt(1.0 - s.zeta * s.zeta);
  double x1 = 0.0, v1 = 0.0, f1 = 0.0;  // the state at the end of the pulse
  impact_state(s, s.pulse_s, x1, v1, f1);
  for (std::size_t k = 0; k < s.n; ++k) {
    const double t = static_cast<double>(k) / s.fs;
    r.time_s.push_back(t);
    double x = 0.0, v = 0.0, f = 0.0;
    if (t >= s.hit_s && t - s.hit_s <= s.pulse_s) {
      impact_state(s, t - s.hit_s, x, v, f);
    } else if (t > s.hit_s) {
      // The free response from the state at the pulse's end (THEORY.md section 2, eq. 60).
      const double d = t - s.hit_s - s.pulse_s, e = std::exp(-sg * d);
      const double b = (v1 + sg * x1) / wd, c = std::cos(wd * d), sn = std::sin(wd * d);
      x = e * (x1 * c + b * sn);
      v = e * (-sg * (x1 * c + b * sn) + wd * (-x1 * sn + b * c));
    }
    const double a = f / s.mass_kg - 2.0 * s.zeta * wn * v - wn * wn * x;
    const double y = s.measured == Measured::kDisplacement ? x
                     : s.measured == Measured::kVelocity   ? v
                                                           : a;
    fc.values.push_back(s.force_offset + f + s.force_noise * g(rng));
    rc.values.push_back(s.response_offset + y + s.response_noise * g(rng));
  }
  r.channels = {std::move(fc), std::move(rc)};
  return r;
}

/// The initial envelope of the response after the pulse (for an SNR): |x| of the free decay.
inline double impact_envelope(const ImpactTest& s) {
  double x = 0.0, v = 0.0, f = 0.0;
  impact_state(s, s.pulse_s, x, v, f);
  const double wn = 2.0 * std::numbers::pi * s.fn, sg = s.zeta * wn;
  const double wd = wn * std::sqrt(1.0 - s.zeta * s.zeta);
  const double disp = std::hypot(x, (v + sg * x) / wd);
  const double m = s.measured == Measured::kDisplacement ? 0.0
                   : s.measured == Measured::kVelocity   ? 1.0
                                                         : 2.0;
  return disp * std::pow(wn, m);
}

}  // namespace sdofid::testing
