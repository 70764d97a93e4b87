#include "sdofid/estimators/noise_model.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace sdofid {
namespace {

// Fewer samples than this give no usable autocorrelation: the white model.
constexpr std::size_t kMinSamples = 16;
// Lags in K = 1 + 2 sum rho_k^2: AR(1) with phi = 0.95 has rho_200 = 3.5e-5, nothing left.
constexpr std::size_t kInflationLags = 200;

std::vector<double> autocovariance(std::span<const double> e, std::size_t lags) {
  const std::size_t n = e.size();
  std::vector<double> r(lags + 1, 0.0);
  for (std::size_t k = 0; k <= lags && k < n; ++k) {
    double s = 0.0;
    for (std::size_t i = k; i < n; ++i) s += e[i] * e[i - k];
    r[k] = s / static_cast<double>(n);
  }
  return r;
}

}  // namespace

ArNoiseModel fit_ar_noise(std::span<const double> e, std::size_t max_order) {
  ArNoiseModel m;
  m.samples = e.size();
  if (e.size() < kMinSamples) {
    for (double v : e) m.variance += v * v;
    m.variance /= std::max<double>(1.0, static_cast<double>(e.size()));
    m.innovation_variance = m.variance;
    return m;
  }
  const std::size_t p_max = std::min(max_order, e.size() / 8);
  const std::size_t lags = std::max(p_max, std::min(kInflationLags, e.size() / 8));
  const std::vector<double> r = autocovariance(e, lags);
  m.variance = m.innovation_variance = r[0];
  if (!(r[0] > 0.0)) return m;
  double rho2 = 0.0;
  for (std::size_t k = 1; k <= lags; ++k) rho2 += (r[k] / r[0]) * (r[k] / r[0]);
  m.variance_inflation = 1.0 + 2.0 * rho2;

  // Levinson-Durbin: a holds the AR(p) coefficients, v its innovation variance.
  const double n = static_cast<double>(e.size());
  std::vector<double> a, best;
  double v = r[0], best_bic = n * std::log(v), best_v = v;
  for (std::size_t p = 1; p <= p_max; ++p) {
    double acc = r[p];
    for (std::size_t k = 1; k < p; ++k) acc -= a[k - 1] * r[p - k];
    const double kappa = acc / v;
    if (!(std::abs(kappa) < 1.0)) break;  // numerically singular: keep the last stable model
    std::vector<double> next(p);
    for (std::size_t k = 1; k < p; ++k) next[k - 1] = a[k - 1] - kappa * a[p - k - 1];
    next[p - 1] = kappa;
    a = std::move(next);
    v *= 1.0 - kappa * kappa;
    const double bic = n * std::log(v) + static_cast<double>(p) * std::log(n);
    if (bic < best_bic) {
      best_bic = bic;
      best = a;
      best_v = v;
    }
  }
  m.coefficients = std::move(best);
  m.innovation_variance = best_v;
  return m;
}

double ar_spectrum_ratio(const ArNoiseModel& m, double frequency_hz, double sample_rate_hz) {
  if (m.coefficients.empty() || !(m.variance > 0.0) || !(sample_rate_hz > 0.0)) return 1.0;
  const double w = 2.0 * std::numbers::pi * frequency_hz / sample_rate_hz;
  std::complex<double> d = 1.0;
  for (std::size_t k = 0; k < m.coefficients.size(); ++k)
    d -= m.coefficients[k] * std::polar(1.0, -w * static_cast<double>(k + 1));
  return m.innovation_variance / std::norm(d) / m.variance;
}

}  // namespace sdofid
