// Peak picking and the half-power bandwidth (THEORY.md section 5, eq. 105 and Table 1).
#include "sdofid/estimators/half_power.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sdofid {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

enum class Family { kOverD, kMobility, kOmega2OverD, kNumeric };

Family family_of(FrfModel model) {
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer:
      return Family::kOverD;
    case FrfModel::kMobility:
      return Family::kMobility;
    case FrfModel::kAccelerance:
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer:
      return Family::kOmega2OverD;
    case FrfModel::kTransmissibility:
    case FrfModel::kTransmittedForce:
      return Family::kNumeric;
  }
  return Family::kNumeric;
}

double shape_power(FrfModel model, double w, double zeta) {
  return std::norm(frf_shape(model, w, zeta));
}

// The first interior maximum of |H(Omega)|^2: a log-spaced scan over [0.02, 50], then a
// golden-section search between the neighbours of the highest sample of that local maximum.
double numeric_peak_ratio(FrfModel model, double zeta) {
  constexpr int kSamples = 4000;
  const double lo = std::log(0.02), hi = std::log(50.0);
  auto omega = [&](int i) { return std::exp(lo + (hi - lo) * i / (kSamples - 1)); };
  double prev = shape_power(model, omega(0), zeta);
  double cur = shape_power(model, omega(1), zeta);
  int found = -1;
  for (int i = 1; i + 1 < kSamples; ++i) {
    const double next = shape_power(model, omega(i + 1), zeta);
    if (cur > prev && cur >= next) {
      found = i;
      break;
    }
    prev = cur;
    cur = next;
  }
  if (found < 0) return kNan;
  double a = omega(found - 1), b = omega(found + 1);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = shape_power(model, c, zeta), fd = shape_power(model, d, zeta);
  for (int it = 0; it < 200 && (b - a) > 1e-15 * b; ++it) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = shape_power(model, c, zeta);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = shape_power(model, d, zeta);
    }
  }
  return 0.5 * (a + b);
}

// Omega where |H|^2 = level, searched from the peak outward (direction -1 or +1); NaN if none.
double numeric_crossing(FrfModel model, double zeta, double peak, double level, int direction) {
  double inner = peak;
  double step = std::max(0.05 * zeta, 1e-9) * peak;
  double outer = peak;
  for (int it = 0; it < 400; ++it) {
    outer = inner + direction * step;
    if (outer <= 0.0) {
      outer = 0.0;
      if (shape_power(model, 0.0, zeta) > level) return kNan;
      break;
    }
    if (outer > 1e4 * peak) return kNan;
    if (shape_power(model, outer, zeta) <= level) break;
    inner = outer;
    step *= 1.5;
    if (it == 399) return kNan;
  }
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (inner + outer);
    if (mid == inner || mid == outer) break;
    if (shape_power(model, mid, zeta) > level) {
      inner = mid;
    } else {
      outer = mid;
    }
  }
  return 0.5 * (inner + outer);
}

// (Omega_2^2 - Omega_1^2) / Omega_peak^2: the measurable ratio (f_2^2 - f_1^2) / f_peak^2.
double band_ratio(FrfModel model, double zeta) {
  const double band = half_power_band_squared(model, zeta);
  const double peak = peak_frequency_ratio(model, zeta);
  return band / (peak * peak);
}

// g(u) = u^p / |H|^2 through three lines, as a + b s + c s^2 with s = u - 1 and
// u = (f / f_ref)^2 (f_ref is the highest line, so the expansion is centred where it matters).
struct Quadratic {
  double a = kNan, b = kNan, c = kNan;
  bool ok = false;
  // The same polynomial in u: c0 + c1 u + c2 u^2.
  [[nodiscard]] double c0() const { return a - b + c; }
  [[nodiscard]] double c1() const { return b - 2.0 * c; }
  [[nodiscard]] double c2() const { return c; }
  [[nodiscard]] double operator()(double u) const {
    const double s = u - 1.0;
    return a + s * (b + s * c);
  }
};

Quadratic fit_quadratic(const double* u, const double* g) {
  Quadratic q;
  const double s0 = u[0] - 1.0, s1 = u[1] - 1.0, s2 = u[2] - 1.0;
  const double d01 = (g[1] - g[0]) / (s1 - s0);
  const double d12 = (g[2] - g[1]) / (s2 - s1);
  q.c = (d12 - d01) / (s2 - s0);
  q.b = d01 - q.c * (s0 + s1);
  q.a = g[0] - q.b * s0 - q.c * s0 * s0;
  q.ok = std::isfinite(q.a) && std::isfinite(q.b) && std::isfinite(q.c);
  return q;
}

struct Triple {
  double u[3], g[3];
  bool ok = true;
};

Triple make_triple(std::span<const double> f, std::span<const double> mag, std::size_t i0,
                   double f_ref, int p) {
  Triple t;
  for (int j = 0; j < 3; ++j) {
    const double fi = f[i0 + static_cast<std::size_t>(j)];
    const double m = mag[i0 + static_cast<std::size_t>(j)];
    t.u[j] = (fi / f_ref) * (fi / f_ref);
    if (!(m > 0.0)) t.ok = false;
    t.g[j] = std::pow(t.u[j], p) / (m * m);
  }
  return t;
}

}  // namespace

double peak_frequency_ratio(FrfModel model, double zeta) noexcept {
  if (!(zeta >= 0.0)) return kNan;
  const double z2 = zeta * zeta;
  switch (family_of(model)) {
    case Family::kOverD:
      return z2 < 0.5 ? std::sqrt(1.0 - 2.0 * z2) : kNan;
    case Family::kMobility:
      return 1.0;
    case Family::kOmega2OverD:
      return z2 < 0.5 ? 1.0 / std::sqrt(1.0 - 2.0 * z2) : kNan;
    case Family::kNumeric:
      if (model == FrfModel::kTransmissibility)  // sqrt(sqrt(1 + 8 z^2) - 1) / (2 z), rewritten
        return std::sqrt(2.0 / (1.0 + std::sqrt(1.0 + 8.0 * z2)));
      return numeric_peak_ratio(model, zeta);
  }
  return kNan;
}

double peak_magnitude(FrfModel model, double zeta) noexcept {
  if (!(zeta > 0.0)) return kNan;
  switch (family_of(model)) {
    case Family::kOverD:
    case Family::kOmega2OverD:
      return zeta * zeta < 0.5 ? 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta)) : kNan;
    case Family::kMobility:
      return 1.0 / (2.0 * zeta);
    case Family::kNumeric: {
      const double w = peak_frequency_ratio(model, zeta);
      return std::isfinite(w) ? std::abs(frf_shape(model, w, zeta)) : kNan;
    }
  }
  return kNan;
}

double half_power_band_squared(FrfModel model, double zeta) noexcept {
  if (!(zeta > 0.0)) return kNan;
  const double z2 = zeta * zeta;
  // A lower (1/D) or upper (Omega^2/D) half-power point needs 8 zeta^2 (1 - zeta^2) < 1.
  const bool both_points = 8.0 * z2 * (1.0 - z2) < 1.0 && z2 < 0.5;
  switch (family_of(model)) {
    case Family::kOverD:
      return both_points ? 4.0 * zeta * std::sqrt(1.0 - z2) : kNan;
    case Family::kMobility:
      return 4.0 * zeta * std::sqrt(1.0 + z2);
    case Family::kOmega2OverD:
      return both_points ? 4.0 * zeta * std::sqrt(1.0 - z2) / (1.0 - 8.0 * z2 * (1.0 - z2)) : kNan;
    case Family::kNumeric:
      return half_power_band_squared_numeric(model, zeta);
  }
  return kNan;
}

double half_power_band_squared_numeric(FrfModel model, double zeta) noexcept {
  if (!(zeta > 0.0)) return kNan;
  const double peak = model == FrfModel::kTransmissibility ? peak_frequency_ratio(model, zeta)
                                                           : numeric_peak_ratio(model, zeta);
  if (!std::isfinite(peak)) return kNan;
  const double level = 0.5 * shape_power(model, peak, zeta);
  const double w1 = numeric_crossing(model, zeta, peak, level, -1);
  const double w2 = numeric_crossing(model, zeta, peak, level, +1);
  if (!std::isfinite(w1) || !std::isfinite(w2)) return kNan;
  return w2 * w2 - w1 * w1;
}

double damping_from_half_power_ratio(FrfModel model, double ratio) noexcept {
  if (!(ratio > 0.0) || !std::isfinite(ratio)) return kNan;
  if (model == FrfModel::kMobility) {
    // (Omega_2^2 - Omega_1^2) / 1 = 4 zeta sqrt(1 + zeta^2): solve the quadratic in zeta^2.
    const double r = ratio / 4.0;
    return std::sqrt(2.0 * r * r / (1.0 + std::sqrt(1.0 + 4.0 * r * r)));
  }
  // Bisection in log zeta; the ratio rises monotonically with zeta until the half-power
  // points cease to exist (NaN), which counts as "too large".
  double lo = std::log(1e-12), hi = std::log(2.0);
  const double guess = std::log(ratio / 4.0);
  if (guess - 1.0 > lo && guess + 1.0 < hi) {
    const double r_lo = band_ratio(model, std::exp(guess - 1.0));
    const double r_hi = band_ratio(model, std::exp(guess + 1.0));
    if (r_lo < ratio) lo = guess - 1.0;
    if (std::isnan(r_hi) || r_hi > ratio) hi = guess + 1.0;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double r = band_ratio(model, std::exp(mid));
    if (std::isnan(r) || r > ratio) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  const double zeta = std::exp(0.5 * (lo + hi));
  const double check = band_ratio(model, zeta);
  if (!std::isfinite(check) || std::abs(check - ratio) > 1e-6 * ratio) return kNan;
  return zeta;
}

PeakPick pick_peak(std::span<const double> f, std::span<const double> mag, FrfModel model,
                   std::size_t first, std::size_t last) {
  PeakPick out;
  if (first >= last || last > f.size() || last > mag.size()) return out;
  std::size_t k = first;
  for (std::size_t i = first; i < last; ++i)
    if (mag[i] > mag[k]) k = i;
  out.line = k;
  out.frequency_hz = f[k];
  out.magnitude = mag[k];
  out.interior = k > first && k + 1 < last && mag[k - 1] < mag[k];
  if (!out.interior) return out;

  const int p = numerator_power(model);
  const Triple t = make_triple(f, mag, k - 1, f[k], p);
  if (t.ok) {
    const Quadratic q = fit_quadratic(t.u, t.g);
    double u = kNan;
    if (q.ok && q.c > 0.0) {
      // The maximum of u^p / g(u): g' = 0 (p = 0), g = u g' (p = 1), 2 g = u g' (p = 2).
      if (p == 0) u = 1.0 - q.b / (2.0 * q.c);
      if (p == 1 && q.c0() / q.c2() > 0.0) u = std::sqrt(q.c0() / q.c2());
      if (p == 2 && q.c1() != 0.0) u = -2.0 * q.c0() / q.c1();
    }
    const double denom = q(u);
    if (std::isfinite(u) && u >= t.u[0] && u <= t.u[2] && denom > 0.0) {
      const double m = std::sqrt(std::pow(u, p) / denom);
      if (std::isfinite(m) && m >= mag[k] * (1.0 - 1e-9)) {
        out.frequency_hz = f[k] * std::sqrt(u);
        out.magnitude = m;
        return out;
      }
    }
  }
  // Fallback: parabola through log |H| against f.
  if (mag[k - 1] > 0.0 && mag[k + 1] > 0.0) {
    const double y0 = std::log(mag[k - 1]), y1 = std::log(mag[k]), y2 = std::log(mag[k + 1]);
    const double x0 = f[k - 1] - f[k], x2 = f[k + 1] - f[k];
    // y = y1 + b x + c x^2 through (x0, y0), (0, y1), (x2, y2).
    const double c = ((y2 - y1) / x2 - (y0 - y1) / x0) / (x2 - x0);
    const double b = (y2 - y1) / x2 - c * x2;
    if (c < 0.0) {
      const double x = std::clamp(-b / (2.0 * c), x0, x2);
      out.frequency_hz = f[k] + x;
      out.magnitude = std::exp(y1 + b * x + c * x * x);
    }
  }
  return out;
}

Expected<HalfPowerResult> half_power(std::span<const double> f, std::span<const double> mag,
                                     const HalfPowerOptions& options, std::size_t first,
                                     std::size_t last) {
  if (f.size() != mag.size())
    return make_error(ErrorCode::kInvalidArgument, "frequency and magnitude differ in length");
  last = std::min(last, f.size());
  if (first + 3 > last)
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few lines for a half-power analysis (" +
                          std::to_string(last > first ? last - first : 0) + ")");
  HalfPowerResult out;
  out.peak = pick_peak(f, mag, options.model, first, last);
  if (!out.peak.interior)
    return make_error(ErrorCode::kNotIdentifiable,
                      "no peak: the highest line is at an end of the band");
  const std::size_t k = out.peak.line;
  const double level = out.peak.magnitude / std::sqrt(2.0);
  const int p = numerator_power(options.model);

  // Crossing between (fa, ma) and (fb, mb), |H| on opposite sides of `level`, from the
  // quadratic through lines t0..t0+2; the interpolated peak itself is an end of the bracket
  // when it lies between the highest line and the crossing (an unresolved peak).
  auto crossing = [&](double fa, double ma, double fb, double mb, std::size_t t0) {
    const Triple t = make_triple(f, mag, t0, f[k], p);
    if (t.ok) {
      // Bisection on |H|^2 = u^p / g(u) = level^2 between the bracket's ends.
      const Quadratic q = fit_quadratic(t.u, t.g);
      const double l2 = level * level;
      auto excess = [&](double u) { return std::pow(u, p) / q(u) - l2; };
      double ua = (fa / f[k]) * (fa / f[k]), ub = (fb / f[k]) * (fb / f[k]);
      double ea = excess(ua), eb = excess(ub);
      if (q.ok && std::isfinite(ea) && std::isfinite(eb) && ea * eb <= 0.0 && q(ua) > 0.0 &&
          q(ub) > 0.0) {
        for (int it = 0; it < 200; ++it) {
          const double um = 0.5 * (ua + ub);
          if (um <= ua || um >= ub) break;
          const double em = excess(um);
          if (!(q(um) > 0.0) || !std::isfinite(em)) break;
          if ((em <= 0.0) == (ea <= 0.0)) {
            ua = um;
            ea = em;
          } else {
            ub = um;
          }
        }
        return f[k] * std::sqrt(0.5 * (ua + ub));
      }
    }
    // Fallback: 1/|H|^2 linear in f (|H| linear when a line is zero).
    double ya = ma, yb = mb, target = level;
    if (ya > 0.0 && yb > 0.0) {
      ya = 1.0 / (ya * ya);
      yb = 1.0 / (yb * yb);
      target = 1.0 / (level * level);
    }
    const double s = yb != ya ? std::clamp((target - ya) / (yb - ya), 0.0, 1.0) : 0.5;
    return fa + s * (fb - fa);
  };

  // Walk outward from the interpolated peak (fpk, mpk), which ends the bracket next to it: when
  // the peak is unresolved, even the highest line may lie below half power.
  const double fpk = out.peak.frequency_hz, mpk = out.peak.magnitude;
  std::size_t kl = k, ku = k;  // the last line below and the first line above the peak
  if (f[k] >= fpk) kl = k - 1;
  if (f[k] <= fpk) ku = k + 1;
  std::size_t lo_line = kl, hi_line = ku;
  bool lower = false, upper = false;
  for (std::size_t j = kl + 1; j-- > first;) {
    if (mag[j] <= level) {
      const std::size_t t0 = j >= first + 1 ? j - 1 : j;
      out.lower_hz = j == kl ? crossing(f[j], mag[j], fpk, mpk, t0)
                             : crossing(f[j], mag[j], f[j + 1], mag[j + 1], t0);
      lo_line = j;
      lower = true;
      break;
    }
  }
  for (std::size_t j = ku; j < last; ++j) {
    if (mag[j] <= level) {
      const std::size_t t0 = j + 1 < last ? j - 1 : j - 2;
      out.upper_hz = j == ku ? crossing(fpk, mpk, f[j], mag[j], t0)
                             : crossing(f[j - 1], mag[j - 1], f[j], mag[j], t0);
      hi_line = j;
      upper = true;
      break;
    }
  }
  if (!lower || !upper)
    return make_error(ErrorCode::kNotIdentifiable,
                      std::string("|H| does not fall to half power (-3 dB) ") +
                          (!lower ? "below" : "above") + " the peak within the band");

  const double fp = out.peak.frequency_hz;
  const double f1 = out.lower_hz, f2 = out.upper_hz;
  out.damping_ratio_approx = (f2 - f1) / (2.0 * fp);  // eq. 105
  out.damping_ratio_exact =
      damping_from_half_power_ratio(options.model, (f2 * f2 - f1 * f1) / (fp * fp));
  out.natural_frequency_hz_exact =
      fp / peak_frequency_ratio(options.model, out.damping_ratio_exact);
  for (std::size_t i = lo_line; i <= hi_line; ++i)
    if (f[i] >= f1 && f[i] <= f2) ++out.lines_in_band;
  const double spacing = (f[hi_line] - f[lo_line]) / static_cast<double>(hi_line - lo_line);
  out.band_lines = (f2 - f1) / spacing;
  out.resolved = out.band_lines >= options.min_lines;
  return out;
}

}  // namespace sdofid
