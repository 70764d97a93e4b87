// identify_sweep: swept-sine input/output record -> f_n, zeta (THEORY.md sections 1, 4, 6), as
// named stages (all in this file):
//   sweep_signals      -> SweepSignals   the checked input and output channels, the sample rate
//   sweep_frf_route    -> SweepFrfRoute  estimate_frf (whole-record ratio by default) and
//                                        identify_frf on the excited band; why it gave no estimate
//   sweep_identification                 the FRF route's Identification, relabelled as a sweep
//   time_fit_starts    -> starts         the FRF route's estimate, the largest |H| (weighted by the
//                                        input's amplitude, and not)
//   best_time_fit      -> SweepTimeFit   fit_sweep, the oscillator driven by the measured input,
//                                        from every start; the best fit inside the excited band
//   recommend_time_fit                   the time fit is the recommended estimate (its warnings)
//   frf_route_answer                     the FRF route's result when it is the answer
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "output/format.hpp"
#include "pipeline/check_options.hpp"
#include "pipeline/modes.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/qualify.hpp"
#include "sdofid/dsp/spectrum.hpp"
#include "sdofid/fit/sweep.hpp"

namespace sdofid {
namespace {

std::string num(double v, int digits = 5) { return detail::significant(v, digits); }

std::string channel_label(const TimeRecord& r, std::size_t i) {
  const Channel& c = r.channels[i];
  return c.name.empty() ? "column " + std::to_string(c.file_column) : c.name;
}

// A crude start for the time fit, beside identify_frf's: the largest |H| (5-line average), each
// line weighted by `weight` when given, and the half-power width of |H| around it (THEORY.md
// section 5, eq. 105), clipped to a sane range.
std::pair<double, double> peak_start(const FrfRecord& frf, std::span<const double> weight = {}) {
  const std::size_t n = frf.size();
  std::vector<double> mag(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    double s = 0.0;
    int c = 0;
    for (std::size_t j = k >= 2 ? k - 2 : 0; j < std::min(n, k + 3); ++j, ++c) {
      s += std::abs(frf.response[j]);
    }
    mag[k] = s / c;
  }
  std::size_t kp = 0;
  for (std::size_t k = 1; k < n; ++k) {
    const double wk = weight.size() == n ? weight[k] : 1.0,
                 wp = weight.size() == n ? weight[kp] : 1.0;
    if (mag[k] * wk > mag[kp] * wp) kp = k;
  }
  const double level = mag[kp] / std::sqrt(2.0);
  std::size_t lo = kp, hi = kp;
  while (lo > 0 && mag[lo] > level) --lo;
  while (hi + 1 < n && mag[hi] > level) ++hi;
  const double fp = frf.frequency_hz[kp];
  const double zeta = (frf.frequency_hz[hi] - frf.frequency_hz[lo]) / (2.0 * fp);
  return {fp, std::clamp(zeta, 1e-3, 0.5)};
}

// Mean coherence over the lines of [f_n (1 - zeta), f_n (1 + zeta)] (at least the nearest 3).
double coherence_near(const FrfRecord& frf, double fn, double zeta) {
  if (frf.coherence.empty()) return kNaN;
  double s = 0.0;
  std::size_t c = 0;
  for (std::size_t k = 0; k < frf.size(); ++k) {
    if (std::abs(frf.frequency_hz[k] - fn) <= std::max(zeta, 0.0) * fn) {
      s += frf.coherence[k];
      ++c;
    }
  }
  if (c < 3) {
    const auto it = std::lower_bound(frf.frequency_hz.begin(), frf.frequency_hz.end(), fn);
    const std::size_t k = static_cast<std::size_t>(it - frf.frequency_hz.begin());
    s = 0.0;
    c = 0;
    for (std::size_t j = k >= 1 ? k - 1 : 0; j < std::min(frf.size(), k + 2); ++j, ++c) {
      s += frf.coherence[j];
    }
  }
  return c > 0 ? s / static_cast<double>(c) : kNaN;
}

bool inside(const Band& b, double f) {
  return f >= b.low_hz && f <= b.high_hz;
}

Estimate time_estimate(const SweepFitResult& r) {
  Estimate e;
  e.method = "sweep_time_fit";
  e.natural_frequency_hz = r.fitted.natural_frequency_hz;
  e.natural_frequency_hz_std = r.natural_frequency_hz_std;
  e.damping_ratio = r.fitted.damping_ratio;
  e.damping_ratio_std = r.damping_ratio_std;
  e.damped_frequency_hz = damped_frequency_hz(e.natural_frequency_hz, e.damping_ratio);
  e.valid = true;
  e.note =
      "oscillator driven by the measured input, exact first-order-hold "
      "discretisation";
  e.numbers = {{"gain", r.fitted.gain},
               {"gain_std", r.gain_std},
               {"offset", r.fitted.offset},
               {"offset_std", r.offset_std},
               {"initial_q", r.fitted.initial_state[0]},
               {"initial_q_dot", r.fitted.initial_state[1]},
               {"correlation_fn_zeta", r.correlation_fn_zeta},
               {"r_squared", r.quality.r_squared},
               {"nrmse", r.quality.nrmse},
               {"residual_rms", r.quality.residual_rms}};
  if (!r.covariance_ok) e.note += "; standard errors unavailable (singular covariance)";
  return e;
}

// Tuning constants of the sweep route.
constexpr std::size_t kMinSweepSamples = 64;  // a sweep needs a few cycles of several lines
constexpr double kConstantRelative = 1e-12;   // max - min within 1e-12 of |x|: constant (rounding)
constexpr double kLowSweepCoherence = 0.8;    // gamma^2 < 0.8: the FRF line's noise is > 25 % of it
constexpr double kSameStart = 0.01;           // starts within 1 % of f_n are one start
constexpr double kMaxStartFraction = 0.49;    // the fit's start below 0.49 fs (Nyquist, a margin)
constexpr double kDisagreeBandwidths = 0.5;   // the routes disagree: f_n by half a half-power band
constexpr double kDisagreeZeta = 0.2;         // ... or zeta by 20 %
constexpr double kLowRSquared = 0.5;          // the model explains less than half the output

// Stage 1: the sweep's checked input and output.
struct SweepSignals {
  const std::vector<double>* x = nullptr;  ///< input
  const std::vector<double>* y = nullptr;  ///< output
  std::string in_name, out_name;
  double sample_rate_hz = 0.0;
  std::size_t size() const { return x->size(); }
};

Expected<void> check_sweep_values(const SweepSignals& s, const std::string& src) {
  for (const auto* v : {s.x, s.y}) {
    if (!std::all_of(v->begin(), v->end(), [](double a) { return std::isfinite(a); })) {
      return make_error(ErrorCode::kMalformedInput, "the sweep record holds a non-finite value",
                        src);
    }
  }
  auto constant = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo <= kConstantRelative * std::max(std::abs(*lo), std::abs(*hi));
  };
  if (constant(*s.x)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the input channel '" + s.in_name + "' is constant: the sweep excited nothing",
                      src);
  }
  if (constant(*s.y)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the output channel '" + s.out_name + "' is constant: no response to identify",
                      src);
  }
  return {};
}

Expected<SweepSignals> sweep_signals(const TimeRecord& record, std::size_t input,
                                     std::size_t output) {
  const std::string& src = record.source;
  if (input >= record.channels.size() || output >= record.channels.size()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the sweep's input or output channel does not exist (the record has " +
                          std::to_string(record.channels.size()) + " channels)",
                      src);
  }
  if (input == output) {
    return make_error(ErrorCode::kInvalidArgument,
                      "a sweep needs two different channels for input and output", src);
  }
  SweepSignals s;
  s.x = &record.channels[input].values;
  s.y = &record.channels[output].values;
  s.in_name = channel_label(record, input);
  s.out_name = channel_label(record, output);
  const std::size_t nx = s.x->size(), ny = s.y->size();
  if (nx != ny || (!record.time_s.empty() && nx != record.time_s.size())) {
    return make_error(
        ErrorCode::kNotIdentifiable,
        "the input '" + s.in_name + "' and output '" + s.out_name + "' have different lengths (" +
            std::to_string(nx) + " and " + std::to_string(ny) + " samples" +
            (record.time_s.empty() ? std::string(")")
                                   : ", time axis " + std::to_string(record.time_s.size()) + ")"),
        src);
  }
  const std::size_t n = nx;
  if (n < kMinSweepSamples) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few samples for a sweep (" + std::to_string(n) + ", need 64)", src);
  }
  double fs = record.sample_rate_hz;
  if (!(fs > 0.0) && record.time_s.size() == n && record.time_s.back() > record.time_s.front()) {
    fs = static_cast<double>(n - 1) / (record.time_s.back() - record.time_s.front());
  }
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    return make_error(ErrorCode::kInvalidArgument, "the record has no valid sample rate", src);
  }
  s.sample_rate_hz = fs;
  if (Expected<void> ok = check_sweep_values(s, src); !ok) return std::unexpected(ok.error());
  return s;
}

// Stage 2: the frequency-domain route, estimate_frf and identify_frf on the excited band.
struct SweepFrfRoute {
  FrfEstimate estimate;
  Band excited;
  Expected<Identification> identification = Identification{};
  std::optional<Error> error;  ///< why the FRF route gave no usable estimate
};

Expected<SweepFrfRoute> sweep_frf_route(const SweepSignals& s, const IdentifyOptions& options,
                                        const std::string& src) {
  auto est = estimate_frf(*s.x, *s.y, s.sample_rate_hz);
  if (!est) {
    Error e = est.error();
    if (e.file.empty()) e.file = src;
    return std::unexpected(std::move(e));
  }
  SweepFrfRoute r;
  r.estimate = std::move(*est);
  r.excited = r.estimate.excited_band;
  r.estimate.frf.source = src;
  r.estimate.frf.name = s.out_name + "/" + s.in_name;
  r.identification = identify_frf(r.estimate.frf, options);
  const std::string band_text = num(r.excited.low_hz, 4) + "-" + num(r.excited.high_hz, 4) + " Hz";
  if (!r.identification) {
    r.error = r.identification.error();
    if (r.error->code == ErrorCode::kNotIdentifiable) {
      r.error->message =
          "no resonance in the band the sweep excited (" + band_text + "): " + r.error->message;
    }
  } else if (!inside(r.excited, r.identification->recommended.natural_frequency_hz)) {
    r.error = Error{ErrorCode::kNotIdentifiable,
                    "no resonance in the band the sweep excited (" + band_text +
                        "): the FRF fit puts f_n at " +
                        num(r.identification->recommended.natural_frequency_hz) + " Hz",
                    src};
  }
  if (r.error && r.error->file.empty()) r.error->file = src;
  return r;
}

// The identification as the FRF route leaves it, relabelled as a sweep: every FRF-route
// estimate carries the FRF estimator's description.
Identification sweep_identification(const TimeRecord& record, const SweepSignals& s,
                                    const SweepFrfRoute& route, const IdentifyOptions& options) {
  const std::size_t n = s.size();
  const double fs = s.sample_rate_hz;
  Identification id;
  if (route.identification) id = *route.identification;
  id.kind = "sweep";
  id.source = record.source;
  id.channel = s.in_name + " -> " + s.out_name;
  id.model = std::string(to_string(*options.model));
  id.window_start_s = record.time_s.size() == n ? record.time_s.front() : 0.0;
  id.window_end_s =
      record.time_s.size() == n ? record.time_s.back() : static_cast<double>(n - 1) / fs;
  id.sample_rate_hz = fs;
  id.samples = n;
  id.samples_used = n;
  id.mass_kg = options.mass_kg;
  const FrfEstimate& est = route.estimate;
  const std::vector<std::pair<std::string, double>> frf_numbers{
      {"excited_band_low_hz", route.excited.low_hz},
      {"excited_band_high_hz", route.excited.high_hz},
      {"frequency_resolution_hz", est.frequency_resolution_hz},
      {"frf_segments", static_cast<double>(est.segments)},
      {"frf_lines", static_cast<double>(est.frf.size())}};
  auto describe = [&](Estimate& e) {
    e.note = e.note.empty() ? "FRF: " + est.description : e.note + "; FRF: " + est.description;
    e.numbers.insert(e.numbers.end(), frf_numbers.begin(), frf_numbers.end());
  };
  for (auto& e : id.estimates) describe(e);
  if (route.identification) describe(id.recommended);
  return id;
}

// The warnings about the FRF's quality at the resonance (f_n, zeta): low coherence, a
// half-power band the sweep did not cover.
void excitation_warnings(const SweepFrfRoute& route, double fn, double zeta,
                         std::vector<std::string>& warnings) {
  const Band& excited = route.excited;
  const double coh = coherence_near(route.estimate.frf, fn, zeta);
  if (std::isfinite(coh) && coh < kLowSweepCoherence) {
    warnings.push_back("low coherence (" + num(coh, 3) +
                       ") around the resonance: noise, nonlinearity or an unmeasured input; "
                       "the FRF-route estimates are less reliable");
  }
  if (zeta < 1.0 && (fn * (1.0 - zeta) < excited.low_hz || fn * (1.0 + zeta) > excited.high_hz)) {
    warnings.push_back("the excited band " + num(excited.low_hz, 4) + "-" +
                       num(excited.high_hz, 4) +
                       " Hz does not cover the resonance's half-power band (f_n = " + num(fn) +
                       " Hz, zeta = " + num(zeta, 4) + "): the estimate extrapolates");
  }
}

// Stage 3: the time fit's starts: the FRF route's estimate, then the largest |H| weighted by
// the input's amplitude and the largest |H| (near the edges of the excited band the input is
// weak and output noise over it makes |H| large: at 10 dB SNR often larger than the resonance).
std::vector<std::pair<double, double>> time_fit_starts(const SweepFrfRoute& route) {
  std::vector<std::pair<double, double>> starts;
  const Expected<Identification>& frf_id = route.identification;
  if (frf_id && frf_id->recommended.valid &&
      std::isfinite(frf_id->recommended.natural_frequency_hz) &&
      std::isfinite(frf_id->recommended.damping_ratio)) {
    starts.emplace_back(frf_id->recommended.natural_frequency_hz,
                        std::clamp(frf_id->recommended.damping_ratio, 1e-4, 2.0));
  }
  const FrfEstimate& est = route.estimate;
  std::vector<double> input_amplitude(est.input_power.size());
  for (std::size_t k = 0; k < input_amplitude.size(); ++k) {
    input_amplitude[k] = std::sqrt(std::max(0.0, est.input_power[k]));
  }
  for (const auto& start : {peak_start(est.frf, input_amplitude), peak_start(est.frf)}) {
    const bool seen = std::any_of(starts.begin(), starts.end(), [&](const auto& s) {
      return std::abs(s.first - start.first) <= kSameStart * start.first;
    });
    if (!seen) starts.push_back(start);
  }
  return starts;
}

// Stage 4: the best time fit over the starts (converged first, then the smaller residual), of
// those with f_n inside the excited band.
struct SweepTimeFit {
  std::optional<SweepFitResult> best;
  std::string failure;        ///< why the last rejected start failed
  bool outside_band = false;  ///< some fit put f_n outside the excited band
};

SweepTimeFit best_time_fit(const std::vector<double>& xt, const std::vector<double>& yt, double fs,
                           const std::vector<std::pair<double, double>>& starts,
                           const Band& excited, const IdentifyOptions& options) {
  SweepTimeFit out;
  // Every distinct start is tried and the best fit kept: the time-domain likelihood decides
  // where the FRF route and the peaks disagree (a narrow noise peak at the edge of the band
  // can pass for a resonance there too).
  for (const auto& [f0, z0] : starts) {
    SweepFitOptions so;
    so.model = *options.model;
    so.initial_natural_frequency_hz = std::min(f0, kMaxStartFraction * fs);
    so.initial_damping_ratio = z0;
    so.max_iterations = options.max_iterations;
    so.keep_fitted = options.keep_curves;
    auto r = fit_sweep(xt, yt, fs, so);
    if (!r) {
      out.failure = r.error().message;
      continue;
    }
    if (!inside(excited, r->fitted.natural_frequency_hz)) {
      out.outside_band = true;
      out.failure = "the time fit put f_n at " + num(r->fitted.natural_frequency_hz) +
                    " Hz, outside the excited band " + num(excited.low_hz, 4) + "-" +
                    num(excited.high_hz, 4) + " Hz";
      continue;
    }
    const auto& best = out.best;
    if (!best || (r->quality.converged && !best->quality.converged) ||
        (r->quality.converged == best->quality.converged &&
         r->quality.residual_rms < best->quality.residual_rms)) {
      out.best = std::move(*r);
    }
  }
  return out;
}

// The warnings of the time route: the FRF route failed or disagrees, the FRF's quality, the
// fit's convergence and R^2.
void time_route_warnings(const SweepFrfRoute& route, const Estimate& te, const SweepFitResult& best,
                         std::vector<std::string>& warnings) {
  if (route.error) {
    warnings.push_back("the FRF route gave no estimate (" + route.error->message +
                       "); the time fit was started from the FRF's peaks");
  } else {
    const Estimate& fr = route.identification->recommended;
    const double dfn = std::abs(fr.natural_frequency_hz - te.natural_frequency_hz);
    const double dz = std::abs(fr.damping_ratio - te.damping_ratio);
    if (dfn > kDisagreeBandwidths * te.damping_ratio * te.natural_frequency_hz ||
        dz > kDisagreeZeta * te.damping_ratio) {
      warnings.push_back("the FRF route (f_n = " + num(fr.natural_frequency_hz) +
                         " Hz, zeta = " + num(fr.damping_ratio, 4) +
                         ") disagrees with the time fit: leakage of a fast sweep, a response "
                         "that has not died out by the record's end, or a poor FRF fit");
    }
  }
  excitation_warnings(route, te.natural_frequency_hz, te.damping_ratio, warnings);
  if (!best.quality.converged) {
    warnings.push_back("the time-domain fit did not converge: " + best.quality.termination);
  }
  if (std::isfinite(best.quality.r_squared) && best.quality.r_squared < kLowRSquared) {
    warnings.push_back("the time-domain model explains little of the output (R^2 = " +
                       num(best.quality.r_squared, 3) + ")");
  }
}

// The time fit is the recommended estimate, first among the FRF route's.
void recommend_time_fit(const TimeRecord& record, const SweepFrfRoute& route,
                        const SweepFitResult& best, const std::vector<double>& yt,
                        const IdentifyOptions& options, Identification& id,
                        std::vector<std::string>& warnings) {
  const std::size_t n = id.samples;
  const double fs = id.sample_rate_hz;
  Estimate te = time_estimate(best);
  if (options.band) te.note += "; input and output band-passed alike";
  id.estimates.insert(id.estimates.begin(), te);
  time_route_warnings(route, te, best, warnings);
  id.recommended = te;
  id.fit = best.quality;
  id.band = options.band ? *options.band : route.excited;
  id.physical.reset();
  if (options.mass_kg) {
    id.physical = physical_parameters(*options.mass_kg, te.natural_frequency_hz, te.damping_ratio,
                                      te.natural_frequency_hz_std, te.damping_ratio_std);
  }
  if (options.keep_curves) {
    id.curves = Curves{};
    id.curves.x = record.time_s.size() == n ? record.time_s : std::vector<double>{};
    if (id.curves.x.empty()) {
      for (std::size_t k = 0; k < n; ++k) id.curves.x.push_back(static_cast<double>(k) / fs);
    }
    id.curves.data = yt;
    id.curves.fit = best.model_output;
  }
  id.report =
      "sweep (" + id.model + ", time-domain fit): f_n = " + num(te.natural_frequency_hz, 7) +
      " +- " + num(te.natural_frequency_hz_std, 2) + " Hz, zeta = " + num(te.damping_ratio, 5) +
      " +- " + num(te.damping_ratio_std, 2) + ", R^2 = " + num(best.quality.r_squared, 4) + ", " +
      std::to_string(best.quality.iterations) + " iterations; FRF: " + route.estimate.description;
}

// The FRF route's result, when it is the answer (frequency domain asked for, no time-domain
// model, or a failed time fit): its error if it has one, else it with `note` (may be empty)
// and the excitation warnings.
Expected<Identification> frf_route_answer(const SweepFrfRoute& route, Identification id,
                                          std::vector<std::string> warnings,
                                          const std::string& note) {
  if (route.error) return std::unexpected(*route.error);
  if (!note.empty()) warnings.push_back(note);
  excitation_warnings(route, id.recommended.natural_frequency_hz, id.recommended.damping_ratio, warnings);
  id.warnings = std::move(warnings);
  return id;
}

Expected<Identification> identify_sweep_impl(const TimeRecord& record, std::size_t input,
                                             std::size_t output, bool frequency_domain,
                                             const IdentifyOptions& options) {
  const std::string& src = record.source;
  const Expected<SweepSignals> sig = sweep_signals(record, input, output);
  if (!sig) return std::unexpected(sig.error());
  const double fs = sig->sample_rate_hz;
  // The frequency-domain route (THEORY.md sections 4-5).
  const Expected<SweepFrfRoute> route = sweep_frf_route(*sig, options, src);
  if (!route) return std::unexpected(route.error());
  Identification id = sweep_identification(record, *sig, *route, options);
  std::vector<std::string> warnings = id.warnings;
  if (frequency_domain) {
    Expected<Identification> a = frf_route_answer(*route, std::move(id), std::move(warnings), "");
    if (a) {
      a->report = "sweep (" + a->model + ", frequency domain): f_n = " +
                  num(a->recommended.natural_frequency_hz, 6) + " Hz, zeta = " +
                  num(a->recommended.damping_ratio, 4) + " (" + a->recommended.method +
                  "); FRF: " + route->estimate.description;
    }
    return a;
  }
  // The time-domain route (THEORY.md sections 1 and 6): the oscillator driven by the input.
  if (!has_time_domain_model(*options.model)) {
    const std::string note = "the " + id.model +
                             " shape has no time-domain model (improper transfer function); the "
                             "FRF-route estimate is recommended";
    return frf_route_answer(*route, std::move(id), std::move(warnings), note);
  }
  std::vector<double> xt = *sig->x, yt = *sig->y;
  if (options.band) {
    // Filtering input and output alike keeps y = h * x (the filter commutes with the oscillator)
    // while removing other modes and out-of-band noise.
    xt = bandpass(*sig->x, fs, options.band->low_hz, options.band->high_hz);
    yt = bandpass(*sig->y, fs, options.band->low_hz, options.band->high_hz);
  }
  const SweepTimeFit tf = best_time_fit(xt, yt, fs, time_fit_starts(*route), route->excited, options);
  if (!tf.best) {
    if (route->error && route->error->code == ErrorCode::kNotIdentifiable) {
      return std::unexpected(*route->error);
    }
    if (tf.outside_band) {
      return make_error(ErrorCode::kNotIdentifiable,
                        "no resonance in the band the sweep excited: " + tf.failure, src);
    }
    return frf_route_answer(*route, std::move(id), std::move(warnings),
                            "the time-domain fit failed (" + tf.failure +
                                "); the FRF-route estimate is recommended");
  }
  recommend_time_fit(record, *route, *tf.best, yt, options, id, warnings);
  id.warnings = std::move(warnings);
  return id;
}

}  // namespace

Expected<Identification> identify_sweep(const TimeRecord& record, std::size_t input,
                                        std::size_t output, bool frequency_domain,
                                        const IdentifyOptions& options) {
  try {
    if (auto ok = detail::check_options(options, record); !ok) return std::unexpected(ok.error());
    // The shape: as given, else receptance (a force input).
    IdentifyOptions resolved = options;
    resolved.model = options.model.value_or(FrfModel::kReceptance);
    auto id = identify_sweep_impl(record, input, output, frequency_domain, resolved);
    if (!id) return id;
    id->model_source = options.model ? ModelSource::kOption : ModelSource::kDefault;
    id->modes = {detail::mode_of(id->recommended)};  // the one mode a sweep's fit holds
    qualify(*id);  // the status rules (pipeline/qualify.cpp)
    return id;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, std::string("identify_sweep failed: ") + e.what(),
                      record.source);
  } catch (...) {
    return make_error(ErrorCode::kInternal, "identify_sweep failed: unknown exception",
                      record.source);
  }
}

}  // namespace sdofid
