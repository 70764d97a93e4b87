// The status rules: when a result is suspect, and why (the first rule: no confident wrong
// number). Generic rules on the recommended estimate, and the free-decay rules that need the fit.
#include "sdofid/pipeline/qualify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/qualify_decay.hpp"
#include "sdofid/estimators/noise_model.hpp"
#include "sdofid/model/crlb.hpp"

namespace sdofid {
namespace {

const Estimate* find_estimate(const Identification& id, std::string_view method) {
  for (const Estimate& e : id.estimates)
    if (e.method == method) return &e;
  return nullptr;
}

bool disagree(double a, double sa, double b, double sb) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(sa) || !std::isfinite(sb))
    return false;
  const double d = std::abs(a - b);
  return d > kDisagreeSigmas * std::hypot(sa, sb) &&
         d > kDisagreeRelative * std::max(std::abs(a), std::abs(b));
}

}  // namespace

std::string_view suspicion_code(Suspicion s) noexcept {
  switch (s) {
    case Suspicion::kDampingAtBound: return "damping_at_bound";
    case Suspicion::kFrequencyAtBound: return "frequency_at_bound";
    case Suspicion::kStdZero: return "std_zero";
    case Suspicion::kStdNotFinite: return "std_not_finite";
    case Suspicion::kStdBelowCrlb: return "std_below_crlb";
    case Suspicion::kNotConverged: return "not_converged";
    case Suspicion::kResidualStructure: return "residual_structure";
    case Suspicion::kEstimatorsDisagree: return "estimators_disagree";
    case Suspicion::kNonlinear: return "nonlinear";
    case Suspicion::kNotADecay: return "not_a_decay";
    case Suspicion::kNoResonanceInBand: return "no_resonance_in_band";
    case Suspicion::kHitsDisagree: return "hits_disagree";
    case Suspicion::kModelAmbiguous: return "model_ambiguous";
    case Suspicion::kMissingSamples: return "missing_samples";
    case Suspicion::kRecordTooShort: return "record_too_short";
    case Suspicion::kSpectralRdDisagree: return "spectral_rd_disagree";
    case Suspicion::kChannelsDisagree: return "channels_disagree";
  }
  return "unknown";
}

std::string_view suspicion_text(Suspicion s) noexcept {
  switch (s) {
    case Suspicion::kDampingAtBound:
      return "suspect: zeta sits at the bound of its search (about 0): the damping is not resolved";
    case Suspicion::kFrequencyAtBound:
      return "suspect: f_n lies at or beyond the edge of the analysed band";
    case Suspicion::kStdZero:
      return "suspect: a standard error is zero, which no measured record gives";
    case Suspicion::kStdNotFinite:
      return "suspect: a standard error is undefined or infinite: f_n or zeta is not determined";
    case Suspicion::kStdBelowCrlb:
      return "suspect: a standard error lies below the Cramer-Rao bound of the record";
    case Suspicion::kNotConverged:
      return "suspect: the recommended fit did not converge";
    case Suspicion::kResidualStructure:
      return "suspect: the residuals change along the window far beyond noise: the model does "
             "not describe the record (a forced start, a nonlinearity, a second event?)";
    case Suspicion::kEstimatorsDisagree:
      return "suspect: the time fit and the log decrement disagree on zeta beyond their errors";
    case Suspicion::kNonlinear:
      return "suspect: a nonlinearity test fired: f_n and zeta are averages over amplitude";
    case Suspicion::kNotADecay:
      return "suspect: the record does not look like a free decay (it hardly decays)";
    case Suspicion::kNoResonanceInBand:
      return "suspect: the band holds no resolved resonance peak";
    case Suspicion::kHitsDisagree:
      return "suspect: the decays of the record disagree beyond their errors (chi^2 test)";
    case Suspicion::kModelAmbiguous:
      return "suspect: the FRF's shape is not known and the shapes that fit alike give different "
             "poles";
    case Suspicion::kMissingSamples:
      return "suspect: samples are missing (empty or NaN cells): only the longest gap-free part "
             "was analysed";
    case Suspicion::kRecordTooShort:
      return "suspect: the record is too short for the damping it shows (the ambient "
             "record-length rule): its standard errors are optimistic";
    case Suspicion::kSpectralRdDisagree:
      return "suspect: the spectral and random-decrement estimates disagree beyond their errors";
    case Suspicion::kChannelsDisagree:
      return "suspect: the channels' own poles disagree beyond their errors with one shared pole "
             "(chi^2 test): different modes, a nonlinearity, or a sensor problem";
  }
  return "suspect";
}

void add_suspicion(Identification& id, Suspicion s) {
  if (std::find(id.suspicions.begin(), id.suspicions.end(), s) == id.suspicions.end())
    id.suspicions.push_back(s);
  id.status = Status::kSuspect;
}

void qualify(Identification& id) {
  const Estimate& r = id.recommended;
  if (r.damping_ratio < kDampingFloor) add_suspicion(id, Suspicion::kDampingAtBound);
  if (id.band && id.kind == "frf" &&
      !(r.natural_frequency_hz >= id.band->low_hz && r.natural_frequency_hz <= id.band->high_hz))
    add_suspicion(id, Suspicion::kFrequencyAtBound);
  for (const double s : {r.natural_frequency_hz_std, r.damping_ratio_std}) {
    if (s == 0.0) add_suspicion(id, Suspicion::kStdZero);
    // NaN: no covariance. +inf is a claim of nothing (unbounded, the route's warning says
    // why): no number it could make confidently wrong.
    if (std::isnan(s)) add_suspicion(id, Suspicion::kStdNotFinite);
  }
  if (!id.fit.converged) add_suspicion(id, Suspicion::kNotConverged);
  const Estimate* fit = find_estimate(id, "time_fit");
  const Estimate* ld = find_estimate(id, "log_decrement_regression");
  if (fit && ld && disagree(fit->damping_ratio, fit->damping_ratio_std, ld->damping_ratio,
                            ld->damping_ratio_std))
    add_suspicion(id, Suspicion::kEstimatorsDisagree);
  id.status = id.suspicions.empty() ? Status::kOk : Status::kSuspect;
}

namespace detail {
namespace {

// Samples of the residual the AR model is fitted to (the window's first ones): enough for
// AR(10) coefficients to +-0.01, O(1) for long records.
constexpr std::size_t kNoiseModelSamples = std::size_t{1} << 16;
constexpr std::size_t kMaxArOrder = 10;  // AR(1)-AR(2) sensor noise and a slow baseline
// Residual variance of the first and last quarter: suspect beyond a ratio of 2 (model error
// of a tenth of the first amplitude at 20 dB SNR) and 6 std of the log ratio (1e-9 under the
// null).
constexpr double kVarianceRatio = 2.0;
constexpr double kVarianceSigmas = 6.0;
// A std under half the CRLB (its own estimate from the fitted numbers scatters by far less):
// an unidentified ridge or a wrong covariance.
constexpr double kCrlbFraction = 0.5;
constexpr std::size_t kMaxCrlbSamples = std::size_t{1} << 18;  // memory: a 5-column Jacobian

double mean_square(std::span<const double> v) {
  double s = 0.0;
  for (double e : v) s += e * e;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// The record's quantisation step: the smallest non-zero change between neighbours (for data
// that are not quantised, far below the noise).
double quantum(std::span<const double> x) {
  double q = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < x.size(); ++i) {
    const double d = std::abs(x[i] - x[i - 1]);
    if (d > 0.0) q = std::min(q, d);
  }
  return std::isfinite(q) ? q : 0.0;
}

// Both variances floored at the quantisation noise q^2 / 12: a quantised tail that reads 0
// while the model still decays has less residual than its noise.
void check_variance_change(Identification& id, std::span<const double> res,
                           std::span<const double> x, double inflation) {
  const std::size_t q = res.size() / 4;
  if (q < 16) return;
  const double floor = std::pow(quantum(x), 2) / 12.0;
  const double v1 = std::max(floor, mean_square(res.subspan(0, q)));
  const double v4 = std::max(floor, mean_square(res.subspan(res.size() - q)));
  if (!(v1 > 0.0) || !(v4 > 0.0)) return;
  const double log_ratio = std::abs(std::log(v1 / v4));
  const double sd = std::sqrt(2.0 * inflation * 2.0 / static_cast<double>(q));
  if (log_ratio > std::log(kVarianceRatio) && log_ratio > kVarianceSigmas * sd)
    add_suspicion(id, Suspicion::kResidualStructure);
}

void check_crlb(Identification& id, const DecayFitResult& f, double fs, std::size_t n,
                double ratio) {
  if (n > kMaxCrlbSamples || !(f.residual_rms > 0.0)) return;
  DecayCrlbInput in;
  in.natural_frequency_hz = f.mode.natural_frequency_hz;
  in.damping_ratio = f.mode.damping_ratio;
  const double wn = kTwoPi * in.natural_frequency_hz;
  const double z = in.damping_ratio;
  if (!(z < 1.0)) return;  // over-damped: the profile interval covers it
  const double wd = wn * std::sqrt(1.0 - z * z);
  const double d0 = f.mode.initial_displacement;
  const double b = (f.mode.initial_velocity + z * wn * d0) / wd;
  in.amplitude = std::hypot(d0, b);
  in.phase_rad = std::atan2(-b, d0);
  in.sample_rate_hz = fs;
  in.samples = n;
  in.noise_std = f.residual_rms;
  in.drift_unknown = f.drift_per_s != 0.0;
  const CrlbResult c = crlb_free_decay(in);
  if (!c.valid) return;
  const double scale = kCrlbFraction * std::sqrt(std::min(1.0, ratio));
  const Estimate& r = id.recommended;
  if (r.natural_frequency_hz_std < scale * c.std_fn_hz || r.damping_ratio_std < scale * c.std_zeta)
    add_suspicion(id, Suspicion::kStdBelowCrlb);
}

}  // namespace

void assess_decay(Identification& id, const DecayFitResult& f, std::span<const double> t,
                   std::span<const double> x) {
  std::vector<double> res = evaluate_free_decay(f, t);
  for (std::size_t i = 0; i < res.size(); ++i) res[i] = x[i] - res[i];
  const std::size_t head = std::min(res.size(), kNoiseModelSamples);
  const ArNoiseModel noise =
      fit_ar_noise(std::span<const double>(res.data(), head), kMaxArOrder);
  const double fd = damped_frequency_hz(f.mode.natural_frequency_hz, f.mode.damping_ratio);
  const double fs = id.sample_rate_hz;
  const double ratio = std::isfinite(fd) ? ar_spectrum_ratio(noise, fd, fs) : 1.0;
  const double scale = std::sqrt(ratio);
  for (Estimate* e : {&id.recommended, id.estimates.empty() ? nullptr : &id.estimates.front()}) {
    if (e == nullptr || e->method != "time_fit") continue;
    e->natural_frequency_hz_std *= scale;
    e->damping_ratio_std *= scale;
    e->numbers.emplace_back("noise_ar_order", static_cast<double>(noise.coefficients.size()));
    e->numbers.emplace_back("noise_ar1", noise.coefficients.empty() ? 0.0 : noise.coefficients[0]);
    e->numbers.emplace_back("noise_spectrum_ratio", ratio);
  }
  // Every mode of the fit, by the noise spectrum's ratio at its own frequency.
  for (ModeEstimate& m : id.modes) {
    const double fm = damped_frequency_hz(m.natural_frequency_hz, m.damping_ratio);
    const double r = std::isfinite(fm) ? ar_spectrum_ratio(noise, fm, fs) : 1.0;
    m.natural_frequency_hz_std *= std::sqrt(r);
    m.damping_ratio_std *= std::sqrt(r);
  }
  // The oscillation hardly decays: its envelope keeps over 95 % of itself over the window (the
  // route's own warning, identify_decay.cpp: kHardlyDecays): no free decay, or not much of one.
  const double decay_ratio = std::exp(-f.mode.damping_ratio * kTwoPi * f.mode.natural_frequency_hz *
                                      (t.back() - t.front()));
  if (decay_ratio > 0.95) add_suspicion(id, Suspicion::kNotADecay);
  check_variance_change(id, res, x, noise.variance_inflation);
  check_crlb(id, f, fs, t.size(), ratio);
  qualify(id);
}

}  // namespace detail
}  // namespace sdofid
