// identify_impact: a hammer test, force pulse and response(s) (issue 21, item 2).
//   the pulse -> the free decay after it (time domain) -> H1 of the windowed hit, fitted (the
//   exponential window's damping removed) -> the estimate with the smaller standard errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "output/format.hpp"
#include "pipeline/modes.hpp"
#include "sdofid/dsp/pulse.hpp"
#include "sdofid/fit/sweep.hpp"
#include "sdofid/pipeline/identify_multi.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

std::string num(double v, int digits = 5) { return detail::significant(v, digits); }

// The exponential window is applied when the fitted decay leaves more than this fraction of the
// initial envelope at the record's end, and brings it down to this fraction (1 %: the usual
// choice in impact testing, where the window's added damping is then a known correction).
constexpr double kResidualEnvelope = 0.01;

// Two estimates of one mode more than this fraction of its half-power bandwidth 2 zeta f_n
// apart in f_n differ by more than a user can read off a plotted FRF: the result is suspect.
constexpr double kSuspectBandwidthFraction = 0.5;

// The FRF of the hit replaces the time fit when it is the better determined and the two agree
// within kDisagreeSigmas combined standard errors (one mode seen two ways). When they do not,
// one error bar is wrong: the time fit of the free decay (THEORY.md section 7) is kept and a
// warning says so; more than kSuspectBandwidthFraction of the bandwidth apart, it is suspect.
void choose_impact_estimate(Identification& id, const Estimate& fe) {
  if (!fe.valid) return;
  const Estimate& te = id.recommended;
  const double apart = detail::sigmas_apart(te, fe);
  if (apart <= kDisagreeSigmas) {
    if (detail::relative_error(fe) < detail::relative_error(te)) id.recommended = fe;
    return;
  }
  id.warnings.push_back("the free decay after the hit and the hit's FRF disagree (" +
                        num(apart, 3) + " std apart; FRF: f_n = " +
                        num(fe.natural_frequency_hz, 7) + " Hz, zeta = " +
                        num(fe.damping_ratio, 4) + "): the time fit is kept");
  const double bandwidth_hz = 2.0 * te.damping_ratio * te.natural_frequency_hz;
  if (std::abs(fe.natural_frequency_hz - te.natural_frequency_hz) >
      kSuspectBandwidthFraction * bandwidth_hz)
    add_suspicion(id, Suspicion::kEstimatorsDisagree);
}


// The record from sample `from` on (the free decay after the hit).
TimeRecord tail_of(const TimeRecord& rec, std::size_t from) {
  TimeRecord t;
  t.source = rec.source;
  t.sample_rate_hz = rec.sample_rate_hz;
  t.time_from_sample_rate = rec.time_from_sample_rate;
  t.max_time_jitter = rec.max_time_jitter;
  const auto off = static_cast<std::ptrdiff_t>(from);
  t.time_s.assign(rec.time_s.begin() + off, rec.time_s.end());
  for (const auto& c : rec.channels) {
    Channel ch{c.name, c.file_column, {}, c.unit};
    ch.values.assign(c.values.begin() + std::min(off, static_cast<std::ptrdiff_t>(c.values.size())),
                     c.values.end());
    t.channels.push_back(std::move(ch));
  }
  return t;
}

// H1 of the windowed hit, fitted; the exponential window's damping removed.
struct FrfRoute {
  Estimate estimate;
  std::vector<std::string> warnings;
};

Expected<FrfRoute> frf_route(const TimeRecord& rec, const Pulse& pulse, std::size_t force,
                             std::size_t response, MeasuredQuantity quantity, const Estimate& time_est,
                             const IdentifyOptions& opt) {
  const double fs = rec.sample_rate_hz;
  const std::vector<double>& y = rec.channels[response].values;
  const std::size_t n = y.size();
  std::vector<double> f = force_window(rec.channels[force].values, pulse);
  // The response: zero before the hit (the structure is at rest; only noise there), its
  // pre-trigger mean removed.
  std::vector<double> r(n, 0.0);
  double mean = 0.0;
  for (std::size_t i = 0; i < pulse.start; ++i) mean += y[i];
  mean = pulse.start > 0 ? mean / static_cast<double>(pulse.start) : 0.0;
  const std::size_t lo = pulse.start > 2 ? pulse.start - 2 : 0;
  for (std::size_t i = lo; i < n; ++i) r[i] = y[i] - mean;
  // Exponential window when the decay outlasts the record (from the time-domain estimate).
  double rate = 0.0;
  const double sigma = time_est.damping_ratio * kTwoPi * time_est.natural_frequency_hz;
  const double span_s = static_cast<double>(n - 1 - pulse.start) / fs;
  if (std::isfinite(sigma) && span_s > 0.0 && std::exp(-sigma * span_s) > kResidualEnvelope) {
    rate = -std::log(kResidualEnvelope) / span_s - sigma;
    const std::vector<double> w = exponential_window(n, pulse.start, rate, fs);
    for (std::size_t i = 0; i < n; ++i) {
      f[i] *= w[i];
      r[i] *= w[i];
    }
  }
  auto est = estimate_frf(f, r, fs);
  if (!est) return std::unexpected(est.error());
  est->frf.source = rec.source;
  est->frf.name = rec.channels[response].name + "/" + rec.channels[force].name;
  IdentifyOptions fo = opt;
  fo.model = frf_model_for(quantity).value_or(FrfModel::kReceptance);
  fo.keep_curves = false;
  auto fid = identify_frf(est->frf, fo);
  if (!fid) return std::unexpected(fid.error());
  FrfRoute out;
  Estimate e = fid->recommended;
  const WindowCorrected c = remove_window_damping(e.natural_frequency_hz, e.damping_ratio, rate);
  const double wn_fit = kTwoPi * e.natural_frequency_hz;
  e.method = "impact_frf_fit";
  e.numbers.insert(e.numbers.begin(), {{"window_rate_per_s", rate},
                                       {"fitted_natural_frequency_hz", e.natural_frequency_hz},
                                       {"fitted_damping_ratio", e.damping_ratio}});
  e.natural_frequency_hz = c.natural_frequency_hz;
  e.damping_ratio = c.damping_ratio;
  // sigma = zeta' w' - rate: std(sigma) = std(zeta' w'), w_n ~ w' (the window leaves w_d).
  e.damping_ratio_std *= wn_fit / (kTwoPi * c.natural_frequency_hz);
  e.damped_frequency_hz = damped_frequency_hz(e.natural_frequency_hz, e.damping_ratio);
  e.note = "H1 of the hit (force window" + std::string(rate > 0.0 ? ", exponential window" : "") +
           "), fitted as " + std::string(to_string(*fo.model)) +
           (rate > 0.0 ? "; the window's damping " + num(rate, 4) + " 1/s removed" : "") +
           "; FRF: " + est->description;
  if (!(c.damping_ratio > 0.0)) {
    e.valid = false;
    e.note += "; the window's damping exceeds the fitted damping: no estimate";
  }
  out.estimate = std::move(e);
  return out;
}

}  // namespace

Expected<Identification> identify_impact(const TimeRecord& rec, const RecordPlan& plan,
                                         const IdentifyOptions& opt) {
  if (!plan.input || plan.responses.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "an impact needs a force and a response channel",
                      rec.source);
  }
  const std::size_t force = *plan.input;
  const double fs = rec.sample_rate_hz;
  const auto pulse = find_pulse(rec.channels[force].values, fs);
  if (!pulse) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "no hammer pulse in the force channel " + rec.channels[force].name,
                      rec.source);
  }
  // 1. The free decay after the pulse and the anti-alias filter's ringing (the guard).
  const std::size_t guard = (pulse->end - pulse->start) + 8;
  const std::size_t from = std::min(rec.size(), pulse->end + guard);
  if (rec.size() - from < 64) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the hit is at the end of the record: no decay follows it", rec.source);
  }
  const TimeRecord tail = tail_of(rec, from);
  RecordPlan tail_plan = plan;
  Expected<Identification> timed = plan.responses.size() > 1
                                       ? identify_responses(tail, tail_plan, opt)
                                       : identify_free_decay(tail, plan.responses.front(), opt);
  if (!timed) return timed;
  Identification id = std::move(*timed);
  id.kind = "impact";
  id.samples = rec.size();
  // Where the hit is and where the fit starts is what the route believed, not a warning (it
  // fired on every clean hammer test: bench/false_alarms.cpp): a note on the time fit, in the
  // report line, and window_s.
  const std::string hit = "the hit in " + rec.channels[force].name + " at " +
                          num(rec.time_s[pulse->peak], 6) + " s (" +
                          std::to_string(pulse->end - pulse->start) +
                          " samples over 10 % of its peak); the free decay is fitted from " +
                          num(rec.time_s[from], 6) + " s";
  for (auto& e : id.estimates) {
    if (e.method == "time_fit" || e.method == "joint_time_fit") e.note += e.note.empty() ? "free decay after " + hit : "; free decay after " + hit;
  }
  // 2. The FRF of the hit, for the best-determined response.
  std::size_t response = plan.responses.front();
  MeasuredQuantity quantity = plan.channels[response].quantity;
  auto frf = frf_route(rec, *pulse, force, response, quantity, id.recommended, opt);
  if (!frf) {
    id.warnings.push_back("the FRF of the hit gave no estimate: " + frf.error().message);
  } else {
    id.estimates.push_back(frf->estimate);
    choose_impact_estimate(id, frf->estimate);
  }
  if (opt.mass_kg) {
    id.physical = physical_parameters(*opt.mass_kg, id.recommended.natural_frequency_hz,
                                      id.recommended.damping_ratio,
                                      id.recommended.natural_frequency_hz_std,
                                      id.recommended.damping_ratio_std);
  }
  id.report = "impact (" + rec.channels[force].name + " -> " + id.channel + "): f_n = " +
              num(id.recommended.natural_frequency_hz, 6) + " Hz, zeta = " +
              num(id.recommended.damping_ratio, 5) + " (" + id.recommended.method + "); " + hit;
  return id;
}

}  // namespace sdofid
