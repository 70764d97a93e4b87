// frequency_domain_decomposition (fdd.hpp) with Eigen's Hermitian eigensolver.
#include "sdofid/estimators/fdd.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "sdofid/fit/psd_fit.hpp"

namespace sdofid {
namespace {

using Shape = std::vector<std::complex<double>>;

// fdd_segment_length (fdd.hpp).
constexpr double kFddLinesInHalfPowerBand = 16.0;
constexpr std::size_t kFddMinSegments = 8;
constexpr std::size_t kFddMinSegmentLength = 64;
// The bell spans at most about +- 10 half-power half-widths (FddOptions::bell_floor_fraction
// 0.01: 1 / (1 + x^2) = 0.01 at x = 9.95); the start of zeta from its width (the fit moves it).
constexpr double kBellHalfWidths = 9.95;
// A bell is isolated when the lines outside it fall below a third of its peak (a noise
// fluctuation of a Welch line of dof >= 29 reaches 3 times its mean with probability < 1e-9).
constexpr double kIsolatedRatio = 3.0;

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

bool is_local_max(const std::vector<double>& s, std::size_t k, std::size_t lo, std::size_t hi,
                  std::size_t h) {
  const std::size_t a = k >= lo + h ? k - h : lo, b = std::min(hi, k + h);
  for (std::size_t j = a; j <= b; ++j) {
    if (j != k && s[j] >= s[k]) return false;
  }
  return true;
}

// Per line: the largest eigenvalue of G (its first singular value) and its unit eigenvector.
void decompose(const CrossSpectralMatrix& g, FddResult& r, std::vector<Shape>& u) {
  const std::size_t lines = g.lines(), m = g.channels;
  const auto em = static_cast<Eigen::Index>(m);
  r.frequency_hz.resize(lines);
  r.first_singular_value.resize(lines);
  u.assign(lines, Shape(m));
  Eigen::MatrixXcd a(em, em);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> eig;
  for (std::size_t k = 0; k < lines; ++k) {
    for (Eigen::Index i = 0; i < em; ++i) {
      for (Eigen::Index j = 0; j < em; ++j) {
        a(i, j) = g.at(k, static_cast<std::size_t>(i), static_cast<std::size_t>(j));
      }
    }
    eig.compute(a);
    const Eigen::Index top = em - 1;  // the eigenvalues ascend
    r.frequency_hz[k] = static_cast<double>(k) * g.resolution_hz;
    r.first_singular_value[k] = eig.info() == Eigen::Success ? std::max(0.0, eig.eigenvalues()(top)) : 0.0;
    for (Eigen::Index i = 0; i < em; ++i) u[k][static_cast<std::size_t>(i)] = eig.eigenvectors()(i, top);
  }
}

// The peak at line k and its bell: the lines on either side while they stay above the floor
// fraction and keep the MAC threshold with the peak's shape.
FddPeak peak_with_bell(const FddResult& r, const std::vector<Shape>& u, std::size_t k,
                       std::size_t lo, std::size_t hi, const FddOptions& o) {
  const std::vector<double>& s = r.first_singular_value;
  FddPeak p;
  p.line = k;
  p.frequency_hz = r.frequency_hz[k];
  p.shape = u[k];
  p.bell_first = p.bell_last = k;
  const auto in_bell = [&](std::size_t j) {
    return s[j] >= o.bell_floor_fraction * s[k] && modal_assurance(u[j], u[k]) >= o.mac_threshold;
  };
  while (p.bell_first > lo && in_bell(p.bell_first - 1)) --p.bell_first;
  while (p.bell_last < hi && in_bell(p.bell_last + 1)) ++p.bell_last;
  return p;
}

}  // namespace

double modal_assurance(const Shape& a, const Shape& b) {
  std::complex<double> ab = 0.0;
  double aa = 0.0, bb = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    ab += std::conj(a[i]) * b[i];
    aa += std::norm(a[i]);
    bb += std::norm(b[i]);
  }
  return aa > 0.0 && bb > 0.0 ? std::norm(ab) / (aa * bb) : 0.0;
}

FddResult frequency_domain_decomposition(const CrossSpectralMatrix& g, const FddOptions& o) {
  FddResult r;
  const std::size_t lines = g.lines();
  if (lines < 3 || g.channels == 0) return r;
  std::vector<Shape> u;
  decompose(g, r, u);
  const std::size_t lo = std::max<std::size_t>(1, o.first_line);
  const std::size_t hi = o.last_line == 0 ? lines - 1 : std::min(o.last_line, lines - 1);
  if (hi <= lo + 2) return r;
  const std::vector<double>& s = r.first_singular_value;
  const double med = median_of({s.begin() + static_cast<std::ptrdiff_t>(lo),
                                s.begin() + static_cast<std::ptrdiff_t>(hi + 1)});
  std::vector<std::size_t> candidates;
  for (std::size_t k = lo; k <= hi; ++k) {
    if (s[k] > o.min_peak_over_median * med && is_local_max(s, k, lo, hi, o.neighbourhood_lines)) {
      candidates.push_back(k);
    }
  }
  std::sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) { return s[a] > s[b]; });
  for (std::size_t k : candidates) {
    const bool on_a_stronger_bell = std::any_of(r.peaks.begin(), r.peaks.end(), [&](const FddPeak& p) {
      return k >= p.bell_first && k <= p.bell_last;
    });
    if (on_a_stronger_bell) continue;
    FddPeak p = peak_with_bell(r, u, k, lo, hi, o);
    // A noise spike on the skirt of a stronger mode keeps that mode's shape: its bell runs up
    // to the stronger peak. A peak is the largest line of its own bell.
    const auto bell_top = std::max_element(s.begin() + static_cast<std::ptrdiff_t>(p.bell_first),
                                           s.begin() + static_cast<std::ptrdiff_t>(p.bell_last + 1));
    if (*bell_top > s[k]) continue;
    r.peaks.push_back(std::move(p));
    if (r.peaks.size() == o.max_peaks) break;
  }
  return r;
}

std::size_t fdd_segment_length(std::size_t samples, double sample_rate_hz,
                               double narrowest_band_hz) {
  const double want = kFddLinesInHalfPowerBand * sample_rate_hz / narrowest_band_hz;
  const double most = static_cast<double>(samples / kFddMinSegments);
  const double len = std::min(std::isfinite(want) && want > 0.0 ? want : most, most);
  if (!(len >= static_cast<double>(kFddMinSegmentLength))) return kFddMinSegmentLength;
  return fast_fft_length_at_most(static_cast<std::size_t>(len));
}

namespace {

EfddMode efdd_mode(const FddResult& fdd, const FddPeak& peak, double resolution_hz, double dof,
                   const EfddOptions& eo) {
  EfddMode m;
  const std::vector<double>& s = fdd.first_singular_value;
  const double top = s[peak.line];
  m.bell_lines = peak.bell_last - peak.bell_first + 1;
  const double left = peak.bell_first > 0 ? s[peak.bell_first - 1] : 0.0;
  const double right = peak.bell_last + 1 < s.size() ? s[peak.bell_last + 1] : 0.0;
  m.isolated = std::max(left, right) * kIsolatedRatio < top;
  if (m.bell_lines < eo.min_bell_lines) {
    m.note = "its bell spans " + std::to_string(m.bell_lines) + " lines";
    return m;
  }
  const auto first = static_cast<std::ptrdiff_t>(peak.bell_first);
  const auto end = static_cast<std::ptrdiff_t>(peak.bell_last + 1);
  const std::vector<double> f(fdd.frequency_hz.begin() + first, fdd.frequency_hz.begin() + end);
  const std::vector<double> p(s.begin() + first, s.begin() + end);
  PsdFitOptions o;
  o.natural_frequency_hz = peak.frequency_hz;
  o.damping_ratio = std::max(0.5 * (f.back() - f.front()) / peak.frequency_hz / kBellHalfWidths, 1e-4);
  o.peak_level = top;
  o.noise_floor = 1e-3 * top;
  o.dof = dof;
  o.line_correlation_factor = eo.line_correlation_factor;
  o.max_iterations = eo.max_iterations;
  o.numerator_power = std::max(0, eo.numerator_power);
  auto fit = eo.numerator_power >= 0 ? fit_output_spectrum(f, p, o) : fit_output_spectrum_any_quantity(f, p, o);
  if (!fit || !fit->covariance_ok) {
    m.note = fit ? "its bell's Fisher information is singular" : fit.error().message;
    return m;
  }
  m.fitted = true;
  m.natural_frequency_hz = fit->natural_frequency_hz;
  m.natural_frequency_hz_std = eo.std_widening * fit->natural_frequency_hz_std;
  m.damping_ratio = fit->damping_ratio;
  m.damping_ratio_std = eo.std_widening * fit->damping_ratio_std;
  m.half_power_lines = 2.0 * fit->damping_ratio * fit->natural_frequency_hz / resolution_hz;
  const double rms = std::sqrt(fit->peak_level * std::numbers::pi * fit->damping_ratio * fit->natural_frequency_hz);
  for (const auto& c : peak.shape) m.channel_rms.push_back(std::abs(c) * rms);
  return m;
}

}  // namespace

std::vector<EfddMode> efdd_modes(const FddResult& fdd, double resolution_hz, double dof,
                                 const EfddOptions& options) {
  std::vector<EfddMode> out;
  for (const FddPeak& p : fdd.peaks) out.push_back(efdd_mode(fdd, p, resolution_hz, dof, options));
  return out;
}

}  // namespace sdofid
