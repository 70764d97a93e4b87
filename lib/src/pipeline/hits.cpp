// Records holding several free decays: cut into hits, each identified, pooled (issue 22 item 5).
#include "sdofid/pipeline/hits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dsp/median.hpp"
#include "pipeline/agreement.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

using detail::chi2_quantile;
using detail::kZ999;
using detail::pool;
using detail::Pooled;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The period of the oscillation after the largest excursion, from its first sign changes
// (loud ones: the decay's, not the noise's); 16 samples when there are too few.
double period_samples(std::span<const double> d, double loud) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < d.size(); ++i)
    if (std::abs(d[i]) > std::abs(d[k])) k = i;
  std::vector<std::size_t> crossings;
  double since_loud = 0.0;
  for (std::size_t i = k + 1; i < d.size() && crossings.size() < 9; ++i) {
    since_loud = std::max(since_loud, std::abs(d[i]));
    if ((d[i] > 0.0) != (d[i - 1] > 0.0) && since_loud > loud) {
      crossings.push_back(i);
      since_loud = 0.0;
    }
  }
  if (crossings.size() < 3) return 16.0;
  const double half = static_cast<double>(crossings.back() - crossings.front()) /
                      static_cast<double>(crossings.size() - 1);
  return std::max(4.0, 2.0 * half);
}

TimeRecord slice(const TimeRecord& rec, std::size_t channel, std::size_t b, std::size_t e) {
  TimeRecord out;
  out.source = rec.source;
  out.sample_rate_hz = rec.sample_rate_hz;
  out.time_from_sample_rate = rec.time_from_sample_rate;
  out.max_time_jitter = rec.max_time_jitter;
  const auto first = rec.time_s.begin();
  out.time_s.assign(first + static_cast<std::ptrdiff_t>(b), first + static_cast<std::ptrdiff_t>(e));
  Channel c = rec.channels[channel];
  c.values.assign(rec.channels[channel].values.begin() + static_cast<std::ptrdiff_t>(b),
                  rec.channels[channel].values.begin() + static_cast<std::ptrdiff_t>(e));
  out.channels.push_back(std::move(c));
  return out;
}

// Quiet samples before a hit's segment: the decay pipeline recognises a pre-trigger of at
// least 16 samples or a period (identify_decay.cpp, step 3); 32 leaves room for the rise.
constexpr std::size_t kMinPretrigger = 32;

bool poolable(const Identification& id, bool ok_only) {
  const Estimate& r = id.recommended;
  const bool finite = std::isfinite(r.natural_frequency_hz_std) && r.natural_frequency_hz_std > 0 &&
                      std::isfinite(r.damping_ratio_std) && r.damping_ratio_std > 0;
  return finite && (!ok_only || id.status == Status::kOk);
}

HitResult hit_result(const Identification& id, double start_s, double end_s) {
  HitResult h;
  h.start_s = start_s;
  h.end_s = end_s;
  h.estimate.natural_frequency_hz = id.recommended.natural_frequency_hz;
  h.estimate.natural_frequency_hz_std = id.recommended.natural_frequency_hz_std;
  h.estimate.damping_ratio = id.recommended.damping_ratio;
  h.estimate.damping_ratio_std = id.recommended.damping_ratio_std;
  h.status = id.status;
  return h;
}

// The pooled top level over the identified hits (`ids`, with their HitResults in `hits`).
Identification pooled(std::vector<Identification>& ids, std::vector<HitResult> hits) {
  // The base of the top level: the hit with the best-determined zeta (NaN std never wins).
  std::size_t ok = 0, best = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ok += poolable(ids[i], true) ? 1 : 0;
    if (ids[i].recommended.damping_ratio_std < ids[best].recommended.damping_ratio_std ||
        std::isnan(ids[best].recommended.damping_ratio_std))
      best = i;
  }
  const bool ok_only = ok >= 2;
  std::vector<double> f, sf, z, sz;
  for (const Identification& id : ids) {
    if (!poolable(id, ok_only)) continue;
    f.push_back(id.recommended.natural_frequency_hz);
    sf.push_back(id.recommended.natural_frequency_hz_std);
    z.push_back(id.recommended.damping_ratio);
    sz.push_back(id.recommended.damping_ratio_std);
  }
  Identification top = std::move(ids[best]);
  top.hits = std::move(hits);
  top.suspicions.clear();
  top.status = Status::kOk;
  top.warnings.push_back("the record holds " + std::to_string(top.hits.size()) +
                         " separate decays (hits): each is identified (`hits`), the top level "
                         "is their pooled estimate");
  if (f.size() < 2) {
    add_suspicion(top, Suspicion::kHitsDisagree);
    return top;
  }
  const Pooled pf = pool(f, sf), pz = pool(z, sz);
  Estimate e = top.recommended;
  e.method = "pooled_hits";
  e.natural_frequency_hz = pf.value;
  e.natural_frequency_hz_std = pf.std;
  e.damping_ratio = pz.value;
  e.damping_ratio_std = pz.std;
  e.damped_frequency_hz = damped_frequency_hz(pf.value, pz.value);
  e.numbers = {{"hits_pooled", static_cast<double>(f.size())},
               {"chi2_frequency", pf.chi2},
               {"chi2_damping", pz.chi2}};
  e.series.clear();
  e.note = "inverse-variance weighted mean of the hits, std widened by sqrt(chi^2 / dof) > 1";
  top.estimates.insert(top.estimates.begin(), e);
  top.recommended = e;
  const double limit = chi2_quantile(static_cast<double>(f.size()) - 1.0, kZ999);
  if (pf.chi2 > limit || pz.chi2 > limit) {
    top.warnings.push_back("the hits disagree: chi^2 of f_n " + fmt("%.3g", pf.chi2) +
                           ", of zeta " + fmt("%.3g", pz.chi2) + " over " +
                           std::to_string(f.size() - 1) + " degrees of freedom (0.999 quantile " +
                           fmt("%.3g", limit) + ")");
    add_suspicion(top, Suspicion::kHitsDisagree);
  }
  if (ok < ids.size()) top.warnings.push_back(std::to_string(ids.size() - ok) + " hit(s) suspect");
  return top;
}

Expected<TimeRecord> windowed(const TimeRecord& rec, std::size_t channel,
                              const std::pair<double, double>& w) {
  const auto b = static_cast<std::size_t>(
      std::lower_bound(rec.time_s.begin(), rec.time_s.end(), w.first) - rec.time_s.begin());
  const auto e = static_cast<std::size_t>(
      std::upper_bound(rec.time_s.begin(), rec.time_s.end(), w.second) - rec.time_s.begin());
  if (!(w.second > w.first) || e <= b || e - b < 16) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the window " + fmt("%g", w.first) + ":" + fmt("%g", w.second) +
                          " s holds fewer than 16 samples of the record",
                      rec.source);
  }
  return slice(rec, channel, b, e);
}

// A held start (a pre-load released at some instant, e.g. a displaced mass let go): the first
// kHoldSamples samples quiet (std under kHoldQuiet of the largest excursion from the final
// equilibrium, the last quarter's median) at a level at least kHoldOffset of it away from that
// equilibrium, until the first sample that leaves the level by 8 of their std. Returns the
// sample before the release, or 0 (no hold: a pre-trigger at the equilibrium is the decay
// pipeline's own business).
constexpr std::size_t kHoldSamples = 16;
constexpr double kHoldQuiet = 0.1;   // 20 dB below the excursion: a ringing start is ~0.7
constexpr double kHoldOffset = 0.3;  // held well away from the equilibrium
constexpr double kHoldMaxCorrelation = 0.5;  // white noise: 0 +- 0.25 over 16 samples
std::size_t held_start(std::span<const double> x) {
  if (x.size() < 8 * kHoldSamples) return 0;
  std::vector<double> tail(x.end() - static_cast<std::ptrdiff_t>(x.size() / 4), x.end());
  const double final_level = detail::median(tail);
  std::vector<double> head(x.begin(), x.begin() + kHoldSamples);
  const double level = detail::median(head);
  double var = 0.0, excursion = 0.0;
  for (double v : head) var += (v - level) * (v - level);
  const double sd = std::sqrt(var / static_cast<double>(kHoldSamples));
  for (double v : x) excursion = std::max(excursion, std::abs(v - final_level));
  if (!(sd < kHoldQuiet * excursion) || !(std::abs(level - final_level) > kHoldOffset * excursion))
    return 0;
  // A hold is noise about a level: its deviations' lag-1 correlation is small; the smooth start
  // of a slow (over-damped) decay has one near 1.
  double c0 = 0.0, c1 = 0.0;
  for (std::size_t i = 0; i < kHoldSamples; ++i) {
    c0 += (head[i] - level) * (head[i] - level);
    if (i > 0) c1 += (head[i] - level) * (head[i - 1] - level);
  }
  if (!(c0 > 0.0) || c1 > kHoldMaxCorrelation * c0) return 0;
  const double leave = std::max(8.0 * sd, 1e-12 * excursion);
  for (std::size_t i = kHoldSamples; i < x.size(); ++i)
    if (std::abs(x[i] - level) > leave) return i - 1;
  return 0;
}

}  // namespace

std::vector<HitSegment> find_hits(std::span<const double> x, double fs) {
  (void)fs;
  if (x.size() < 64) return {};
  std::vector<double> d(x.begin(), x.end());
  const double med = detail::median(d);
  for (double& v : d) v -= med;
  std::vector<double> a(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) a[i] = std::abs(d[i]);
  const double sigma = 1.4826 * detail::median(a);
  if (!(sigma > 0.0)) return {};
  const double thr = kHitThreshold * sigma;
  const auto gap = static_cast<std::size_t>(kHitGapPeriods * period_samples(d, thr));
  struct Event {
    std::size_t first, last;
    double peak;
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (a[i] <= thr) continue;
    if (events.empty() || i - events.back().last > gap) events.push_back({i, i, 0.0});
    events.back().last = i;
    events.back().peak = std::max(events.back().peak, a[i]);
  }
  double top = 0.0;
  for (const Event& e : events) top = std::max(top, e.peak);
  std::erase_if(events, [&](const Event& e) { return e.peak < kMinHitFraction * top; });
  // Each segment starts a pre-trigger before its event: half the quiet gap before it, at least
  // kMinPretrigger samples (what the decay pipeline needs to see a quiet stretch) where the
  // gap allows.
  const auto pre_for = [&](std::size_t k) {
    const std::size_t quiet = k == 0 ? events[0].first : events[k].first - events[k - 1].last;
    return std::min(std::max(gap / 2, kMinPretrigger), quiet / 2);
  };
  std::vector<HitSegment> out;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const std::size_t b = events[k].first - pre_for(k);
    const std::size_t e = k + 1 < events.size() ? events[k + 1].first - pre_for(k + 1) : d.size();
    if (e > b + 32) out.push_back({b, e});
  }
  return out;
}

Expected<Identification> identify_decay_record(const TimeRecord& record, std::size_t channel,
                                               const IdentifyOptions& options) {
  if (channel >= record.channels.size())
    return make_error(ErrorCode::kInvalidArgument, "no such channel", record.source);
  if (options.window_s) {
    auto part = windowed(record, channel, *options.window_s);
    if (!part) return std::unexpected(part.error());
    IdentifyOptions o = options;
    o.window_s.reset();
    return identify_decay_record(*part, 0, o);
  }
  const auto& x = record.channels[channel].values;
  const std::size_t n = std::min(x.size(), record.time_s.size());
  const std::vector<HitSegment> segs =
      find_hits(std::span<const double>(x.data(), n), record.sample_rate_hz);
  if (options.hit && (*options.hit < 1 || *options.hit > std::max<std::size_t>(segs.size(), 1))) {
    return make_error(ErrorCode::kInvalidArgument,
                      "--hit " + std::to_string(*options.hit) + " does not exist: the record holds " +
                          std::to_string(std::max<std::size_t>(segs.size(), 1)) + " decay(s)",
                      record.source);
  }
  if (segs.size() < 2) {
    const std::size_t release = held_start(std::span<const double>(x.data(), n));
    if (release == 0) return identify_free_decay(record, channel, options);
    auto id = identify_free_decay(slice(record, channel, release, n), 0, options);
    if (id) {
      id->samples = n;
      id->warnings.push_back("the record starts held away from its equilibrium (a pre-load) "
                             "until " + fmt("%.4g", record.time_s[release]) +
                             " s: analysed from the release");
    }
    return id;
  }
  if (options.hit) {
    const HitSegment& s = segs[*options.hit - 1];
    return identify_free_decay(slice(record, channel, s.begin, s.end), 0, options);
  }
  std::vector<Identification> ids;
  std::vector<HitResult> hits;
  for (const HitSegment& s : segs) {
    auto id = identify_free_decay(slice(record, channel, s.begin, s.end), 0, options);
    if (!id) continue;  // a segment without an identifiable decay is no hit
    hits.push_back(hit_result(*id, id->window_start_s, id->window_end_s));
    ids.push_back(std::move(*id));
  }
  if (ids.size() < 2) return identify_free_decay(record, channel, options);
  Identification top = pooled(ids, std::move(hits));
  top.window_start_s = record.time_s.front();
  top.window_end_s = record.time_s[n - 1];
  top.samples = n;
  qualify(top);
  return top;
}

}  // namespace sdofid
