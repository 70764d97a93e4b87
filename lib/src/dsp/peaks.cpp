#include "sdofid/dsp/peaks.hpp"

#include <algorithm>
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

// Least-squares parabola y = c0 + c1 u + c2 u^2 (u = i - centre, in samples) through the
// samples within m of the centre, k and then once more the sample nearest its vertex; the
// three-point refinement where the fit has the wrong curvature or its vertex lies outside the
// samples it used. n: the record's length.
template <class Y>
Peak refine_crest(std::span<const double> t, const Y& y, std::size_t k, std::size_t m,
                  std::size_t n) {
  const Peak three = refine(t, y, k);
  const double sign = y[k] >= 0.0 ? 1.0 : -1.0;
  std::size_t centre = k;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t a = centre > m ? centre - m : 0;
    const std::size_t b = std::min(n, centre + m + 1);  // [a, b)
    if (b - a < 5) return three;
    double s[5] = {0, 0, 0, 0, 0}, r[3] = {0, 0, 0};  // sums of u^p and of y u^p
    for (std::size_t i = a; i < b; ++i) {
      const double u = static_cast<double>(i) - static_cast<double>(centre), v = y[i];
      const double u2 = u * u;
      s[0] += 1.0, s[1] += u, s[2] += u2, s[3] += u2 * u, s[4] += u2 * u2;
      r[0] += v, r[1] += v * u, r[2] += v * u2;
    }
    // Cramer's rule on the 3 x 3 normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4] c = r.
    const auto det3 = [](double a11, double a12, double a13, double a21, double a22, double a23,
                         double a31, double a32, double a33) {
      return a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31) +
             a13 * (a21 * a32 - a22 * a31);
    };
    const double d = det3(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    if (!(std::abs(d) > 0.0)) return three;
    const double c0 = det3(r[0], s[1], s[2], r[1], s[2], s[3], r[2], s[3], s[4]) / d;
    const double c1 = det3(s[0], r[0], s[2], s[1], r[1], s[3], s[2], r[2], s[4]) / d;
    const double c2 = det3(s[0], s[1], r[0], s[1], s[2], r[1], s[2], s[3], r[2]) / d;
    if (!(sign * c2 < 0.0)) return three;
    const double u_top = -c1 / (2.0 * c2);
    const double from = static_cast<double>(a) - static_cast<double>(centre);
    const double to = static_cast<double>(b - 1) - static_cast<double>(centre);
    if (!(u_top >= from && u_top <= to)) return three;
    // The sample nearest the vertex: within [a, b), as the vertex is.
    const auto nearest = static_cast<std::size_t>(static_cast<long>(centre) + std::lround(u_top));
    if (pass == 0 && nearest != centre) {
      centre = nearest;
      continue;
    }
    // Time by the mean sample spacing of the samples used (a uniform record: exact).
    const double dt = (t[b - 1] - t[a]) / static_cast<double>(b - 1 - a);
    Peak p;
    p.index = nearest;
    p.time_s = t[centre] + u_top * dt;
    p.value = c0 - c1 * c1 / (4.0 * c2);
    return p;
  }
  return three;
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

  constexpr std::size_t kCrestLobe = 12;  // samples; see PeakOptions::crest_fit
  int sign = 0;          // lobe we are in: +1, -1, or 0 before the first crossing of +-h
  std::size_t best = 0;  // extremum of the current lobe
  std::size_t lobe = 0;  // where the current lobe began (its crossing of +-h)
  auto emit = [&](std::size_t k, std::size_t end) {
    // Only interior samples that really are local extrema (a lobe cut by the record's ends is not).
    if (k == 0 || k + 1 >= n) return;
    const bool is_max = y[k] >= y[k - 1] && y[k] >= y[k + 1];
    const bool is_min = y[k] <= y[k - 1] && y[k] <= y[k + 1];
    if (!((sign > 0 && is_max) || (sign < 0 && is_min))) return;
    // The lobe between its crossings of +-h: at most the half-cycle, so a sixth of it is at
    // most +-30 deg of phase.
    const std::size_t length = end - lobe;
    if (options.crest_fit && length >= kCrestLobe) {
      peaks.push_back(refine_crest(time_s, y, k, length / 6, n));
    } else {
      peaks.push_back(refine(time_s, y, k));
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double v = y[i];
    if (sign >= 0 && v < -h) {
      if (sign > 0) emit(best, i);
      sign = -1;
      best = lobe = i;
    } else if (sign <= 0 && v > h) {
      if (sign < 0) emit(best, i);
      sign = 1;
      best = lobe = i;
    } else if ((sign > 0 && v > y[best]) || (sign < 0 && v < y[best])) {
      best = i;
    }
  }
  // The last lobe counts only if the signal came back towards the baseline after its extremum.
  if (sign != 0 && best + 1 < n && std::abs(y[n - 1]) < 0.5 * std::abs(y[best])) emit(best, n);
  return peaks;
}

}  // namespace sdofid
