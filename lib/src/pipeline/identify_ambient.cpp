// identify_ambient: stationary response to unmeasured broadband excitation (ambient.hpp).
//   stationarity test -> whole-record periodogram -> start values (block medians) -> Whittle
//   fit of the output spectrum (+ harmonic lines left out) -> random decrement (+ block
//   bootstrap) -> recommendation, agreement, record-length rule -> several channels: FDD.
#include "sdofid/pipeline/ambient.hpp"

#include "output/format.hpp"
#include "pipeline/modes.hpp"
#include "sdofid/pipeline/qualify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "dsp/fft.hpp"
#include "sdofid/dsp/welch.hpp"
#include "sdofid/estimators/fdd.hpp"
#include "sdofid/estimators/random_decrement.hpp"
#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/fit/psd_fit.hpp"

namespace sdofid {
namespace {

using detail::fmt;
using detail::sigmas_apart;

// --- The stationarity test (classify_stationarity). ---
// 16 blocks: each holds 1/16 of the record, so a stationary record of the field's length
// (hundreds of correlation times) has tens of correlation times a block and block rms within
// about +-20 % of each other, while a decay over the record spreads over a factor e^(alpha/16).
constexpr std::size_t kStationarityBlocks = 16;
constexpr std::size_t kMinBlockSamples = 64;
// A factor 3 between the loudest (or quietest) block's rms and the median block's: a
// stationary block of 10 correlation times stays within +-50 % (rms std ~ 1/sqrt(2 * 10)
// at 3 sigma), a decay that ends in noise or an impact goes far beyond.
constexpr double kStationaryBlockRatio = 3.0;
// A short decay in a long record of noise (../shared/cases/decay_low_snr: 4 s of an 8 dB decay
// in 20 s) raises one block by less than that factor (1.5) but far beyond the scatter of the
// others: the loudest block is an outlier when it exceeds the median by more than 10 robust
// std (1.4826 x the median absolute deviation of the block rms) and by 20 %. A seeded Monte
// Carlo of stationary AR(2) response (30-800 correlation times, zeta 0.002-0.05, 200 records
// each) put the 99th percentile of that ratio at 4.6-6.5 and its largest value at 8.1.
constexpr double kOutlierRobustSigmas = 10.0;
constexpr double kOutlierMinRatio = 1.2;
// A light decay that rings through the record (its envelope falls to 30 %: the speed bench's
// "hard" decay) stays within those factors, but its block rms fall block after block: Kendall's
// tau of block rms against block index is -1. The same seeded Monte Carlo (10-800 correlation
// times, 300 records each) put its 1st percentile at -0.42 to -0.48 and its least value at
// -0.63: below -0.7, the level falls.
constexpr double kFallingTau = -0.7;
// Gaussian response has kurtosis 3, a sine 1.5, a sine with as much power again in Gaussian
// noise 2.6; impacts and bursts far above 3. The band [2, 6] keeps response with harmonic
// lines of up to about half its power, and refuses slowly decaying sines and impacts.
constexpr double kMinStationaryKurtosis = 2.0;
constexpr double kMaxStationaryKurtosis = 6.0;

// --- Start values and the spectral fit. ---
// Start values come from medians of blocks of lines (a block's median is ln 2 times the mean
// of its exponential lines, and unmoved by a harmonic line in it): at most 64 blocks (a
// block's median of m lines scatters by 1.44 / sqrt(m) of itself: under 15 % from 6000 lines
// on), narrowed until the half-power band spans at least 4 blocks.
constexpr std::size_t kStartBlocks = 64;
constexpr double kMinBlocksInHalfPowerBand = 4.0;
// Lines above 0.45 fs are left out (anti-alias filters roll off there); below
// kLowestLines lines (the record's mean and drift) too.
constexpr double kHighestFraction = 0.45;
constexpr std::size_t kLowestLines = 3;
// The fitted band is f_n (1 +- kBandHalfWidths zeta): the bell and enough of its skirts and
// the floor to resolve the floor; the output spectrum is within 1/(1 + 8^2) = 1.5 % of its
// floor-free peak-relative level at the band's ends.
constexpr double kBandHalfWidths = 8.0;
// A harmonic line: a line whose periodogram exceeds the fitted spectrum by ln(lines / 0.01)
// (the largest of `lines` exponential variables exceeds that once in 100 records), extended
// over its neighbours while they exceed 3 times the fit (leakage).
constexpr double kLineFalseAlarm = 0.01;
constexpr double kLeakageRatio = 3.0;
constexpr int kHarmonicRounds = 3;

// --- Random decrement. ---
// The signature runs for 3 / (zeta w_n): its envelope falls to e^-3 = 5 %.
constexpr double kSignatureDecayTimes = 3.0;
// Block bootstrap: blocks at least 4 signatures long (the segments that straddle a block
// boundary are a small part of it), between 8 and 32 blocks.
constexpr std::size_t kMinBlockSignatures = 4;
constexpr std::size_t kMinRdBlocks = 8;
constexpr std::size_t kMaxRdBlocks = 32;
constexpr std::uint64_t kBootstrapSeed = 0x5d0f1d;

// --- Standard errors against their scatter. ---
// A seeded Monte Carlo (tests/pipeline/identify_ambient_test.cpp,
// StandardErrorsMatchTheScatterInASeededMonteCarlo; 140 records at zeta 0.01-0.05, 200
// correlation times) measured the rms of (estimate - truth) / std before these factors: random
// decrement 1.07-1.38 for f_n and 1.14-1.46 for zeta (the block bootstrap over 8-32 blocks
// misses the correlation of neighbouring blocks), the Whittle f_n 1.18-1.32 (zeta 1.01-1.10:
// left as it is). The standard errors are widened by the pooled rms, 1.25.
constexpr double kRdStdWidening = 1.25;
constexpr double kWhittleFnStdWidening = 1.25;

// --- Honest limits. ---
// The Whittle estimate of zeta has the asymptotic relative std 1 / sqrt(zeta w_n T) (the
// Fisher information of the output spectrum, fit/psd_fit.hpp; it is the manifest's
// asymptotic_zeta_rel_std of the shared stationary cases). Below 30 correlation times the
// half-power band spans under 30 / pi ~ 10 lines of the periodogram, where its resolution
// (Fejer-kernel) bias of zeta and the random decrement's few independent blocks make the
// standard errors optimistic (bench/RESULTS.md, ambient Monte Carlo): suspect. Below 10 the
// band spans 3 lines: refused.
constexpr double kSuspectCorrelationTimes = 30.0;
constexpr double kRefuseCorrelationTimes = 10.0;
// --- Several channels: FDD / EFDD (estimators/fdd.hpp). ---
// Below 4 lines in the half-power band the resolution (the Hann kernel widens the bell by
// about (1/3) / (lines / 2)^2: over 8 % of zeta) exceeds the scatter of the EFDD damping of a
// record that short: no standard error of zeta is claimed.
constexpr double kEfddMinHalfPowerLines = 4.0;

// Estimates that differ by more than 3 combined standard errors disagree.
constexpr double kDisagreementSigmas = 3.0;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double median_of(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The verdict of the numbers of `t`: stationary, or the reason it is not.
void set_verdict(StationarityTest& t) {
  const bool outlier = t.loudest_block_sigmas > kOutlierRobustSigmas && t.loudest_block_ratio > kOutlierMinRatio;
  if (t.loudest_block_ratio > kStationaryBlockRatio || outlier) {
    t.reason = "its energy is concentrated in part of the record (a decay or an impact)";
  } else if (t.quietest_block_ratio < 1.0 / kStationaryBlockRatio || t.block_trend_tau < kFallingTau ||
             !(t.trend_ratio > 1.0 / kStationaryBlockRatio && t.trend_ratio < kStationaryBlockRatio)) {
    t.reason = "its level falls or rises over the record (a decay)";
  } else if (!(t.kurtosis >= kMinStationaryKurtosis && t.kurtosis <= kMaxStationaryKurtosis)) {
    t.reason = t.kurtosis < kMinStationaryKurtosis
                   ? "its amplitude is that of a sine, not of random response"
                   : "its amplitude distribution has heavy tails (impacts or bursts)";
  } else {
    t.stationary = true;
  }
}

// Kendall's tau of v against its index: (concordant - discordant pairs) / all pairs.
double kendall_tau(const std::vector<double>& v) {
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j) sum += v[j] > v[i] ? 1.0 : (v[j] < v[i] ? -1.0 : 0.0);
  }
  const double n = static_cast<double>(v.size());
  return v.size() < 2 ? 0.0 : sum / (0.5 * n * (n - 1.0));
}

}  // namespace

StationarityTest classify_stationarity(std::span<const double> x) {
  StationarityTest t;
  const std::size_t n = x.size(), bl = n / kStationarityBlocks;
  if (bl < kMinBlockSamples) {
    t.reason = "too short for the stationarity test";
    return t;
  }
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  double m2 = 0.0, m4 = 0.0;
  std::vector<double> rms(kStationarityBlocks, 0.0);
  for (std::size_t b = 0; b < kStationarityBlocks; ++b) {
    double s = 0.0, bm = 0.0;
    for (std::size_t i = b * bl; i < (b + 1) * bl; ++i) bm += x[i];
    bm /= static_cast<double>(bl);
    for (std::size_t i = b * bl; i < (b + 1) * bl; ++i) {
      const double d = x[i] - mean, e = x[i] - bm;
      s += e * e;
      m2 += d * d;
      m4 += d * d * d * d;
    }
    rms[b] = std::sqrt(s / static_cast<double>(bl));
  }
  const double used = static_cast<double>(bl * kStationarityBlocks);
  m2 /= used;
  m4 /= used;
  const double med = median_of(rms);
  if (!(med > 0.0)) {
    t.reason = "most of the record is constant";
    return t;
  }
  const auto [lo, hi] = std::minmax_element(rms.begin(), rms.end());
  t.loudest_block_ratio = *hi / med;
  t.quietest_block_ratio = *lo / med;
  std::vector<double> deviation(rms.size());
  for (std::size_t b = 0; b < rms.size(); ++b) deviation[b] = std::abs(rms[b] - med);
  const double robust_std = 1.4826 * median_of(deviation);
  t.block_trend_tau = kendall_tau(rms);
  t.loudest_block_sigmas = robust_std > 0.0 ? (*hi - med) / robust_std : std::numeric_limits<double>::infinity();
  const std::size_t q = kStationarityBlocks / 4;
  double first = 0.0, last = 0.0;
  for (std::size_t b = 0; b < q; ++b) {
    first += rms[b] * rms[b];
    last += rms[kStationarityBlocks - 1 - b] * rms[kStationarityBlocks - 1 - b];
  }
  t.trend_ratio = first > 0.0 ? std::sqrt(last / first) : kNaN;
  t.kurtosis = m2 > 0.0 ? m4 / (m2 * m2) : kNaN;
  set_verdict(t);
  return t;
}

namespace {

struct SpectralStart {
  double natural_frequency_hz = kNaN;
  double damping_ratio = kNaN;
  double peak_level = kNaN;
  double noise_floor = kNaN;
};

// The lowest and highest line of the search: given band, or kLowestLines .. 0.45 fs.
std::pair<std::size_t, std::size_t> search_lines(const PowerSpectrum& p, double fs,
                                                 const std::optional<Band>& band) {
  std::size_t lo = kLowestLines;
  auto hi = static_cast<std::size_t>(kHighestFraction * fs / p.resolution_hz);
  if (band) {
    lo = std::max<std::size_t>(1, static_cast<std::size_t>(band->low_hz / p.resolution_hz));
    hi = static_cast<std::size_t>(band->high_hz / p.resolution_hz);
  }
  hi = std::min(hi, p.size() - 1);
  return {lo, hi};
}

// Medians of blocks of `width` lines in [lo, hi], scaled to means (/ ln 2), at block centres.
void block_medians(const PowerSpectrum& p, std::size_t lo, std::size_t hi, std::size_t width,
                   std::vector<double>& f, std::vector<double>& s) {
  f.clear();
  s.clear();
  for (std::size_t k = lo; k + width <= hi + 1; k += width) {
    std::vector<double> v(p.psd.begin() + static_cast<std::ptrdiff_t>(k),
                          p.psd.begin() + static_cast<std::ptrdiff_t>(k + width));
    f.push_back(p.frequency_hz(k) + 0.5 * static_cast<double>(width - 1) * p.resolution_hz);
    s.push_back(median_of(std::move(v)) / (width > 1 ? std::numbers::ln2 : 1.0));
  }
}

// Half-power crossing of the smoothed spectrum s - floor from block `peak` in direction dir.
double half_power_crossing(const std::vector<double>& f, const std::vector<double>& s,
                           std::size_t peak, double floor, int dir) {
  const double half = 0.5 * (s[peak] - floor);
  std::size_t i = peak;
  while (true) {
    if ((dir < 0 && i == 0) || (dir > 0 && i + 1 >= s.size())) return f[i];
    const std::size_t j = dir < 0 ? i - 1 : i + 1;
    // Below half power at j and (noise aside) at the block after it too.
    const bool next_low = (dir < 0 && j == 0) || (dir > 0 && j + 1 >= s.size()) ||
                          s[dir < 0 ? j - 1 : j + 1] - floor <= half;
    if (s[j] - floor <= half && next_low) {
      const double a = s[i] - floor - half, b = half - (s[j] - floor);
      return f[i] + (f[j] - f[i]) * a / std::max(a + b, 1e-300);
    }
    i = j;
  }
}

// The start values of every round of the narrowing (the first, of the widest blocks, and each
// narrower one): a narrow round can take a noise spike of its few-line medians for the peak,
// so each is a candidate and the fits decide (spectral_estimate).
std::vector<SpectralStart> spectral_starts(const PowerSpectrum& p, double fs,
                                           const std::optional<Band>& band) {
  const auto [lo, hi] = search_lines(p, fs, band);
  std::vector<SpectralStart> starts;
  if (hi <= lo + 16) return starts;
  std::size_t width = std::max<std::size_t>(1, (hi - lo) / kStartBlocks);
  std::vector<double> f, s;
  for (int round = 0; round < 4; ++round) {
    block_medians(p, lo, hi, width, f, s);
    if (s.size() < 8) break;
    const auto peak = static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin());
    const double floor = *std::min_element(s.begin(), s.end());
    const double f1 = half_power_crossing(f, s, peak, floor, -1);
    const double f2 = half_power_crossing(f, s, peak, floor, +1);
    SpectralStart st;
    st.natural_frequency_hz = f[peak];
    st.damping_ratio = std::clamp((f2 - f1) / (2.0 * f[peak]), 1e-5, 0.5);
    st.peak_level = s[peak] - floor;
    st.noise_floor = std::max(0.5 * floor, 1e-9 * s[peak]);
    if (st.peak_level > 0.0) starts.push_back(st);
    const double blocks_in_band = (f2 - f1) / (static_cast<double>(width) * p.resolution_hz);
    if (width == 1 || blocks_in_band >= kMinBlocksInHalfPowerBand) break;
    width = std::max<std::size_t>(
        1, static_cast<std::size_t>(static_cast<double>(width) * blocks_in_band /
                                    (2.0 * kMinBlocksInHalfPowerBand)));
  }
  return starts;
}

// One harmonic line left out of the fit.
struct HarmonicLine {
  double frequency_hz = 0.0;
  double ratio = 0.0;  ///< periodogram over the fitted spectrum at its highest line
};

struct SpectralResult {
  PsdFitResult fit;
  std::size_t lo = 0, hi = 0;     ///< fitted lines
  std::vector<HarmonicLine> harmonics;
  std::vector<double> f, psd;     ///< the band's lines (harmonics as 0: left out)
  std::vector<char> mask;         ///< per periodogram line: 1 where a harmonic was left out
};

// The band's lines, with masked lines set to 0 (fit_output_spectrum skips them).
void band_lines(const PowerSpectrum& p, std::size_t lo, std::size_t hi,
                const std::vector<char>& mask, SpectralResult& r) {
  r.lo = lo;
  r.hi = hi;
  r.f.resize(hi - lo + 1);
  r.psd.resize(hi - lo + 1);
  for (std::size_t k = lo; k <= hi; ++k) {
    r.f[k - lo] = p.frequency_hz(k);
    r.psd[k - lo] = mask[k] ? 0.0 : p.psd[k];
  }
}

std::pair<std::size_t, std::size_t> fit_band(const PowerSpectrum& p, double fs, double fn,
                                             double zeta, const std::optional<Band>& band) {
  if (band) return search_lines(p, fs, band);
  const auto [lo0, hi0] = search_lines(p, fs, std::nullopt);
  const double half = kBandHalfWidths * zeta * fn;
  auto lo = static_cast<std::size_t>(std::max(0.0, (fn - half) / p.resolution_hz));
  auto hi = static_cast<std::size_t>((fn + half) / p.resolution_hz) + 1;
  return {std::max(lo, lo0), std::min(hi, hi0)};
}

// The best of the three output quantities (p = 0, 1, 2) by deviance.
Expected<PsdFitResult> fit_best_power(const SpectralResult& r, PsdFitOptions o,
                                      const IdentifyOptions& io) {
  o.max_iterations = io.max_iterations;
  return fit_output_spectrum_any_quantity(r.f, r.psd, o);
}

// Lines far above the fit: harmonic lines, masked (with their leakage) in `mask`.
std::vector<HarmonicLine> find_harmonics(const PowerSpectrum& p, const SpectralResult& r,
                                         std::vector<char>& mask) {
  const PsdFitResult& fit = r.fit;
  const std::size_t n = r.hi - r.lo + 1;
  const double threshold = std::log(static_cast<double>(n) / kLineFalseAlarm);
  std::vector<HarmonicLine> found;
  auto ratio = [&](std::size_t k) {
    return p.psd[k] / output_spectrum(p.frequency_hz(k), fit.natural_frequency_hz,
                                      fit.damping_ratio, fit.peak_level, fit.noise_floor,
                                      fit.numerator_power);
  };
  for (std::size_t k = r.lo; k <= r.hi; ++k) {
    if (mask[k] || ratio(k) <= threshold) continue;
    // The local maximum of the line, then its extent while its leakage exceeds kLeakageRatio.
    std::size_t top = k;
    while (top + 1 <= r.hi && ratio(top + 1) > ratio(top)) ++top;
    std::size_t a = top, b = top;
    while (a > r.lo && ratio(a - 1) > kLeakageRatio) --a;
    while (b < r.hi && ratio(b + 1) > kLeakageRatio) ++b;
    found.push_back({p.frequency_hz(top), ratio(top)});
    for (std::size_t j = a; j <= b; ++j) mask[j] = 1;
    k = b;
  }
  return found;
}

// The fit from one start: fitted band f_n (1 +- kBandHalfWidths zeta) around the latest fit,
// harmonic lines left out, refitted until neither the band nor the lines change.
Expected<SpectralResult> refine_spectral(const PowerSpectrum& p, double fs, const IdentifyOptions& io,
                                         const SpectralStart& start) {
  PsdFitOptions o;
  o.natural_frequency_hz = start.natural_frequency_hz;
  o.damping_ratio = start.damping_ratio;
  o.peak_level = start.peak_level;
  o.noise_floor = start.noise_floor;
  o.dof = p.dof;
  SpectralResult r;
  r.mask.assign(p.size(), 0);
  double fn = o.natural_frequency_hz, zeta = o.damping_ratio;
  for (int round = 0; round < kHarmonicRounds + 1; ++round) {
    const auto [lo, hi] = fit_band(p, fs, fn, zeta, io.band);
    if (hi <= lo + 8) return make_error(ErrorCode::kNotIdentifiable, "the fitted band is empty");
    band_lines(p, lo, hi, r.mask, r);
    auto fit = fit_best_power(r, o, io);
    if (!fit) return std::unexpected(fit.error());
    r.fit = *fit;
    const bool band_moved = std::abs(fit->damping_ratio / zeta - 1.0) > 0.3 ||
                            std::abs(fit->natural_frequency_hz - fn) > zeta * fn;
    fn = fit->natural_frequency_hz;
    zeta = fit->damping_ratio;
    o.natural_frequency_hz = fn;
    o.damping_ratio = zeta;
    o.peak_level = fit->peak_level;
    o.noise_floor = std::max(fit->noise_floor, 1e-6 * fit->peak_level);
    auto lines = find_harmonics(p, r, r.mask);
    r.harmonics.insert(r.harmonics.end(), lines.begin(), lines.end());
    if (lines.empty() && !band_moved) break;
  }
  band_lines(p, r.lo, r.hi, r.mask, r);
  return r;
}

// The Whittle deviance sum dof (u - 1 - ln u), u = P / S, of fit `r` over lines lo..hi that
// no candidate left out: the fits of different starts compared on the same lines.
double common_deviance(const PowerSpectrum& p, const SpectralResult& r, std::size_t lo, std::size_t hi,
                       const std::vector<char>& left_out) {
  const PsdFitResult& q = r.fit;
  double d = 0.0;
  for (std::size_t k = lo; k <= hi; ++k) {
    if (left_out[k] || !(p.psd[k] > 0.0)) continue;
    const double u = p.psd[k] / output_spectrum(p.frequency_hz(k), q.natural_frequency_hz, q.damping_ratio,
                                               q.peak_level, q.noise_floor, q.numerator_power);
    d += p.dof * (u - 1.0 - std::log(u));
  }
  return d;
}

// The spectral estimate: a fit from each start (spectral_starts), the one of least Whittle
// deviance over the lines of all their bands kept.
Expected<SpectralResult> spectral_estimate(const PowerSpectrum& p, double fs,
                                           const IdentifyOptions& io) {
  const std::vector<SpectralStart> starts = spectral_starts(p, fs, io.band);
  if (starts.empty()) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "no resonance in the response spectrum (too few lines, or flat)");
  }
  std::vector<SpectralResult> fits;
  std::optional<Error> first_error;
  for (const SpectralStart& st : starts) {
    auto r = refine_spectral(p, fs, io, st);
    if (r) {
      fits.push_back(std::move(*r));
    } else if (!first_error) {
      first_error = r.error();
    }
  }
  if (fits.empty()) return std::unexpected(*first_error);
  std::size_t lo = fits.front().lo, hi = fits.front().hi;
  std::vector<char> left_out(p.size(), 0);
  for (const auto& r : fits) {
    lo = std::min(lo, r.lo);
    hi = std::max(hi, r.hi);
    for (std::size_t k = 0; k < left_out.size(); ++k) left_out[k] |= r.mask[k];
  }
  std::size_t best = 0;
  double best_deviance = kInfinity;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    const double d = common_deviance(p, fits[i], lo, hi, left_out);
    if (d < best_deviance) {
      best_deviance = d;
      best = i;
    }
  }
  return std::move(fits[best]);
}

// --- Random decrement with a block bootstrap. ---

struct RdResult {
  Estimate estimate;
  RandomDecrementSignature signature;
};

double sample_std(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double s = 0.0;
  for (double e : v) s += (e - m) * (e - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

Expected<DecayFitResult> fit_signature(const RandomDecrementSignature& s,
                                       std::span<const double> values, ModeGuess guess,
                                       bool polish) {
  // tau = 0 is left out: white measurement noise correlates with itself there only.
  const std::span<const double> t(s.time_s.data() + 1, s.time_s.size() - 1);
  DecayFitOptions o;
  o.initial = guess;
  o.gauss_newton_only = polish;
  return fit_free_decay(t, values.subspan(1), o);
}

// The bootstrap std of f_n and zeta: the std over replicates that resample the blocks.
std::pair<double, double> bootstrap_std(const RandomDecrementSignature& s, const DecayFitResult& full,
                                        std::size_t replicates) {
  std::mt19937_64 rng(kBootstrapSeed);
  std::vector<double> fn, zeta;
  std::vector<std::size_t> picks(s.block_count);
  const ModeGuess from{full.mode.natural_frequency_hz, full.mode.damping_ratio};
  for (std::size_t r = 0; r < replicates; ++r) {
    for (auto& b : picks) b = static_cast<std::size_t>(rng() % s.block_count);
    const auto v = resampled_signature(s, picks);
    auto fit = fit_signature(s, v, from, true);
    if (!fit || !fit->converged) continue;
    fn.push_back(fit->mode.natural_frequency_hz);
    zeta.push_back(fit->mode.damping_ratio);
  }
  if (2 * fn.size() < replicates) return {kNaN, kNaN};
  return {sample_std(fn), sample_std(zeta)};
}

Estimate invalid_estimate(const char* method, std::string why) {
  Estimate e;
  e.method = method;
  e.valid = false;
  e.note = std::move(why);
  return e;
}

Estimate random_decrement_estimate(std::span<const double> x, double fs, double fn, double zeta,
                                   const AmbientOptions& ao) {
  const double omega = 2.0 * std::numbers::pi * fn;
  const double len_s = std::max(kSignatureDecayTimes / (zeta * omega), 4.0 / fn);
  const auto len = static_cast<std::size_t>(std::ceil(len_s * fs)) + 1;
  const std::size_t blocks = std::min(kMaxRdBlocks, x.size() / (kMinBlockSignatures * len));
  if (blocks < kMinRdBlocks) {
    return invalid_estimate("random_decrement",
                            "the record holds fewer than " +
                                std::to_string(kMinRdBlocks * kMinBlockSignatures) +
                                " signatures of 3 / (zeta w_n): no block bootstrap");
  }
  RandomDecrementOptions o;
  o.signature_samples = len;
  o.blocks = blocks;
  auto s = random_decrement(x, fs, o);
  if (!s) return invalid_estimate("random_decrement", s.error().message);
  auto fit = fit_signature(*s, s->values, {fn, zeta}, false);
  if (!fit || !fit->converged) {
    return invalid_estimate("random_decrement", "the signature's free-decay fit did not converge");
  }
  Estimate e;
  e.method = "random_decrement";
  e.natural_frequency_hz = fit->mode.natural_frequency_hz;
  e.damping_ratio = fit->mode.damping_ratio;
  const auto [sf, sz] = bootstrap_std(*s, *fit, ao.bootstrap_replicates);
  e.natural_frequency_hz_std = kRdStdWidening * sf;
  e.damping_ratio_std = kRdStdWidening * sz;
  e.damped_frequency_hz = e.natural_frequency_hz * std::sqrt(std::max(0.0, 1.0 - e.damping_ratio * e.damping_ratio));
  e.numbers = {{"trigger_level", s->level},
               {"trigger_level_std", o.level_std},
               {"triggers", static_cast<double>(s->triggers)},
               {"blocks", static_cast<double>(blocks)},
               {"signature_s", s->time_s.back()},
               {"bootstrap_replicates", static_cast<double>(ao.bootstrap_replicates)}};
  if (!std::isfinite(sz)) {
    e.valid = false;
    e.note = "the block bootstrap failed on most replicates";
  }
  e.note = e.valid ? "level-crossing trigger; std by block bootstrap" : e.note;
  return e;
}

Estimate spectral_estimate_of(const SpectralResult& r, double duration_s) {
  const PsdFitResult& f = r.fit;
  Estimate e;
  e.method = "whittle_psd";
  e.natural_frequency_hz = f.natural_frequency_hz;
  e.natural_frequency_hz_std = kWhittleFnStdWidening * f.natural_frequency_hz_std;
  e.damping_ratio = f.damping_ratio;
  e.damping_ratio_std = f.damping_ratio_std;
  e.damped_frequency_hz =
      f.natural_frequency_hz * std::sqrt(std::max(0.0, 1.0 - f.damping_ratio * f.damping_ratio));
  const double alpha = f.damping_ratio * 2.0 * std::numbers::pi * f.natural_frequency_hz * duration_s;
  e.numbers = {{"numerator_power", static_cast<double>(f.numerator_power)},
               {"peak_level", f.peak_level},
               {"noise_floor", f.noise_floor},
               {"lines", static_cast<double>(f.lines)},
               {"deviance_per_line", f.deviance / std::max<double>(1.0, static_cast<double>(f.lines))},
               {"correlation_times", alpha},
               {"half_power_lines", alpha / std::numbers::pi},
               {"harmonic_lines", static_cast<double>(r.harmonics.size())}};
  if (!f.converged) e.note = "the Whittle fit stopped before converging: " + f.termination;
  if (!f.covariance_ok) {
    e.valid = false;
    e.note = "the Fisher information is singular: no standard errors";
  }
  return e;
}

// The recommended estimate: the valid one with the smaller damping std.
std::size_t recommend(const std::vector<Estimate>& es) {
  std::size_t best = 0;
  double best_std = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < es.size(); ++i) {
    if (es[i].valid && std::isfinite(es[i].damping_ratio_std) && es[i].damping_ratio_std < best_std) {
      best = i;
      best_std = es[i].damping_ratio_std;
    }
  }
  return best;
}

bool disagree(const Estimate& a, const Estimate& b, double Estimate::*value, double Estimate::*std_of) {
  return sigmas_apart(a.*value, a.*std_of, b.*value, b.*std_of) > kDisagreementSigmas;
}

void check_agreement(Identification& id) {
  if (id.estimates.size() < 2 || !id.estimates[0].valid || !id.estimates[1].valid) return;
  const Estimate &a = id.estimates[0], &b = id.estimates[1];
  const bool zeta = disagree(a, b, &Estimate::damping_ratio, &Estimate::damping_ratio_std);
  const bool fn = disagree(a, b, &Estimate::natural_frequency_hz, &Estimate::natural_frequency_hz_std);
  if (!zeta && !fn) return;
  add_suspicion(id, Suspicion::kSpectralRdDisagree);
  id.warnings.push_back("the spectral and random-decrement estimates disagree by more than " +
                        fmt("%.0f", kDisagreementSigmas) + " combined standard errors (" +
                        (zeta ? "zeta " + fmt("%.4g", a.damping_ratio) + " vs " + fmt("%.4g", b.damping_ratio)
                              : "f_n " + fmt("%.6g", a.natural_frequency_hz) + " vs " +
                                    fmt("%.6g", b.natural_frequency_hz) + " Hz") +
                        "): the record may not be stationary response of one mode");
}

// The record-length rule (kSuspectCorrelationTimes, kRefuseCorrelationTimes).
Expected<void> check_length(Identification& id, double fn, double zeta, double duration_s) {
  const double rate = zeta * 2.0 * std::numbers::pi * fn;
  const double alpha = rate * duration_s;
  const std::string need = fmt("%.3g s", kSuspectCorrelationTimes / rate);
  const std::string holds = "the record (" + fmt("%.3g s", duration_s) + ") holds " +
                            fmt("%.3g", alpha) + " correlation times 1 / (zeta w_n) at zeta " +
                            fmt("%.3g", zeta) + ", f_n " + fmt("%.4g Hz", fn);
  if (alpha < kRefuseCorrelationTimes) {
    return make_error(ErrorCode::kNotIdentifiable,
                      holds + "; ambient damping needs at least " +
                          fmt("%.0f", kSuspectCorrelationTimes) + ": a record of " + need +
                          " or more would do");
  }
  if (alpha < kSuspectCorrelationTimes) {
    add_suspicion(id, Suspicion::kRecordTooShort);
    id.warnings.push_back(holds + ", fewer than the " + fmt("%.0f", kSuspectCorrelationTimes) +
                          " its estimators need for honest standard errors (the periodogram's "
                          "resolution biases zeta): a record of " + need + " or more would do");
  }
  return {};
}

void add_harmonic_warnings(Identification& id, const SpectralResult& r) {
  for (const auto& h : r.harmonics) {
    id.warnings.push_back("harmonic line at " + fmt("%.6g Hz", h.frequency_hz) + " (" +
                          fmt("%.3g", h.ratio) +
                          " times the structural spectrum) left out of the spectral fit");
  }
}

// x with the harmonic lines' bins zeroed (for the random decrement), or x itself.
std::vector<double> without_harmonics(std::span<const double> x, const PowerSpectrum& p,
                                      const SpectralResult& r) {
  std::vector<double> out(x.begin(), x.end());
  if (r.harmonics.empty()) return out;
  auto spec = record_spectrum(x);
  const std::size_t n = p.samples;
  for (std::size_t k = r.lo; k <= r.hi; ++k) {
    if (r.psd[k - r.lo] == 0.0) spec[k] = 0.0;
  }
  detail::RealFft fft(n);
  std::copy(spec.begin(), spec.end(), fft.spectrum());
  fft.backward();
  out.assign(fft.real(), fft.real() + n);
  for (double& v : out) v /= static_cast<double>(n);
  return out;
}

void keep_curves(Identification& id, const SpectralResult& r) {
  const PsdFitResult& f = r.fit;
  id.curves.x = r.f;
  id.curves.data = r.psd;
  id.curves.fit.resize(r.f.size());
  for (std::size_t k = 0; k < r.f.size(); ++k) {
    id.curves.fit[k] = output_spectrum(r.f[k], f.natural_frequency_hz, f.damping_ratio,
                                       f.peak_level, f.noise_floor, f.numerator_power);
  }
}

Expected<Identification> identify_one_channel(const TimeRecord& rec, std::size_t ch,
                                              const IdentifyOptions& io, const AmbientOptions& ao) {
  const std::vector<double>& x = rec.channels[ch].values;
  const double fs = rec.sample_rate_hz;
  const PowerSpectrum p = periodogram(x, fs);
  if (p.size() < 64) {
    return make_error(ErrorCode::kNotIdentifiable, "too few samples for an ambient record",
                      rec.source);
  }
  auto sr = spectral_estimate(p, fs, io);
  if (!sr) return make_error(sr.error().code, sr.error().message, rec.source);
  const double duration = static_cast<double>(p.samples) / fs;
  Identification id;
  id.kind = "ambient";
  id.source = rec.source;
  id.channel = rec.channels[ch].name;
  id.sample_rate_hz = fs;
  id.samples = x.size();
  id.samples_used = p.samples;
  id.window_start_s = rec.time_s.front();
  id.window_end_s = rec.time_s.front() + duration;
  id.band = Band{sr->f.front(), sr->f.back()};
  id.estimates.push_back(spectral_estimate_of(*sr, duration));
  if (auto ok = check_length(id, sr->fit.natural_frequency_hz, sr->fit.damping_ratio, duration); !ok) {
    return make_error(ok.error().code, ok.error().message, rec.source);
  }
  const auto clean = without_harmonics(x, p, *sr);
  id.estimates.push_back(random_decrement_estimate(clean, fs, sr->fit.natural_frequency_hz,
                                                   sr->fit.damping_ratio, ao));
  add_harmonic_warnings(id, *sr);
  check_agreement(id);
  id.recommended = id.estimates[recommend(id.estimates)];
  id.modes.push_back(detail::mode_of(id.recommended));
  id.fit.converged = sr->fit.converged;
  id.fit.termination = sr->fit.termination;
  id.fit.iterations = sr->fit.iterations;
  id.fit.residuals = sr->fit.lines;
  id.fit.parameters = 4;
  if (io.keep_curves) keep_curves(id, *sr);
  qualify(id);  // the status rules every route shares (pipeline/qualify.cpp)
  return id;
}

// --- Several channels: FDD / EFDD (Brincker, Zhang & Andersen 2001; estimators/fdd.hpp). ---

// FDD of the channels (Welch's cross-spectral matrix, segments by fdd_segment_length) and an
// EFDD estimate per peak, sorted by frequency; sharp lines left out, and a resolution too
// coarse for a mode's damping, go to `warnings`.
std::vector<ModeEstimate> fdd_modes(const TimeRecord& rec, std::span<const std::size_t> channels,
                                    double narrowest_band_hz, int numerator_power,
                                    const IdentifyOptions& io, std::vector<std::string>& warnings) {
  std::vector<std::span<const double>> x;
  for (std::size_t c : channels) x.emplace_back(rec.channels[c].values);
  const double fs = rec.sample_rate_hz;
  const std::size_t len = fdd_segment_length(rec.size(), fs, narrowest_band_hz);
  if (len > rec.size()) return {};
  const CrossSpectralMatrix g = cross_spectral_matrix(x, fs, {len});
  FddOptions fo;
  fo.first_line = kLowestLines;
  fo.last_line = static_cast<std::size_t>(kHighestFraction * fs / g.resolution_hz);
  if (io.band) {
    fo.first_line = std::max<std::size_t>(1, static_cast<std::size_t>(io.band->low_hz / g.resolution_hz));
    fo.last_line = static_cast<std::size_t>(io.band->high_hz / g.resolution_hz);
  }
  const FddResult fdd = frequency_domain_decomposition(g, fo);
  EfddOptions eo;
  eo.max_iterations = io.max_iterations;
  eo.numerator_power = numerator_power;
  const std::vector<EfddMode> efdd = efdd_modes(fdd, g.resolution_hz, g.dof, eo);
  std::vector<ModeEstimate> modes;
  for (std::size_t i = 0; i < efdd.size(); ++i) {
    const EfddMode& e = efdd[i];
    const std::string at = fmt("%.6g Hz", e.fitted ? e.natural_frequency_hz : fdd.peaks[i].frequency_hz);
    if (!e.fitted) {
      // A sharp isolated line is named (a harmonic); noise peaks between modes are not.
      if (e.isolated) warnings.push_back("FDD: a sharp line at " + at + " (" + e.note + ") left out of `modes`");
      continue;
    }
    ModeEstimate m;
    m.natural_frequency_hz = e.natural_frequency_hz;
    m.natural_frequency_hz_std = e.natural_frequency_hz_std;
    m.damping_ratio = e.damping_ratio;
    m.damping_ratio_std = e.damping_ratio_std;
    m.amplitude = e.channel_rms;
    if (e.half_power_lines < kEfddMinHalfPowerLines) {
      warnings.push_back("FDD mode at " + at + ": its half-power band spans " +
                         fmt("%.3g", e.half_power_lines) + " lines of the " +
                         std::to_string(g.segments) + " Welch segments of " + std::to_string(len) +
                         " samples (the record allows no longer): its EFDD damping is biased high "
                         "by the resolution, no standard error is claimed");
      m.damping_ratio_std = kInfinity;
    }
    modes.push_back(std::move(m));
  }
  detail::sort_by_frequency(modes);
  return modes;
}

// The measured quantity's numerator power the channel's spectral fit chose (its whole band
// decides it far better than an FDD bell), or -1.
int numerator_power_of(const Identification& id) {
  for (const auto& e : id.estimates) {
    if (e.method != "whittle_psd") continue;
    for (const auto& [name, value] : e.numbers) {
      if (name == "numerator_power" && value >= 0.0 && value <= 2.0) return static_cast<int>(value);
    }
  }
  return -1;
}

ChannelResult channel_result(const Identification& id) {
  ChannelResult c;
  c.channel = id.channel;
  c.estimate = detail::mode_of(id.recommended);
  c.modes = id.modes;
  c.status = id.status;
  return c;
}

// The top level's warnings: the best channel's, and every suspect channel's suspicions with its
// warnings, each prefixed by the channel's name.
void carry_channel_suspicions(Identification& top, const std::vector<Identification>& each,
                              std::size_t best) {
  top.warnings.clear();
  for (std::size_t i = 0; i < each.size(); ++i) {
    const Identification& e = each[i];
    if (i != best && e.status != Status::kSuspect) continue;
    for (Suspicion s : e.suspicions) add_suspicion(top, s);
    for (const auto& w : e.warnings) top.warnings.push_back(e.channel + ": " + w);
  }
}

// The EFDD mode nearest the top level's f_n, and whether the two disagree (kDisagreementSigmas).
void check_fdd_agreement(Identification& top, const std::string& best_channel) {
  const Estimate& r = top.recommended;
  const ModeEstimate* near = nullptr;
  for (const auto& m : top.modes) {
    if (!near || std::abs(m.natural_frequency_hz - r.natural_frequency_hz) <
                     std::abs(near->natural_frequency_hz - r.natural_frequency_hz)) {
      near = &m;
    }
  }
  if (near == nullptr) return;
  const double sf = sigmas_apart(near->natural_frequency_hz, near->natural_frequency_hz_std,
                                 r.natural_frequency_hz, r.natural_frequency_hz_std);
  const double sz = sigmas_apart(near->damping_ratio, near->damping_ratio_std, r.damping_ratio,
                                 r.damping_ratio_std);
  if (std::max(sf, sz) <= kDisagreementSigmas) return;
  add_suspicion(top, Suspicion::kEstimatorsDisagree);
  top.warnings.push_back("the EFDD mode at " + fmt("%.6g Hz", near->natural_frequency_hz) +
                         " (zeta " + fmt("%.4g", near->damping_ratio) + ") and the channel " +
                         best_channel + "'s estimate disagree by more than " +
                         fmt("%.0f", kDisagreementSigmas) + " combined standard errors");
}

// Several channels: each identified on its own (`channels`); the top level is the channel whose
// recommended damping is best determined (the channels share one excitation: no pooling that
// would count it several times), carrying every channel's suspicions; `modes` from FDD / EFDD,
// checked against the top level; then the status rules (qualify).
Expected<Identification> identify_channels(const TimeRecord& rec, std::span<const std::size_t> channels,
                                           const IdentifyOptions& io, const AmbientOptions& ao) {
  std::vector<Identification> each;
  std::optional<Error> first_error;
  for (std::size_t c : channels) {
    auto id = identify_one_channel(rec, c, io, ao);
    if (id) each.push_back(std::move(*id));
    else if (!first_error) first_error = id.error();
  }
  if (each.empty()) return std::unexpected(*first_error);
  std::size_t best = 0;
  double narrowest = kInfinity;
  for (std::size_t i = 0; i < each.size(); ++i) {
    const Estimate& e = each[i].recommended;
    const Estimate& b = each[best].recommended;
    if (e.damping_ratio_std / e.damping_ratio < b.damping_ratio_std / b.damping_ratio) best = i;
    if (e.damping_ratio > 0.0) narrowest = std::min(narrowest, 2.0 * e.damping_ratio * e.natural_frequency_hz);
  }
  Identification top = each[best];
  top.channel.clear();
  for (const auto& e : each) {
    top.channels.push_back(channel_result(e));
    top.channel += (top.channel.empty() ? "" : ", ") + e.channel;
  }
  carry_channel_suspicions(top, each, best);
  if (first_error) top.warnings.push_back("a channel was not identified: " + first_error->message);
  auto modes = fdd_modes(rec, channels, narrowest, numerator_power_of(each[best]), io, top.warnings);
  if (!modes.empty()) {
    top.modes = std::move(modes);
    check_fdd_agreement(top, each[best].channel);
  } else {
    top.warnings.push_back("FDD found no mode in the cross-spectral matrix: `modes` is the top level's");
  }
  qualify(top);
  return top;
}

// Every channel of `rec` inside [first, second] s (`--window START:END`).
Expected<TimeRecord> in_window(const TimeRecord& rec, const std::pair<double, double>& w) {
  const auto t = rec.time_s.begin();
  const auto b = std::lower_bound(rec.time_s.begin(), rec.time_s.end(), w.first);
  const auto e = std::upper_bound(rec.time_s.begin(), rec.time_s.end(), w.second);
  if (!(w.second > w.first) || e <= b || e - b < 16) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the window " + fmt("%g", w.first) + ":" + fmt("%g", w.second) +
                          " s holds fewer than 16 samples of the record",
                      rec.source);
  }
  TimeRecord out = rec;
  out.time_s.assign(b, e);
  for (auto& c : out.channels) c.values.assign(c.values.begin() + (b - t), c.values.begin() + (e - t));
  return out;
}

}  // namespace

Expected<Identification> identify_ambient(const TimeRecord& record,
                                          std::span<const std::size_t> channels,
                                          const IdentifyOptions& options,
                                          const AmbientOptions& ambient) {
  if (channels.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "no channel to identify", record.source);
  }
  for (std::size_t c : channels) {
    if (c >= record.channels.size()) {
      return make_error(ErrorCode::kInvalidArgument, "no such channel", record.source);
    }
  }
  if (!(record.sample_rate_hz > 0.0) || record.size() < 2) {
    return make_error(ErrorCode::kMalformedInput, "no sample rate", record.source);
  }
  if (options.window_s) {  // the window's part of every channel, identified as a record
    auto part = in_window(record, *options.window_s);
    if (!part) return std::unexpected(part.error());
    IdentifyOptions o = options;
    o.window_s.reset();
    return identify_ambient(*part, channels, o, ambient);
  }
  if (channels.size() == 1) return identify_one_channel(record, channels.front(), options, ambient);
  return identify_channels(record, channels, options, ambient);
}

}  // namespace sdofid
