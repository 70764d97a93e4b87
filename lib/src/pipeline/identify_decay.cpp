// identify_free_decay: the free-decay route (THEORY.md sections 2, 3 and 7), as named stages.
//
// Stages (declared with their types in decay_stages.hpp, defined here, in this order):
//   decay_signal    -> DecaySignal       the analysed signal (band-passed with a band) and its
//                                        equilibrium line; refuses short, constant records
//   decay_spectrum  -> DecaySpectrum     dominant mode, noise floor (sigma)
//   decay_start     -> DecayStart        skip a quiet pre-trigger, clipped samples, filter start
//   weaker_modes    -> SpectralModes     weaker modes riding along, harmonics
//   decay_peaks     -> DecayPeaks        half-cycle peaks over the decay's extent, log decrement
//   decay_window    -> DecayWindow       the analysed window and the rule that ended it
//   start_values    -> DecayStartValues  initial f_n, zeta and drift, and where they came from
//   time_fit        -> TimeFit           Ceres fit, a restart from the grid, residual modes
//   qualify_decay   -> errors/warnings   is there a decay at all; too few cycles; Nyquist
//   frequency_drift_warning, time_fit_estimate (profile interval without oscillation),
//   log_decrement_estimates, spectrum_peak_estimate -> Identification::estimates; the time fit
//   is the recommended estimate.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <string>

#include "dsp/median.hpp"
#include "fit/fit_quality.hpp"
#include "pipeline/damping_model.hpp"
#include "pipeline/decay_stages.hpp"
#include "pipeline/check_options.hpp"
#include "pipeline/modes.hpp"
#include "pipeline/qualify_decay.hpp"
#include "sdofid/dsp/peaks.hpp"
#include "sdofid/dsp/spectrum.hpp"
#include "sdofid/estimators/log_decrement.hpp"
#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

using detail::LineFit;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

LineFit fit_line(std::span<const double> t, std::span<const double> y) {
  const auto n = static_cast<double>(y.size());
  double tm = 0.0, ym = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    tm += t[i] - t[0];
    ym += y[i];
  }
  tm /= n;
  ym /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double dt = t[i] - t[0] - tm;
    sxx += dt * dt;
    sxy += dt * (y[i] - ym);
  }
  LineFit l;
  l.b = sxx > 0.0 ? sxy / sxx : 0.0;
  l.a = ym - l.b * tm;
  return l;
}

// The noise std from the median line of a spectrum (`floor`): for white noise |X|^2 is
// exponential with mean sigma^2 sum w^2, whose median is ln 2 times that.
double noise_from_spectrum(const Spectrum& s, double floor) {
  return floor / std::sqrt(std::log(2.0) * s.window_energy);
}

SpectrumOptions decay_spectrum_options() {
  SpectrumOptions o;
  o.window = SpectrumOptions::Window::kTrailingHann;
  o.zero_pad_factor = 2;  // with the log-parabola interpolation, peaks to a small part of a bin
  return o;
}

// Coarse search of the variable-projection profile over (f_n, zeta), for records without a
// usable log decrement (heavy, critical and over-damping, or very few cycles).
ModeGuess grid_start(std::span<const double> t, std::span<const double> x, double fs, bool drift) {
  const std::size_t stride = std::max<std::size_t>(1, x.size() / 3000);
  std::vector<double> ts, xs;
  for (std::size_t i = 0; i < x.size(); i += stride) {
    ts.push_back(t[i]);
    xs.push_back(x[i]);
  }
  const double duration = t.back() - t.front();
  const double f_lo = 0.1 / duration, f_hi = fs / 3.0;
  ModeGuess best{f_lo, 0.5};
  double best_rss = std::numeric_limits<double>::infinity();
  const int nf = 80, nz = 40;
  for (int i = 0; i < nf; ++i) {
    const double f = f_lo * std::pow(f_hi / f_lo, i / (nf - 1.0));
    for (int j = 0; j < nz; ++j) {
      const double z = 0.02 * std::pow(500.0, j / (nz - 1.0));  // 0.02 .. 10
      const double rss = profile_rss(ts, xs, f, z, drift);
      if (rss < best_rss) {
        best_rss = rss;
        best = {f, z};
      }
    }
  }
  return best;
}

// Every k-th sample, k chosen so that at most max_samples remain and f_max keeps >= 4
// samples a period: for searches and checks that need not see every sample.
struct Strided {
  std::vector<double> t, x;
};
Strided strided(std::span<const double> t, std::span<const double> x, double fs, double f_max,
                std::size_t max_samples) {
  std::size_t k = (x.size() + max_samples - 1) / max_samples;
  if (f_max > 0.0) k = std::min(k, static_cast<std::size_t>(std::max(1.0, std::floor(fs / (4.0 * f_max)))));
  k = std::max<std::size_t>(k, 1);
  Strided s;
  for (std::size_t i = 0; i < x.size(); i += k) {
    s.t.push_back(t[i]);
    s.x.push_back(x[i]);
  }
  return s;
}

Estimate estimate_from_fit(const DecayFitResult& f) {
  Estimate e;
  e.method = "time_fit";
  e.natural_frequency_hz = f.mode.natural_frequency_hz;
  e.natural_frequency_hz_std = f.mode.natural_frequency_hz_std;
  e.damping_ratio = f.mode.damping_ratio;
  e.damping_ratio_std = f.mode.damping_ratio_std;
  e.damped_frequency_hz = damped_frequency_hz(e.natural_frequency_hz, e.damping_ratio);
  e.numbers = {{"offset", f.offset},
               {"drift_per_s", f.drift_per_s},
               {"initial_displacement", f.mode.initial_displacement},
               {"initial_velocity", f.mode.initial_velocity},
               {"correlation_fn_zeta", f.correlation_fn_zeta},
               {"extra_modes", static_cast<double>(f.extra_modes.size())}};
  for (std::size_t k = 0; k < f.extra_modes.size(); ++k) {
    const std::string p = "extra_mode_" + std::to_string(k + 1) + "_";
    e.numbers.emplace_back(p + "frequency_hz", f.extra_modes[k].natural_frequency_hz);
    e.numbers.emplace_back(p + "damping_ratio", f.extra_modes[k].damping_ratio);
  }
  if (!f.converged) e.note = "the fit did not converge: " + f.termination;
  return e;
}

// The decay rate the data fix best when the fast part is not resolved: the slow exponential's
// rate w_n (zeta - sqrt(zeta^2 - 1)) when over-damped, the envelope's zeta w_n below (THEORY.md
// section 2).
double slow_rate_per_s(double fn_hz, double zeta) {
  const double wn = kTwoPi * fn_hz;
  return zeta > 1.0 ? wn * (zeta - std::sqrt(zeta * zeta - 1.0)) : zeta * wn;
}

// The 95 % profile-likelihood interval of zeta for a fit without oscillation: the zeta whose
// best f_n (with the amplitudes, offset and drift profiled out, as profile_rss does) raises the
// RSS by at most chi^2_1(0.95) = 3.84 sigma^2. Walks out from the estimate in steps that start
// at a quarter of the curvature's std and grow by half each time, then bisects the crossing;
// still inside at zeta_hat / 1000 or 100 zeta_hat, the interval is open there. At each zeta,
// f_n is searched around the value that keeps the slow decay rate of the previous step.
struct ProfileInterval {
  double zeta_low = kNaN, zeta_high = kNaN;  // 0 and inf when open
  double fn_low = kNaN, fn_high = kNaN;      // the range of the best f_n inside the interval
};
ProfileInterval profile_interval(std::span<const double> t, std::span<const double> x,
                                 double fn_hat, double zeta_hat, double zeta_std, bool drift,
                                 std::size_t parameters) {
  ProfileInterval out;
  const double rss_hat = profile_rss(t, x, fn_hat, zeta_hat, drift);
  const double dof = static_cast<double>(x.size()) - static_cast<double>(parameters);
  if (!(rss_hat > 0.0) || !(dof > 0.0) || !(zeta_hat > 0.0)) return out;
  const double limit = rss_hat + 3.84 * rss_hat / dof;
  // Best f_n at this zeta: a 9-point scan of log f over a factor 1.6 either side of `centre`,
  // then golden section around the best point. Returns (f, rss).
  const auto best_fn = [&](double zeta, double centre) {
    constexpr int kScan = 9;
    const double span = std::log(1.6), h = 2.0 * span / (kScan - 1);
    const auto rss_at = [&](double u) {
      return profile_rss(t, x, centre * std::exp(u), zeta, drift);
    };
    double best_u = 0.0, best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < kScan; ++i) {
      const double u = -span + h * i, r = rss_at(u);
      if (r < best) best = r, best_u = u;
    }
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = best_u - h, b = best_u + h;
    double c = b - g * (b - a), d = a + g * (b - a), fc = rss_at(c), fd = rss_at(d);
    for (int it = 0; it < 16; ++it) {
      if (fc < fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = rss_at(c);
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = rss_at(d);
      }
    }
    if (std::min(fc, fd) < best) best = std::min(fc, fd), best_u = fc < fd ? c : d;
    return std::pair{centre * std::exp(best_u), best};
  };
  // The f_n at zeta that keeps the slow decay rate of (fn, zeta_from).
  const auto along = [](double fn, double zeta_from, double zeta) {
    return slow_rate_per_s(fn, zeta_from) / slow_rate_per_s(1.0, zeta);
  };
  out.fn_low = out.fn_high = fn_hat;
  for (const int dir : {-1, +1}) {
    double h = std::max(0.25 * (zeta_std > 0.0 ? zeta_std : 0.01 * zeta_hat), 1e-4 * zeta_hat);
    double z_in = zeta_hat, f_in = fn_hat;
    double edge = dir < 0 ? 0.0 : std::numeric_limits<double>::infinity();  // open
    for (int k = 0; k < 60; ++k, h *= 1.5) {
      double z = z_in + dir * h;
      if (dir < 0 && z < 0.5 * z_in) z = 0.5 * z_in;  // geometric towards zero
      if (z < 1e-3 * zeta_hat || z > 100.0 * zeta_hat) break;
      const auto [fn, rss] = best_fn(z, along(f_in, z_in, z));
      if (rss > limit) {
        double lo = z_in, hi = z;  // inside, outside
        for (int b = 0; b < 6; ++b) {
          const double mid = 0.5 * (lo + hi);
          (best_fn(mid, along(f_in, z_in, mid)).second > limit ? hi : lo) = mid;
        }
        edge = 0.5 * (lo + hi);
        break;
      }
      z_in = z, f_in = fn;
      out.fn_low = std::min(out.fn_low, fn);
      out.fn_high = std::max(out.fn_high, fn);
    }
    (dir < 0 ? out.zeta_low : out.zeta_high) = edge;
  }
  return out;
}

// Tuning constants of the route (each says where its value comes from).
// A "peak" of the first spectrum barely above the floor is no resonance: 8 x the median line
// is beyond the exponential distribution's 99.9 % point of |X|^2 (ln 1000 / ln 2 ~ 10 in power,
// 3.2 in magnitude) with room for leakage.
constexpr double kResonanceOverFloor = 8.0;
// A weaker mode must stand 12 x the floor and 3 % of the dominant peak, and lie 25 % of f_d
// (and 6 lines) away: below that it is the dominant peak's skirt or noise.
constexpr double kWeakModeOverFloor = 12.0;
constexpr double kWeakModeOverDominant = 0.03;
constexpr double kModeSeparation = 0.25;
constexpr double kModeSeparationLines = 6.0;
// A peak within 6 % of an integer multiple (above 1.5) of f_d is a harmonic: a nonlinearity,
// when it could not be another mode: when it is weak (a distortion harmonic of a decaying
// oscillation decays n times as fast as its fundamental and its spectral peak stands that much
// lower again) or not resolved from the dominant peak's skirt (kModeProminence). Measured
// (identify_decay's first spectrum, peak over the dominant one): the near-integer peaks of the
// field nonlinear decays 1.2-4.6 %; the resolved third harmonic of the seismometer_blow5 real
// record (a pendulum whose period shortens 15.8 -> 13 s) 6.8 %, its and seismometer_blow's
// second harmonics 20-24 % but unresolved (prominence 1.7-1.9); the real modes of the field
// multimode decays near 3 and 7 f_d 11.1-12.1 %. 9 % is near the geometric middle of 6.8 and
// 11.1 %.
constexpr double kHarmonicTolerance = 0.06;
constexpr double kHarmonicMaxOverDominant = 0.09;

// Is a peak of `magnitude` at `ratio` x f_d a harmonic of the dominant peak (of `dominant`)?
// `resolved`: the peak rises kModeProminence above the valley towards the dominant one.
bool is_harmonic(double ratio, double magnitude, double dominant, bool resolved) {
  const double order = std::round(ratio);
  return ratio > 1.5 && std::abs(ratio - order) < kHarmonicTolerance * order &&
         (!resolved || !(magnitude > kHarmonicMaxOverDominant * dominant));
}
// A mode's peak rises at least twice above the lowest line towards the dominant peak (6 dB).
constexpr double kModeProminence = 2.0;
// Excursions of 4 / 6 noise std: a quiet stretch stays within 4 (a 6e-5 two-sided tail); noise
// alone practically never exceeds 6 (2e-9), so beyond it is signal (a decay, a second hit).
constexpr double kQuietSigmas = 4.0;
constexpr double kEventSigmas = 6.0;
// A mean square within 6 of its sampling std sigma^2 sqrt(2 / L) of the noise's: noise alone.
constexpr double kMeanSquareSigmas = 6.0;
// Peaks are isolated by a band-pass around f_d when weaker modes ride along or the start is
// below 30 noise std; the band is 0.6 .. 1.4 f_d with a 0.2 transition (fraction of the band).
constexpr double kIsolateBelowSnr = 30.0;
constexpr double kIsolateLow = 0.6, kIsolateHigh = 1.4, kIsolateEdge = 0.2;
// The band-pass filter of a user band: transition width a tenth of the band.
constexpr double kBandEdge = 0.1;
// Peak detector hysteresis: 3 noise std (a noise excursion beyond it: 2.7e-3); peaks below 2
// hysteresis are biased upwards by noise (THEORY.md section 7) and dropped.
constexpr double kHysteresisSigmas = 3.0, kKeepPeakHysteresis = 2.0;
// The window ends where the slowest envelope the peaks allow (the regression's delta less 2
// std) falls to 0.3 noise std: beyond that the decay adds no information.
constexpr double kEnvelopeEndSigmas = 0.3, kEnvelopeRateStds = 2.0;
// Without oscillation: the last excursion beyond 3 noise std ends the decay's extent.
constexpr double kFlatTailSigmas = 3.0;
// Oscillating: at least 2 cycles with a decrement zeta below 0.6 (above it the half-cycle
// peaks of THEORY.md section 3 no longer decay geometrically).
constexpr double kOscillatingMaxZeta = 0.6;
// A drift is fitted when the line moves more than 2 noise std over the window.
constexpr double kDriftSigmas = 2.0;
// A fit explaining less than half the variance (R^2 < 0.5) has wandered off.
constexpr double kRestartBelowRSquared = 0.5;
// F ratio of a residual mode's four parameters needed to keep it (far beyond F(4, N)'s 99.9 %
// point ~ 4.6): weaker modes must earn their parameters. The decay as a whole: F > 15.
constexpr double kResidualModeF = 25.0, kDecayF = 15.0;
// A residual peak must also stand 4 x the floor beside it, the median line 25-50 % of its
// frequency away on both sides (its own skirt, 2 zeta f wide at half power, mostly left out):
// coloured sensor noise (AR(1) phi 0.9 rises 13 x above the whole spectrum's median towards
// 0 Hz) has no peak there, and the F test, which takes the residual for white, passes any slow
// component of it (bench/false_alarms.cpp: without this, a nuisance mode on 56 % of AR(1) 0.9
// decays). 4 x in magnitude is beyond the 99.99 % point of a noise line over its median
// (exponential power: sqrt(ln(1e4) / ln 2) = 3.6); a mode's peak stands 0.375 / zeta over its
// skirt there (7.5 at zeta 0.05).
constexpr double kSideFloorContrast = 4.0;
constexpr double kSideFloorNear = 0.25, kSideFloorFar = 0.5;
// The oscillation hardly decays when its envelope keeps more than 95 % over the window.
constexpr double kHardlyDecays = 0.95;
// Amplitude-dependent damping: classes above 20 residual rms, a change of 25 % and 3 std.
constexpr double kAmplitudeClassResiduals = 20.0, kDampingChange = 0.25, kDampingChangeStds = 3.0;
// Frequency drift with amplitude: the early part up to where the envelope falls to 35 % (or
// half the window), at least 1.5 cycles in each part, a change of 2 % and 4 std.
constexpr double kDriftSplitEnvelope = 0.35, kDriftMinCycles = 1.5;
constexpr double kFrequencyChange = 0.02, kFrequencyChangeStds = 4.0;

}  // namespace

namespace detail {

std::vector<double> DecaySignal::detrended(std::size_t from, std::size_t to) const {
  std::vector<double> v(to - from);
  for (std::size_t i = from; i < to; ++i) v[i - from] = deviation(i);
  return v;
}

Expected<DecaySignal> decay_signal(const TimeRecord& rec, std::size_t channel,
                                   const IdentifyOptions& opt) {
  if (channel >= rec.channels.size()) {
    return make_error(ErrorCode::kInvalidArgument, "no such channel", rec.source);
  }
  const std::vector<double>& x_all = rec.channels[channel].values;
  const std::size_t n = std::min(x_all.size(), rec.time_s.size());
  if (n < kMinDecaySamples) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few samples for a free decay: " + std::to_string(n) + ", need at least " +
                          std::to_string(kMinDecaySamples),
                      rec.source);
  }
  const double fs = rec.sample_rate_hz;  // in range: check_options (also the options)
  if (auto ok = detail::check_options(opt, rec); !ok) return std::unexpected(ok.error());
  // Constant when no sample differs from the first (found at once in a signal that varies,
  // where a scan for the extremes would read the whole record).
  const auto first_other =
      std::find_if(x_all.begin() + 1, x_all.begin() + static_cast<std::ptrdiff_t>(n),
                   [x0 = x_all[0]](double v) { return v != x0; });
  if (first_other == x_all.begin() + static_cast<std::ptrdiff_t>(n)) {
    return make_error(
        ErrorCode::kNotIdentifiable,
        "the signal is constant (" + fmt("%g", x_all[0]) + "): nothing oscillates or decays",
        rec.source);
  }
  DecaySignal sig;
  sig.t = std::span<const double>(rec.time_s.data(), n);
  sig.record = std::span<const double>(x_all.data(), n);
  sig.x = sig.record;
  sig.sample_rate_hz = fs;
  if (opt.band) {
    const Band b = *opt.band;
    if (!(b.low_hz >= 0.0) || !(b.high_hz > b.low_hz) || b.low_hz >= fs / 2.0) {
      return make_error(ErrorCode::kInvalidArgument,
                        "the band " + fmt("%g", b.low_hz) + ":" + fmt("%g", b.high_hz) +
                            " Hz is empty or above the Nyquist frequency " + fmt("%g", fs / 2) + " Hz");
    }
    sig.filtered = bandpass(sig.record, fs, b.low_hz, b.high_hz, kBandEdge);
    sig.x = sig.filtered;
    sig.band_edge_hz = kBandEdge * (b.high_hz - b.low_hz);
  }
  sig.line = fit_line(sig.t, sig.x);
  return sig;
}

DecaySpectrum decay_spectrum(const DecaySignal& sig, const IdentifyOptions& opt) {
  const std::size_t n = sig.size();
  const double fs = sig.sample_rate_hz;
  DecaySpectrum out;
  // The spectrum of (at most) the first 2^16 samples from the first large excursion on: enough
  // to find the modes and the noise floor, and O(1) for long records.
  double dmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) dmax = std::max(dmax, std::abs(sig.deviation(i)));
  std::size_t k80 = 0;
  while (k80 + 1 < n && std::abs(sig.deviation(k80)) < 0.8 * dmax) ++k80;
  out.first_large = k80;
  const std::size_t seg0 = n - k80 >= std::min<std::size_t>(n, kDecaySpectrumSamples) ? k80 : n - std::min<std::size_t>(n, kDecaySpectrumSamples);
  const std::size_t seg_n = std::min(n - seg0, kDecaySpectrumSamples);
  // Zero-padding refines where a peak lies within a bin; from 2^14 samples on the bins are
  // fine enough for a start value (the profile scan of start_values refines it), and without
  // it the spectrum of a long record costs half as much.
  SpectrumOptions spectrum_options = decay_spectrum_options();
  if (seg_n >= kDecaySpectrumSamples / 4) spectrum_options.zero_pad_factor = 1;
  out.spectrum = amplitude_spectrum(sig.detrended(seg0, seg0 + seg_n), fs, spectrum_options);
  out.segment_duration_s = sig.t[seg0 + seg_n - 1] - sig.t[seg0];
  const double f_search_lo = opt.band ? opt.band->low_hz : 1.5 / out.segment_duration_s;
  const double f_search_hi = opt.band ? std::min(opt.band->high_hz, fs / 2) : fs / 2;
  out.peaks = spectral_peaks(out.spectrum, f_search_lo, f_search_hi, 60, 0.01);
  out.floor = median(out.spectrum.magnitude);
  out.noise_std = noise_from_spectrum(out.spectrum, out.floor);
  out.dominant_hz = out.peaks.empty() ? kNaN : out.peaks.front().frequency_hz;
  // A dominant "peak" barely above the noise floor is no resonance.
  if (!out.peaks.empty() && out.peaks.front().magnitude < kResonanceOverFloor * out.floor) {
    out.dominant_hz = kNaN;
  }
  return out;
}

namespace {

// A pre-trigger shorter than quiet_pre_trigger_end's period but at least a quarter of it: the
// samples from the record start up to the first beyond 4 noise std (before the first large
// excursion), their mean square about their own mean within 6 of its sampling std of the
// noise's, then a large excursion beyond 6 noise std (an event, not noise). A decay ringing from
// its first sample reaches a crest of |x| within a quarter period, so above 4 noise std (12 dB)
// it leaves the band sooner; below, over a quarter period its mean square exceeds the noise's.
// (The back-extrapolated decay misfits every pre-trigger sample by about its amplitude: a few
// such samples bias zeta by tens of percent.)
std::size_t short_pre_trigger_end(const DecaySignal& sig, const DecaySpectrum& spec) {
  const double sigma = spec.noise_std, f_dom = spec.dominant_hz;
  if (!(sigma > 0.0) || !std::isfinite(f_dom) ||
      !(std::abs(sig.deviation(spec.first_large)) > kEventSigmas * sigma)) {
    return 0;
  }
  const double quarter_period = 0.25 * sig.sample_rate_hz / f_dom;
  std::size_t run = 0;
  double sum = 0.0, sum_sq = 0.0;
  for (; run < spec.first_large; ++run) {
    const double d = sig.deviation(run);
    if (!(std::abs(d) < kQuietSigmas * sigma)) break;
    sum += d;
    sum_sq += d * d;
  }
  const double l = static_cast<double>(run);
  if (run < 2 || l < quarter_period) return 0;
  // About the stretch's own mean: the record's line, fitted through the decay too, sits a few
  // noise std off a short pre-trigger's level.
  const double quiet_sum_sq = l * sigma * sigma * (1.0 + kMeanSquareSigmas * std::sqrt(2.0 / l));
  return sum_sq - sum * sum / l <= quiet_sum_sq ? run : 0;
}

// Back from the first large excursion to the end of the last quiet stretch (a pre-trigger: at
// least a period, or 16 samples, all within 4 noise std of the equilibrium, and their mean
// square within 6 of its sampling std, sigma^2 sqrt(2 / L), of the noise's: at 10 dB SNR a
// ringing decay stays within 4 sigma too); without one, the record start.
std::size_t quiet_pre_trigger_end(const DecaySignal& sig, const DecaySpectrum& spec) {
  const double sigma = spec.noise_std, f_dom = spec.dominant_hz, fs = sig.sample_rate_hz;
  const double quiet = kQuietSigmas * sigma;
  const auto period = static_cast<std::size_t>(std::isfinite(f_dom) ? fs / f_dom : 0.0);
  const std::size_t need = std::max<std::size_t>(16, period);
  const double quiet_sum_sq = static_cast<double>(need) * sigma * sigma *
                              (1.0 + kMeanSquareSigmas * std::sqrt(2.0 / static_cast<double>(need)));
  std::size_t run = 0, release = 0;
  double sum_sq = 0.0;  // over the last `need` samples of the run
  for (std::size_t i = 0; i < spec.first_large; ++i) {
    const double d = sig.deviation(i);
    if (std::abs(d) < quiet) {
      ++run;
      sum_sq += d * d;
      if (run > need) {
        const double old = sig.deviation(i - need);
        sum_sq -= old * old;
      }
    } else {
      run = 0;
      sum_sq = 0.0;
    }
    if (run >= need && sum_sq <= quiet_sum_sq) release = i + 1;
  }
  if (release == 0) release = short_pre_trigger_end(sig, spec);
  return release;
}

}  // namespace

Expected<DecayStart> decay_start(const DecaySignal& sig, const DecaySpectrum& spec,
                                 const IdentifyOptions& opt, const std::string& source,
                                 std::vector<std::string>& warnings) {
  const std::size_t n = sig.size();
  DecayStart s;
  // The first sample within 80 % of the largest excursion (the release after a quiet
  // pre-trigger, the first crest of a record that starts ringing at once), back to the end of
  // a quiet pre-trigger.
  s.quiet_end = quiet_pre_trigger_end(sig, spec);
  std::size_t k0 = s.quiet_end;
  {
    std::size_t clipped = 0;
    std::size_t k = k0;
    while (k + 1 < n && sig.record[k + 1] == sig.record[k0]) ++k, ++clipped;
    if (clipped >= 2) {
      warnings.push_back("the record is clipped at " + fmt("%g", sig.record[k0]) + " (" +
                         std::to_string(clipped + 1) + " equal samples): the decay starts after them");
      s.clipped_samples = clipped + 1;
      k0 = k + 1;
    }
  }
  if (opt.band && sig.band_edge_hz > 0.0) {
    // Skip the band-pass filter's response to the abrupt start.
    const auto skip = static_cast<std::size_t>(std::ceil(1.0 / sig.band_edge_hz * sig.sample_rate_hz));
    s.filter_settling = skip;
    k0 = std::min(k0 + skip, n - kMinDecaySamples);
  }
  if (n - k0 < kMinDecaySamples) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the largest excursion is at the end of the record: no decay follows it",
                      source);
  }
  s.index = k0;
  s.amplitude = std::abs(sig.deviation(k0));
  const double duration = sig.t[n - 1] - sig.t[0];
  if (sig.t[k0] - sig.t[0] > 0.02 * duration) {
    warnings.push_back("skipped the first " + fmt("%.4g", sig.t[k0] - sig.t[0]) +
                       " s before the decay starts (pre-trigger or excitation)");
  }
  return s;
}

SpectralModes weaker_modes(const DecaySpectrum& spec, double fs, const IdentifyOptions& opt) {
  SpectralModes m;
  m.isolate_high_hz = fs / 2.0;
  const double f_dom = spec.dominant_hz;
  if (opt.band || !std::isfinite(f_dom)) return m;
  const std::vector<SpectralPeak>& speaks = spec.peaks;
  if (!speaks.empty()) m.dominant_magnitude = speaks.front().magnitude;
  for (std::size_t k = 1; k < speaks.size() && m.extra.size() < 2; ++k) {
    const SpectralPeak& p = speaks[k];
    const double sep = std::abs(p.frequency_hz - f_dom);
    if (p.magnitude < kWeakModeOverDominant * speaks.front().magnitude ||
        p.magnitude < kWeakModeOverFloor * spec.floor) {
      continue;
    }
    if (sep < kModeSeparation * f_dom || sep < kModeSeparationLines / spec.segment_duration_s) continue;
    // A maximum near a mode already taken is that mode's skirt, not a harmonic nor a mode.
    bool near_other = false;
    for (const auto& e : m.extra) {
      near_other |= std::abs(e.natural_frequency_hz - p.frequency_hz) < kModeSeparation * p.frequency_hz;
    }
    if (near_other) continue;
    // A maximum on the dominant peak's skirt (its leakage, which falls monotonically away
    // from it, has a noise bump every few lines) is no mode: a mode's peak rises at least
    // twice above the lowest line between it and the dominant peak (a prominence of 6 dB).
    const bool resolved = peak_prominence(spec.spectrum, p.bin, speaks.front().bin) >= kModeProminence;
    // Harmonics of the dominant frequency come from a nonlinearity, not from another mode.
    const double ratio = p.frequency_hz / f_dom;
    if (is_harmonic(ratio, p.magnitude, m.dominant_magnitude, resolved)) {
      m.harmonic = std::round(ratio);
      continue;
    }
    if (!resolved) continue;
    m.extra.push_back({p.frequency_hz, 0.01});
    if (p.frequency_hz < f_dom) m.isolate_low_hz = std::max(m.isolate_low_hz, 0.5 * (p.frequency_hz + f_dom));
    if (p.frequency_hz > f_dom) m.isolate_high_hz = std::min(m.isolate_high_hz, 0.5 * (p.frequency_hz + f_dom));
  }
  return m;
}

namespace {

// The decay's extent: up to the last stretch that noise alone practically never makes, and
// three times as far again, so that a long record whose decay ends early costs no more than
// its decay. A stretch of about a period whose largest excursion exceeds 6 noise std, or one of
// 8 periods whose mean square exceeds the noise's sigma^2 by 6 of its sampling std
// sigma^2 sqrt(2 / L) (L samples): this one finds a decay down to an amplitude of about
// 1.2 sigma, where at 10 dB SNR no single excursion reaches 6 sigma.
std::size_t decay_extent(const DecaySignal& sig, const DecaySpectrum& spec, std::size_t k0) {
  const std::size_t n = sig.size();
  const double sigma = spec.noise_std, f_dom = spec.dominant_hz;
  if (!(sigma > 0.0)) return n;
  const std::size_t block = std::max<std::size_t>(
      16, std::isfinite(f_dom) ? static_cast<std::size_t>(sig.sample_rate_hz / f_dom) : 16);
  std::size_t last = k0;
  double sum_sq = 0.0;
  std::size_t in_sum = 0;
  for (std::size_t b = k0; b < n; b += block) {
    const std::size_t e = std::min(n, b + block);
    double m = 0.0;
    for (std::size_t i = b; i < e; ++i) {
      const double d = sig.deviation(i);
      m = std::max(m, std::abs(d));
      sum_sq += d * d;
    }
    in_sum += e - b;
    if (m > kEventSigmas * sigma) last = e;
    if (in_sum >= 8 * block || e == n) {
      const double len = static_cast<double>(in_sum);
      if (sum_sq / len > sigma * sigma * (1.0 + kMeanSquareSigmas * std::sqrt(2.0 / len))) last = e;
      sum_sq = 0.0;
      in_sum = 0;
    }
  }
  return std::min(n, last + 3 * (last - k0) + 4 * block);
}

}  // namespace

DecayPeaks decay_peaks(const DecaySignal& sig, const DecaySpectrum& spec, const DecayStart& start,
                       const SpectralModes& modes, const IdentifyOptions& opt) {
  DecayPeaks out;
  const std::size_t k0 = start.index;
  const double sigma = spec.noise_std, f_dom = spec.dominant_hz, fs = sig.sample_rate_hz;
  out.search_end = decay_extent(sig, spec, k0);
  const std::size_t k_search = out.search_end;
  // Peaks are measured from the equilibrium line, or from zero in a signal isolated around the
  // dominant mode when other modes or strong noise would corrupt them.
  std::vector<double> isolated;
  std::span<const double> p_sig(sig.x.data() + k0, k_search - k0);
  const std::span<const double> t_win0(sig.t.data() + k0, k_search - k0);
  double p_sigma = sigma;
  PeakOptions po;
  po.baseline = sig.equilibrium(k0);
  po.baseline_slope_per_s = sig.line.b;
  if (std::isfinite(f_dom) && !opt.band &&
      (!modes.extra.empty() || start.amplitude < kIsolateBelowSnr * sigma)) {
    const double lo = std::max(modes.isolate_low_hz, kIsolateLow * f_dom);
    const double hi = std::min(modes.isolate_high_hz, kIsolateHigh * f_dom);
    isolated = bandpass(sig.detrended(k0, k_search), fs, lo, hi, kIsolateEdge);
    p_sig = isolated;
    p_sigma = sigma * std::sqrt(std::min(1.0, 2.0 * (hi - lo) / fs));
    po.baseline = po.baseline_slope_per_s = 0.0;
    out.isolated = true;
  }
  po.hysteresis = std::max(kHysteresisSigmas * p_sigma, 1e-9 * start.amplitude);
  po.crest_fit = true;  // a measured record has noise; the fit's own error cancels in ratios
  out.hysteresis = po.hysteresis;
  out.peaks = find_half_cycle_peaks(t_win0, p_sig, po);
  // Peaks near the noise are biased upwards (THEORY.md section 7): keep those well above it.
  const auto weak = std::find_if(out.peaks.begin(), out.peaks.end(), [&](const Peak& p) {
    return std::abs(p.value) < kKeepPeakHysteresis * po.hysteresis;
  });
  out.peaks.erase(weak, out.peaks.end());
  out.log_decrement = log_decrement(out.peaks);
  return out;
}

DecayWindow decay_window(const DecaySignal& sig, const DecaySpectrum& spec,
                         const DecayStart& start, const DecayPeaks& peaks) {
  const std::size_t n = sig.size(), k0 = start.index;
  const double sigma = spec.noise_std, f_dom = spec.dominant_hz, fs = sig.sample_rate_hz;
  const Expected<LogDecrementResult>& ld = peaks.log_decrement;
  DecayWindow w;
  // End of the decay: where the envelope falls to a fraction of the noise, at the slowest
  // decay the peaks allow (their regression's rate less two std): a window cut short loses
  // information, a long one costs only time.
  std::size_t k_end = n;
  if (ld && ld->damping_ratio_regression - kEnvelopeRateStds * ld->damping_ratio_regression_std > 0.0 &&
      sigma > 0.0) {
    const double a_last = ld->peak_value.back();
    const double alpha = (ld->delta_regression - kEnvelopeRateStds * ld->delta_regression_std) *
                         ld->damped_frequency_hz;  // zeta w_n = delta f_d
    const double t_env = ld->peak_time_s.back() + std::log(std::max(a_last / (kEnvelopeEndSigmas * sigma), 1.0)) / alpha;
    if (t_env < sig.t[n - 1]) {
      k_end = static_cast<std::size_t>(std::lower_bound(sig.t.begin(), sig.t.end(), t_env) - sig.t.begin());
      w.ended_by = DecayWindow::End::kEnvelopeInNoise;
    }
  } else if (!ld && sigma > 0.0) {
    std::size_t last = k0;
    for (std::size_t i = k0; i < n; ++i) {
      if (std::abs(sig.deviation(i)) > kFlatTailSigmas * sigma) last = i;
    }
    // Without oscillation the slow exponential's tail still informs; cut only a long flat tail.
    k_end = std::min(n, last + 3 * (last - k0) + kMinDecaySamples);
    if (k_end < n) w.ended_by = DecayWindow::End::kFlatTail;
  }
  // A short window saves no time and loses information: at low SNR the rules above judge
  // from peaks and excursions that noise hides, and end the window where the decay still
  // informs (at 10 dB, zeta = 0.2 and 100 samples a period they kept 64 of 398 samples, with
  // gross errors the whole record's likelihood rejects). Up to 2^12 samples from the start
  // (the size of the fit's own subset), the window runs on to the end of the record, or to a
  // period before a new event: an excursion beyond 6 noise std, which noise alone practically
  // never makes (a second hit).
  if (sigma > 0.0) {
    const std::size_t k_max = std::min(n, k0 + kProfileSubsetSamples);
    std::size_t k = k_end;
    while (k < k_max && !(std::abs(sig.deviation(k)) > kEventSigmas * sigma)) ++k;
    const auto back = static_cast<std::size_t>(std::isfinite(f_dom) ? fs / f_dom : 16.0);
    if (k == k_max) {
      if (k_max > k_end) {
        w.ended_by = k_max == n ? DecayWindow::End::kRecordEnd : DecayWindow::End::kShortWindow;
      }
      k_end = std::max(k_end, k_max);
    } else if (k > k_end + back) {
      k_end = k - back;
      w.ended_by = DecayWindow::End::kBeforeNewEvent;
    }
  }
  k_end = std::max(k_end, std::min(n, k0 + 4 * kMinDecaySamples));
  w.begin = k0;
  w.end = k_end;
  w.t = std::span<const double>(sig.t.data() + k0, k_end - k0);
  w.x = std::span<const double>(sig.x.data() + k0, k_end - k0);
  return w;
}

namespace {

// Refines an oscillating start on the variable-projection profile: the cost has a local minimum
// every 1/T in frequency for a long record, so the start must be within a fraction of that.
ModeGuess refine_on_profile(const DecayWindow& w, double fs, ModeGuess start, bool drift) {
  const std::span<const double> tw = w.t, xw = w.x;
  const double span = tw.back() - tw.front();
  const double df = 0.2 / span;
  // A subset of 2^12 samples, as sparse as that takes: the search spans +-1/T, far less
  // than the spacing fs / stride of the aliases an undersampled subset has.
  const Strided sub = strided(tw, xw, fs, 0.0, kProfileSubsetSamples);
  ModeGuess best = start;
  double best_rss = std::numeric_limits<double>::infinity();
  const auto try_guess = [&](const ModeGuess& g) {
    if (!(g.natural_frequency_hz > 0)) return false;
    const double rss = profile_rss(sub.t, sub.x, g.natural_frequency_hz, g.damping_ratio, drift);
    if (!(rss < best_rss)) return false;
    best_rss = rss;
    best = g;
    return true;
  };
  // Frequency first (the cost is far steeper in f than in zeta), then zeta at the best
  // frequency, then frequency again only if zeta moved.
  const auto scan_frequency = [&](double zeta) {
    const double f0 = best.natural_frequency_hz;
    for (int i = -5; i <= 5; ++i) try_guess({f0 + i * df, zeta});
  };
  scan_frequency(start.damping_ratio);
  bool moved = false;
  for (double zf : {0.3, 3.0}) {
    moved |= try_guess({best.natural_frequency_hz, std::min(start.damping_ratio * zf, 0.95)});
  }
  if (moved) scan_frequency(best.damping_ratio);
  return best;
}

}  // namespace

DecayStartValues start_values(const DecayWindow& w, const DecaySignal& sig,
                              const DecaySpectrum& spec, const DecayPeaks& peaks,
                              SpectralModes& modes, const IdentifyOptions& opt) {
  const Expected<LogDecrementResult>& ld = peaks.log_decrement;
  const double fs = sig.sample_rate_hz;
  DecayStartValues s;
  s.oscillating = ld.has_value() && ld->cycles >= 2 && ld->damping_ratio_regression < kOscillatingMaxZeta;
  // Without oscillation there is no resonance peak: the spectrum's maxima are window artefacts.
  if (!s.oscillating) {
    modes.extra.clear();
    modes.harmonic = 0.0;
  }
  s.fit_drift = opt.remove_drift.value_or(
      s.oscillating && std::abs(sig.line.b) * (w.t.back() - w.t.front()) > kDriftSigmas * spec.noise_std);
  if (s.oscillating) {
    const double z = std::clamp(ld->damping_ratio_regression, 1e-6, 0.9);
    const double fd = std::isfinite(spec.dominant_hz) ? spec.dominant_hz : ld->damped_frequency_hz;
    s.initial = refine_on_profile(w, fs, {fd / std::sqrt(1.0 - z * z), z}, s.fit_drift);
    s.source = DecayStartValues::Source::kLogDecrementProfileScan;
  } else {
    s.initial = grid_start(w.t, w.x, fs, s.fit_drift);
    s.source = DecayStartValues::Source::kProfileGrid;
  }
  return s;
}

namespace {

// A weaker mode the first look missed shows in the residual's spectrum: the strongest residual
// peak that is neither the mode nor a known one nor a (weak) harmonic and stands 12 x the
// floor around it. `dominant_magnitude`: the first spectrum's dominant peak (the same scaling).
std::optional<double> residual_mode_hz(const DecayWindow& w, double fs, const DecayFitResult& fit,
                                       const DecayFitOptions& fo, double dominant_magnitude) {
  const std::span<const double> tw = w.t, xw = w.x;
  // The residual of the window's first (at most) 2^16 samples, where the modes are largest:
  // as for the first spectrum, O(1) for long records.
  const std::size_t rn = std::min(xw.size(), kDecaySpectrumSamples);
  std::vector<double> res = evaluate_free_decay(fit, tw.subspan(0, rn));
  for (std::size_t i = 0; i < rn; ++i) res[i] = xw[i] - res[i];
  // Not zero-padded (half the cost): a candidate needs no finer frequency than a bin (the fit
  // refines it), and its interpolated height and the median floor are about those of the
  // padded spectrum.
  SpectrumOptions ro = decay_spectrum_options();
  ro.zero_pad_factor = 1;
  const Spectrum rs = amplitude_spectrum(res, fs, ro);
  const auto rp = spectral_peaks(rs, 3.0 / (tw[rn - 1] - tw.front()), fs / 2, 60, 0.0);
  const double fm = fit.mode.natural_frequency_hz;
  const double rfloor = median(rs.magnitude);
  const auto side_floor = [&](std::size_t bin) {
    const auto b = static_cast<double>(bin);
    const auto line = [&](double f) { return std::min(rs.magnitude.size(), static_cast<std::size_t>(f * b)); };
    std::vector<double> side(rs.magnitude.begin() + static_cast<std::ptrdiff_t>(line(1.0 - kSideFloorFar)),
                             rs.magnitude.begin() + static_cast<std::ptrdiff_t>(line(1.0 - kSideFloorNear)));
    side.insert(side.end(), rs.magnitude.begin() + static_cast<std::ptrdiff_t>(line(1.0 + kSideFloorNear)),
                rs.magnitude.begin() + static_cast<std::ptrdiff_t>(line(1.0 + kSideFloorFar)));
    return side.empty() ? 0.0 : median(side);
  };
  for (const auto& p : rp) {
    const double ratio = p.frequency_hz / fm;
    const bool harm = is_harmonic(ratio, p.magnitude, dominant_magnitude, true);
    bool known = std::abs(p.frequency_hz - fm) < kModeSeparation * fm;
    for (const auto& e : fo.extra_modes) {
      known |= std::abs(p.frequency_hz - e.natural_frequency_hz) < kModeSeparation * p.frequency_hz;
    }
    if (harm || known) continue;
    if (p.magnitude < kWeakModeOverFloor * rfloor) return std::nullopt;
    if (!(p.magnitude < kSideFloorContrast * side_floor(p.bin))) return p.frequency_hz;
  }
  return std::nullopt;
}

// The residual sum of squares of a fit, from its residual rms sqrt(RSS / (N - p)).
double rss_of(const DecayFitResult& f) {
  return f.residual_rms * f.residual_rms * static_cast<double>(f.residuals - f.parameters);
}

// Adds residual modes to the fit while each explains significantly more (F ratio of its four
// parameters) and refits: at most two extra modes.
void add_residual_modes(const DecayWindow& w, double fs, double dominant_magnitude, TimeFit& tf) {
  while (tf.result.converged && tf.result.nrmse > 1e-6 && tf.options.extra_modes.size() < 2) {
    const std::optional<double> cand = residual_mode_hz(w, fs, tf.result, tf.options, dominant_magnitude);
    if (!cand) break;
    DecayFitOptions fo2 = tf.options;
    fo2.initial = {tf.result.mode.natural_frequency_hz, tf.result.mode.damping_ratio};
    fo2.extra_modes.clear();
    for (const auto& m : tf.result.extra_modes) fo2.extra_modes.push_back({m.natural_frequency_hz, m.damping_ratio});
    fo2.extra_modes.push_back({*cand, 0.01});
    Expected<DecayFitResult> more = fit_free_decay(w.t, w.x, fo2);
    if (!more || !more->converged) break;
    const double rss1 = rss_of(tf.result), rss2 = rss_of(*more);
    const double f_add = (rss1 - rss2) / 4.0 / (rss2 / static_cast<double>(more->residuals - more->parameters));
    if (!(f_add > kResidualModeF)) break;
    tf.options = fo2;
    tf.result = std::move(*more);
    ++tf.residual_modes;
  }
}

}  // namespace

Expected<TimeFit> time_fit(const DecayWindow& w, double fs, const DecayStartValues& start,
                           const SpectralModes& modes, const IdentifyOptions& opt,
                           const std::string& source) {
  TimeFit tf;
  DecayFitOptions& fo = tf.options;
  fo.initial = start.initial;
  // Weaker modes enter the fit only through the residual test, where they must earn their
  // four parameters; the spectral candidates only isolate the peaks.
  fo.extra_modes.clear();
  fo.fit_drift = start.fit_drift;
  fo.max_iterations = opt.max_iterations;
  Expected<DecayFitResult> fit = fit_free_decay(w.t, w.x, fo);
  if (!fit) {
    fit.error().file = source;
    return std::unexpected(fit.error());
  }
  // A fit that wandered off (or a poor start) gets one more try from the profile grid.
  if (!fit->converged || fit->r_squared < kRestartBelowRSquared || !(fit->mode.natural_frequency_hz < fs / 2)) {
    fo.initial = grid_start(w.t, w.x, fs, start.fit_drift);
    Expected<DecayFitResult> second = fit_free_decay(w.t, w.x, fo);
    if (second && second->r_squared > fit->r_squared) {
      fit = std::move(second);
      tf.restarted_from_grid = true;
    }
  }
  tf.result = std::move(*fit);
  // Not with a band (it isolates the mode) nor for a visibly nonlinear record: its residual
  // holds distortion, not modes.
  if (!opt.band && start.oscillating && modes.harmonic == 0.0) {
    add_residual_modes(w, fs, modes.dominant_magnitude, tf);
  }
  return tf;
}

namespace {

// Fits one part of the window from the whole window's optimum: Gauss-Newton steps settle at
// once where the frequency holds (most records); where it drifts they may not, and Ceres'
// search takes over.
Expected<DecayFitResult> part_fit(const Strided& part, const DecayFitOptions& so) {
  DecayFitOptions gn = so;
  gn.gauss_newton_only = true;
  Expected<DecayFitResult> f = fit_free_decay(part.t, part.x, gn);
  return f && f->converged ? f : fit_free_decay(part.t, part.x, so);
}

}  // namespace

// Does the frequency drift with amplitude? Fit the early (large) and the late (small) part of
// the window separately and compare their damped periods. (Each part is at most 2^12 strided
// samples: on a helper thread, which starts 1-3 ms late on a loaded VM, this was slower than
// in turn.)
std::optional<std::string> frequency_drift_warning(const DecayWindow& w, double fs,
                                                   const TimeFit& fit) {
  const std::span<const double> tw = w.t, xw = w.x;
  const DecayFitResult& f = fit.result;
  const double fd_fit = damped_frequency_hz(f.mode.natural_frequency_hz, f.mode.damping_ratio);
  const double cycles = fd_fit * (tw.back() - tw.front());
  if (!(f.mode.damping_ratio < 0.3 && cycles >= 4.0)) return std::nullopt;
  const double alpha = f.mode.damping_ratio * kTwoPi * f.mode.natural_frequency_hz;
  const double t_split = std::min(tw.front() + 0.5 * (tw.back() - tw.front()),
                                  tw.front() + std::log(1.0 / kDriftSplitEnvelope) / alpha);
  const auto split =
      static_cast<std::size_t>(std::lower_bound(tw.begin(), tw.end(), t_split) - tw.begin());
  DecayFitOptions so = fit.options;
  so.function_tolerance = 1e-10;  // started at the whole window's optimum: a few steps do
  so.initial = {f.mode.natural_frequency_hz, f.mode.damping_ratio};
  so.extra_modes.clear();
  for (const auto& m : f.extra_modes) so.extra_modes.push_back({m.natural_frequency_hz, m.damping_ratio});
  if (!(fd_fit * (tw[split] - tw.front()) >= kDriftMinCycles &&
        fd_fit * (tw.back() - tw[split]) >= kDriftMinCycles)) {
    return std::nullopt;
  }
  double f_top = f.mode.natural_frequency_hz;
  for (const auto& m : f.extra_modes) f_top = std::max(f_top, m.natural_frequency_hz);
  const Strided a = strided(tw.subspan(0, split), xw.subspan(0, split), fs, f_top, kProfileSubsetSamples);
  const Strided b = strided(tw.subspan(split), xw.subspan(split), fs, f_top, kProfileSubsetSamples);
  const Expected<DecayFitResult> early = part_fit(a, so);
  const Expected<DecayFitResult> late_fit = part_fit(b, so);
  if (!(early && late_fit && early->covariance_ok && late_fit->covariance_ok &&
        early->converged && late_fit->converged)) {
    return std::nullopt;
  }
  const DecayFitResult& late = *late_fit;
  const double f1 = damped_frequency_hz(early->mode.natural_frequency_hz, early->mode.damping_ratio);
  const double f2 = damped_frequency_hz(late.mode.natural_frequency_hz, late.mode.damping_ratio);
  const double se = std::hypot(early->mode.natural_frequency_hz_std, late.mode.natural_frequency_hz_std);
  if (f1 > 0 && f2 > 0 && std::abs(f2 - f1) > kFrequencyChange * f1 &&
      std::abs(f2 - f1) > kFrequencyChangeStds * se) {
    return "the frequency drifts with amplitude: the period " +
           std::string(f2 > f1 ? "shortens" : "lengthens") + " from " + fmt("%.4g", 1.0 / f1) +
           " s to " + fmt("%.4g", 1.0 / f2) +
           " s as the oscillation decays (amplitude-dependent stiffness); "
           "f_n is an average over the window";
  }
  return std::nullopt;
}

// Is there a decay at all? Explained variance against the residual (an F ratio); enough cycles;
// below the Nyquist frequency. A warning when it hardly decays.
Expected<void> qualify_decay(const DecayWindow& w, double fs, const DecayFitResult& f,
                             const std::string& source, std::vector<std::string>& warnings) {
  const std::span<const double> tw = w.t;
  const double p_count = static_cast<double>(f.parameters);
  const double dof = static_cast<double>(f.residuals) - p_count;
  const double r2 = std::clamp(f.r_squared, 0.0, 1.0 - 1e-300);
  const double f_ratio = r2 / (1.0 - r2) * dof / p_count;
  if (!(f_ratio > kDecayF)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "no free decay found: the best-fitting oscillator explains only " +
                          fmt("%.1f", 100.0 * f.r_squared) + " % of the signal (noise without a decay?)",
                      source);
  }
  const double fd_fit = damped_frequency_hz(f.mode.natural_frequency_hz, f.mode.damping_ratio);
  const double cycles = fd_fit * (tw.back() - tw.front());
  if (f.mode.damping_ratio < 0.2 && cycles < 1.0) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few cycles: the analysed window holds " + fmt("%.2f", cycles) +
                          " cycles of the " + fmt("%.4g", fd_fit) + " Hz oscillation, need at least 1",
                      source);
  }
  if (!(f.mode.natural_frequency_hz < fs / 2.0)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the identified frequency " + fmt("%.4g", f.mode.natural_frequency_hz) +
                          " Hz is above the Nyquist frequency: the record is undersampled",
                      source);
  }
  const double decay_ratio = std::exp(-f.mode.damping_ratio * kTwoPi * f.mode.natural_frequency_hz *
                                      (tw.back() - tw.front()));
  if (decay_ratio > kHardlyDecays) {
    warnings.push_back("the oscillation hardly decays in the analysed window (to " +
                       fmt("%.1f", 100 * decay_ratio) + " %): the damping estimate is weak");
  }
  return {};
}

}  // namespace detail

namespace {

using namespace detail;

// Why f_n and zeta are not determined at all, if they are not (empty otherwise): the slow
// exponential hardly decays in the window (it cannot be told from the offset; the one decay the
// record shows is the fast one's), or the interval of zeta is open above.
std::string undetermined_reason(std::span<const double> tw, const DecayFitResult& f,
                                const ProfileInterval& pi, bool wide_z) {
  const double z = f.mode.damping_ratio, fn = f.mode.natural_frequency_hz;
  const double slow_decay = slow_rate_per_s(fn, z) * (tw.back() - tw.front());
  if (z > 1.0 && slow_decay < 0.1) {
    return "the slow exponential of the fitted over-damped response falls by only " +
           fmt("%.2g", 100.0 * (1.0 - std::exp(-slow_decay))) +
           " % over the window: it cannot be told from the offset, so f_n and zeta are "
           "not determined, only one decay rate (" +
           fmt("%.4g", kTwoPi * fn * (z + std::sqrt(z * z - 1.0))) + " 1/s)";
  }
  if (wide_z && !std::isfinite(pi.zeta_high)) {
    return "the record bounds zeta only from below (zeta >= " + fmt("%.3g", pi.zeta_low) +
           " at 95 %): f_n and zeta are not determined apart, only the slow decay rate " +
           fmt("%.4g", slow_rate_per_s(fn, z)) +
           " 1/s (the fast part of an over-damped response is over within a sample or "
           "two)";
  }
  return {};
}

// The time fit's estimate. Without oscillation the std from the curvature at the optimum can
// understate the uncertainty badly: over-damped, the fast exponential may be over within a
// sample or two, and then (f_n, zeta) slide along a ridge on which only the slow decay rate is
// fixed. The profile-likelihood interval of zeta says how far; where it is much wider than
// +-1.96 std, the std is widened to cover it (infinite where the interval is open).
Estimate time_fit_estimate(const DecayWindow& w, double fs, const DecayStartValues& start,
                           const DecayFitResult& f, std::vector<std::string>& warnings) {
  Estimate fit_est = estimate_from_fit(f);
  if (start.oscillating) return fit_est;
  const std::span<const double> tw = w.t;
  const Strided sub = strided(tw, w.x, fs, 0.0, kProfileSubsetSamples);
  const ProfileInterval pi =
      profile_interval(sub.t, sub.x, f.mode.natural_frequency_hz, f.mode.damping_ratio,
                       f.mode.damping_ratio_std, start.fit_drift, f.parameters);
  const double z = f.mode.damping_ratio, fn = f.mode.natural_frequency_hz;
  const double z_std = std::max(z - pi.zeta_low, pi.zeta_high - z) / 1.96;
  const double fn_std = std::max(fn - pi.fn_low, pi.fn_high - fn) / 1.96;
  fit_est.numbers.emplace_back("decay_rate_per_s", slow_rate_per_s(fn, z));
  fit_est.numbers.emplace_back("zeta_95_low", pi.zeta_low);
  fit_est.numbers.emplace_back("zeta_95_high", pi.zeta_high);
  // Each std is widened where the profile says far more (also where the curvature gave none).
  const auto wider = [](double profile, double curvature) {
    return !std::isnan(profile) && !(profile <= 1.5 * curvature);
  };
  const bool wide_z = wider(z_std, fit_est.damping_ratio_std);
  const bool wide_f = wider(fn_std, fit_est.natural_frequency_hz_std);
  const std::string undetermined = undetermined_reason(tw, f, pi, wide_z);
  if (!undetermined.empty()) {
    fit_est.damping_ratio_std = fit_est.natural_frequency_hz_std =
        std::numeric_limits<double>::infinity();
    warnings.push_back(undetermined + "; their std is infinite");
  } else if (wide_z || wide_f) {
    if (wide_z) fit_est.damping_ratio_std = z_std;
    if (wide_f) fit_est.natural_frequency_hz_std = fn_std;
    warnings.push_back(
        "f_n and zeta are poorly determined: the 95 % profile-likelihood interval of zeta is " +
        fmt("%.3g", pi.zeta_low) + " .. " + fmt("%.3g", pi.zeta_high) + " (f_n " +
        fmt("%.4g", pi.fn_low) + " .. " + fmt("%.4g", pi.fn_high) +
        " Hz), far from +-1.96 std of the curvature; the std covers it");
  }
  return fit_est;
}

// The log decrement over n cycles (with the half-cycle peaks it was taken from, for plots) and
// its regression (with the zeta-against-amplitude table), THEORY.md section 3.
std::pair<Estimate, Estimate> log_decrement_estimates(const LogDecrementResult& ld,
                                                      const DecayPeaks& peaks,
                                                      const DecayWindow& w, const DecaySignal& sig) {
  Estimate e;
  e.method = "log_decrement";
  e.damping_ratio = ld.damping_ratio_n_cycles;
  e.damped_frequency_hz = ld.damped_frequency_hz;
  e.natural_frequency_hz = ld.damped_frequency_hz /
                           std::sqrt(1.0 - ld.damping_ratio_n_cycles * ld.damping_ratio_n_cycles);
  e.numbers = {{"cycles", static_cast<double>(ld.cycles)}, {"delta", ld.delta_n_cycles}};
  // The half-cycle peaks in the analysed window, in the record's units (on the equilibrium
  // line), for plots: the heights the decrement was taken from.
  std::vector<double> peak_t, peak_x;
  for (const Peak& p : peaks.peaks) {
    if (p.time_s > w.t.back()) break;
    peak_t.push_back(p.time_s);
    peak_x.push_back(p.value + sig.line.a + sig.line.b * (p.time_s - sig.t[0]));  // on the line
  }
  e.series = {{"cycle_amplitude", ld.cycle_amplitude},
              {"cycle_delta", ld.cycle_delta},
              {"cycle_damping_ratio", ld.cycle_damping_ratio},
              {"cycle_period_s", ld.cycle_period_s},
              {"peak_time_s", std::move(peak_t)},
              {"peak_record_value", std::move(peak_x)}};

  Estimate r;
  r.method = "log_decrement_regression";
  r.damping_ratio = ld.damping_ratio_regression;
  r.damping_ratio_std = ld.damping_ratio_regression_std;
  r.damped_frequency_hz = ld.damped_frequency_hz;
  r.natural_frequency_hz = ld.natural_frequency_hz;
  const double dz = std::sqrt(std::max(0.0, 1.0 - ld.damping_ratio_regression * ld.damping_ratio_regression));
  r.natural_frequency_hz_std = ld.damped_frequency_hz_std / (dz > 0 ? dz : 1.0);
  r.numbers = {{"delta", ld.delta_regression},
               {"delta_std", ld.delta_regression_std},
               {"log_residual_rms", ld.log_residual_rms},
               {"cycles", static_cast<double>(ld.cycles)}};
  r.series = {{"table_amplitude", ld.table_amplitude},
              {"table_damping_ratio", ld.table_damping_ratio},
              {"table_damping_ratio_std", ld.table_damping_ratio_std},
              {"table_period_s", ld.table_period_s}};
  r.note = "zeta against amplitude in the series table_amplitude / table_damping_ratio";
  return {std::move(e), std::move(r)};
}

// Does the damping change with amplitude? Only amplitude classes well above the noise: near
// it, noise biases the peaks upwards and the decrement low, which would look like
// amplitude-dependent damping.
std::optional<std::string> amplitude_damping_warning(const LogDecrementResult& ld,
                                                     double residual_rms) {
  std::size_t last = ld.table_damping_ratio.size();
  while (last > 0 && ld.table_amplitude[last - 1] < kAmplitudeClassResiduals * residual_rms) --last;
  if (last < 2) return std::nullopt;
  const double z1 = ld.table_damping_ratio.front(), z2 = ld.table_damping_ratio[last - 1];
  const double s1 = ld.table_damping_ratio_std.front(), s2 = ld.table_damping_ratio_std[last - 1];
  const double se = std::hypot(s1, s2);
  if (!(std::abs(z1 - z2) > kDampingChange * std::max(z1, z2) &&
        std::abs(z1 - z2) > kDampingChangeStds * se && se > 0)) {
    return std::nullopt;
  }
  return "the damping changes with amplitude: zeta " + fmt("%.3g", z1) + " at amplitude " +
         fmt("%.3g", ld.table_amplitude.front()) + ", " + fmt("%.3g", z2) + " at " +
         fmt("%.3g", ld.table_amplitude[last - 1]) + " (not linear viscous damping)";
}

Estimate spectrum_peak_estimate(const DecaySpectrum& spec) {
  Estimate s;
  s.method = "spectrum_peak";
  s.damped_frequency_hz = spec.dominant_hz;
  s.note = "frequency of the largest spectral peak (Hann window, zero-padded FFT): f_d, not f_n";
  s.numbers = {{"noise_std", spec.noise_std}, {"peaks", static_cast<double>(spec.peaks.size())}};
  return s;
}

// The warnings of the final fit the report prints last: not converged, a harmonic, residual
// modes fitted alongside.
void fit_warnings(const TimeFit& tf, const SpectralModes& modes, std::vector<std::string>& warnings) {
  const DecayFitResult& f = tf.result;
  if (!f.converged) warnings.push_back("the time-domain fit did not converge: " + f.termination);
  if (modes.harmonic > 0.0) {
    warnings.push_back("the spectrum shows a harmonic at " + fmt("%.0f", modes.harmonic) +
                       " x f_d: the oscillator is not quite linear");
  }
  if (!tf.options.extra_modes.empty()) {
    warnings.push_back(std::to_string(tf.options.extra_modes.size()) +
                       " weaker mode(s) ride along; fitted alongside as nuisance modes (use "
                       "--band to choose another mode)");
  }
}

// The fit's modes (issue 21, item 6: the identified one with the estimate's own stds), its
// quality, the physical parameters, the curves and the report line.
void fit_outputs(Identification& id, const DecayFitResult& f, const Estimate& fit_est,
                 const DecayWindow& w, const IdentifyOptions& opt) {
  id.modes = detail::decay_fit_modes(f);
  for (auto& m : id.modes) {
    if (m.natural_frequency_hz != f.mode.natural_frequency_hz) continue;
    m.natural_frequency_hz_std = fit_est.natural_frequency_hz_std;
    m.damping_ratio_std = fit_est.damping_ratio_std;
  }
  id.fit = detail::fit_quality(f);
  if (opt.mass_kg) {
    id.physical = physical_parameters(*opt.mass_kg, f.mode.natural_frequency_hz, f.mode.damping_ratio,
                                      f.mode.natural_frequency_hz_std, f.mode.damping_ratio_std);
  }
  if (opt.keep_curves) {
    id.curves.x.assign(w.t.begin(), w.t.end());
    id.curves.data.assign(w.x.begin(), w.x.end());
    id.curves.fit = evaluate_free_decay(f, w.t);
  }
  id.report = "free decay of " + id.channel + ": f_n = " + fmt("%.6g", f.mode.natural_frequency_hz) +
              " Hz, zeta = " + fmt("%.5g", f.mode.damping_ratio) + " (time-domain fit over " +
              fmt("%.4g", w.t.front()) + " .. " + fmt("%.4g", w.t.back()) + " s, R^2 = " +
              fmt("%.4f", f.r_squared) + ")";
}

}  // namespace

Expected<Identification> identify_free_decay(const TimeRecord& rec, std::size_t channel,
                                             const IdentifyOptions& opt) {
  // The analysed signal and its equilibrium (THEORY.md section 2).
  Expected<DecaySignal> signal = decay_signal(rec, channel, opt);
  if (!signal) return std::unexpected(signal.error());
  const DecaySignal& sig = *signal;
  const double fs = sig.sample_rate_hz;
  Identification id;
  id.kind = "free_decay";
  id.source = rec.source;
  id.channel = rec.channels[channel].name;
  id.sample_rate_hz = fs;
  id.samples = sig.t.size();
  id.mass_kg = opt.mass_kg;
  if (opt.band) id.band = *opt.band;

  // The spectrum's look (dominant mode, noise), the decay's start, weaker modes, half-cycle
  // peaks and log decrement (THEORY.md section 3), the analysed window.
  const DecaySpectrum spec = decay_spectrum(sig, opt);
  const Expected<DecayStart> start = decay_start(sig, spec, opt, rec.source, id.warnings);
  if (!start) return std::unexpected(start.error());
  SpectralModes modes = weaker_modes(spec, fs, opt);
  const DecayPeaks peaks = decay_peaks(sig, spec, *start, modes, opt);
  const DecayWindow w = decay_window(sig, spec, *start, peaks);
  id.window_start_s = w.t.front();
  id.window_end_s = w.t.back();
  id.samples_used = w.t.size();

  // Start values and the nonlinear fit of the free response (THEORY.md section 2).
  const DecayStartValues sv = start_values(w, sig, spec, peaks, modes, opt);
  const Expected<TimeFit> tf = time_fit(w, fs, sv, modes, opt, rec.source);
  if (!tf) return std::unexpected(tf.error());
  const DecayFitResult& f = tf->result;
  std::optional<std::string> drift_message = frequency_drift_warning(w, fs, *tf);
  if (Expected<void> q = qualify_decay(w, fs, f, rec.source, id.warnings); !q) {
    return std::unexpected(q.error());
  }
  if (drift_message) add_suspicion(id, Suspicion::kNonlinear);
  if (drift_message) id.warnings.push_back(std::move(*drift_message));

  // The estimates; the time fit is recommended (THEORY.md section 7: it attains the bound).
  const Estimate fit_est = time_fit_estimate(w, fs, sv, f, id.warnings);
  id.estimates.push_back(fit_est);
  if (const Expected<LogDecrementResult>& ld = peaks.log_decrement) {
    auto [e, r] = log_decrement_estimates(*ld, peaks, w, sig);
    id.estimates.push_back(std::move(e));
    id.estimates.push_back(std::move(r));
    if (auto m = amplitude_damping_warning(*ld, f.residual_rms)) {
      id.warnings.push_back(std::move(*m));
      add_suspicion(id, Suspicion::kNonlinear);
    }
  }
  if (std::isfinite(spec.dominant_hz) && sv.oscillating) id.estimates.push_back(spectrum_peak_estimate(spec));
  id.recommended = fit_est;
  fit_outputs(id, f, fit_est, w, opt);
  fit_warnings(*tf, modes, id.warnings);
  // The damping model (pipeline/damping_model.cpp), the noise model and the status rules
  // (pipeline/qualify.cpp).
  if (peaks.log_decrement && sv.oscillating) detail::classify_damping(id, *peaks.log_decrement);
  detail::assess_decay(id, f, w.t, w.x);
  return id;
}

}  // namespace sdofid
