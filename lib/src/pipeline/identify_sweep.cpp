// identify_sweep: swept-sine input/output record -> f_n, zeta (THEORY.md sections 1, 4, 6).
//
// Frequency-domain route: estimate_frf (whole-record ratio by default) and identify_frf on the
// excited band. Time-domain route: fit_sweep, the oscillator driven by the measured input, started
// from the FRF route's estimate; it is the recommended estimate.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/check_options.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/dsp/spectrum.hpp"
#include "sdofid/fit/sweep.hpp"

namespace sdofid {
namespace {

std::string num(double v, int digits = 5) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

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

Expected<Identification> identify_sweep_impl(const TimeRecord& record, std::size_t input,
                                             std::size_t output, bool frequency_domain,
                                             const IdentifyOptions& options) {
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
  const auto& x = record.channels[input].values;
  const auto& y = record.channels[output].values;
  const std::string in_name = channel_label(record, input),
                    out_name = channel_label(record, output);
  if (x.size() != y.size() || (!record.time_s.empty() && x.size() != record.time_s.size())) {
    return make_error(
        ErrorCode::kNotIdentifiable,
        "the input '" + in_name + "' and output '" + out_name + "' have different lengths (" +
            std::to_string(x.size()) + " and " + std::to_string(y.size()) + " samples" +
            (record.time_s.empty() ? std::string(")")
                                   : ", time axis " + std::to_string(record.time_s.size()) + ")"),
        src);
  }
  const std::size_t n = x.size();
  if (n < 64) {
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
  for (const auto* v : {&x, &y}) {
    if (!std::all_of(v->begin(), v->end(), [](double a) { return std::isfinite(a); })) {
      return make_error(ErrorCode::kMalformedInput, "the sweep record holds a non-finite value",
                        src);
    }
  }
  auto constant = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo <= 1e-12 * std::max(std::abs(*lo), std::abs(*hi));
  };
  if (constant(x)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the input channel '" + in_name + "' is constant: the sweep excited nothing",
                      src);
  }
  if (constant(y)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the output channel '" + out_name + "' is constant: no response to identify",
                      src);
  }

  // ---- Frequency-domain route.
  auto est = estimate_frf(x, y, fs);
  if (!est) {
    Error e = est.error();
    if (e.file.empty()) e.file = src;
    return std::unexpected(std::move(e));
  }
  const Band excited = est->excited_band;
  est->frf.source = src;
  est->frf.name = out_name + "/" + in_name;

  IdentifyOptions fo = options;
  auto frf_id = identify_frf(est->frf, fo);
  std::optional<Error> frf_error;
  const std::string band_text = num(excited.low_hz, 4) + "-" + num(excited.high_hz, 4) + " Hz";
  if (!frf_id) {
    frf_error = frf_id.error();
    if (frf_error->code == ErrorCode::kNotIdentifiable) {
      frf_error->message =
          "no resonance in the band the sweep excited (" + band_text + "): " + frf_error->message;
    }
  } else if (!inside(excited, frf_id->recommended.natural_frequency_hz)) {
    frf_error = Error{ErrorCode::kNotIdentifiable,
                      "no resonance in the band the sweep excited (" + band_text +
                          "): the FRF fit puts f_n at " +
                          num(frf_id->recommended.natural_frequency_hz) + " Hz",
                      src};
  }
  if (frf_error && frf_error->file.empty()) frf_error->file = src;

  Identification id;
  std::vector<std::string> warnings;
  if (frf_id) {
    id = *frf_id;
    warnings = id.warnings;
  }
  id.kind = "sweep";
  id.source = src;
  id.channel = in_name + " -> " + out_name;
  id.model = std::string(to_string(options.model));
  id.window_start_s = record.time_s.size() == n ? record.time_s.front() : 0.0;
  id.window_end_s =
      record.time_s.size() == n ? record.time_s.back() : static_cast<double>(n - 1) / fs;
  id.sample_rate_hz = fs;
  id.samples = n;
  id.samples_used = n;
  id.mass_kg = options.mass_kg;
  // The FRF estimator's description on every FRF-route estimate.
  const std::vector<std::pair<std::string, double>> frf_numbers{
      {"excited_band_low_hz", excited.low_hz},
      {"excited_band_high_hz", excited.high_hz},
      {"frequency_resolution_hz", est->frequency_resolution_hz},
      {"frf_segments", static_cast<double>(est->segments)},
      {"frf_lines", static_cast<double>(est->frf.size())}};
  auto describe = [&](Estimate& e) {
    e.note = e.note.empty() ? "FRF: " + est->description : e.note + "; FRF: " + est->description;
    e.numbers.insert(e.numbers.end(), frf_numbers.begin(), frf_numbers.end());
  };
  for (auto& e : id.estimates) describe(e);
  if (frf_id) describe(id.recommended);

  auto frf_warnings = [&](double fn, double zeta) {
    const double coh = coherence_near(est->frf, fn, zeta);
    if (std::isfinite(coh) && coh < 0.8) {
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
  };

  if (frequency_domain) {
    if (frf_error) return std::unexpected(*frf_error);
    frf_warnings(id.recommended.natural_frequency_hz, id.recommended.damping_ratio);
    id.warnings = std::move(warnings);
    id.report = "sweep (" + id.model +
                ", frequency domain): f_n = " + num(id.recommended.natural_frequency_hz, 6) +
                " Hz, zeta = " + num(id.recommended.damping_ratio, 4) + " (" +
                id.recommended.method + "); FRF: " + est->description;
    return id;
  }

  // ---- Time-domain route.
  if (!has_time_domain_model(options.model)) {
    if (frf_error) return std::unexpected(*frf_error);
    warnings.push_back("the " + id.model +
                       " shape has no time-domain model (improper transfer function); the "
                       "FRF-route estimate is recommended");
    frf_warnings(id.recommended.natural_frequency_hz, id.recommended.damping_ratio);
    id.warnings = std::move(warnings);
    return id;
  }
  std::vector<double> xt = x, yt = y;
  if (options.band) {
    // Filtering input and output alike keeps y = h * x (the filter commutes with the oscillator)
    // while removing other modes and out-of-band noise.
    xt = bandpass(x, fs, options.band->low_hz, options.band->high_hz);
    yt = bandpass(y, fs, options.band->low_hz, options.band->high_hz);
  }
  std::vector<std::pair<double, double>> starts;
  if (frf_id && frf_id->recommended.valid &&
      std::isfinite(frf_id->recommended.natural_frequency_hz) &&
      std::isfinite(frf_id->recommended.damping_ratio)) {
    starts.emplace_back(frf_id->recommended.natural_frequency_hz,
                        std::clamp(frf_id->recommended.damping_ratio, 1e-4, 2.0));
  }
  // Fallbacks: the largest |H|, and the line where H stands out most from the noise, the
  // largest |H| sqrt(S_xx) (the output's amplitude): near the edges of the excited band the
  // input is weak and output noise over it makes |H| large (at 10 dB SNR often larger than the
  // resonance).
  std::vector<double> input_amplitude(est->input_power.size());
  for (std::size_t k = 0; k < input_amplitude.size(); ++k) {
    input_amplitude[k] = std::sqrt(std::max(0.0, est->input_power[k]));
  }
  for (const auto& start : {peak_start(est->frf, input_amplitude), peak_start(est->frf)}) {
    const bool seen = std::any_of(starts.begin(), starts.end(), [&](const auto& s) {
      return std::abs(s.first - start.first) <= 0.01 * start.first;
    });
    if (!seen) starts.push_back(start);
  }

  std::optional<SweepFitResult> best;
  std::string fit_failure;
  bool fit_outside_band = false;
  // Every distinct start is tried and the best fit kept: the time-domain likelihood decides
  // where the FRF route and the peaks disagree (a narrow noise peak at the edge of the band
  // can pass for a resonance there too).
  for (const auto& [f0, z0] : starts) {
    SweepFitOptions so;
    so.model = options.model;
    so.initial_natural_frequency_hz = std::min(f0, 0.49 * fs);
    so.initial_damping_ratio = z0;
    so.max_iterations = options.max_iterations;
    so.keep_fitted = options.keep_curves;
    auto r = fit_sweep(xt, yt, fs, so);
    if (!r) {
      fit_failure = r.error().message;
      continue;
    }
    const bool usable = inside(excited, r->fitted.natural_frequency_hz);
    if (!usable) {
      fit_outside_band = true;
      fit_failure = "the time fit put f_n at " + num(r->fitted.natural_frequency_hz) +
                    " Hz, outside the excited band " + num(excited.low_hz, 4) + "-" +
                    num(excited.high_hz, 4) + " Hz";
      continue;
    }
    if (!best || (r->quality.converged && !best->quality.converged) ||
        (r->quality.converged == best->quality.converged &&
         r->quality.residual_rms < best->quality.residual_rms)) {
      best = std::move(*r);
    }
  }
  if (!best) {
    if (frf_error && frf_error->code == ErrorCode::kNotIdentifiable) {
      return std::unexpected(*frf_error);
    }
    if (fit_outside_band) {
      return make_error(ErrorCode::kNotIdentifiable,
                        "no resonance in the band the sweep excited: " + fit_failure, src);
    }
    if (frf_error) return std::unexpected(*frf_error);
    warnings.push_back("the time-domain fit failed (" + fit_failure +
                       "); the FRF-route estimate is recommended");
    frf_warnings(id.recommended.natural_frequency_hz, id.recommended.damping_ratio);
    id.warnings = std::move(warnings);
    return id;
  }

  Estimate te = time_estimate(*best);
  if (options.band) te.note += "; input and output band-passed alike";
  const std::vector<Estimate> frf_estimates = id.estimates;
  id.estimates.clear();
  id.estimates.push_back(te);
  id.estimates.insert(id.estimates.end(), frf_estimates.begin(), frf_estimates.end());
  if (frf_error) {
    warnings.push_back("the FRF route gave no estimate (" + frf_error->message +
                       "); the time fit was started from the FRF's peaks");
  } else {
    const Estimate& fr = frf_id->recommended;
    const double dfn = std::abs(fr.natural_frequency_hz - te.natural_frequency_hz);
    const double dz = std::abs(fr.damping_ratio - te.damping_ratio);
    if (dfn > 0.5 * te.damping_ratio * te.natural_frequency_hz || dz > 0.2 * te.damping_ratio) {
      warnings.push_back("the FRF route (f_n = " + num(fr.natural_frequency_hz) +
                         " Hz, zeta = " + num(fr.damping_ratio, 4) +
                         ") disagrees with the time fit: leakage of a fast sweep, a response "
                         "that has not died out by the record's end, or a poor FRF fit");
    }
  }
  frf_warnings(te.natural_frequency_hz, te.damping_ratio);
  if (!best->quality.converged) {
    warnings.push_back("the time-domain fit did not converge: " + best->quality.termination);
  }
  if (std::isfinite(best->quality.r_squared) && best->quality.r_squared < 0.5) {
    warnings.push_back("the time-domain model explains little of the output (R^2 = " +
                       num(best->quality.r_squared, 3) + ")");
  }
  id.recommended = te;
  id.fit = best->quality;
  id.band = options.band ? *options.band : excited;
  id.physical.reset();
  if (options.mass_kg) {
    id.physical = physical_parameters(*options.mass_kg, te.natural_frequency_hz, te.damping_ratio);
  }
  if (options.keep_curves) {
    id.curves = Curves{};
    id.curves.x = record.time_s.size() == n ? record.time_s : std::vector<double>{};
    if (id.curves.x.empty()) {
      for (std::size_t k = 0; k < n; ++k) id.curves.x.push_back(static_cast<double>(k) / fs);
    }
    id.curves.data = yt;
    id.curves.fit = best->model_output;
  }
  id.warnings = std::move(warnings);
  id.report =
      "sweep (" + id.model + ", time-domain fit): f_n = " + num(te.natural_frequency_hz, 7) +
      " +- " + num(te.natural_frequency_hz_std, 2) + " Hz, zeta = " + num(te.damping_ratio, 5) +
      " +- " + num(te.damping_ratio_std, 2) + ", R^2 = " + num(best->quality.r_squared, 4) + ", " +
      std::to_string(best->quality.iterations) + " iterations; FRF: " + est->description;
  return id;
}

}  // namespace

Expected<Identification> identify_sweep(const TimeRecord& record, std::size_t input,
                                        std::size_t output, bool frequency_domain,
                                        const IdentifyOptions& options) {
  try {
    if (auto ok = detail::check_options(options, record); !ok) return std::unexpected(ok.error());
    return identify_sweep_impl(record, input, output, frequency_domain, options);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, std::string("identify_sweep failed: ") + e.what(),
                      record.source);
  } catch (...) {
    return make_error(ErrorCode::kInternal, "identify_sweep failed: unknown exception",
                      record.source);
  }
}

}  // namespace sdofid
