#include "sdofid/estimators/backbone.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sdofid {
namespace {

struct Linear2 {  // y = a + b x, with standard errors (weights w = 1 / s^2, or 1)
  double a = kNaN, b = kNaN, sa = kNaN, sb = kNaN, chi2 = 0.0;
};

// Weighted least-squares line; the errors from the weights, widened by sqrt(chi^2 / dof) when
// that exceeds 1 (unit weights: the scatter alone).
Linear2 line_fit(std::span<const double> x, std::span<const double> y, std::span<const double> w,
                 bool scatter_only) {
  Linear2 r;
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sw += w[i], sx += w[i] * x[i], sy += w[i] * y[i];
    sxx += w[i] * x[i] * x[i], sxy += w[i] * x[i] * y[i];
  }
  const double det = sw * sxx - sx * sx;
  if (!(det > 0.0) || x.size() < 3) return r;
  r.b = (sw * sxy - sx * sy) / det;
  r.a = (sy - r.b * sx) / sw;
  for (std::size_t i = 0; i < x.size(); ++i) r.chi2 += w[i] * std::pow(y[i] - r.a - r.b * x[i], 2);
  const double dof = static_cast<double>(x.size()) - 2.0;
  const double scale = scatter_only ? r.chi2 / dof : std::max(1.0, r.chi2 / dof);
  r.sa = std::sqrt(sxx / det * scale);
  r.sb = std::sqrt(sw / det * scale);
  return r;
}

// For a given alpha: least-squares B (and C when `mixed`) of a = B e^{-alpha t} - C; the RSS.
double envelope_rss(std::span<const double> t, std::span<const double> a, double alpha,
                    bool mixed, double* b_out = nullptr, double* c_out = nullptr) {
  double see = 0, se = 0, sae = 0, sa = 0;
  const auto m = static_cast<double>(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double e = std::exp(-alpha * t[i]);
    see += e * e, se += e, sae += a[i] * e, sa += a[i];
  }
  double b = 0, c = 0;
  if (mixed) {
    const double det = see * m - se * se;
    if (!(std::abs(det) > 0)) return std::numeric_limits<double>::infinity();
    b = (sae * m - sa * se) / det;
    c = -(see * sa - se * sae) / det;  // a = b e - c
  } else {
    b = sae / see;
  }
  double rss = 0;
  for (std::size_t i = 0; i < t.size(); ++i) rss += std::pow(a[i] - b * std::exp(-alpha * t[i]) + c, 2);
  if (b_out) *b_out = b;
  if (c_out) *c_out = c;
  return rss;
}

// The alpha in [0, alpha_max] that minimises envelope_rss: a 60-point scan, then golden section.
double best_alpha(std::span<const double> t, std::span<const double> a, double alpha_max,
                  bool mixed) {
  constexpr int kScan = 60;
  double best = 0.0, best_rss = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kScan; ++i) {
    const double al = alpha_max * i / kScan, r = envelope_rss(t, a, al, mixed);
    if (r < best_rss) best_rss = r, best = al;
  }
  const double h = alpha_max / kScan, g = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = std::max(0.0, best - h), hi = best + h;
  for (int it = 0; it < 40; ++it) {
    const double c = hi - g * (hi - lo), d = lo + g * (hi - lo);
    if (envelope_rss(t, a, c, mixed) < envelope_rss(t, a, d, mixed)) {
      hi = d;
    } else {
      lo = c;
    }
  }
  const double mid = 0.5 * (lo + hi);
  return envelope_rss(t, a, mid, mixed) < best_rss ? mid : best;
}

}  // namespace

double f1_upper_tail(double f, std::size_t dof) noexcept {
  if (dof == 0 || std::isnan(f)) return kNaN;
  if (!(f > 0.0)) return 1.0;
  const double nu = static_cast<double>(dof);
  const double theta = std::atan(std::sqrt(f / nu));
  const double c = std::cos(theta), s = std::sin(theta);
  double term = dof % 2 == 1 ? c : 1.0, sum = term;
  // The terms' ratio: cos^2 theta times (k - 1) / k, from k = 2 (odd) or k = 1 (even) by 2.
  for (std::size_t k = dof % 2 == 1 ? 2 : 1; k + 2 <= dof; k += 2) {
    term *= c * c * static_cast<double>(k) / static_cast<double>(k + 1);
    sum += term;
  }
  const double a = dof % 2 == 1 ? (dof == 1 ? 2.0 * theta / std::numbers::pi : 2.0 / std::numbers::pi * (theta + s * sum))
                                : s * sum;
  return std::clamp(1.0 - a, 0.0, 1.0);
}

EnvelopeFit fit_envelope(std::span<const double> time_s, std::span<const double> magnitude) {
  EnvelopeFit out;
  const std::size_t m = std::min(time_s.size(), magnitude.size());
  out.peaks = m;
  if (m < 6) return out;
  std::vector<double> t(m);
  for (std::size_t i = 0; i < m; ++i) t[i] = time_s[i] - time_s[0];
  const std::span<const double> a = magnitude.subspan(0, m);
  const double span = t.back();
  if (!(span > 0) || !(a.front() > 0) || !(a.back() > 0)) return out;
  // Up to 10 times the rate of the first-to-last fall read as exponential.
  const double alpha_max = 10.0 * std::max(std::log(a.front() / a.back()), 0.1) / span;
  const double a_exp = best_alpha(t, a, alpha_max, false);
  const double a_mix = best_alpha(t, a, alpha_max, true);
  out.rss_exponential = envelope_rss(t, a, a_exp, false);
  double b = 0, c = 0;
  out.rss_mixed = envelope_rss(t, a, a_mix, true, &b, &c);
  // a = B e^{-alpha t} - C solves da/dt = -alpha a - alpha C: the friction rate is alpha C.
  out.alpha_per_s = a_mix;
  out.coulomb_per_s = a_mix * c;
  const double dof = static_cast<double>(m) - 3.0;
  const double s2 = out.rss_mixed / dof;
  out.f_ratio = (out.rss_exponential - out.rss_mixed) / std::max(s2, 1e-300);
  out.p_value = f1_upper_tail(out.f_ratio, m - 3);
  // Covariance of (B, C, alpha) from the Jacobian at the optimum.
  Eigen::MatrixXd j(m, 3);
  for (std::size_t i = 0; i < m; ++i) {
    const double e = std::exp(-a_mix * t[i]);
    j(static_cast<Eigen::Index>(i), 0) = e;
    j(static_cast<Eigen::Index>(i), 1) = -1.0;
    j(static_cast<Eigen::Index>(i), 2) = -b * t[i] * e;
  }
  const Eigen::Matrix3d info = j.transpose() * j;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
  if (lu.isInvertible()) {
    const Eigen::Matrix3d cov = lu.inverse() * s2;
    // Delta method for alpha C.
    const double var = c * c * cov(2, 2) + a_mix * a_mix * cov(1, 1) + 2.0 * a_mix * c * cov(1, 2);
    out.coulomb_per_s_std = std::sqrt(std::max(0.0, var));
    out.alpha_per_s_std = std::sqrt(std::max(0.0, cov(2, 2)));
  }
  out.valid = std::isfinite(out.f_ratio);
  return out;
}

BackboneFit fit_backbone(std::span<const double> time_s, std::span<const double> magnitude) {
  BackboneFit out;
  const std::size_t m = std::min(time_s.size(), magnitude.size());
  const std::size_t group = kBackboneCycles + 1;
  std::vector<double> amp2, fd, sfd, zeta, szeta;
  for (std::size_t g0 = 0; g0 + group <= m; g0 += kBackboneCycles) {
    std::vector<double> k(group), tt(group), la(group), ones(group, 1.0);
    double lsum = 0;
    for (std::size_t i = 0; i < group; ++i) {
      k[i] = static_cast<double>(i);
      tt[i] = time_s[g0 + i];
      la[i] = std::log(std::max(magnitude[g0 + i], 1e-300));
      lsum += la[i];
    }
    const Linear2 per = line_fit(k, tt, ones, true), dec = line_fit(k, la, ones, true);
    if (!(per.b > 0) || !std::isfinite(per.sb) || !(per.sb > 0) || !(dec.sb > 0)) continue;
    const double delta = -dec.b;  // per cycle
    const double z = delta / std::sqrt(4.0 * std::numbers::pi * std::numbers::pi + delta * delta);
    BackbonePoint p;
    p.amplitude = std::exp(lsum / static_cast<double>(group));
    p.estimate.natural_frequency_hz = 1.0 / per.b;  // f_d of the group
    p.estimate.natural_frequency_hz_std = per.sb / (per.b * per.b);
    p.estimate.damping_ratio = z;
    p.estimate.damping_ratio_std = dec.sb / (2.0 * std::numbers::pi);
    out.points.push_back(p);
    amp2.push_back(p.amplitude * p.amplitude);
    fd.push_back(p.estimate.natural_frequency_hz);
    sfd.push_back(1.0 / std::pow(p.estimate.natural_frequency_hz_std, 2));
    zeta.push_back(z);
    szeta.push_back(1.0 / std::pow(p.estimate.damping_ratio_std, 2));
  }
  if (out.points.size() < 4) return out;
  const Linear2 f = line_fit(amp2, fd, sfd, false), zl = line_fit(amp2, zeta, szeta, false);
  out.frequency0_hz = f.a, out.frequency0_hz_std = f.sa;
  out.slope_hz = f.b, out.slope_hz_std = f.sb;
  out.zeta0 = zl.a, out.zeta0_std = zl.sa;
  const double a2max = *std::max_element(amp2.begin(), amp2.end());
  out.relative_change = std::abs(f.b) * a2max / std::abs(f.a);
  out.valid = std::isfinite(f.a) && std::isfinite(f.sb);
  return out;
}

}  // namespace sdofid
