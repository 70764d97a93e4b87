// identify_frf: an FRF table -> f_n, zeta (THEORY.md sections 4-5), as named stages.
//
// Stages (declared with their types in frf_stages.hpp, defined here, in this order):
//   frf_lines      -> FrfLines     the checked table, |H|, the first line above 0 Hz
//   frf_band       -> FrfBand      options.band, or the dominant peak (largest prominence) +- 4
//                                  half-power bandwidths (at least +- 15 lines), cut at the
//                                  minimum between it and any other significant peak; or the
//                                  whole table (AutoBand: the retries of identify_frf)
//   frf_start      -> FrfStart     peak picking and the half-power bandwidth (eq. 105 and its
//                                  exact inversion per shape): the fit's start, and from what
//   frf_fit_stage  -> FrfFitStage  the Ceres fit of G shape(f / f_n; zeta) (+ residual terms when
//                                  they pay for themselves by BIC; of conj(H) when that fits
//                                  better), weighted by the coherence when there is one; G is
//                                  then refitted as real when its phase is within 2.5 standard
//                                  errors of 0 or 180 deg
//   resonance_test                 refusals (kNotIdentifiable): a fit that explains too little
//                                  (F test), an unresolved peak no higher than a noise spike
//   frf_fit_estimate, recommend    the fit's estimate and checks; the recommended estimate
// Refused earlier (kNotIdentifiable): a flat FRF, no local maximum, a peak less than 10 % above
// its bases or less than 3 noise std (from second differences) above them, < 7 lines.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "output/format.hpp"
#include "dsp/median.hpp"
#include "fit/fit_quality.hpp"
#include "pipeline/frf_stages.hpp"
#include "sdofid/fit/frf_fit.hpp"
#include "sdofid/estimators/half_power.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "pipeline/frf_route.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;

// v averaged over 5 lines (fewer at the ends of [first, last)), at the lines of [first, last).
std::vector<double> five_line_average(const std::vector<double>& v, std::size_t first,
                                      std::size_t last) {
  std::vector<double> avg(v.size(), 0.0);
  for (std::size_t j = first; j < last; ++j) {
    const std::size_t a = std::max(first, j >= 2 ? j - 2 : 0), b = std::min(last, j + 3);
    double sum = 0.0;
    for (std::size_t i = a; i < b; ++i) sum += v[i];
    avg[j] = sum / static_cast<double>(b - a);
  }
  return avg;
}

// The first lines l <= k <= r (within [first, last)) where v falls to v[k] / sqrt(2) or below:
// the line-level half-power band around k.
std::pair<std::size_t, std::size_t> half_power_lines(const std::vector<double>& v, std::size_t k,
                                                     std::size_t first, std::size_t last) {
  const double level = v[k] / std::sqrt(2.0);
  std::size_t l = k, r = k;
  while (l > first && v[l] > level) --l;
  while (r + 1 < last && v[r] > level) ++r;
  return {l, r};
}

using detail::kMinFrfLines;                   // fewer lines in the band: refused
constexpr double kBandHalfWidths = 4.0;       // automatic band: peak +- 4 bandwidths ...
constexpr std::size_t kMinHalfLines = 15;     // ... and at least +- 15 lines
constexpr double kMinPeakToBase = 1.1;        // a resonance rises 10 % above its bases ...
constexpr double kMinProminenceSigmas = 3.0;  // ... and 3 noise std above the higher base;
constexpr double kMinResonanceF = 20.0;       // then the fit must explain it (F ratio)
constexpr double kSpikeFalseAlarm = 0.01;     // an unresolved peak: P(noise spike this high)
constexpr std::size_t kMaxWholeTableLines = 2048;  // last look at the whole table: up to this
// |arg G| this far from 0 and from 180 deg: the model's phase disagrees with the data's. Half of
// the 90 deg between the numerators of receptance, mobility and accelerance (THEORY.md
// section 4), so the warning names the shape the phase is nearest to.
constexpr double kPhaseWarningDeg = 45.0;
constexpr double kLowCoherence = 0.6;

std::string num(double v, int digits = 6) { return detail::significant(v, digits); }

// A local maximum of |H| and its topographic prominence over [first, last).
struct ProminentPeak {
  std::size_t line = 0;
  double prominence = 0.0;
  double base = 0.0;                        // the higher of the two bases
  std::size_t left_min = 0, right_min = 0;  // lowest lines between it and a higher line
};

std::vector<ProminentPeak> prominent_peaks(const std::vector<double>& mag, std::size_t first,
                                           std::size_t last) {
  std::vector<ProminentPeak> out;
  for (std::size_t i = first + 1; i + 1 < last; ++i) {
    if (!(mag[i] > mag[i - 1])) continue;
    std::size_t plateau_end = i;  // a flat top counts once, at its first line
    while (plateau_end + 1 < last && mag[plateau_end + 1] == mag[i]) ++plateau_end;
    if (plateau_end + 1 >= last || !(mag[plateau_end + 1] < mag[i])) continue;
    ProminentPeak p;
    p.line = i;
    std::size_t lmin = i;
    for (std::size_t j = i; j-- > first;) {
      if (mag[j] > mag[i]) break;
      if (mag[j] < mag[lmin]) lmin = j;
    }
    std::size_t rmin = plateau_end;
    for (std::size_t j = plateau_end + 1; j < last; ++j) {
      if (mag[j] > mag[i]) break;
      if (mag[j] < mag[rmin]) rmin = j;
    }
    p.left_min = lmin;
    p.right_min = rmin;
    p.base = std::max(mag[lmin], mag[rmin]);
    p.prominence = mag[i] - p.base;
    out.push_back(p);
    i = plateau_end;
  }
  return out;
}

// Robust noise std per real component from second differences of H (a smooth FRF has nearly
// none away from the peak): e_j = H_j - (H_{j-1} + H_{j+1}) / 2 has variance 1.5 sigma^2 per
// component, and the median of |e| (Rayleigh) is 1.1774 sqrt(1.5) sigma; for magnitudes (real,
// Gaussian) it is 0.6745 sqrt(1.5) sigma.
double noise_std(const FrfRecord& frf, const std::vector<double>& mag, std::size_t first,
                 std::size_t last) {
  std::vector<double> e;
  for (std::size_t j = first + 1; j + 1 < last; ++j) {
    if (frf.has_phase) {
      e.push_back(std::abs(frf.response[j] - 0.5 * (frf.response[j - 1] + frf.response[j + 1])));
    } else {
      e.push_back(std::abs(mag[j] - 0.5 * (mag[j - 1] + mag[j + 1])));
    }
  }
  const double m = detail::median(e);
  return frf.has_phase ? m / (1.1774 * std::sqrt(1.5)) : m / (0.6745 * std::sqrt(1.5));
}

// The phase of the numerator of `model` at Omega = 1 (THEORY.md section 4), in degrees.
double numerator_phase_deg(FrfModel model) {
  switch (model) {
    case FrfModel::kMobility:
      return 90.0;
    case FrfModel::kAccelerance:
      return 180.0;
    default:
      return 0.0;
  }
}

double wrap_deg(double d) {
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0.0) d += 360.0;
  return d - 180.0;
}

Estimate make_estimate(std::string method, double fn, double zeta) {
  Estimate e;
  e.method = std::move(method);
  e.natural_frequency_hz = fn;
  e.damping_ratio = zeta;
  if (std::isfinite(fn) && std::isfinite(zeta) && zeta < 1.0)
    e.damped_frequency_hz = damped_frequency_hz(fn, zeta);
  return e;
}

// The fitted half-power band 2 zeta f_n in line spacings at f_n.
double fitted_half_power_lines(const FrfFitResult& r, std::span<const double> f_band) {
  const auto it = std::lower_bound(f_band.begin(), f_band.end(), r.natural_frequency_hz);
  const std::size_t j =
      std::clamp<std::size_t>(static_cast<std::size_t>(it - f_band.begin()), 1, f_band.size() - 1);
  return 2.0 * r.damping_ratio * r.natural_frequency_hz / (f_band[j] - f_band[j - 1]);
}

double bic(const FrfFitResult& r) {
  const double m = static_cast<double>(r.residuals);
  return m * std::log(std::max(r.weighted_cost, 1e-300) / m) +
         static_cast<double>(r.parameters) * std::log(m);
}

// The choices of stage 3 and the resonance's qualification.
constexpr double kRealGainStds = 2.5;          // |arg G| within 2.5 std of 0 / 180: G is real
constexpr std::size_t kMinResidualLines = 12;  // residual terms (4 more parameters) from 12 lines
constexpr double kAlternateStartRatio = 2.0;   // the 5-line average's width 2x off: fit from it too
constexpr double kSignificantProminence = 0.1; // another peak counts with 10 % of the prominence
constexpr double kSignificantSigmas = 6.0;     // ... or 6 noise std (noise alone: 2e-9)
// Another resonance of the table is looked at when its peak rises 1 % of the largest peak's
// prominence (and kSignificantSigmas noise std) above its bases: a mode 40 dB below the
// dominant one is still one a user would name; the fit of its band then decides (resonance
// test, status).
constexpr double kOtherModeProminence = 0.01;
constexpr double kZetaLowerBound = 1.01e-8;    // the fit's bound on zeta (1e-8) and 1 % above
constexpr double kPhaseCheckRSquared = 0.5;    // the phase is judged only on a fit that explains

}  // namespace

namespace detail {

Expected<FrfLines> frf_lines(const FrfRecord& frf, const IdentifyOptions& options) {
  const std::string& src = frf.source;
  const std::size_t n = frf.size();
  if (n == 0) return make_error(ErrorCode::kMalformedInput, "the FRF has no lines", src);
  if (frf.response.size() != n || (!frf.coherence.empty() && frf.coherence.size() != n))
    return make_error(ErrorCode::kInvalidArgument,
                      "the FRF's frequency, response and coherence differ in length", src);
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(frf.frequency_hz[j]) || frf.frequency_hz[j] < 0.0 ||
        (j > 0 && !(frf.frequency_hz[j] > frf.frequency_hz[j - 1])))
      return make_error(ErrorCode::kMalformedInput,
                        "the FRF's frequencies must be >= 0 and strictly increasing (line " +
                            std::to_string(j + 1) + ")",
                        src);
    if (!std::isfinite(frf.response[j].real()) || !std::isfinite(frf.response[j].imag()))
      return make_error(
          ErrorCode::kMalformedInput,
          "the FRF has a value that is not finite (line " + std::to_string(j + 1) + ")", src);
  }
  if (options.band && !(options.band->low_hz < options.band->high_hz))
    return make_error(ErrorCode::kInvalidArgument,
                      "the band must have low < high (" + num(options.band->low_hz) + ":" +
                          num(options.band->high_hz) + ")",
                      src);
  if (options.mass_kg && !(*options.mass_kg > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "the mass must be positive", src);
  FrfLines lines;
  lines.frf = &frf;
  lines.magnitude.resize(n);
  for (std::size_t j = 0; j < n; ++j)
    lines.magnitude[j] = frf.has_phase ? std::abs(frf.response[j]) : std::abs(frf.response[j].real());
  // DC lines carry nothing about a resonance (and are often spurious): never used.
  while (lines.positive < n && !(frf.frequency_hz[lines.positive] > 0.0)) ++lines.positive;
  return lines;
}

namespace {

// The lines a band of options.band holds, or all lines above 0 Hz; refused below kMinFrfLines.
Expected<std::pair<std::size_t, std::size_t>> candidate_lines(const FrfLines& lines,
                                                              const IdentifyOptions& options) {
  const FrfRecord& frf = *lines.frf;
  const std::size_t n = lines.size();
  std::size_t first = lines.positive, last = n;
  if (options.band) {
    while (first < n && frf.frequency_hz[first] < options.band->low_hz) ++first;
    last = first;
    while (last < n && frf.frequency_hz[last] <= options.band->high_hz) ++last;
    if (last - first < kMinFrfLines)
      return make_error(ErrorCode::kNotIdentifiable,
                        "the band " + num(options.band->low_hz) + "-" + num(options.band->high_hz) +
                            " Hz holds " + std::to_string(last - first) + " FRF lines; at least " +
                            std::to_string(kMinFrfLines) + " are needed",
                        frf.source);
  } else if (n - lines.positive < kMinFrfLines) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the FRF has " + std::to_string(n - lines.positive) + " lines; at least " +
                          std::to_string(kMinFrfLines) + " are needed",
                      frf.source);
  }
  const std::vector<double>& mag = lines.magnitude;
  const auto [lo, hi] = std::minmax_element(mag.begin() + static_cast<std::ptrdiff_t>(first),
                                            mag.begin() + static_cast<std::ptrdiff_t>(last));
  if (!(*hi > *lo))
    return make_error(ErrorCode::kNotIdentifiable,
                      "the FRF is flat (|H| = " + num(*hi) + " on every line" +
                          (options.band ? " of the band" : "") + "): no resonance",
                      frf.source);
  return std::pair{first, last};
}

// The most prominent peak of `peak_mag` over [first, last); refused when there is none, or
// when it rises less than 10 % or 3 noise std above its bases.
Expected<ProminentPeak> dominant_peak(const FrfLines& lines, const std::vector<double>& peak_mag,
                                      const std::vector<ProminentPeak>& peaks, std::size_t first,
                                      std::size_t last, double sigma,
                                      const IdentifyOptions& options) {
  const FrfRecord& frf = *lines.frf;
  const std::vector<double>& mag = lines.magnitude;
  auto dominant = std::max_element(
      peaks.begin(), peaks.end(),
      [](const ProminentPeak& a, const ProminentPeak& b) { return a.prominence < b.prominence; });
  if (dominant == peaks.end()) {
    const std::size_t top =
        static_cast<std::size_t>(std::max_element(mag.begin() + static_cast<std::ptrdiff_t>(first),
                                                  mag.begin() + static_cast<std::ptrdiff_t>(last)) -
                                 mag.begin());
    return make_error(ErrorCode::kNotIdentifiable,
                      "no peak " + std::string(options.band ? "in the band" : "in the FRF") +
                          ": |H| is largest at its edge (" + num(frf.frequency_hz[top]) +
                          " Hz), with no local maximum inside",
                      frf.source);
  }
  const ProminentPeak main_peak = *dominant;
  if (peak_mag[main_peak.line] < kMinPeakToBase * main_peak.base ||
      main_peak.prominence < kMinProminenceSigmas * sigma)
    return make_error(
        ErrorCode::kNotIdentifiable,
        "no resonance" + std::string(options.band ? " in the band" : "") + ": the highest peak (" +
            num(frf.frequency_hz[main_peak.line]) + " Hz) rises only " +
            num(100.0 * (peak_mag[main_peak.line] / std::max(main_peak.base, 1e-300) - 1.0), 3) +
            " % above its surroundings (" + num(main_peak.prominence / std::max(sigma, 1e-300), 3) +
            " noise std)",
        frf.source);
  return main_peak;
}

// Peak +- 4 line-level half-power bandwidths, at least +- 15 lines, cut at other peaks. The
// bandwidth is that of |H| or of its 5-line average, whichever is wider: at low SNR a noise
// spike on the top of a broad peak would make the raw one a line or two, the band too narrow
// to show the resonance (and its F test fail).
std::pair<std::size_t, std::size_t> band_around_peak(const FrfLines& lines,
                                                     const std::vector<double>& peak_mag,
                                                     const std::vector<ProminentPeak>& peaks,
                                                     const ProminentPeak& main_peak,
                                                     std::size_t first, std::size_t last,
                                                     double sigma) {
  const std::vector<double>& f_hz = lines.frf->frequency_hz;
  const std::size_t k = main_peak.line;
  auto [l, r] = half_power_lines(peak_mag, k, first, last);
  const auto [sl, sr] = half_power_lines(five_line_average(lines.magnitude, first, last), k, first, last);
  if (sr - sl > r - l) l = sl, r = sr;
  const double spacing =
      (f_hz[std::min(k + 1, last - 1)] - f_hz[k > first ? k - 1 : k]) /
      static_cast<double>(std::min(k + 1, last - 1) - (k > first ? k - 1 : k));
  const double bw = std::max(f_hz[r] - f_hz[l], 2.0 * spacing);
  const double fk = f_hz[k];
  double lo_f = fk - kBandHalfWidths * bw, hi_f = fk + kBandHalfWidths * bw;
  std::size_t b_first = first, b_last = last;
  while (b_first < k && f_hz[b_first] < lo_f) ++b_first;
  while (b_last > k + 1 && f_hz[b_last - 1] > hi_f) --b_last;
  b_first = std::min(b_first, k >= first + kMinHalfLines ? k - kMinHalfLines : first);
  b_last = std::max(b_last, std::min(last, k + kMinHalfLines + 1));
  // Other significant peaks: cut at the lowest line between them and the main peak.
  const double significant = std::max(kSignificantProminence * main_peak.prominence, kSignificantSigmas * sigma);
  for (const ProminentPeak& p : peaks) {
    if (p.line == k || p.prominence < significant) continue;
    if (p.line < k && p.line >= b_first) {
      std::size_t m = p.line;
      for (std::size_t j = p.line; j < k; ++j)
        if (peak_mag[j] < peak_mag[m]) m = j;
      b_first = std::max(b_first, m);
    } else if (p.line > k && p.line < b_last) {
      std::size_t m = p.line;
      for (std::size_t j = k + 1; j <= p.line; ++j)
        if (peak_mag[j] < peak_mag[m]) m = j;
      b_last = std::min(b_last, m + 1);
    }
  }
  return {b_first, b_last};
}

}  // namespace

Expected<FrfBand> frf_band(const FrfLines& lines, const IdentifyOptions& options, AutoBand how) {
  const FrfRecord& frf = *lines.frf;
  const Expected<std::pair<std::size_t, std::size_t>> candidates = candidate_lines(lines, options);
  if (!candidates) return std::unexpected(candidates.error());
  auto [first, last] = *candidates;
  FrfBand b;
  b.how = how;
  b.noise_std = noise_std(frf, lines.magnitude, first, last);
  // The automatic band's peak and its bandwidth are read from |H| or from its 5-line average.
  const bool averaged = how == AutoBand::kFiveLineAverage;
  const std::vector<double> avg_mag =
      averaged ? five_line_average(lines.magnitude, first, last) : std::vector<double>{};
  const std::vector<double>& peak_mag = averaged ? avg_mag : lines.magnitude;
  const std::vector<ProminentPeak> peaks = prominent_peaks(peak_mag, first, last);
  const Expected<ProminentPeak> main_peak =
      dominant_peak(lines, peak_mag, peaks, first, last, b.noise_std, options);
  if (!main_peak) return std::unexpected(main_peak.error());
  b.peak_line = main_peak->line;
  if (!options.band && how == AutoBand::kWholeTable) {
    b.source = FrfBand::Source::kWholeTable;
    b.band = Band{frf.frequency_hz[first], frf.frequency_hz[last - 1]};
  } else if (!options.band) {
    std::tie(first, last) = band_around_peak(lines, peak_mag, peaks, *main_peak, first, last, b.noise_std);
    b.source = FrfBand::Source::kAroundPeak;
    b.band = Band{frf.frequency_hz[first], frf.frequency_hz[last - 1]};
  } else {
    b.source = FrfBand::Source::kOption;
    b.band = *options.band;
  }
  b.first = first;
  b.last = last;
  if (b.size() < kMinFrfLines)
    return make_error(ErrorCode::kNotIdentifiable,
                      "the resonance's band holds only " + std::to_string(b.size()) + " lines",
                      frf.source);
  return b;
}

std::vector<Band> other_peak_bands(const FrfRecord& frf, const IdentifyOptions& options,
                                   const Band& skip, std::size_t max_bands) {
  const Expected<FrfLines> lines = frf_lines(frf, options);
  if (!lines) return {};
  const Expected<std::pair<std::size_t, std::size_t>> range = candidate_lines(*lines, options);
  if (!range) return {};
  const auto [first, last] = *range;
  const std::vector<double>& mag = lines->magnitude;
  const double sigma = noise_std(frf, mag, first, last);
  std::vector<ProminentPeak> peaks = prominent_peaks(mag, first, last);
  double top = 0.0;
  for (const ProminentPeak& p : peaks) top = std::max(top, p.prominence);
  const double significant = std::max(kOtherModeProminence * top, kSignificantSigmas * sigma);
  std::vector<ProminentPeak> others;
  for (const ProminentPeak& p : peaks) {
    const double f = frf.frequency_hz[p.line];
    if (p.prominence >= significant && (f < skip.low_hz || f > skip.high_hz)) others.push_back(p);
  }
  std::sort(others.begin(), others.end(),
            [](const ProminentPeak& a, const ProminentPeak& b) { return a.prominence > b.prominence; });
  if (others.size() > max_bands) others.resize(max_bands);
  std::vector<Band> bands;
  for (const ProminentPeak& p : others) {
    const auto [b_first, b_last] = band_around_peak(*lines, mag, peaks, p, first, last, sigma);
    if (b_last - b_first >= kMinFrfLines)
      bands.push_back(Band{frf.frequency_hz[b_first], frf.frequency_hz[b_last - 1]});
  }
  return bands;
}

namespace {

// The half-power estimates (eq. 105 and the shape's exact inversion, THEORY.md section 5).
void half_power_estimates(const FrfStart& s, const std::string& model_name, Identification& id) {
  const auto& hp = s.half_power;
  if (!hp) {
    Estimate approx = make_estimate("half_power", kNaN, kNaN);
    approx.valid = false;
    approx.note = hp.error().message;
    id.estimates.push_back(approx);
    id.warnings.push_back("half-power estimate unavailable: " + hp.error().message);
    return;
  }
  Estimate approx = make_estimate("half_power", hp->peak.frequency_hz, hp->damping_ratio_approx);
  approx.numbers = {{"lower_hz", hp->lower_hz},
                    {"upper_hz", hp->upper_hz},
                    {"peak_magnitude", hp->peak.magnitude},
                    {"lines_in_band", static_cast<double>(hp->lines_in_band)},
                    {"band_lines", hp->band_lines}};
  approx.note = "eq. 105: zeta = (f2 - f1) / (2 f_peak)";
  Estimate exact =
      make_estimate("half_power_exact", hp->natural_frequency_hz_exact, hp->damping_ratio_exact);
  exact.numbers = approx.numbers;
  exact.note = "exact half-power relation of the " + model_name + " shape (THEORY.md section 5)";
  if (!std::isfinite(hp->damping_ratio_exact)) {
    exact.valid = false;
    exact.note = "the half-power band admits no exact " + model_name + " inversion";
  }
  // An unresolved half-power band is a note on these two estimates, not a warning: they are
  // then not valid, so never recommended, and the recommended fit does not rest on them (on
  // clean single-mode FRFs of zeta 0.002 at 400 lines the warning fired on 33 % of the records
  // whose fit was right: bench/false_alarms.cpp, RESULTS.md).
  if (!hp->resolved) {
    approx.valid = false;
    exact.valid = false;
    approx.note += "; unresolved (" + num(hp->band_lines, 2) + " lines in the band)";
    exact.note += "; unresolved (" + num(hp->band_lines, 2) + " lines in the band)";
  }
  id.estimates.push_back(approx);
  id.estimates.push_back(exact);
}

}  // namespace

Expected<FrfStart> frf_start(const FrfLines& lines, const FrfBand& band,
                             const IdentifyOptions& options, Identification& id,
                             bool& band_suspect) {
  const FrfRecord& frf = *lines.frf;
  const std::vector<double>& mag = lines.magnitude;
  const std::size_t first = band.first, last = band.last;
  const std::span<const double> f_all(frf.frequency_hz);
  FrfStart s;
  // The 5-line average of |H| over the band and its highest line: at low SNR they show a broad
  // peak where a noise spike can top |H| (a second look at the peak, and a second fit start).
  s.band_average = five_line_average(mag, first, last);
  s.average_top = static_cast<std::size_t>(
      std::max_element(s.band_average.begin() + static_cast<std::ptrdiff_t>(first),
                       s.band_average.begin() + static_cast<std::ptrdiff_t>(last)) -
      s.band_average.begin());
  s.peak = pick_peak(f_all, mag, *options.model, first, last);
  if (!s.peak.interior && band.how != AutoBand::kHighestLine) {
    // A second look (see identify_frf): the highest line is noise at the band's edge; the peak
    // is the highest line of |H| within the half-power band of its 5-line average.
    const auto [l, r] = half_power_lines(s.band_average, s.average_top, first, last);
    if (r >= l + 2) s.peak = pick_peak(f_all, mag, *options.model, l, r + 1);
  }
  if (!s.peak.interior) {
    band_suspect = true;
    return make_error(ErrorCode::kNotIdentifiable,
                      "no peak in the band: |H| is largest at its edge (" +
                          num(frf.frequency_hz[s.peak.line]) + " Hz)",
                      frf.source);
  }
  Estimate pick = make_estimate("peak_pick", s.peak.frequency_hz, kNaN);
  pick.note = "interpolated peak of |H|; peak picking gives no damping";
  pick.numbers = {{"peak_magnitude", s.peak.magnitude},
                  {"peak_line_hz", frf.frequency_hz[s.peak.line]}};
  id.estimates.push_back(pick);

  HalfPowerOptions hpo;
  hpo.model = *options.model;
  s.half_power = half_power(f_all, mag, hpo, first, last);
  half_power_estimates(s, std::string(to_string(*options.model)), id);
  const auto& hp = s.half_power;
  s.natural_frequency_hz = s.peak.frequency_hz;
  if (hp && std::isfinite(hp->damping_ratio_exact)) {
    s.natural_frequency_hz = hp->natural_frequency_hz_exact;
    s.damping_ratio = hp->damping_ratio_exact;
    s.source = FrfStart::Source::kHalfPowerExact;
  } else if (hp) {
    s.damping_ratio = hp->damping_ratio_approx;
    s.source = FrfStart::Source::kHalfPowerApprox;
  }
  if (!(s.damping_ratio > 0.0)) {
    // A line-level bandwidth, at least one line wide.
    const auto [l, r] = half_power_lines(mag, s.peak.line, first, last);
    s.damping_ratio = std::max(frf.frequency_hz[r] - frf.frequency_hz[l], 1e-9) / (2.0 * s.natural_frequency_hz);
    s.source = FrfStart::Source::kLineBandwidth;
  }
  s.damping_ratio = std::clamp(s.damping_ratio, 1e-6, 1.0);
  return s;
}

namespace {

// The half-power start reads |H| line by line: at low SNR a noise spike on a broad peak makes
// it a narrow one, beyond the reach of the fit's start search. Where the 5-line average of |H|
// says otherwise (a width 2x off), the fit from there too; the better stays.
void try_alternate_start(const FrfLines& lines, const FrfBand& band, const FrfStart& start,
                         std::span<const double> f_band, std::span<const Complex> h_band,
                         FrfFitStage& st) {
  const std::vector<double>& f_hz = lines.frf->frequency_hz;
  const auto [l, r] = half_power_lines(start.band_average, start.average_top, band.first, band.last);
  const double fs_hz = f_hz[start.average_top];
  const double zs = std::clamp((f_hz[r] - f_hz[l]) / (2.0 * fs_hz), 1e-6, 1.0);
  if (!(zs > kAlternateStartRatio * start.damping_ratio || zs < start.damping_ratio / kAlternateStartRatio)) return;
  FrfFitOptions so = st.options;
  so.initial_natural_frequency_hz = fs_hz;
  so.initial_damping_ratio = zs;
  auto other = fit_frf(f_band, h_band, st.noise_std, so);
  if (other && (!st.fit || other->weighted_cost < st.fit->weighted_cost)) {
    st.fit = std::move(other);
    st.alternate_start = true;
  }
}

// A gain whose phase is consistent with 0 or 180 deg (within 2.5 standard errors) is fitted
// as real, the physical gain of the right model: std(f_n) then drops (no phase to trade).
void try_real_gain(std::span<const double> f_band, std::span<const Complex> h_band,
                   FrfFitStage& st) {
  const double ph = std::arg(st.fit->gain);
  st.free_phase_deg = ph * 180.0 / std::numbers::pi;
  st.free_phase_std_deg = st.fit->gain_phase_std_rad * 180.0 / std::numbers::pi;
  const double off = std::min(std::abs(ph), std::numbers::pi - std::abs(ph));
  if (!(std::isfinite(st.fit->gain_phase_std_rad) && off <= kRealGainStds * st.fit->gain_phase_std_rad)) {
    return;
  }
  FrfFitOptions go = st.options;
  go.upper_residual = go.lower_residual = st.residual_terms;
  go.real_gain = true;
  go.initial_natural_frequency_hz = st.fit->natural_frequency_hz;
  go.initial_damping_ratio = st.fit->damping_ratio;
  go.initial_search = false;
  auto real = fit_frf(f_band, h_band, st.noise_std, go);
  if (real && real->converged) {
    st.fit = std::move(real);
    st.real_gain = true;
  }
}

// Where the residuals look heteroscedastic (the fit's Breusch-Pagan test, or its sandwich std
// twice the classical one) and no coherence weighted the lines, the final fit again with
// weights 1 / |H_model| (refit_for_growing_noise), kept where that noise model's likelihood is
// very strongly better: efficient, and its s^2 (J^T J)^-1 honest (bench/coverage.cpp).
void reweight_for_growing_noise(std::span<const double> f_band, std::span<const Complex> h_band,
                                FrfFitStage& st, std::vector<std::string>& warnings) {
  if (!st.fit || !st.fit->heteroscedastic || !st.noise_std.empty()) return;
  FrfFitOptions o = st.options;
  o.upper_residual = o.lower_residual = st.residual_terms;
  o.real_gain = st.real_gain;
  auto refit = refit_for_growing_noise(f_band, h_band, *st.fit, o);
  if (!refit) return;
  const FrfNoiseModel& n = *refit->noise_model;
  warnings.push_back("the FRF's noise grows with |H| (about " +
                     num(100.0 * std::sqrt(n.relative_variance), 2) + " % of |H| and " +
                     num(std::sqrt(n.additive_variance), 2) +
                     " absolute per line, 2 ln LR = " + num(n.likelihood_ratio, 3) +
                     " against constant noise): refitted with weights 1 / sqrt(" +
                     num(n.additive_variance, 3) + " + " + num(n.relative_variance, 3) +
                     " |H|^2)");
  st.fit = std::move(refit);
}

}  // namespace

FrfFitStage frf_fit_stage(const FrfLines& lines, const FrfBand& band, const FrfStart& start,
                          const IdentifyOptions& options, std::vector<std::string>& warnings) {
  const FrfRecord& frf = *lines.frf;
  const std::size_t used = band.size();
  const std::span<const double> f_band = std::span<const double>(frf.frequency_hz).subspan(band.first, used);
  const std::span<const Complex> h_band = std::span<const Complex>(frf.response).subspan(band.first, used);
  FrfFitStage st;
  if (!frf.coherence.empty()) {
    st.noise_std = coherence_noise_std(h_band, std::span<const double>(frf.coherence).subspan(band.first, used));
  }
  FrfFitOptions& fo = st.options;
  fo.model = *options.model;
  fo.initial_natural_frequency_hz = start.natural_frequency_hz;
  fo.initial_damping_ratio = start.damping_ratio;
  fo.magnitude_only = !frf.has_phase;
  fo.max_iterations = options.max_iterations;
  st.fit = fit_frf(f_band, h_band, st.noise_std, fo);
  try_alternate_start(lines, band, start, f_band, h_band, st);
  if (st.fit && frf.has_phase) {
    FrfFitOptions co = fo;
    co.conjugate = true;
    auto conj = fit_frf(f_band, h_band, st.noise_std, co);
    if (conj && conj->weighted_cost < st.fit->weighted_cost) {
      st.fit = std::move(conj);
      fo = co;
      st.conjugated = true;
      warnings.push_back(
          "the phase rises through the resonance: the FRF is written in the opposite sign "
          "convention (H(-w)); its conjugate was fitted");
    }
  }
  if (st.fit && frf.has_phase && used >= kMinResidualLines) {
    FrfFitOptions ro = fo;
    ro.upper_residual = ro.lower_residual = true;
    ro.initial_natural_frequency_hz = st.fit->natural_frequency_hz;
    ro.initial_damping_ratio = st.fit->damping_ratio;
    ro.initial_search = false;  // started at the plain fit's solution
    auto res = fit_frf(f_band, h_band, st.noise_std, ro);
    if (res && bic(*res) < bic(*st.fit)) {
      st.fit = std::move(res);
      st.residual_terms = true;
    }
  }
  if (st.fit && frf.has_phase) try_real_gain(f_band, h_band, st);
  reweight_for_growing_noise(f_band, h_band, st, warnings);
  return st;
}

// Is there a resonance at all? A noisy FRF's highest line can look like a peak; the fitted
// resonance must explain the band's variation about its mean (the null model, 2 parameters,
// 1 for magnitudes) significantly: F = R^2 / (1 - R^2) (N - p) / (p - p0). This, not the
// height of a single line, decides, so a low-SNR FRF with many lines is still identified.
Expected<void> resonance_test(const FrfLines& lines, const FrfBand& band, const FrfFitResult& fit,
                              const IdentifyOptions& options) {
  const FrfRecord& frf = *lines.frf;
  const std::size_t used = band.size();
  const double p0 = frf.has_phase ? 2.0 : 1.0;
  const double p = static_cast<double>(fit.parameters);
  const double dof = static_cast<double>(fit.residuals) - p;
  const double r2 = std::clamp(fit.r_squared, 0.0, 1.0 - 1e-300);
  const double f_ratio = p > p0 && dof > 0.0 ? r2 / (1.0 - r2) * dof / (p - p0) : 0.0;
  if (!(f_ratio > kMinResonanceF)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "no resonance" + std::string(options.band ? " in the band" : "") +
                          ": the best-fitting resonance explains only " + num(100.0 * r2, 3) +
                          " % of the FRF's variation there (F = " + num(f_ratio, 3) + ", needs " +
                          num(kMinResonanceF, 2) + "): noise without a resonance?",
                      frf.source);
  }
  // An unresolved fit (a half-power band under one line) rests on its highest line or two,
  // and the F test does not know that f_n was free to settle on the highest of `used` noisy
  // lines. That line must rise above the band's median |H| by more than the largest of `used`
  // noise lines does but once in 1 / kSpikeFalseAlarm: with the Rayleigh tail P(|e| > t sigma)
  // = exp(-t^2 / 2), t = sqrt(2 ln(used / kSpikeFalseAlarm)).
  const std::span<const double> f_band = std::span<const double>(frf.frequency_hz).subspan(band.first, used);
  const double resolved_lines = fitted_half_power_lines(fit, f_band);
  if (!(resolved_lines < 1.0)) return {};
  const std::span<const double> band_mag(lines.magnitude.data() + band.first, used);
  const double rise =
      (*std::max_element(band_mag.begin(), band_mag.end()) - median(band_mag)) / band.noise_std;
  const double needed = std::sqrt(2.0 * std::log(static_cast<double>(used) / kSpikeFalseAlarm));
  if (rise > needed) return {};
  return make_error(
      ErrorCode::kNotIdentifiable,
      "no resonance" + std::string(options.band ? " in the band" : "") +
          ": the fitted peak is unresolved (its half-power band spans " +
          num(resolved_lines, 2) + " lines) and its highest line rises only " + num(rise, 3) +
          " noise std above the median |H|, which the largest of " + std::to_string(used) +
          " noise lines exceeds more often than once in " + num(1.0 / kSpikeFalseAlarm, 3) +
          " (needs " + num(needed, 3) +
          "): a noise spike? Finer lines or more averages would tell",
      frf.source);
}

}  // namespace detail

namespace {

using namespace detail;

// How far a phase is from a real gain of either sign (0 or 180 deg), in [0, 90] deg.
double off_real_deg(double phase_deg) {
  const double a = std::abs(wrap_deg(phase_deg));
  return std::min(a, 180.0 - a);
}

// A warning when the fitted phase near resonance is far from the model's (the complex gain
// absorbs it): e.g. velocity data fitted as receptance. A phase near 180 deg is not one: a
// negative residue is what a transfer FRF with the response beyond a node of the mode shows
// (and an inverted sign convention the same), and neither changes f_n or zeta.
void phase_warning(FrfModel model, double phase, std::vector<std::string>& warnings) {
  if (!(off_real_deg(phase) > kPhaseWarningDeg)) return;
  const std::string model_name(to_string(model));
  std::string like;
  for (FrfModel m : {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance}) {
    const double d = numerator_phase_deg(m) - numerator_phase_deg(model) - phase;
    if (off_real_deg(d) < kPhaseWarningDeg && m != model)
      like = " (it looks like " + std::string(to_string(m)) + " data)";
  }
  warnings.push_back(
      "the fitted phase suggests this is not " +
      std::string(std::string_view("aeiou").find(model_name[0]) != std::string_view::npos
                      ? "an "
                      : "a ") +
      model_name + " FRF: near resonance the data's phase is " + num(phase, 3) +
      " deg from the model's, which the fitted complex gain absorbs" + like +
      "; e.g. velocity data fitted as receptance");
}

// Mean coherence over the fitted half-power band (at least the 3 nearest lines).
double coherence_near_resonance(const FrfRecord& frf, const FrfBand& band, const FrfFitResult& r) {
  const double fn = r.natural_frequency_hz, half = r.damping_ratio * fn;
  double s = 0.0;
  std::size_t c = 0;
  for (std::size_t j = band.first; j < band.last; ++j) {
    if (std::abs(frf.frequency_hz[j] - fn) <= half) {
      s += frf.coherence[j];
      ++c;
    }
  }
  if (c < 3) {
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t j = band.first; j < band.last; ++j)
      near.emplace_back(std::abs(frf.frequency_hz[j] - fn), j);
    std::sort(near.begin(), near.end());
    s = 0.0;
    c = 0;
    for (std::size_t q = 0; q < std::min<std::size_t>(3, near.size()); ++q, ++c)
      s += frf.coherence[near[q].second];
  }
  return c ? s / static_cast<double>(c) : kNaN;
}

// The fit's estimate (the fit succeeded), its checks and their warnings. `band_suspect` is set
// when f_n lies outside the band.
Estimate frf_fit_estimate(const FrfLines& lines, const FrfBand& band, const FrfFitStage& st,
                          std::vector<std::string>& warnings, bool& band_suspect) {
  const FrfRecord& frf = *lines.frf;
  const FrfFitResult& r = *st.fit;
  const std::span<const double> f_band = std::span<const double>(frf.frequency_hz).subspan(band.first, band.size());
  Estimate fe = make_estimate("frf_fit", r.natural_frequency_hz, r.damping_ratio);
  fe.natural_frequency_hz_std = r.natural_frequency_hz_std;
  fe.damping_ratio_std = r.damping_ratio_std;
  fe.numbers = {{"gain_re", r.gain.real()},
                {"gain_im", r.gain.imag()},
                {"gain_abs", std::abs(r.gain)},
                {"gain_abs_std", r.gain_abs_std},
                {"gain_phase_deg", std::arg(r.gain) * 180.0 / std::numbers::pi},
                {"correlation_fn_zeta", r.correlation_fn_zeta},
                {"r_squared", r.r_squared},
                {"nrmse", r.nrmse},
                {"conjugated", r.conjugate ? 1.0 : 0.0},
                {"real_gain", st.real_gain ? 1.0 : 0.0},
                {"free_gain_phase_deg", st.free_phase_deg},
                {"free_gain_phase_std_deg", st.free_phase_std_deg},
                {"residual_terms", st.residual_terms ? 1.0 : 0.0}};
  if (st.residual_terms) {
    fe.numbers.push_back({"upper_residual_re", r.upper_residual.real()});
    fe.numbers.push_back({"upper_residual_im", r.upper_residual.imag()});
    fe.numbers.push_back({"lower_residual_re", r.lower_residual.real()});
    fe.numbers.push_back({"lower_residual_im", r.lower_residual.imag()});
  }
  fe.note = std::string(r.magnitude_only ? "|G| |shape| fitted to |H| (no phase)"
                                         : "complex G shape fitted to H") +
            (st.real_gain ? " (G real: its fitted phase is consistent with 0 or 180 deg)" : "") +
            (st.noise_std.empty() ? "" : ", weighted by coherence") +
            (st.residual_terms ? ", with upper and lower residual terms" : "");
  if (!r.converged) warnings.push_back("the FRF fit did not converge: " + r.termination);
  const double band_lo = f_band.front(), band_hi = f_band.back();
  if (!(r.natural_frequency_hz >= band_lo && r.natural_frequency_hz <= band_hi)) {
    band_suspect = true;
    fe.valid = false;
    fe.note += "; f_n outside the band";
    warnings.push_back("the fitted f_n (" + num(r.natural_frequency_hz) + " Hz) lies outside the band " +
                       num(band_lo) + "-" + num(band_hi) + " Hz");
  }
  if (r.damping_ratio <= kZetaLowerBound) {
    fe.valid = false;
    fe.note += "; zeta at its lower bound";
    warnings.push_back("the fitted zeta ran to its lower bound: the damping is not resolved");
  } else {
    // The fitted half-power band in lines: below one line zeta rests on the tails of an
    // unresolved peak (its phase mostly), which the gain and residual terms also shape.
    const double fitted_lines = fitted_half_power_lines(r, f_band);
    fe.numbers.push_back({"fitted_half_power_lines", fitted_lines});
    // A note on the estimate, not a warning: on a record the model describes zeta and its std
    // hold below a line (bench/false_alarms.cpp: 33 % of clean zeta-0.002 FRFs would warn);
    // where the peak is smeared by leakage the low-coherence warning and a failed fit say so.
    if (fitted_lines < 1.0)
      fe.note += "; the fitted half-power band spans only " + num(fitted_lines, 2) +
                 " lines: zeta rests on the tails of an unresolved peak";
  }
  if (frf.has_phase && fe.valid && r.r_squared > kPhaseCheckRSquared) {
    phase_warning(st.options.model, wrap_deg(std::isfinite(st.free_phase_deg)
                                        ? st.free_phase_deg
                                        : std::arg(r.gain) * 180.0 / std::numbers::pi),
                  warnings);
  }
  if (!frf.coherence.empty()) {
    const double mean = coherence_near_resonance(frf, band, r);
    fe.numbers.push_back({"coherence_near_resonance", mean});
    if (mean < kLowCoherence)
      warnings.push_back("coherence near the resonance is low (" + num(mean, 2) +
                         "): noise, leakage or nonlinearity; the estimates are less reliable");
  }
  return fe;
}

// The recommendation: the fit, else the best half-power estimate; with nothing fully valid,
// the fit when it produced numbers (with the warnings the checks gave). Null: none.
const Estimate* recommend(const std::vector<Estimate>& estimates) {
  for (const char* method : {"frf_fit", "half_power_exact", "half_power"}) {
    for (const Estimate& e : estimates) {
      if (e.method == method && e.valid && std::isfinite(e.natural_frequency_hz) &&
          std::isfinite(e.damping_ratio)) {
        return &e;
      }
    }
  }
  const Estimate* rec = nullptr;
  for (const Estimate& e : estimates)
    if (e.method == "frf_fit" && std::isfinite(e.natural_frequency_hz) &&
        std::isfinite(e.damping_ratio))
      rec = &e;
  return rec;
}

// The data and the fitted model over the band, for plots.
void frf_curves(const FrfLines& lines, const FrfBand& band, const FrfFitStage& st, Curves& curves) {
  const FrfRecord& frf = *lines.frf;
  const std::size_t used = band.size();
  const std::span<const double> f_band = std::span<const double>(frf.frequency_hz).subspan(band.first, used);
  const std::span<const Complex> h_band = std::span<const Complex>(frf.response).subspan(band.first, used);
  curves.x.assign(f_band.begin(), f_band.end());
  std::vector<Complex> model_values;
  if (st.fit) model_values = evaluate_frf_fit(*st.fit, f_band);
  for (std::size_t j = 0; j < used; ++j) {
    if (frf.has_phase) {
      curves.data.push_back(h_band[j].real());
      curves.data_imag.push_back(h_band[j].imag());
    } else {
      curves.data.push_back(lines.magnitude[band.first + j]);
    }
    if (st.fit) {
      curves.fit.push_back(model_values[j].real());
      if (frf.has_phase) curves.fit_imag.push_back(model_values[j].imag());
    }
  }
}

std::string frf_report(const FrfRecord& frf, const Identification& id, const FrfStart& start,
                       const FrfFitStage& st, std::size_t used) {
  std::string report = "FRF '" + frf.name + "' (" + id.model + "), " + std::to_string(used) +
                       " lines in " + num(id.band->low_hz) + "-" + num(id.band->high_hz) +
                       " Hz: f_n = " + num(id.recommended.natural_frequency_hz, 7) + " Hz";
  if (std::isfinite(id.recommended.natural_frequency_hz_std))
    report += " +- " + num(id.recommended.natural_frequency_hz_std, 2);
  report += ", zeta = " + num(id.recommended.damping_ratio, 5);
  if (std::isfinite(id.recommended.damping_ratio_std))
    report += " +- " + num(id.recommended.damping_ratio_std, 2);
  report += " (" + id.recommended.method + ")";
  if (const auto& hp = start.half_power)
    report += "; half-power: f_peak = " + num(hp->peak.frequency_hz, 7) +
              " Hz, zeta = " + num(hp->damping_ratio_approx, 4) + " (eq. 105), " +
              num(hp->damping_ratio_exact, 4) + " (exact)";
  if (st.fit) report += "; fit R^2 = " + num(st.fit->r_squared, 4);
  return report;
}

// identify_frf with the automatic band chosen by `how`. `band_suspect` says whether the band
// failed: an error for |H| largest at its edge, or for a fit that explains too little of it;
// or an identification whose fitted f_n lies outside it.
Expected<Identification> identify_frf_in(const FrfRecord& frf, const IdentifyOptions& options,
                                         AutoBand how, bool& band_suspect) {
  band_suspect = false;
  const Expected<FrfLines> lines = frf_lines(frf, options);
  if (!lines) return std::unexpected(lines.error());
  Identification id;
  id.kind = "frf";
  id.source = frf.source;
  id.channel = frf.name;
  id.model = std::string(to_string(*options.model));
  id.samples = frf.size();
  id.mass_kg = options.mass_kg;

  // The band (THEORY.md section 5: the resonance and its surroundings).
  const Expected<FrfBand> band = frf_band(*lines, options, how);
  if (!band) return std::unexpected(band.error());
  id.band = band->band;
  id.samples_used = band->size();
  // Peak picking and the half-power band (eq. 105 and its exact inversion per shape).
  const Expected<FrfStart> start = frf_start(*lines, *band, options, id, band_suspect);
  if (!start) return std::unexpected(start.error());
  // The fit of G shape(f / f_n; zeta) (THEORY.md section 4), and is there a resonance at all.
  const FrfFitStage st = frf_fit_stage(*lines, *band, *start, options, id.warnings);
  if (st.fit) {
    if (Expected<void> ok = resonance_test(*lines, *band, *st.fit, options); !ok) {
      band_suspect = true;
      return std::unexpected(ok.error());
    }
  }
  if (st.fit) {
    id.fit = detail::fit_quality(*st.fit);
    id.estimates.push_back(frf_fit_estimate(*lines, *band, st, id.warnings, band_suspect));
  } else {
    Estimate fe = make_estimate("frf_fit", kNaN, kNaN);
    fe.valid = false;
    fe.note = st.fit.error().message;
    id.warnings.push_back("the FRF fit failed: " + st.fit.error().message);
    id.estimates.push_back(fe);
  }

  // The recommendation: the fit, else the best half-power estimate.
  const Estimate* rec = recommend(id.estimates);
  if (!rec)
    return make_error(ErrorCode::kNotIdentifiable,
                      "no estimator identified the resonance near " + num(start->peak.frequency_hz) +
                          " Hz" + (st.fit ? "" : ": " + st.fit.error().message),
                      frf.source);
  if (rec->method != "frf_fit")
    id.warnings.push_back("recommending the " + rec->method + " estimate: the FRF fit is not usable");
  id.recommended = *rec;
  if (options.mass_kg && std::isfinite(id.recommended.natural_frequency_hz))
    id.physical = physical_parameters(*options.mass_kg, id.recommended.natural_frequency_hz,
                                      id.recommended.damping_ratio,
                                      id.recommended.natural_frequency_hz_std,
                                      id.recommended.damping_ratio_std);
  if (options.keep_curves) frf_curves(*lines, *band, st, id.curves);
  id.report = frf_report(frf, id, *start, st, band->size());
  return id;
}

}  // namespace

namespace detail {

// options.model is set (identify_frf, model_choice.cpp, resolves it).
Expected<Identification> identify_frf_shape(const FrfRecord& frf, const IdentifyOptions& options) {
  bool band_suspect = false;
  auto id = identify_frf_in(frf, options, AutoBand::kHighestLine, band_suspect);
  if (options.band || !band_suspect) return id;
  // At low SNR a noise spike on the top of a broad peak, or on the floor beside it, can make
  // the automatic band too narrow, or put it elsewhere, to show the resonance. Before refusing
  // (or reporting an f_n outside the band), the band is chosen from the 5-line average of |H|,
  // then it is the whole table; the F test decides each time.
  for (const AutoBand how : {AutoBand::kFiveLineAverage, AutoBand::kWholeTable}) {
    // The whole table only for a short one, where a broad peak can span it (its fit's start
    // search costs about 0.1 s per 1000 lines, paid mostly for noise that is then refused).
    if (how == AutoBand::kWholeTable && frf.size() > kMaxWholeTableLines) break;
    auto again = identify_frf_in(frf, options, how, band_suspect);
    if (!again || band_suspect) continue;
    again->warnings.push_back(
        std::string("the band around the highest line of |H| (a noise spike?) did not hold the "
                    "resonance; ") +
        (how == AutoBand::kWholeTable ? "the whole table was fitted instead"
                                      : "it was chosen around the peak of |H|'s 5-line average"));
    return again;
  }
  return id;
}

}  // namespace detail

}  // namespace sdofid
